#include "ppos/analysis/method_comparison.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "ppos/analysis/output_files.hpp"
#include "ppos/analysis/run_grouping.hpp"

namespace ppos::analysis {

namespace {

constexpr double kInterval = 0.95;
const char* const kRivals[] = {"ppo", "pporb"};

/// The cell Table 1 shows for `method` in `row`, or nullptr.
const Table1Cell* shown_cell(const Table1& table, const Table1Row& row, const std::string& method) {
  const auto shown = row.shown.find(method);
  return shown == row.shown.end() ? nullptr : &table.cells[shown->second];
}

std::string number(double value) {
  return format_significant(value);
}

}  // namespace

std::string paper_cell_text(const std::string& task, const std::string& method) {
  const std::optional<SeedSummary> paper = paper_table1_cell(task, method);
  return paper ? number(paper->mean) + " ± " + number(paper->std) : "—";
}

double student_t_two_sided_p(double t, double dof) {
  if (!(dof > 0.0)) throw std::invalid_argument("t test: degrees of freedom must be > 0");
  if (std::isnan(t)) return std::numeric_limits<double>::quiet_NaN();
  if (std::isinf(t)) return 0.0;
  return student_t_upper_tail(std::fabs(t), dof) * 2.0;
}

WelchTest welch_t_test(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2 || b.size() < 2) {
    throw std::invalid_argument("Welch's t-test needs at least 2 values per sample, got " +
                                std::to_string(a.size()) + " and " + std::to_string(b.size()));
  }
  const double na = static_cast<double>(a.size());
  const double nb = static_cast<double>(b.size());
  const double va = std::pow(sample_std(a), 2) / na;  // squared standard errors
  const double vb = std::pow(sample_std(b), 2) / nb;
  WelchTest test;
  test.difference = mean(a) - mean(b);
  if (va + vb == 0.0) {
    // No spread at all: the means differ for certain, or not at all.
    test.dof = na + nb - 2.0;
    test.t = test.difference == 0.0 ? 0.0 : std::copysign(HUGE_VAL, test.difference);
    test.p_value = test.difference == 0.0 ? 1.0 : 0.0;
    return test;
  }
  test.t = test.difference / std::sqrt(va + vb);
  test.dof = (va + vb) * (va + vb) / (va * va / (na - 1.0) + vb * vb / (nb - 1.0));
  test.p_value = student_t_two_sided_p(test.t, test.dof);
  return test;
}

std::optional<SeedSummary> paper_table1_cell(const std::string& task, const std::string& method) {
  // The paper's Table 1 (mean, std over ten seeds), in the order PPO, PPORB, PPOS.
  static const std::map<std::string, std::array<std::pair<double, double>, 3>> kPaper = {
      {"Humanoid", {{{473.3, 61.18}, {499.4, 59.15}, {535.6, 59.67}}}},
      {"Ant", {{{2481, 380.6}, {2582, 404.9}, {2964, 189.3}}}},
      {"HalfCheetah", {{{2625, 164.5}, {2341, 399.7}, {2684, 191.1}}}},
      {"Swimmer", {{{53.68, 5.126}, {57.89, 2.733}, {57.50, 1.744}}}},
      {"Reacher", {{{-4.306, 0.053}, {-4.294, 0.061}, {-4.290, 0.053}}}},
  };
  static const std::map<std::string, int> kColumn = {{"ppo", 0}, {"pporb", 1}, {"ppos", 2}};
  const auto row = kPaper.find(task);
  const auto column = kColumn.find(method);
  if (row == kPaper.end() || column == kColumn.end()) return std::nullopt;
  SeedSummary cell;
  cell.n = 10;
  cell.mean = row->second[column->second].first;
  cell.std = row->second[column->second].second;
  cell.low = cell.high = std::numeric_limits<double>::quiet_NaN();
  return cell;
}

std::string method_comparison_markdown(const Table1& table) {
  std::ostringstream md;
  md << "Per task and method: our Table 1 score, mean over seeds with its 95% confidence interval "
        "(Student t), beside the paper's mean ± std over ten seeds; then PPOS against PPO and "
        "PPORB, unpaired (the seeds taken as independent samples): difference of means, Welch's "
        "t, its degrees of freedom and the two-sided p value, not adjusted for multiple tests. "
        "The paired tests by seed are in paired_tests.md.\n\n";
  md << "| task | method | seeds | ours: mean [95% CI] | paper | PPOS − it | Welch t | dof | p |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (const Table1Row& row : table.rows) {
    const Table1Cell* ppos = shown_cell(table, row, "ppos");
    for (const std::string& method : table.methods) {
      const Table1Cell* cell = shown_cell(table, row, method);
      if (cell == nullptr) continue;
      const SeedSummary ci = summarize_seeds(cell_scores(*cell), kInterval);
      md << "| " << row.task << " | " << display_method(method) << " | " << ci.n << " | "
         << number(ci.mean);
      if (ci.n >= 2) md << " [" << number(ci.low) << ", " << number(ci.high) << "]";
      md << " | " << paper_cell_text(row.task, method) << " |";
      if (method != "ppos" && ppos != nullptr && ppos->runs.size() >= 2 && ci.n >= 2) {
        const WelchTest test = welch_t_test(cell_scores(*ppos), cell_scores(*cell));
        md << " " << number(test.difference) << " | " << number(test.t) << " | " << number(test.dof)
           << " | " << format_p_value(test.p_value) << " |\n";
      } else {
        md << " | | | |\n";
      }
    }
  }
  return md.str();
}

std::string method_comparison_csv(const Table1& table) {
  std::ostringstream csv;
  csv << "task,method,seeds,mean,std,ci95_low,ci95_high,paper_mean,paper_std,vs_method,"
         "difference,t,dof,p_value\n";
  for (const Table1Row& row : table.rows) {
    for (const std::string& method : table.methods) {
      const Table1Cell* cell = shown_cell(table, row, method);
      if (cell == nullptr) continue;
      const SeedSummary ci = summarize_seeds(cell_scores(*cell), kInterval);
      const std::optional<SeedSummary> paper = paper_table1_cell(row.task, method);
      const std::string prefix =
          csv_field(row.task) + "," + csv_field(method) + "," + std::to_string(ci.n) + "," +
          csv_number(ci.mean) + "," + csv_number(ci.std) + "," + csv_number(ci.low) + "," +
          csv_number(ci.high) + "," + (paper ? csv_number(paper->mean) : "") + "," +
          (paper ? csv_number(paper->std) : "") + ",";
      bool wrote = false;
      if (method == "ppos" && ci.n >= 2) {
        for (const char* rival : kRivals) {
          const Table1Cell* other = shown_cell(table, row, rival);
          if (other == nullptr || other->runs.size() < 2) continue;
          const WelchTest test = welch_t_test(cell_scores(*cell), cell_scores(*other));
          csv << prefix << rival << "," << csv_number(test.difference) << "," << csv_number(test.t)
              << "," << csv_number(test.dof) << "," << csv_number(test.p_value) << "\n";
          wrote = true;
        }
      }
      if (!wrote) csv << prefix << ",,,,\n";
    }
  }
  return csv.str();
}

}  // namespace ppos::analysis
