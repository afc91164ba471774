// gtest entry point of test_taskfile: the task file loader is installed, as the executables'
// mains install it.

#include <gtest/gtest.h>

#include "ppos/taskfile/task_file_loader.hpp"

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ppos::taskfile::install_task_file_loader();
  return RUN_ALL_TESTS();
}
