#include "ppos/analysis/curves.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ppos/analysis/output_files.hpp"

namespace ppos::analysis {

const std::vector<CurveMetric>& all_curve_metrics() {
  static const std::vector<CurveMetric> kMetrics = {
      CurveMetric::kEvaluationReturn, CurveMetric::kTrainingReturn, CurveMetric::kEntropy,
      CurveMetric::kClipFraction, CurveMetric::kMaxRatioDeviation};
  return kMetrics;
}

std::string metric_name(CurveMetric metric) {
  switch (metric) {
    case CurveMetric::kEvaluationReturn:
      return "evaluation_return";
    case CurveMetric::kTrainingReturn:
      return "training_return";
    case CurveMetric::kEntropy:
      return "entropy";
    case CurveMetric::kClipFraction:
      return "clip_fraction";
    case CurveMetric::kMaxRatioDeviation:
      return "max_ratio_deviation";
  }
  throw std::logic_error("unknown curve metric");
}

std::string metric_label(CurveMetric metric) {
  switch (metric) {
    case CurveMetric::kEvaluationReturn:
      return "evaluation return (deterministic test episodes)";
    case CurveMetric::kTrainingReturn:
      return "training return (episodes ended since the previous update)";
    case CurveMetric::kEntropy:
      return "policy entropy (nats)";
    case CurveMetric::kClipFraction:
      return "fraction of samples with |r-1| > eps";
    case CurveMetric::kMaxRatioDeviation:
      return "max |r-1|";
  }
  throw std::logic_error("unknown curve metric");
}

std::string axis_name(XAxis x) {
  return x == XAxis::kGradientSteps ? "gradient_steps" : "env_steps";
}

XAxis parse_axis(const std::string& text) {
  if (text == "env_steps") return XAxis::kEnvSteps;
  if (text == "gradient_steps") return XAxis::kGradientSteps;
  throw std::invalid_argument("'" + text + "' is no axis: expected env_steps or gradient_steps");
}

std::string axis_label(XAxis x) {
  return x == XAxis::kGradientSteps ? "gradient steps" : "environment steps";
}

Series extract_series(const RunRecord& run, CurveMetric metric, XAxis x) {
  Series series;
  const auto add = [&series, x](const auto& msg, double value) {
    // A NaN (failed evaluation, empty update) would poison every mean it enters.
    const std::uint64_t at = x == XAxis::kGradientSteps ? msg.gradient_steps : msg.env_steps;
    if (!std::isnan(value)) series.push_back({static_cast<double>(at), value});
  };
  switch (metric) {
    case CurveMetric::kEvaluationReturn:
      for (const ppos::Evaluation& e : run.evaluations) add(e, e.mean_return);
      break;
    case CurveMetric::kTrainingReturn:
      for (const TrainingReturn& r : run.training_returns) add(r, r.mean_return);
      break;
    case CurveMetric::kEntropy:
      for (const ppos::UpdateStats& u : run.updates) add(u, u.entropy);
      break;
    case CurveMetric::kClipFraction:
      for (const ppos::UpdateStats& u : run.updates) add(u, u.clip_fraction);
      break;
    case CurveMetric::kMaxRatioDeviation:
      for (const ppos::UpdateStats& u : run.updates) add(u, u.max_ratio_deviation);
      break;
  }
  std::stable_sort(series.begin(), series.end(), [](const CurvePoint& a, const CurvePoint& b) {
    return a.env_steps < b.env_steps;
  });
  return series;
}

EnvStepGrid EnvStepGrid::covering(double max_env_steps, std::size_t bins) {
  if (bins == 0) throw std::invalid_argument("environment-step grid needs at least 1 bin");
  EnvStepGrid grid;
  grid.bins = bins;
  grid.width = max_env_steps > 0.0 ? max_env_steps / static_cast<double>(bins) : 1.0;
  return grid;
}

std::size_t EnvStepGrid::bin_of(double env_steps) const {
  if (env_steps <= 0.0) return 0;
  const auto bin = static_cast<std::size_t>(std::floor(env_steps / width));
  return std::min(bin, bins - 1);
}

EnvStepGrid grid_for_runs(const std::vector<const RunRecord*>& runs, std::size_t bins, XAxis x) {
  double max_env_steps = 0.0;
  for (const RunRecord* run : runs) {
    for (CurveMetric metric : all_curve_metrics()) {
      const Series series = extract_series(*run, metric, x);
      if (!series.empty()) max_env_steps = std::max(max_env_steps, series.back().env_steps);
    }
  }
  return EnvStepGrid::covering(max_env_steps, bins);
}

std::vector<std::optional<double>> resample(const Series& series, const EnvStepGrid& grid) {
  std::vector<std::optional<double>> values(grid.bins);
  if (series.empty()) return values;
  std::vector<double> sums(grid.bins, 0.0);
  std::vector<std::size_t> counts(grid.bins, 0);
  for (const CurvePoint& p : series) {
    const std::size_t bin = grid.bin_of(p.env_steps);
    sums[bin] += p.value;
    ++counts[bin];
  }
  const double first = series.front().env_steps;
  const double last = series.back().env_steps;
  for (std::size_t bin = 0; bin < grid.bins; ++bin) {
    if (counts[bin] > 0) {
      values[bin] = sums[bin] / static_cast<double>(counts[bin]);
      continue;
    }
    const double x = grid.centre(bin);
    if (x < first || x > last) continue;
    // The bin is empty, so samples lie strictly on both sides of its centre.
    const auto right =
        std::upper_bound(series.begin(), series.end(), x,
                         [](double value, const CurvePoint& p) { return value < p.env_steps; });
    if (right == series.begin() || right == series.end()) continue;
    const CurvePoint& r = *right;
    const CurvePoint& l = *(right - 1);
    const double span = r.env_steps - l.env_steps;
    values[bin] = span > 0.0 ? l.value + (r.value - l.value) * (x - l.env_steps) / span : l.value;
  }
  return values;
}

std::vector<AggregatePoint> aggregate(const std::vector<Series>& runs, const EnvStepGrid& grid) {
  std::vector<std::vector<std::optional<double>>> resampled;
  resampled.reserve(runs.size());
  for (const Series& series : runs) resampled.push_back(resample(series, grid));
  std::vector<AggregatePoint> points;
  for (std::size_t bin = 0; bin < grid.bins; ++bin) {
    std::vector<double> values;
    for (const auto& run : resampled) {
      if (run[bin]) values.push_back(*run[bin]);
    }
    if (values.empty()) continue;
    points.push_back({grid.centre(bin), summarize_seeds(values)});
  }
  return points;
}

std::string aggregate_csv(const std::vector<AggregatePoint>& points, XAxis x) {
  std::ostringstream csv;
  csv << axis_name(x) << ",mean,std,ci60_low,ci60_high,runs\n";
  for (const AggregatePoint& p : points) {
    csv << csv_number(p.env_steps) << "," << csv_number(p.summary.mean) << ","
        << csv_number(p.summary.std) << "," << csv_number(p.summary.low) << ","
        << csv_number(p.summary.high) << "," << p.summary.n << "\n";
  }
  return csv.str();
}

std::string seeds_csv(const std::vector<Series>& runs, const std::vector<std::string>& names,
                      const EnvStepGrid& grid, XAxis x) {
  if (names.size() != runs.size()) {
    throw std::invalid_argument("seeds_csv: " + std::to_string(names.size()) + " names for " +
                                std::to_string(runs.size()) + " runs");
  }
  std::vector<std::vector<std::optional<double>>> resampled;
  for (const Series& series : runs) resampled.push_back(resample(series, grid));
  std::ostringstream csv;
  csv << axis_name(x);
  for (const std::string& name : names) csv << "," << csv_field(name);
  csv << "\n";
  for (std::size_t bin = 0; bin < grid.bins; ++bin) {
    const bool any = std::any_of(resampled.begin(), resampled.end(),
                                 [bin](const auto& run) { return run[bin].has_value(); });
    if (!any) continue;
    csv << csv_number(grid.centre(bin));
    for (const auto& run : resampled) csv << "," << (run[bin] ? csv_number(*run[bin]) : "nan");
    csv << "\n";
  }
  return csv.str();
}

namespace {

/// aggregate_csv_path() below the output directory.
std::string aggregate_csv_relative_path(const GroupKey& key, CurveMetric metric) {
  return "aggregate/" + group_file_stem(key) + "_" + metric_name(metric) + ".csv";
}

/// seeds_csv_path() below the output directory.
std::string seeds_csv_relative_path(const GroupKey& key, CurveMetric metric) {
  return "aggregate/" + group_file_stem(key) + "_" + metric_name(metric) + "_seeds.csv";
}

}  // namespace

std::string aggregate_csv_path(const std::string& out_dir, const GroupKey& key,
                               CurveMetric metric) {
  return (std::filesystem::path(out_dir) / aggregate_csv_relative_path(key, metric)).string();
}

std::string seeds_csv_path(const std::string& out_dir, const GroupKey& key, CurveMetric metric) {
  return (std::filesystem::path(out_dir) / seeds_csv_relative_path(key, metric)).string();
}

RunCsv run_csv(const RunRecord& run) {
  RunCsv files;
  std::ostringstream evaluations, episodes, updates;
  evaluations << "epoch,env_steps,mean_return,std_return,mean_length,episodes\n";
  for (const ppos::Evaluation& e : run.evaluations) {
    evaluations << e.epoch << "," << e.env_steps << "," << csv_number(e.mean_return) << ","
                << csv_number(e.std_return) << "," << csv_number(e.mean_length) << "," << e.episodes
                << "\n";
  }
  episodes << "env_steps,episode_return,length,terminated,mean_entropy\n";
  for (const ppos::Episode& e : run.episodes) {
    episodes << e.env_steps << "," << csv_number(e.episode_return) << "," << e.length << ","
             << (e.terminated ? 1 : 0) << "," << csv_number(e.mean_entropy) << "\n";
  }
  updates << "update,env_steps,entropy,clip_fraction,max_ratio_deviation,approx_kl,"
             "policy_loss,value_loss,learning_rate,steps_per_second,train_episodes,train_return\n";
  for (std::size_t k = 0; k < run.updates.size(); ++k) {
    const ppos::UpdateStats& u = run.updates[k];
    const bool trained = k < run.training_returns.size();
    updates << u.update << "," << u.env_steps << "," << csv_number(u.entropy) << ","
            << csv_number(u.clip_fraction) << "," << csv_number(u.max_ratio_deviation) << ","
            << csv_number(u.approx_kl) << "," << csv_number(u.policy_loss) << ","
            << csv_number(u.value_loss) << "," << csv_number(u.learning_rate) << ","
            << csv_number(u.steps_per_second) << ","
            << (trained ? std::to_string(run.training_returns[k].episodes) : "") << ","
            << (trained ? csv_number(run.training_returns[k].mean_return) : "") << "\n";
  }
  files.evaluations = evaluations.str();
  files.episodes = episodes.str();
  files.updates = updates.str();
  return files;
}

CurveFiles write_curves(const std::vector<RunGroup>& groups, const std::string& out_dir,
                        std::size_t bins, XAxis x) {
  CurveFiles written;
  const std::filesystem::path root(out_dir);

  // Raw series, one label per bag.
  std::set<std::string> labels;
  for (const RunGroup& group : groups) {
    for (const RunRecord* run : group.runs) {
      std::string label = run_label(*run);
      for (int suffix = 2; !labels.insert(label).second; ++suffix) {
        label = run_label(*run) + "_" + std::to_string(suffix);
      }
      const RunCsv csv = run_csv(*run);
      const std::pair<const char*, const std::string*> files[] = {
          {"_evaluations.csv", &csv.evaluations},
          {"_episodes.csv", &csv.episodes},
          {"_updates.csv", &csv.updates}};
      for (const auto& [suffix, text] : files) {
        const std::string relative = "runs/" + label + suffix;
        write_text_file((root / relative).string(), *text);
        written.run_files.push_back(relative);
      }
    }
  }

  // One grid per task, so that the curves of its methods and alphas share their x values.
  std::map<std::string, std::vector<const RunRecord*>> task_runs;
  for (const RunGroup& group : groups) {
    auto& runs = task_runs[group.key.task];
    runs.insert(runs.end(), group.runs.begin(), group.runs.end());
  }
  std::map<std::string, EnvStepGrid> task_grid;
  for (const auto& [task, runs] : task_runs) task_grid[task] = grid_for_runs(runs, bins, x);

  for (const RunGroup& group : groups) {
    std::vector<std::string> names;
    for (const RunRecord* run : group.runs)
      names.push_back("seed" + std::to_string(run->identity.seed));
    const EnvStepGrid& grid = task_grid.at(group.key.task);
    for (CurveMetric metric : all_curve_metrics()) {
      std::vector<Series> series;
      for (const RunRecord* run : group.runs) series.push_back(extract_series(*run, metric, x));
      write_text_file(aggregate_csv_path(out_dir, group.key, metric),
                      aggregate_csv(aggregate(series, grid), x));
      write_text_file(seeds_csv_path(out_dir, group.key, metric),
                      seeds_csv(series, names, grid, x));
      written.aggregate_files.push_back(aggregate_csv_relative_path(group.key, metric));
      written.aggregate_files.push_back(seeds_csv_relative_path(group.key, metric));
    }
  }
  return written;
}

}  // namespace ppos::analysis
