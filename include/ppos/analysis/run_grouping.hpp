#pragma once
/// @file
/// Which runs are pooled over seeds: same task, same method and, for methods that use it, the
/// same alpha. Also the order tasks and methods are shown in (the paper's).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ppos/analysis/run_record.hpp"

namespace ppos::analysis {

/// What the runs of one group share.
struct GroupKey {
  std::string task;
  std::string method;           ///< lower case, as published
  std::optional<double> alpha;  ///< empty for methods that do not use alpha (PPO)
};

/// Paper order: tasks Humanoid, Ant, HalfCheetah, Swimmer, Reacher, then the others by name;
/// methods PPO, PPORB, PPOS, then the others by name; alpha ascending.
bool operator<(const GroupKey& a, const GroupKey& b);
bool operator==(const GroupKey& a, const GroupKey& b);

/// Position of a task in the paper's Table 1 (0 = Humanoid ... 4 = Reacher); tasks the paper
/// did not run all get 5, and are then ordered by name.
int paper_task_rank(const std::string& task);
/// Position of a method in the paper's columns (0 = ppo, 1 = pporb, 2 = ppos, others 3).
int paper_method_rank(const std::string& method);
/// Method as the paper writes it: "PPO", "PPORB", "PPOS" (others upper-cased).
std::string display_method(const std::string& method);

/// The seeds of one experiment.
struct RunGroup {
  GroupKey key;
  std::vector<const RunRecord*> runs;  ///< in input order; point into the caller's vector
};

/// Groups `runs` by GroupKey, in paper order. Alpha values are compared after rounding to 6
/// significant digits (what format_alpha() prints), so 0.3 and 0.30000000001 are one group.
/// The returned pointers stay valid as long as `runs` is not modified.
std::vector<RunGroup> group_runs(const std::vector<RunRecord>& runs);

/// Warnings about a grouping that would make a mean over seeds misleading: runs of one group
/// that differ in eps or environment-step budget, runs of one task with other dimensions, and
/// two bags with the same identity (the same seed counted twice). Each names the bags.
std::vector<std::string> grouping_warnings(const std::vector<RunGroup>& groups);

/// format_alpha(`alpha`), followed by " (auto)" when every one of `runs` was given `alpha: auto`
/// (the paper's rule, 0.3333 exp(-0.0048 |O|), of the task's observation size) and there is at
/// least one.
std::string alpha_label(double alpha, const std::vector<const RunRecord*>& runs);
/// format_alpha(`alpha`), followed by " (auto)" when `given_auto`.
std::string alpha_label(double alpha, bool given_auto);

/// "HalfCheetah PPOS" or, when alpha matters, "HalfCheetah PPOS alpha=0.3".
std::string describe_group(const GroupKey& key);

/// File-name stem of a group: `<task>_<method>[_alpha<a>]`.
std::string group_file_stem(const GroupKey& key);

}  // namespace ppos::analysis
