#include "ppos/analysis/run_record.hpp"

#include <cstdio>

namespace ppos::analysis {

bool method_uses_alpha(const std::string& method) {
  return method != "ppo";
}

std::vector<double> evaluation_returns(const RunRecord& run) {
  std::vector<double> returns;
  returns.reserve(run.evaluations.size());
  for (const ppos::Evaluation& e : run.evaluations) returns.push_back(e.mean_return);
  return returns;
}

std::vector<double> update_training_returns(const RunRecord& run) {
  std::vector<double> returns;
  returns.reserve(run.training_returns.size());
  for (const TrainingReturn& r : run.training_returns) {
    if (r.episodes > 0) returns.push_back(r.mean_return);
  }
  return returns;
}

std::string file_name_safe(const std::string& text) {
  std::string safe = text;
  for (char& c : safe) {
    const bool keep = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '-';
    if (!keep) c = '_';
  }
  return safe.empty() ? "_" : safe;
}

std::string format_alpha(double alpha) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", alpha);
  return text;
}

std::string run_label(const RunRecord& run) {
  const ppos::RunInfo& id = run.identity;
  std::string label = file_name_safe(id.task) + "_" + file_name_safe(id.method);
  if (method_uses_alpha(id.method)) label += "_alpha" + format_alpha(id.alpha);
  return label + "_seed" + std::to_string(id.seed);
}

}  // namespace ppos::analysis
