#include "ppos/analysis/table1.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "ppos/analysis/output_files.hpp"

namespace ppos::analysis {

namespace {

/// The alpha of `cell` as shown: "0.3", or "0.195633 (auto)".
std::string cell_alpha_label(const Table1Cell& cell) {
  return alpha_label(cell.key.alpha.value_or(0.0), cell_alpha_is_auto(cell));
}

/// `mean ± std (n=seeds[, alpha=a])`; the std of a single seed is "n/a".
std::string cell_text(const Table1Cell& cell, bool with_alpha) {
  std::string text = format_significant(cell.summary.mean) + " ± ";
  text += cell.summary.n < 2 ? std::string("n/a") : format_significant(cell.summary.std);
  text += " (n=" + std::to_string(cell.summary.n);
  if (with_alpha && cell.key.alpha) text += ", alpha=" + cell_alpha_label(cell);
  return text + ")";
}

std::string bold(const std::string& text) {
  return "**" + text + "**";
}

}  // namespace

ScoreWindow centred_window(std::size_t best, std::size_t count, std::size_t window) {
  if (count == 0 || window == 0 || best >= count) {
    throw std::invalid_argument("centred window of " + std::to_string(window) + " around " +
                                std::to_string(best) + " of " + std::to_string(count));
  }
  ScoreWindow w;
  w.best = best;
  if (count <= window) {
    w.end = count;
    return w;
  }
  w.begin = best >= window / 2 ? best - window / 2 : 0;
  if (w.begin + window > count) w.begin = count - window;
  w.end = w.begin + window;
  return w;
}

ScoreWindow score_window(const std::vector<double>& returns, std::size_t window) {
  if (returns.empty()) throw std::invalid_argument("score window of an empty return sequence");
  if (window == 0) throw std::invalid_argument("score window of size 0");
  // The first maximum; NaN (a failed evaluation) is never the best.
  std::size_t best = 0;
  bool found = false;
  for (std::size_t i = 0; i < returns.size(); ++i) {
    if (std::isnan(returns[i])) continue;
    if (!found || returns[i] > returns[best]) best = i;
    found = true;
  }
  return centred_window(best, returns.size(), window);
}

double window_score(const std::vector<double>& returns, std::size_t window) {
  const ScoreWindow w = score_window(returns, window);
  double sum = 0.0;
  for (std::size_t i = w.begin; i < w.end; ++i) sum += returns[i];
  return sum / static_cast<double>(w.end - w.begin);
}

Table1 compute_table1(const std::vector<RunGroup>& groups, std::size_t window) {
  if (window == 0) throw std::invalid_argument("Table 1 window must be at least 1 evaluation");
  Table1 table;
  table.window = window;
  for (const RunGroup& group : groups) {
    Table1Cell cell;
    cell.key = group.key;
    std::vector<double> scores;
    for (const RunRecord* run : group.runs) {
      const std::vector<double> returns = evaluation_returns(*run);
      if (returns.empty()) throw std::runtime_error(run->source + ": no evaluations to score");
      RunScore score;
      score.run = run;
      score.window = score_window(returns, window);
      score.score = window_score(returns, window);
      scores.push_back(score.score);
      cell.runs.push_back(score);
    }
    cell.summary = summarize_seeds(scores);
    table.cells.push_back(std::move(cell));
  }

  // Columns: the paper's three methods always (so the layout is the paper's), then any other.
  std::set<std::tuple<int, std::string>> methods = {{0, "ppo"}, {1, "pporb"}, {2, "ppos"}};
  for (const Table1Cell& cell : table.cells) {
    methods.emplace(paper_method_rank(cell.key.method), cell.key.method);
  }
  for (const auto& [rank, method] : methods) table.methods.push_back(method);

  // Rows: groups come sorted by task in paper order, so one task's cells are contiguous.
  for (std::size_t i = 0; i < table.cells.size(); ++i) {
    const Table1Cell& cell = table.cells[i];
    if (table.rows.empty() || table.rows.back().task != cell.key.task) {
      Table1Row row;
      row.task = cell.key.task;
      row.obs_dim = cell.runs.front().run->identity.obs_dim;
      row.act_dim = cell.runs.front().run->identity.act_dim;
      table.rows.push_back(row);
    }
    Table1Row& row = table.rows.back();
    ++row.alpha_count[cell.key.method];
    auto shown = row.shown.find(cell.key.method);
    if (shown == row.shown.end()) {
      row.shown[cell.key.method] = i;
    } else if (cell.summary.mean > table.cells[shown->second].summary.mean) {
      shown->second = i;
    }
  }
  return table;
}

std::vector<double> cell_scores(const Table1Cell& cell) {
  std::vector<double> scores;
  scores.reserve(cell.runs.size());
  for (const RunScore& run : cell.runs) scores.push_back(run.score);
  return scores;
}

std::string cell_method_label(const Table1& table, const Table1Cell& cell) {
  std::string label = display_method(cell.key.method);
  for (const Table1Row& row : table.rows) {
    if (row.task != cell.key.task || !cell.key.alpha) continue;
    const auto count = row.alpha_count.find(cell.key.method);
    if (count != row.alpha_count.end() && count->second > 1) {
      label += " alpha=" + cell_alpha_label(cell);
    }
  }
  return label;
}

bool cell_alpha_is_auto(const Table1Cell& cell) {
  return cell.key.alpha && !cell.runs.empty() &&
         std::all_of(cell.runs.begin(), cell.runs.end(), [](const RunScore& score) {
           return score.run->identity.alpha_setting == "auto";
         });
}

std::string cell_alpha_text(const Table1Cell& cell) {
  return cell.key.alpha ? format_alpha(*cell.key.alpha) : std::string();
}

std::string cell_csv_key(const Table1Cell& cell) {
  return csv_field(cell.key.task) + "," + csv_field(cell.key.method) + "," + cell_alpha_text(cell);
}

std::string format_significant(double value, int digits) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (value == 0.0) return "0";
  const int magnitude = static_cast<int>(std::floor(std::log10(std::fabs(value))));
  const int decimals = std::clamp(digits - 1 - magnitude, 0, 15);
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  return text;
}

std::string format_with_interval(double value, double low, double high) {
  std::string text = format_significant(value);
  if (!std::isnan(low) && !std::isnan(high)) {
    text += " [" + format_significant(low) + ", " + format_significant(high) + "]";
  }
  return text;
}

std::string table1_markdown(const Table1& table) {
  std::ostringstream md;
  md << "Table 1: per run, the mean evaluation return over the " << table.window
     << " evaluations (epochs) around its best one; mean ± sample standard deviation "
        "(n - 1 denominator) over seeds; n = seeds.\n\n";
  md << "| task | obs dim | act dim |";
  for (const std::string& method : table.methods) md << " " << display_method(method) << " |";
  md << "\n|---|---|---|";
  for (std::size_t i = 0; i < table.methods.size(); ++i) md << "---|";
  md << "\n";
  for (const Table1Row& row : table.rows) {
    // The best mean of the row is bold, as in the paper, when there is something to compare.
    double best = -HUGE_VAL;
    for (const auto& [method, index] : row.shown) {
      best = std::max(best, table.cells[index].summary.mean);
    }
    md << "| " << row.task << " | " << row.obs_dim << " | " << row.act_dim << " |";
    for (const std::string& method : table.methods) {
      const auto shown = row.shown.find(method);
      if (shown == row.shown.end()) {
        md << " — |";
        continue;
      }
      const Table1Cell& cell = table.cells[shown->second];
      const std::string text = cell_text(cell, row.alpha_count.at(method) > 1);
      md << " " << (row.shown.size() > 1 && cell.summary.mean == best ? bold(text) : text) << " |";
    }
    md << "\n";
  }
  return md.str();
}

std::string alpha_sweep_markdown(const Table1& table) {
  std::ostringstream md;
  bool any = false;
  for (const Table1Row& row : table.rows) {
    for (const auto& [method, count] : row.alpha_count) {
      if (count < 2) continue;
      if (!any) {
        md << "Alpha sweep: the Table 1 statistic per alpha value (bold: the alpha shown in "
              "Table 1).\n\n| task | obs dim | method | alpha | return |\n|---|---|---|---|---|\n";
        any = true;
      }
      for (std::size_t i = 0; i < table.cells.size(); ++i) {
        const Table1Cell& cell = table.cells[i];
        if (cell.key.task != row.task || cell.key.method != method) continue;
        const std::string text = cell_text(cell, false);
        md << "| " << row.task << " | " << row.obs_dim << " | " << display_method(method) << " | "
           << cell_alpha_label(cell) << " | " << (row.shown.at(method) == i ? bold(text) : text)
           << " |\n";
      }
    }
  }
  return md.str();
}

std::string table1_csv(const Table1& table) {
  std::ostringstream csv;
  csv << "task,method,alpha,obs_dim,act_dim,seeds,mean,std,shown_in_table1\n";
  for (const Table1Row& row : table.rows) {
    for (std::size_t i = 0; i < table.cells.size(); ++i) {
      const Table1Cell& cell = table.cells[i];
      if (cell.key.task != row.task) continue;
      csv << cell_csv_key(cell) << "," << row.obs_dim << "," << row.act_dim << "," << cell.summary.n
          << "," << csv_number(cell.summary.mean) << "," << csv_number(cell.summary.std) << ","
          << (row.shown.at(cell.key.method) == i ? 1 : 0) << "\n";
    }
  }
  return csv.str();
}

std::string run_scores_csv(const Table1& table) {
  std::ostringstream csv;
  csv << "bag,task,method,alpha,seed,evaluations,best_epoch,best_return,window_first_epoch,"
         "window_last_epoch,score\n";
  for (const Table1Cell& cell : table.cells) {
    for (const RunScore& score : cell.runs) {
      const RunRecord& run = *score.run;
      csv << csv_field(run.source) << "," << csv_field(run.identity.task) << ","
          << csv_field(run.identity.method) << "," << format_alpha(run.identity.alpha) << ","
          << run.identity.seed << "," << run.evaluations.size() << ","
          << run.evaluations[score.window.best].epoch << ","
          << csv_number(run.evaluations[score.window.best].mean_return) << ","
          << run.evaluations[score.window.begin].epoch << ","
          << run.evaluations[score.window.end - 1].epoch << "," << csv_number(score.score) << "\n";
    }
  }
  return csv.str();
}

}  // namespace ppos::analysis
