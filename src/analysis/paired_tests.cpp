#include "ppos/analysis/paired_tests.hpp"

#include <algorithm>
#include <boost/math/distributions/non_central_t.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "ppos/analysis/method_comparison.hpp"
#include "ppos/analysis/output_files.hpp"
#include "ppos/analysis/seed_statistics.hpp"

namespace ppos::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kLevel = 0.95;
const char* const kRivals[] = {"ppo", "pporb"};

/// The noncentrality at which P(T <= t) = `target` for T noncentral t with `dof`: the cdf falls
/// as the noncentrality grows, so the root is bracketed around t and found by TOMS 748. NaN when
/// Boost cannot evaluate the distribution there.
double noncentrality_at(double t, double dof, double target) {
  const auto excess = [&](double ncp) {
    return boost::math::cdf(boost::math::non_central_t(dof, ncp), t) - target;
  };
  try {
    double step = 2.0 + std::fabs(t);
    double low = t - step, high = t + step;
    for (int k = 0; k < 64 && excess(low) < 0.0; ++k) low -= (step *= 2.0);
    for (int k = 0; k < 64 && excess(high) > 0.0; ++k) high += (step *= 2.0);
    if (excess(low) < 0.0 || excess(high) > 0.0) return kNaN;
    std::uintmax_t iterations = 200;
    const auto root = boost::math::tools::toms748_solve(
        excess, low, high, boost::math::tools::eps_tolerance<double>(45), iterations);
    return 0.5 * (root.first + root.second);
  } catch (const std::exception&) {  // boost::math::evaluation_error, overflow_error
    return kNaN;
  }
}

/// The first score of every seed of `cell`.
std::map<std::uint64_t, double> scores_by_seed(const Table1Cell& cell) {
  std::map<std::uint64_t, double> scores;
  for (const RunScore& run : cell.runs) scores.emplace(run.run->identity.seed, run.score);
  return scores;
}

std::string number(double value) {
  return format_significant(value);
}

/// `mine` − `other` on the seeds both have.
PairedComparison compare_cells(const Table1Cell& mine, const Table1Cell& other) {
  PairedComparison c;
  c.ppos = &mine;
  c.rival = &other;
  const std::map<std::uint64_t, double> ours = scores_by_seed(mine);
  std::vector<double> differences;
  for (const auto& [seed, score] : scores_by_seed(other)) {
    const auto found = ours.find(seed);
    if (found == ours.end()) continue;
    c.seeds.push_back(seed);
    differences.push_back(found->second - score);
  }
  if (!differences.empty()) c.test = paired_t_test(differences);
  return c;
}

/// Holm's adjustment over the comparisons that have a p value.
void adjust_family(std::vector<PairedComparison>& comparisons) {
  std::vector<double> p;
  for (const PairedComparison& c : comparisons) p.push_back(c.test.p_value);
  const std::vector<double> adjusted = holm_adjust(p);
  for (std::size_t k = 0; k < comparisons.size(); ++k) comparisons[k].p_holm = adjusted[k];
}

std::ptrdiff_t tests_in(const std::vector<PairedComparison>& comparisons) {
  return std::count_if(comparisons.begin(), comparisons.end(),
                       [](const auto& c) { return !std::isnan(c.test.p_value); });
}

const char* const kTableHead =
    "| task | comparison | pairs | mean d [95% CI] | t | dof | p | p (Holm) | g [95% CI] "
    "|\n|---|---|---|---|---|---|---|---|---|\n";

const char* const kEffectSize =
    "g: Hedges' g_z = J(pairs − 1) · mean(d) / sd(d), with the exact 95% interval of the "
    "population mean(d)/sd(d) from the noncentral t (not shrunk by J; none below 3 pairs)";

/// One Markdown row per comparison: d = `ppos` − `rival`.
std::string comparison_rows(const Table1& table, const std::vector<PairedComparison>& comparisons) {
  std::ostringstream md;
  for (const PairedComparison& c : comparisons) {
    const PairedTest& t = c.test;
    md << "| " << c.ppos->key.task << " | " << cell_method_label(table, *c.ppos) << " − "
       << cell_method_label(table, *c.rival) << " | " << t.n << " | ";
    if (t.n == 0) {
      md << "— | | | | | |\n";
      continue;
    }
    md << format_with_interval(t.mean_difference, t.ci_low, t.ci_high) << " | "
       << (t.n < 2 ? "" : number(t.t)) << " | " << (t.n < 2 ? "" : number(t.dof)) << " | "
       << format_p_value(t.p_value) << " | " << format_p_value(c.p_holm) << " | "
       << (std::isnan(t.hedges_g) ? std::string("—")
                                  : format_with_interval(t.hedges_g, t.g_low, t.g_high))
       << " |\n";
  }
  return md.str();
}

std::string comparisons_csv(const std::vector<PairedComparison>& comparisons) {
  std::ostringstream csv;
  csv << "task,method,alpha,vs_method,vs_alpha,pairs,seeds,mean_difference,std_difference,"
         "ci95_low,ci95_high,t,dof,p_value,p_holm,hedges_g,g_ci95_low,g_ci95_high\n";
  for (const PairedComparison& c : comparisons) {
    const PairedTest& t = c.test;
    std::string seeds;
    for (std::uint64_t seed : c.seeds) seeds += (seeds.empty() ? "" : ";") + std::to_string(seed);
    csv << cell_csv_key(*c.ppos) << "," << csv_field(c.rival->key.method) << ","
        << cell_alpha_text(*c.rival) << "," << t.n << "," << seeds;
    for (double x : {t.mean_difference, t.std_difference, t.ci_low, t.ci_high, t.t, t.dof,
                     t.p_value, c.p_holm, t.hedges_g, t.g_low, t.g_high}) {
      csv << "," << csv_number(x);
    }
    csv << "\n";
  }
  return csv.str();
}

}  // namespace

double hedges_correction(double dof) {
  if (!(dof > 1.0)) return kNaN;
  return std::exp(std::lgamma(0.5 * dof) - 0.5 * std::log(0.5 * dof) -
                  std::lgamma(0.5 * (dof - 1.0)));
}

PairedTest paired_t_test(const std::vector<double>& differences) {
  if (differences.empty()) throw std::invalid_argument("paired t-test of no pairs");
  PairedTest r;
  r.n = differences.size();
  r.mean_difference = mean(differences);
  r.std_difference = sample_std(differences);
  r.dof = static_cast<double>(r.n) - 1.0;
  if (r.n < 2) return r;
  const double n = static_cast<double>(r.n);
  const double se = r.std_difference / std::sqrt(n);
  if (se == 0.0) {
    // Every pair differs by the same amount: certainly apart, or certainly not.
    r.t = r.mean_difference == 0.0 ? 0.0 : std::copysign(HUGE_VAL, r.mean_difference);
    r.p_value = r.mean_difference == 0.0 ? 1.0 : 0.0;
    r.ci_low = r.ci_high = r.mean_difference;
    return r;
  }
  r.t = r.mean_difference / se;
  r.p_value = student_t_two_sided_p(r.t, r.dof);
  const double half = student_t_quantile(0.5 * (1.0 + kLevel), r.dof) * se;
  r.ci_low = r.mean_difference - half;
  r.ci_high = r.mean_difference + half;
  if (r.n < 3) return r;
  const double d_z = r.mean_difference / r.std_difference;
  r.hedges_g = hedges_correction(r.dof) * d_z;
  r.g_low = noncentrality_at(r.t, r.dof, 0.5 * (1.0 + kLevel)) / std::sqrt(n);
  r.g_high = noncentrality_at(r.t, r.dof, 0.5 * (1.0 - kLevel)) / std::sqrt(n);
  return r;
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!std::isnan(p[k])) order.push_back(k);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> adjusted(p.size(), kNaN);
  const double m = static_cast<double>(order.size());
  double running = 0.0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    running = std::max(running, std::min(1.0, (m - static_cast<double>(i)) * p[order[i]]));
    adjusted[order[i]] = running;
  }
  return adjusted;
}

std::vector<PairedComparison> paired_comparisons(const Table1& table) {
  std::vector<PairedComparison> comparisons;
  for (const Table1Row& row : table.rows) {
    for (const Table1Cell& ppos : table.cells) {
      if (ppos.key.task != row.task || ppos.key.method != "ppos") continue;
      for (const char* rival_method : kRivals) {
        for (const Table1Cell& rival : table.cells) {
          if (rival.key.task != row.task || rival.key.method != rival_method) continue;
          comparisons.push_back(compare_cells(ppos, rival));
        }
      }
    }
  }
  adjust_family(comparisons);
  return comparisons;
}

std::vector<PairedComparison> alpha_rule_comparisons(const Table1& table) {
  std::vector<PairedComparison> comparisons;
  for (const Table1Row& row : table.rows) {
    for (const auto& [method, count] : row.alpha_count) {
      if (count < 2) continue;
      for (const Table1Cell& rule : table.cells) {
        if (rule.key.task != row.task || rule.key.method != method || !cell_alpha_is_auto(rule)) {
          continue;
        }
        for (const Table1Cell& other : table.cells) {
          if (other.key.task == row.task && other.key.method == method && &other != &rule) {
            comparisons.push_back(compare_cells(other, rule));
          }
        }
      }
    }
  }
  adjust_family(comparisons);
  return comparisons;
}

std::string paired_tests_markdown(const Table1& table) {
  const std::vector<PairedComparison> comparisons = paired_comparisons(table);
  std::ostringstream md;
  if (comparisons.empty()) {
    md << "Paired comparisons of the Table 1 scores by seed: no task has runs of PPOS and of PPO "
          "or PPORB, nothing to pair.\n";
  } else {
    md << "Paired comparisons of the Table 1 scores (per run: the mean evaluation return over "
          "the "
       << table.window
       << " evaluations around its best one). A seed gives every method the same initial "
          "networks and environment streams, so PPOS and each rival are compared on the seeds "
          "both ran: d = PPOS − rival, seed by seed. t: paired t-test, two-sided, dof = pairs − "
          "1; p (Holm): Holm's step-down adjustment over the "
       << tests_in(comparisons) << " tests of this table (all tasks, both rivals); " << kEffectSize
       << ".\n\n"
       << kTableHead;
  }
  md << comparison_rows(table, comparisons);
  md << "\nPer cell: the mean Table 1 score over seeds with its 95% percentile-bootstrap "
        "interval ("
     << kBootstrapResamples << " resamples of the seeds, generator seed " << kBootstrapSeed
     << "; none for a single seed).\n\n| task | method | seeds | mean [95% bootstrap CI] |\n"
        "|---|---|---|---|\n";
  for (const Table1Cell& cell : table.cells) {
    const BootstrapInterval b = bootstrap_mean_interval(cell_scores(cell));
    md << "| " << cell.key.task << " | " << cell_method_label(table, cell) << " | " << b.n << " | "
       << format_with_interval(b.mean, b.low, b.high) << " |\n";
  }
  return md.str();
}

std::string paired_tests_csv(const Table1& table) {
  return comparisons_csv(paired_comparisons(table));
}

std::string alpha_rule_markdown(const Table1& table) {
  const std::vector<PairedComparison> comparisons = alpha_rule_comparisons(table);
  if (comparisons.empty()) {
    return "The alpha rule: no method was run with several alpha values one of which is `auto`, "
           "nothing to compare.\n";
  }
  std::ostringstream md;
  md << "The alpha rule, alpha(|O|) = 0.3333 exp(−0.0048 |O|) (`alpha: auto`), against every "
        "other alpha of the sweep, paired by seed: d = that alpha − auto, on the Table 1 "
        "scores. t: paired t-test, two-sided, dof = pairs − 1; p (Holm): Holm's step-down "
        "adjustment over the "
     << tests_in(comparisons) << " tests of this table; " << kEffectSize << ".\n\n"
     << kTableHead << comparison_rows(table, comparisons);
  return md.str();
}

std::string alpha_rule_csv(const Table1& table) {
  return comparisons_csv(alpha_rule_comparisons(table));
}

std::string cell_bootstrap_csv(const Table1& table) {
  std::ostringstream csv;
  csv << "task,method,alpha,seeds,mean,boot_ci95_low,boot_ci95_high\n";
  for (const Table1Cell& cell : table.cells) {
    const BootstrapInterval b = bootstrap_mean_interval(cell_scores(cell));
    csv << cell_csv_key(cell) << "," << b.n << "," << csv_number(b.mean) << "," << csv_number(b.low)
        << "," << csv_number(b.high) << "\n";
  }
  return csv.str();
}

}  // namespace ppos::analysis
