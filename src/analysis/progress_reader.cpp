#include "ppos/analysis/progress_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "ppos/analysis/bag_reader.hpp"
#include "ppos/training/progress_format.hpp"

namespace ppos::analysis {

namespace {

// Far above any run's: a file beyond them is refused before it fills the memory.
constexpr std::size_t kMaxLineBytes = std::size_t{1} << 22;
constexpr std::size_t kMaxRows = std::size_t{1} << 23;
constexpr std::size_t kMaxEpisodesPerEvaluation = 1u << 20;

class Parser {
 public:
  Parser(const std::string& path) : path_(path) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw BagReadError(path_, "line " + std::to_string(line_) + ": " + what);
  }

  void next_line() { ++line_; }

  double real(const std::string& text, const std::string& column) const {
    if (text.empty()) fail("column " + column + " is empty");
    errno = 0;
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || errno == ERANGE) {
      fail("column " + column + ": '" + text + "' is not a number");
    }
    return x;
  }

  unsigned long long count(const std::string& text, const std::string& column) const {
    if (text.empty() || text[0] == '-')
      fail("column " + column + ": '" + text + "' is not a count");
    errno = 0;
    char* end = nullptr;
    const unsigned long long x = std::strtoull(text.c_str(), &end, 10);
    if (end != text.c_str() + text.size() || errno == ERANGE) {
      fail("column " + column + ": '" + text + "' is not a count");
    }
    return x;
  }

 private:
  std::string path_;
  long line_ = 0;
};

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> out;
  std::string item;
  std::stringstream in(line);
  while (std::getline(in, item, separator)) out.push_back(item);
  if (!line.empty() && line.back() == separator) out.emplace_back();
  return out;
}

}  // namespace

bool is_progress_file(const std::string& path) {
  return path.size() > 4 && path.compare(path.size() - 4, 4, ".csv") == 0;
}

RunRecord read_progress_record(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BagReadError(path, "cannot open the progress file");
  RunRecord run;
  run.source = path;
  Parser p(path);
  std::map<std::string, std::string> identity;
  std::string config;
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> at;
  std::string line;
  std::size_t rows = 0;
  bool first = true;
  while (std::getline(in, line)) {
    p.next_line();
    if (line.size() > kMaxLineBytes)
      p.fail("longer than " + std::to_string(kMaxLineBytes) + " bytes");
    if (in.eof()) {
      // The last line has no newline: a run killed while writing it.
      run.warnings.push_back("the last line is cut (a run killed while writing it): left out");
      break;
    }
    if (first) {
      if (line != training::kProgressFormatLine) {
        p.fail("not a ppos progress file (expected '" + std::string(training::kProgressFormatLine) +
               "')");
      }
      first = false;
      continue;
    }
    if (line.rfind("# ", 0) == 0) {
      const auto colon = line.find(": ");
      if (colon == std::string::npos) p.fail("an identity line without ': '");
      const std::string key = line.substr(2, colon - 2), value = line.substr(colon + 2);
      if (key.rfind("config.", 0) == 0) {
        config += key.substr(7) + " = " + value + "\n";
      } else {
        identity[key] = value;
      }
      continue;
    }
    if (columns.empty()) {
      columns = split(line, ',');
      for (std::size_t k = 0; k < columns.size(); ++k) at[columns[k]] = k;
      for (const char* needed : {"kind", "update", "epoch", "env_steps", "gradient_steps",
                                 "test_returns", "entropy", "clip_fraction"}) {
        if (!at.count(needed)) p.fail(std::string("the header has no column '") + needed + "'");
      }
      continue;
    }
    if (++rows > kMaxRows) p.fail("more than " + std::to_string(kMaxRows) + " rows");
    const std::vector<std::string> cells = split(line, ',');
    if (cells.size() != columns.size()) {
      p.fail(std::to_string(cells.size()) + " columns, the header has " +
             std::to_string(columns.size()));
    }
    const auto cell = [&](const char* name) -> const std::string& {
      const auto it = at.find(name);
      static const std::string none;
      return it == at.end() ? none : cells[it->second];
    };
    const auto real_or_zero = [&](const char* name) {
      const std::string& text = cell(name);
      return text.empty() ? 0.0 : p.real(text, name);
    };
    const std::string& kind = cell("kind");
    if (kind == "update") {
      ppos::UpdateStats u;
      u.update = p.count(cell("update"), "update");
      u.env_steps = p.count(cell("env_steps"), "env_steps");
      u.gradient_steps = p.count(cell("gradient_steps"), "gradient_steps");
      u.samples = static_cast<std::uint32_t>(p.count(cell("samples"), "samples"));
      u.minibatches = static_cast<std::uint32_t>(p.count(cell("minibatches"), "minibatches"));
      u.policy_loss = real_or_zero("policy_loss");
      u.value_loss = real_or_zero("value_loss");
      u.entropy = real_or_zero("entropy");
      u.approx_kl = real_or_zero("approx_kl");
      u.clip_fraction = real_or_zero("clip_fraction");
      u.max_ratio_deviation = real_or_zero("max_ratio_deviation");
      u.learning_rate = real_or_zero("learning_rate");
      u.grad_norm = real_or_zero("grad_norm");
      u.explained_variance = real_or_zero("explained_variance");
      u.steps_per_second = real_or_zero("steps_per_second");
      u.update_seconds = real_or_zero("update_seconds");
      u.simulator_seconds = real_or_zero("simulator_seconds");
      u.acting_seconds = real_or_zero("acting_seconds");
      u.updating_seconds = real_or_zero("updating_seconds");
      u.evaluating_seconds = real_or_zero("evaluating_seconds");
      run.updates.push_back(u);
      TrainingReturn r;
      r.update = u.update;
      r.env_steps = u.env_steps;
      r.gradient_steps = u.gradient_steps;
      const std::string& episodes = cell("train_episodes");
      r.episodes =
          episodes.empty() ? 0 : static_cast<std::uint32_t>(p.count(episodes, "train_episodes"));
      if (r.episodes > 0) {
        r.mean_return = p.real(cell("train_return"), "train_return");
        r.mean_length = p.real(cell("train_length"), "train_length");
      }
      run.training_returns.push_back(r);
    } else if (kind == "evaluation") {
      ppos::Evaluation e;
      e.epoch = static_cast<std::uint32_t>(p.count(cell("epoch"), "epoch"));
      e.env_steps = p.count(cell("env_steps"), "env_steps");
      e.gradient_steps = p.count(cell("gradient_steps"), "gradient_steps");
      e.mean_return = p.real(cell("test_return"), "test_return");
      e.std_return = real_or_zero("test_std");
      e.mean_length = real_or_zero("test_length");
      const std::vector<std::string> returns = split(cell("test_returns"), ';');
      if (returns.size() > kMaxEpisodesPerEvaluation) p.fail("too many test returns");
      for (const std::string& r : returns) e.returns.push_back(p.real(r, "test_returns"));
      e.episodes = static_cast<std::uint32_t>(e.returns.size());
      run.evaluations.push_back(std::move(e));
    } else {
      p.fail("a row of kind '" + kind + "' (expected update or evaluation)");
    }
  }
  if (first) throw BagReadError(path, "empty: not a ppos progress file");
  if (run.evaluations.empty()) {
    throw BagReadError(path,
                       "no evaluation row: Table 1 and the reward curves are built from the "
                       "end-of-epoch evaluations");
  }
  const auto field = [&](const char* key) -> std::string {
    const auto it = identity.find(key);
    if (it == identity.end())
      throw BagReadError(path, std::string("no identity line '# ") + key + "'");
    return it->second;
  };
  ppos::RunInfo& id = run.identity;
  Parser q(path);
  id.task = field("task");
  id.method = field("method");
  id.alpha = q.real(field("alpha"), "alpha");
  id.alpha_setting = field("alpha_setting");
  id.seed = q.count(field("seed"), "seed");
  id.total_steps = q.count(field("total_steps"), "total_steps");
  id.budget_unit = field("budget_unit");
  id.obs_dim = static_cast<std::uint32_t>(q.count(field("obs_dim"), "obs_dim"));
  id.act_dim = static_cast<std::uint32_t>(q.count(field("act_dim"), "act_dim"));
  id.num_envs = static_cast<std::uint32_t>(q.count(field("num_envs"), "num_envs"));
  id.ppos_version = field("ppos_version");
  const auto eps = config.find("eps = ");
  id.eps = eps == std::string::npos ? 0.2 : std::atof(config.c_str() + eps + 6);
  id.config = config;
  // Both in every progress file (since eb1fa9f, where the files began); missing, they read as
  // an older bag's run_info has them: "" and 0.
  if (const auto it = identity.find("test_policy"); it != identity.end()) {
    id.test_policy = it->second;
  }
  if (const auto it = identity.find("test_episodes"); it != identity.end()) {
    id.test_episodes = static_cast<std::uint32_t>(q.count(it->second, "test_episodes"));
  }
  std::stable_sort(
      run.evaluations.begin(), run.evaluations.end(),
      [](const ppos::Evaluation& a, const ppos::Evaluation& b) { return a.epoch < b.epoch; });
  // Both by update, stably: the training returns stay beside their updates.
  std::stable_sort(
      run.updates.begin(), run.updates.end(),
      [](const ppos::UpdateStats& a, const ppos::UpdateStats& b) { return a.update < b.update; });
  std::stable_sort(
      run.training_returns.begin(), run.training_returns.end(),
      [](const TrainingReturn& a, const TrainingReturn& b) { return a.update < b.update; });
  return run;
}

}  // namespace ppos::analysis
