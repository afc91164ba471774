// load_checkpoint() on paths that are not checkpoint files: refused by what they are, before
// anything is read (a FIFO would block the reader, a huge file fill the memory).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <string>

#include "ppos/core/checkpoint.hpp"

namespace fs = std::filesystem;

namespace {

class CheckpointFileKinds : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ppos_ckpt_kinds_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// The error load_checkpoint(path) throws ("loaded" if it does not).
  static std::string load_error(const std::string& path) {
    try {
      ppos::core::load_checkpoint(path);
      return "loaded";
    } catch (const std::exception& e) {
      return e.what();
    }
  }
  fs::path dir_;
};

TEST_F(CheckpointFileKinds, ADirectoryIsReportedAsADirectory) {
  const std::string error = load_error(dir_.string());
  EXPECT_NE(error.find("is a directory"), std::string::npos) << error;
  EXPECT_NE(error.find(dir_.string()), std::string::npos) << error;
}

TEST_F(CheckpointFileKinds, AFifoIsRefusedWithoutBlocking) {
  const std::string fifo = (dir_ / "agent.ckpt").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto result = std::async(std::launch::async, [&] { return load_error(fifo); });
  if (result.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    // The loader is blocked in open(): a writer that closes at once lets it go on.
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
    ADD_FAILURE() << "load_checkpoint blocked on a FIFO";
  }
  const std::string error = result.get();
  EXPECT_NE(error.find("not a regular file"), std::string::npos) << error;
}

TEST_F(CheckpointFileKinds, AHugeFileIsRefusedBeforeReading) {
  const std::string path = (dir_ / "huge.ckpt").string();
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fclose(f);
  }
  fs::resize_file(path, (std::uintmax_t{1} << 30) + 1);  // sparse: no disk space used
  const std::string error = load_error(path);
  EXPECT_NE(error.find("1073741825 bytes, more than"), std::string::npos) << error;
}

TEST_F(CheckpointFileKinds, AMissingFileCannotBeOpened) {
  const std::string error = load_error((dir_ / "missing.ckpt").string());
  EXPECT_NE(error.find("cannot open file"), std::string::npos) << error;
}

}  // namespace
