#include "ppos/training/progress_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "ppos/core/durable_file.hpp"
#include "ppos/training/training_run.hpp"

namespace ppos::training {

namespace {

/// Shortest text that reads back as the same double (returns, which Table 1 is built from).
std::string exact(double x) {
  char out[32];
  std::snprintf(out, sizeof(out), "%.17g", x);
  return out;
}

/// Six significant digits: losses, rates and other diagnostics.
std::string brief(double x) {
  char out[32];
  std::snprintf(out, sizeof(out), "%.6g", x);
  return out;
}

std::string join(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t k = 0; k < cells.size(); ++k) line += (k ? "," : "") + cells[k];
  return line + "\n";
}

/// The value of column `name` in a row split at commas.
const std::string& cell(const std::vector<std::string>& row, const std::string& name) {
  const std::vector<std::string>& columns = progress_columns();
  for (std::size_t k = 0; k < columns.size() && k < row.size(); ++k)
    if (columns[k] == name) return row[k];
  static const std::string none;
  return none;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

/// The lines of an existing file of the same identity that a resumed run keeps.
std::string kept_rows(const std::string& path, const std::string& head, long keep_updates,
                      long keep_epochs) {
  std::ifstream in(path);
  if (!in) return "";
  std::string text, line;
  std::string file_head;
  std::vector<std::string> rows;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // a last line without its newline was cut: not a row
    if (!line.empty() && line[0] == '#') {
      file_head += line + "\n";
    } else if (line.rfind("kind,", 0) == 0) {
      file_head += line + "\n";
    } else {
      rows.push_back(line);
    }
  }
  if (file_head != head) return "";  // another run's file (or another format): start afresh
  for (const std::string& row : rows) {
    const std::vector<std::string> cells = split(row);
    const std::string& kind = cell(cells, "kind");
    try {
      if (kind == "update" && std::stol(cell(cells, "update")) <= keep_updates) {
        text += row + "\n";
      } else if (kind == "evaluation" && std::stol(cell(cells, "epoch")) <= keep_epochs) {
        text += row + "\n";
      }
    } catch (const std::exception&) {
      // A row that does not parse is dropped with the ones after the checkpoint.
    }
  }
  return text;
}

}  // namespace

const std::vector<std::string>& progress_columns() {
  static const std::vector<std::string> columns = {"kind",
                                                   "update",
                                                   "epoch",
                                                   "env_steps",
                                                   "gradient_steps",
                                                   "samples",
                                                   "minibatches",
                                                   "policy_loss",
                                                   "value_loss",
                                                   "entropy",
                                                   "approx_kl",
                                                   "clip_fraction",
                                                   "max_ratio_deviation",
                                                   "learning_rate",
                                                   "grad_norm",
                                                   "explained_variance",
                                                   "steps_per_second",
                                                   "update_seconds",
                                                   "simulator_seconds",
                                                   "acting_seconds",
                                                   "updating_seconds",
                                                   "evaluating_seconds",
                                                   "train_episodes",
                                                   "train_return",
                                                   "train_length",
                                                   "test_episodes",
                                                   "test_return",
                                                   "test_std",
                                                   "test_length",
                                                   "test_returns"};
  return columns;
}

ProgressFile::ProgressFile(const std::string& path, const std::vector<std::string>& identity,
                           long keep_updates, long keep_epochs)
    : path_(path) {
  std::string head = std::string(kProgressFormatLine) + "\n";
  for (const std::string& line : identity) head += "# " + line + "\n";
  head += join(progress_columns());
  const std::string rows =
      keep_updates > 0 || keep_epochs > 0 ? kept_rows(path, head, keep_updates, keep_epochs) : "";
  try {
    core::write_file_durably(path, head + rows);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("progress file ") + e.what());
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::runtime_error("progress file '" + path +
                             "': cannot open it to append: " + std::strerror(errno));
  }
}

ProgressFile::~ProgressFile() {
  if (fd_ >= 0) ::close(fd_);
}

void ProgressFile::append(const std::string& line) {
  // One write: a SIGKILL leaves whole lines. A failure is not worth a run: the checkpoint and
  // the bag hold the same numbers.
  const char* data = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    data += n;
    left -= static_cast<std::size_t>(n);
  }
}

void ProgressFile::add_update(const core::UpdateStats& s, double steps_per_second,
                              double update_seconds, const RunTimes& times,
                              const EpisodeWindow& episodes) {
  const double n = static_cast<double>(episodes.count);
  std::vector<std::string> row(progress_columns().size());
  row[0] = "update";
  row[1] = std::to_string(s.update_index);
  row[3] = std::to_string(s.env_steps);
  row[4] = std::to_string(s.gradient_steps);
  row[5] = std::to_string(s.samples);
  row[6] = std::to_string(s.minibatches);
  row[7] = brief(s.policy_loss);
  row[8] = brief(s.value_loss);
  row[9] = brief(s.entropy);
  row[10] = brief(s.approx_kl);
  row[11] = brief(s.clip_fraction);
  row[12] = brief(s.max_ratio_deviation);
  row[13] = brief(s.learning_rate);
  row[14] = brief(s.grad_norm);
  row[15] = brief(s.explained_variance);
  row[16] = brief(steps_per_second);
  row[17] = brief(update_seconds);
  row[18] = brief(times.simulator);
  row[19] = brief(times.acting);
  row[20] = brief(times.updating);
  row[21] = brief(times.evaluating);
  row[22] = std::to_string(episodes.count);
  if (episodes.count > 0) {
    row[23] = exact(episodes.return_sum / n);
    row[24] = brief(episodes.length_sum / n);
  }
  append(join(row));
}

void ProgressFile::add_evaluation(long epoch, long env_steps, long gradient_steps,
                                  const evaluation::EvaluationResult& r) {
  std::vector<std::string> row(progress_columns().size());
  row[0] = "evaluation";
  row[2] = std::to_string(epoch);
  row[3] = std::to_string(env_steps);
  row[4] = std::to_string(gradient_steps);
  row[25] = std::to_string(r.returns.size());
  row[26] = exact(r.mean_return);
  row[27] = exact(r.std_return);
  row[28] = brief(r.mean_length);
  std::string returns;
  for (std::size_t k = 0; k < r.returns.size(); ++k)
    returns += (k ? ";" : "") + exact(r.returns[k]);
  row[29] = returns;
  append(join(row));
}

}  // namespace ppos::training
