#pragma once

// Helpers shared by the taskfile tests.

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "ppos/envs/task.hpp"

namespace ppos::taskfile::testing_support {

/// The package's task file `file` (tasks/), by absolute path.
inline std::string task_file(const std::string& file) {
  return std::string(PPOS_TEST_TASK_DIR) + "/" + file;
}

/// Writes `text` to a file of its own in the test's temporary directory and returns its path;
/// "MODELS/" in the text becomes the package's models directory.
inline std::string write_task_file(const std::string& name, std::string text) {
  for (std::size_t at; (at = text.find("MODELS/")) != std::string::npos;) {
    text.replace(at, 7, std::string(PPOS_TEST_MODEL_DIR) + "/");
  }
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

/// Uniform action in [mid - overshoot x half, mid + overshoot x half] per entry, from the test's
/// own stream.
inline std::vector<double> random_action(const envs::Task& task, std::mt19937_64& gen,
                                         double overshoot = 1.0) {
  std::vector<double> a(static_cast<std::size_t>(task.act_dim()));
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double u = static_cast<double>(gen() >> 11) * 0x1.0p-53;
    const double lo = task.action_low()[i], hi = task.action_high()[i];
    const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo) * overshoot;
    a[i] = mid - half + 2.0 * half * u;
  }
  return a;
}

}  // namespace ppos::taskfile::testing_support
