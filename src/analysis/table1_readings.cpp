#include "ppos/analysis/table1_readings.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "ppos/analysis/method_comparison.hpp"
#include "ppos/analysis/output_files.hpp"
#include "ppos/analysis/seed_statistics.hpp"

namespace ppos::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_over(const std::vector<double>& values, std::size_t begin, std::size_t end) {
  double sum = 0.0;
  for (std::size_t i = begin; i < end; ++i) sum += values[i];
  return sum / static_cast<double>(end - begin);
}

/// The Table 1 mean of `values` (NaN when there are none).
double windowed(const std::vector<double>& values, std::size_t window) {
  if (values.empty()) return kNaN;
  const ScoreWindow w = score_window(values, window);
  return mean_over(values, w.begin, w.end);
}

/// Per evaluation epoch, the episode-weighted training return of its updates; epochs without
/// training episodes are left out.
std::vector<double> training_returns_per_epoch(const RunRecord& run) {
  std::vector<double> epochs;
  std::size_t next = 0;
  for (const ppos::Evaluation& e : run.evaluations) {
    double sum = 0.0, episodes = 0.0;
    for (;
         next < run.training_returns.size() && run.training_returns[next].env_steps <= e.env_steps;
         ++next) {
      const TrainingReturn& r = run.training_returns[next];
      if (r.episodes == 0) continue;
      sum += r.mean_return * r.episodes;
      episodes += r.episodes;
    }
    if (episodes > 0.0) epochs.push_back(sum / episodes);
  }
  return epochs;
}

/// The test returns with a window of updates around the update after which the best ran.
double test_returns_over_updates(const RunRecord& run, std::size_t window) {
  const std::vector<double> returns = evaluation_returns(run);
  if (returns.empty()) return kNaN;
  // Position of evaluation k: the updates at or below its environment steps.
  std::vector<std::size_t> position(run.evaluations.size());
  for (std::size_t k = 0; k < run.evaluations.size(); ++k) {
    position[k] = static_cast<std::size_t>(
        std::upper_bound(
            run.updates.begin(), run.updates.end(), run.evaluations[k].env_steps,
            [](std::uint64_t steps, const ppos::UpdateStats& u) { return steps < u.env_steps; }) -
        run.updates.begin());
  }
  const std::size_t best = score_window(returns, window).best;
  const ScoreWindow w = centred_window(position[best], run.updates.size() + 1, window);
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t k = 0; k < returns.size(); ++k) {
    if (position[k] < w.begin || position[k] >= w.end) continue;
    sum += returns[k];
    ++count;
  }
  return sum / static_cast<double>(count);  // the best itself is in the window
}

std::string series_name(ReturnSeries s) {
  return s == ReturnSeries::kTest ? "test" : "training";
}

std::string unit_name(IterationUnit u) {
  return u == IterationUnit::kEvaluation ? "evaluation" : "update";
}

std::string summary_text(const ReadingSummary& s, bool population) {
  if (s.n == 0) return "—";
  const double spread = population ? s.population_std : s.sample_std;
  return format_significant(s.mean) + " ± " +
         (std::isnan(spread) ? std::string("n/a") : format_significant(spread)) +
         " (n=" + std::to_string(s.n) + ")";
}

}  // namespace

const std::vector<Reading>& all_readings() {
  static const std::vector<Reading> kReadings = {
      {ReturnSeries::kTest, IterationUnit::kEvaluation},
      {ReturnSeries::kTest, IterationUnit::kUpdate},
      {ReturnSeries::kTraining, IterationUnit::kUpdate},
      {ReturnSeries::kTraining, IterationUnit::kEvaluation},
  };
  return kReadings;
}

std::string describe_reading(const Reading& reading, std::size_t window) {
  return series_name(reading.series) + " returns, " + std::to_string(window) + " " +
         (reading.unit == IterationUnit::kEvaluation ? "evaluations (epochs)"
                                                     : "updates (collects)") +
         " around the best";
}

double reading_score(const RunRecord& run, const Reading& reading, std::size_t window) {
  if (window == 0) throw std::invalid_argument("Table 1 reading with a window of 0");
  if (reading.series == ReturnSeries::kTest) {
    return reading.unit == IterationUnit::kEvaluation ? windowed(evaluation_returns(run), window)
                                                      : test_returns_over_updates(run, window);
  }
  return windowed(reading.unit == IterationUnit::kUpdate ? update_training_returns(run)
                                                         : training_returns_per_epoch(run),
                  window);
}

ReadingSummary summarize_reading(const Table1Cell& cell, const Reading& reading,
                                 std::size_t window) {
  std::vector<double> scores;
  for (const RunScore& run : cell.runs) {
    const double score = reading_score(*run.run, reading, window);
    if (!std::isnan(score)) scores.push_back(score);
  }
  ReadingSummary s;
  s.n = scores.size();
  if (scores.empty()) {
    s.mean = s.sample_std = s.population_std = kNaN;
    return s;
  }
  s.mean = mean(scores);
  s.sample_std = sample_std(scores);
  s.population_std = population_std(scores);
  return s;
}

std::string readings_markdown(const Table1& table) {
  std::ostringstream md;
  md << "Table 1 in each reading of the paper's \"mean of the average return over " << table.window
     << " iterations around the best reward, ± standard deviation over ten random seeds\": test "
        "returns (the evaluation after each epoch) or training returns (per update, the mean "
        "return of the training episodes that ended since the previous update); an iteration "
        "an evaluation epoch or an update (a collect); the standard deviation over seeds with "
        "the n − 1 or the n denominator. Per run, the mean over the window centred on its best "
        "value; mean ± std (n = runs with a value) over seeds. The first row is Table 1.\n";
  for (const Table1Row& row : table.rows) {
    std::vector<const Table1Cell*> cells;
    for (const Table1Cell& cell : table.cells) {
      if (cell.key.task == row.task) cells.push_back(&cell);
    }
    md << "\n#### " << row.task << " (|O| = " << row.obs_dim << ")\n\n| reading |";
    for (const Table1Cell* cell : cells) md << " " << cell_method_label(table, *cell) << " |";
    md << "\n|---|";
    for (std::size_t k = 0; k < cells.size(); ++k) md << "---|";
    md << "\n";
    for (const Reading& reading : all_readings()) {
      std::vector<ReadingSummary> summaries;
      for (const Table1Cell* cell : cells) {
        summaries.push_back(summarize_reading(*cell, reading, table.window));
      }
      for (bool population : {false, true}) {
        md << "| " << describe_reading(reading, table.window) << "; std "
           << (population ? "n" : "n − 1") << " |";
        for (const ReadingSummary& s : summaries) md << " " << summary_text(s, population) << " |";
        md << "\n";
      }
    }
    md << "| paper (ten seeds) |";
    for (const Table1Cell* cell : cells)
      md << " " << paper_cell_text(row.task, cell->key.method) << " |";
    md << "\n";
  }
  return md.str();
}

std::string readings_csv(const Table1& table) {
  std::ostringstream csv;
  csv << "task,method,alpha,series,iteration,window,std_denominator,seeds,mean,std,paper_mean,"
         "paper_std\n";
  for (const Table1Cell& cell : table.cells) {
    const std::optional<SeedSummary> paper = paper_table1_cell(cell.key.task, cell.key.method);
    for (const Reading& reading : all_readings()) {
      const ReadingSummary s = summarize_reading(cell, reading, table.window);
      for (bool population : {false, true}) {
        csv << cell_csv_key(cell) << "," << series_name(reading.series) << ","
            << unit_name(reading.unit) << "," << table.window << "," << (population ? "n" : "n-1")
            << "," << s.n << "," << csv_number(s.mean) << ","
            << csv_number(population ? s.population_std : s.sample_std) << ","
            << (paper ? csv_number(paper->mean) : "") << ","
            << (paper ? csv_number(paper->std) : "") << "\n";
      }
    }
  }
  return csv.str();
}

}  // namespace ppos::analysis
