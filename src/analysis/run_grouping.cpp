#include "ppos/analysis/run_grouping.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <tuple>

namespace ppos::analysis {

namespace {

/// Alpha as grouped: rounded to what format_alpha() prints.
double grouping_alpha(double alpha) {
  return std::strtod(format_alpha(alpha).c_str(), nullptr);
}

}  // namespace

int paper_task_rank(const std::string& task) {
  static const char* const kPaperTasks[] = {"Humanoid", "Ant", "HalfCheetah", "Swimmer", "Reacher"};
  for (int i = 0; i < 5; ++i) {
    if (task == kPaperTasks[i]) return i;
  }
  return 5;
}

int paper_method_rank(const std::string& method) {
  if (method == "ppo") return 0;
  if (method == "pporb") return 1;
  if (method == "ppos") return 2;
  return 3;
}

std::string display_method(const std::string& method) {
  std::string upper = method;
  for (char& c : upper) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return upper;
}

bool operator<(const GroupKey& a, const GroupKey& b) {
  // An absent alpha (PPO) sorts first; alpha values ascending.
  return std::make_tuple(paper_task_rank(a.task), a.task, paper_method_rank(a.method), a.method,
                         a.alpha.has_value(), a.alpha.value_or(0.0)) <
         std::make_tuple(paper_task_rank(b.task), b.task, paper_method_rank(b.method), b.method,
                         b.alpha.has_value(), b.alpha.value_or(0.0));
}

bool operator==(const GroupKey& a, const GroupKey& b) {
  return a.task == b.task && a.method == b.method && a.alpha == b.alpha;
}

std::vector<RunGroup> group_runs(const std::vector<RunRecord>& runs) {
  std::map<GroupKey, std::vector<const RunRecord*>> by_key;
  for (const RunRecord& run : runs) {
    GroupKey key{run.identity.task, run.identity.method, std::nullopt};
    if (method_uses_alpha(run.identity.method)) key.alpha = grouping_alpha(run.identity.alpha);
    by_key[key].push_back(&run);
  }
  std::vector<RunGroup> groups;
  for (auto& [key, members] : by_key) groups.push_back(RunGroup{key, std::move(members)});
  return groups;
}

std::vector<std::string> grouping_warnings(const std::vector<RunGroup>& groups) {
  std::vector<std::string> warnings;
  // Table 1 shows one obs dim and act dim per task.
  std::map<std::string, const RunRecord*> first_of_task;
  for (const RunGroup& group : groups) {
    for (const RunRecord* run : group.runs) {
      const RunRecord* first = first_of_task.emplace(group.key.task, run).first->second;
      if (run->identity.obs_dim != first->identity.obs_dim ||
          run->identity.act_dim != first->identity.act_dim) {
        warnings.push_back(group.key.task + ": " + run->source + " has other dimensions than " +
                           first->source + "; Table 1 shows those of " + first->source);
      }
    }
  }
  for (const RunGroup& group : groups) {
    const RunRecord& first = *group.runs.front();
    const std::string what = describe_group(group.key);
    for (const RunRecord* run : group.runs) {
      const ppos::RunInfo& a = first.identity;
      const ppos::RunInfo& b = run->identity;
      if (a.eps != b.eps || a.total_steps != b.total_steps) {
        warnings.push_back(what + ": " + run->source + " differs from " + first.source +
                           " in eps or total_steps; the mean over seeds mixes them");
      }
    }
    std::map<std::uint64_t, const RunRecord*> by_seed;
    for (const RunRecord* run : group.runs) {
      auto [it, inserted] = by_seed.emplace(run->identity.seed, run);
      if (!inserted) {
        warnings.push_back(what + ": " + run->source + " and " + it->second->source +
                           " are the same run (seed " + std::to_string(run->identity.seed) +
                           "); both are counted as seeds");
      }
    }
  }
  return warnings;
}

std::string alpha_label(double alpha, const std::vector<const RunRecord*>& runs) {
  const bool all_auto = !runs.empty() && std::all_of(runs.begin(), runs.end(), [](const auto* run) {
    return run->identity.alpha_setting == "auto";
  });
  return alpha_label(alpha, all_auto);
}

std::string alpha_label(double alpha, bool given_auto) {
  return format_alpha(alpha) + (given_auto ? " (auto)" : "");
}

std::string describe_group(const GroupKey& key) {
  std::string text = key.task + " " + display_method(key.method);
  if (key.alpha) text += " alpha=" + format_alpha(*key.alpha);
  return text;
}

std::string group_file_stem(const GroupKey& key) {
  std::string stem = file_name_safe(key.task) + "_" + file_name_safe(key.method);
  if (key.alpha) stem += "_alpha" + format_alpha(*key.alpha);
  return stem;
}

}  // namespace ppos::analysis
