#include "ppos/analysis/gnuplot_figures.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "ppos/analysis/bootstrap.hpp"
#include "ppos/analysis/curves.hpp"
#include "ppos/analysis/output_files.hpp"

extern char** environ;

namespace ppos::analysis {

namespace {

/// Exit status of a finished child, or why it did not run.
struct ProcessResult {
  bool started = false;
  int exit_status = -1;  ///< -1 when killed by a signal
  std::string output;    ///< stdout and stderr, interleaved
  std::string start_error;
};

/// Runs argv[0] (looked up in PATH) in `working_dir` (empty: the current one), with stdin from
/// /dev/null and stdout+stderr captured. No shell, so no quoting of paths is needed.
ProcessResult run_process(const std::vector<std::string>& argv, const std::string& working_dir) {
  ProcessResult result;
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) {
    result.start_error = std::string("pipe: ") + std::strerror(errno);
    return result;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 2);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);
  if (!working_dir.empty()) posix_spawn_file_actions_addchdir_np(&actions, working_dir.c_str());

  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int spawn_error = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  if (spawn_error != 0) {
    close(pipe_fds[0]);
    result.start_error = std::strerror(spawn_error);
    return result;
  }
  result.started = true;
  char buffer[4096];
  for (;;) {
    const ssize_t n = read(pipe_fds[0], buffer, sizeof(buffer));
    if (n > 0) {
      result.output.append(buffer, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  close(pipe_fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  // posix_spawn reports a failed exec (no such program) as exit status 127.
  result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// `text` as a gnuplot single-quoted string (no escapes inside; a quote is doubled).
std::string quoted(const std::string& text) {
  std::string q = "'";
  for (char c : text) {
    q += c;
    if (c == '\'') q += '\'';
  }
  return q + "'";
}

/// `lines` as one gnuplot double-quoted string of several lines ("\n" breaks a line there).
std::string quoted_lines(const std::vector<std::string>& lines) {
  std::string q = "\"";
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i > 0) q += "\\n";
    for (char c : lines[i]) {
      if (c == '"' || c == '\\') q += '\\';
      q += c;
    }
  }
  return q + "\"";
}

const char* const kMethodColours[] = {"#1f77b4", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};
const char* const kSweepColours[] = {"#e41a1c", "#377eb8", "#4daf4a", "#984ea3",
                                     "#ff7f00", "#a65628", "#f781bf", "#999999"};
constexpr const char* kBandNote =
    "mean over seeds, shaded: 60% confidence band of the mean, thin: each seed";

std::string method_colour(const std::string& method) {
  return kMethodColours[std::min(paper_method_rank(method), 3)];
}

/// Terminal, output and the settings every figure shares.
std::string preamble(const std::string& name, const std::string& terminal,
                     const GnuplotOptions& options) {
  std::ostringstream gp;
  gp << "# Drawn by ppos_analyze; run from the output directory: gnuplot figures/" << name
     << ".gp\n";
  // libgd's png terminal needs truecolor for the transparent bands.
  gp << "set terminal " << terminal << (terminal == "png" ? " truecolor" : "") << " size "
     << options.width << "," << options.height << " noenhanced font ',11'\n";
  gp << "set output " << quoted("figures/" + name + ".png") << "\n";
  gp << "set datafile separator ','\n";
  gp << "set grid\nset key below horizontal\n";
  gp << "set style fill transparent solid 0.2 noborder\n";
  return gp.str();
}

/// One curve: its aggregated and per-seed CSV files, colour and legend entry.
struct Line {
  std::string csv;        ///< relative to the output directory
  std::string seeds_csv;  ///< relative to the output directory
  std::size_t seeds = 0;  ///< its columns after the first
  std::string colour;     ///< "#rrggbb"
  std::string title;
};

Line group_line(const RunGroup& group, CurveMetric metric, const std::string& colour,
                const std::string& title) {
  return {aggregate_csv_path("", group.key, metric), seeds_csv_path("", group.key, metric),
          group.runs.size(), colour, title};
}

/// A figure of mean curves with their 60% bands over environment steps.
std::string band_plot(const std::string& name, const std::string& title, const std::string& ylabel,
                      const std::vector<Line>& lines, const std::string& extra_plot,
                      const std::string& terminal, const GnuplotOptions& options) {
  std::ostringstream gp;
  gp << preamble(name, terminal, options);
  gp << "set title " << quoted_lines({title, kBandNote}) << "\n";
  gp << "set xlabel " << quoted(options.x_label) << "\nset ylabel " << quoted(ylabel) << "\n";
  gp << "set format x '%.0s%c'\n";  // 250k, 1M
  gp << "plot ";
  std::string separator;
  // Every seed first, thin and half transparent ('#AARRGGBB'), so that bands and means lie over
  // them; columns of the seeds' file: x, one per seed.
  for (const Line& line : lines) {
    gp << separator << "for [c=2:" << line.seeds + 1 << "] " << quoted(line.seeds_csv)
       << " skip 1 using 1:c with lines lw 0.7 lc rgb " << quoted("#80" + line.colour.substr(1))
       << " notitle";
    separator = ", \\\n     ";
  }
  for (const Line& line : lines) {
    // Columns: env_steps, mean, std, ci60_low, ci60_high, runs.
    gp << separator << quoted(line.csv) << " skip 1 using 1:4:5 with filledcurves lc rgb "
       << quoted(line.colour) << " notitle, \\\n     " << quoted(line.csv)
       << " skip 1 using 1:2 with lines lw 2 lc rgb " << quoted(line.colour) << " title "
       << quoted(line.title);
  }
  if (!extra_plot.empty()) gp << ", \\\n     " << extra_plot;
  gp << "\n";
  return gp.str();
}

/// Whether any run of the group has samples of `metric` (an empty CSV cannot be plotted).
bool has_data(const RunGroup& group, CurveMetric metric) {
  for (const RunRecord* run : group.runs) {
    if (!extract_series(*run, metric).empty()) return true;
  }
  return false;
}

const RunGroup* find_group(const std::vector<RunGroup>& groups, const GroupKey& key) {
  for (const RunGroup& group : groups) {
    if (group.key == key) return &group;
  }
  return nullptr;
}

/// The sweep of `method` on `row`'s task in numbers: each alpha's Table 1 score per seed (a
/// thin line joins one seed's scores, as every alpha ran the same seeds) and their mean with
/// its 95% bootstrap interval, beside the paper's rule (dashed) and PPO's mean (dotted) when
/// the task has PPO cells.
std::string alpha_scores_plot(const std::string& name, const Table1& table, const Table1Row& row,
                              const std::string& method, const std::string& terminal,
                              const GnuplotOptions& options) {
  std::ostringstream gp;
  gp << preamble(name, terminal, options);
  std::map<std::uint64_t, std::vector<std::pair<double, double>>> by_seed;  // (alpha, score)
  std::ostringstream means;
  std::string ppo_mean;
  double max_alpha = 0.0;
  for (const Table1Cell& cell : table.cells) {
    if (cell.key.task != row.task) continue;
    if (cell.key.method == "ppo") ppo_mean = csv_number(cell.summary.mean);
    if (cell.key.method != method || !cell.key.alpha) continue;
    const double alpha = *cell.key.alpha;
    max_alpha = std::max(max_alpha, alpha);
    for (const RunScore& score : cell.runs) {
      by_seed[score.run->identity.seed].push_back({alpha, score.score});
    }
    const BootstrapInterval b = bootstrap_mean_interval(cell_scores(cell));
    means << csv_number(alpha) << "," << csv_number(b.mean) << ","
          << csv_number(std::isnan(b.low) ? b.mean : b.low) << ","
          << csv_number(std::isnan(b.high) ? b.mean : b.high) << "\n";
  }
  gp << "$seeds << EOD\n";
  for (auto& [seed, points] : by_seed) {
    std::sort(points.begin(), points.end());
    for (const auto& [alpha, score] : points)
      gp << csv_number(alpha) << "," << csv_number(score) << "\n";
    gp << "\n";  // a blank line ends one seed's line
  }
  gp << "EOD\n$means << EOD\n" << means.str() << "EOD\n";
  const double rule = paper_alpha_regression(row.obs_dim);
  gp << "set title "
     << quoted_lines({row.task + " (|O|=" + std::to_string(row.obs_dim) +
                          "): " + display_method(method) + " Table 1 statistic per alpha",
                      "thin: each seed; points: mean over seeds, bars: 95% "
                      "bootstrap interval"})
     << "\n";
  gp << "set xlabel 'alpha'\nset ylabel 'Table 1 statistic (evaluation return)'\n";
  gp << "set xrange [-0.02:" << csv_number(std::max(max_alpha, rule) * 1.08 + 0.02) << "]\n";
  gp << "set arrow from " << csv_number(rule) << ", graph 0 to " << csv_number(rule)
     << ", graph 1 nohead dt 2 lw 1.5 lc rgb 'black'\n";
  // No band between the alphas: nothing was run there.
  gp << "plot $seeds using 1:2 with linespoints lw 0.8 pt 7 ps 0.5 lc rgb '#60707070' title "
        "'each seed', \\\n     $means using 1:2:3:4 with yerrorbars pt 7 "
     << "ps 1.3 lw 1.5 lc rgb " << quoted(method_colour(method)) << " title "
     << quoted(display_method(method) + " mean") << ", \\\n     1/0 with lines dt 2 lw 1.5 lc rgb "
     << "'black' title " << quoted("the paper's rule: alpha = " + format_alpha(rule));
  if (!ppo_mean.empty()) {
    gp << ", \\\n     " << ppo_mean << " with lines dt 3 lw 1.5 lc rgb "
       << quoted(method_colour("ppo")) << " title 'PPO mean'";
  }
  gp << "\n";
  return gp.str();
}

std::string seeds_text(const RunGroup& group) {
  return " (n=" + std::to_string(group.runs.size()) + ")";
}

}  // namespace

std::optional<std::string> detect_png_terminal(const std::string& executable) {
  for (const char* terminal : {"pngcairo", "png"}) {
    const ProcessResult r =
        run_process({executable, "-e", std::string("set terminal ") + terminal}, "");
    // 127: the shell convention for "no such program", which is also what posix_spawnp's
    // child reports when the exec fails.
    if (!r.started || r.exit_status == 127) return std::nullopt;
    if (r.exit_status == 0) return std::string(terminal);
  }
  return std::nullopt;
}

void run_gnuplot(const std::string& executable, const std::string& working_dir,
                 const std::string& script) {
  // The child changes directory before it executes: a relative path to gnuplot must not be
  // resolved from there. A bare name is looked up in PATH.
  const std::string program = executable.find('/') == std::string::npos
                                  ? executable
                                  : std::filesystem::absolute(executable).string();
  const ProcessResult r = run_process({program, script}, working_dir);
  const std::string where = (std::filesystem::path(working_dir) / script).string();
  if (!r.started) {
    throw std::runtime_error(where + ": cannot run " + executable + ": " + r.start_error);
  }
  if (r.exit_status != 0) {
    throw std::runtime_error(where + ": " + executable + " failed (exit status " +
                             std::to_string(r.exit_status) + "): " + r.output);
  }
}

double paper_alpha_regression(double obs_dim) {
  return 0.3333 * std::exp(-0.0048 * obs_dim);
}

std::vector<Figure> figure_scripts(const std::vector<RunGroup>& groups, const Table1& table,
                                   const std::string& terminal, const GnuplotOptions& options) {
  std::vector<Figure> figures;
  for (const Table1Row& row : table.rows) {
    const std::string task = row.task;
    const std::string dims = " (|O|=" + std::to_string(row.obs_dim) + ")";
    // One line per method: the alpha Table 1 shows when several were run.
    std::vector<const RunGroup*> shown;
    for (const std::string& method : table.methods) {
      const auto it = row.shown.find(method);
      if (it == row.shown.end()) continue;
      if (const RunGroup* group = find_group(groups, table.cells[it->second].key)) {
        shown.push_back(group);
      }
    }
    std::set<double> eps_values;
    for (const RunGroup* group : shown) {
      for (const RunRecord* run : group->runs) eps_values.insert(run->identity.eps);
    }
    for (CurveMetric metric : all_curve_metrics()) {
      std::vector<Line> lines;
      for (const RunGroup* group : shown) {
        if (!has_data(*group, metric)) continue;
        std::string title = display_method(group->key.method);
        if (group->key.alpha && row.alpha_count.at(group->key.method) > 1) {
          title += " alpha=" + alpha_label(*group->key.alpha, group->runs);
        }
        lines.push_back(group_line(*group, metric, method_colour(group->key.method),
                                   title + seeds_text(*group)));
      }
      if (lines.empty()) continue;
      // The clip range is what max |r - 1| is measured against.
      std::string extra;
      if (metric == CurveMetric::kMaxRatioDeviation && eps_values.size() == 1) {
        extra = csv_number(*eps_values.begin()) +
                " with lines dt 2 lw 1 lc rgb 'black' title 'eps (clip range)'";
      }
      const std::string name = file_name_safe(task) + "_" + metric_name(metric);
      figures.push_back({name, band_plot(name, task + dims + ": " + metric_label(metric),
                                         metric_label(metric), lines, extra, terminal, options)});
    }

    // Fig. 5: one method run with several alpha values.
    for (const auto& [method, count] : row.alpha_count) {
      if (count < 2) continue;
      std::vector<Line> lines;
      std::size_t colour = 0;
      for (const RunGroup& group : groups) {
        if (group.key.task != task || group.key.method != method) continue;
        if (!has_data(group, CurveMetric::kEvaluationReturn)) continue;
        lines.push_back(group_line(
            group, CurveMetric::kEvaluationReturn, kSweepColours[colour++ % 8],
            "alpha=" + alpha_label(group.key.alpha.value_or(0.0), group.runs) + seeds_text(group)));
      }
      const std::string name = file_name_safe(task) + "_" + file_name_safe(method) + "_alpha_sweep";
      figures.push_back(
          {name,
           band_plot(name,
                     task + dims + ": " + display_method(method) + " evaluation return per alpha",
                     metric_label(CurveMetric::kEvaluationReturn), lines, "", terminal, options)});
      const std::string scores =
          file_name_safe(task) + "_" + file_name_safe(method) + "_alpha_scores";
      figures.push_back({scores, alpha_scores_plot(scores, table, row, method, terminal, options)});
    }
  }

  // Fig. 6: the best alpha of every (task, method) run with several, against |O|.
  std::map<std::string, std::vector<std::pair<std::uint32_t, std::string>>> best_by_method;
  std::map<std::string, std::vector<double>> best_alpha_by_method;
  double max_obs_dim = 0.0;
  for (const Table1Row& row : table.rows) {
    for (const auto& [method, count] : row.alpha_count) {
      if (count < 2) continue;
      const Table1Cell& best = table.cells[row.shown.at(method)];
      best_by_method[method].push_back({row.obs_dim, row.task});
      best_alpha_by_method[method].push_back(best.key.alpha.value_or(0.0));
      max_obs_dim = std::max(max_obs_dim, static_cast<double>(row.obs_dim));
    }
  }
  if (!best_by_method.empty()) {
    const std::string name = "alpha_vs_obs_dim";
    std::ostringstream gp;
    gp << preamble(name, terminal, options);
    for (const auto& [method, points] : best_by_method) {
      gp << "$" << file_name_safe(method) << " << EOD\n";
      for (std::size_t i = 0; i < points.size(); ++i) {
        std::string label = points[i].second;
        std::replace(label.begin(), label.end(), ',', ' ');
        gp << points[i].first << "," << csv_number(best_alpha_by_method[method][i]) << "," << label
           << "\n";
      }
      gp << "EOD\n";
    }
    gp << "set title 'best alpha (highest Table 1 statistic) against observation dimension'\n";
    gp << "set xlabel 'observation dimension |O|'\nset ylabel 'alpha'\n";
    gp << "set xrange [0:" << csv_number(std::max(400.0, std::ceil(max_obs_dim * 1.1))) << "]\n";
    gp << "set yrange [0:*]\nset samples 400\n";
    gp << "plot 0.3333*exp(-0.0048*x) with lines lw 2 lc rgb 'black' title "
          "'paper: alpha = 0.3333 exp(-0.0048 |O|)'";
    for (const auto& [method, points] : best_by_method) {
      const std::string block = "$" + file_name_safe(method);
      gp << ", \\\n     " << block << " using 1:2 with points pt 7 ps 1.5 lc rgb "
         << quoted(method_colour(method)) << " title "
         << quoted(display_method(method) + " best alpha") << ", \\\n     " << block
         << " using 1:2:3 with labels offset char 1,1 left notitle";
    }
    gp << "\n";
    figures.push_back({name, gp.str()});
  }
  return figures;
}

std::vector<std::string> draw_figures(const std::vector<RunGroup>& groups, const Table1& table,
                                      const std::string& out_dir, const std::string& terminal,
                                      const GnuplotOptions& options) {
  std::vector<std::string> pngs;
  const std::filesystem::path root(out_dir);
  std::filesystem::create_directories(root / "figures");
  for (const Figure& figure : figure_scripts(groups, table, terminal, options)) {
    const std::string script = "figures/" + figure.name + ".gp";
    write_text_file((root / script).string(), figure.script);
    run_gnuplot(options.executable, out_dir, script);
    pngs.push_back((root / "figures" / (figure.name + ".png")).string());
  }
  return pngs;
}

}  // namespace ppos::analysis
