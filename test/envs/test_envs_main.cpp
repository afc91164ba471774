// gtest entry point of test_envs (catkin_add_gtest links GTest::gtest without gtest_main).

#include <gtest/gtest.h>

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
