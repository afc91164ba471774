#pragma once

// Helpers shared by the taskfile tests (random actions: test/envs/test_support.hpp).

#include <gtest/gtest.h>

#include <fstream>
#include <string>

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

}  // namespace ppos::taskfile::testing_support
