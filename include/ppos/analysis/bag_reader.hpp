#pragma once
/// @file
/// Reading one training bag into a RunRecord, with rosbag (an intact bag) or with the scan of
/// bag_recovery.hpp (a bag rosbag cannot open). The rest of the analysis sees only RunRecords.

#include <stdexcept>
#include <string>

#include "ppos/analysis/run_record.hpp"

namespace ppos::analysis {

/// A bag that cannot be analysed. what() starts with the bag's path.
class BagReadError : public std::runtime_error {
 public:
  BagReadError(const std::string& path, const std::string& problem)
      : std::runtime_error(path + ": " + problem), path_(path) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Reads the run in the bag at `path`.
///
/// An intact bag (any compression) is read with rosbag::Bag and rosbag::View. When rosbag
/// cannot open or read it (unindexed `.bag.active` left by a killed recorder, file cut short),
/// its uncompressed chunks are recovered with scan_uncompressed_bag() up to the last whole
/// message, and a warning in RunRecord::warnings says so and how much was read. When `path` does
/// not exist but `path.active` does (what `rosbag record -O path` leaves when killed), that file is
/// read.
///
/// Throws BagReadError when the file cannot be read or is not a bag, when a topic holds a
/// message type other than the ppos one (or a ppos type of another definition), or when the
/// run_info message or the evaluations are missing.
RunRecord read_run_record(const std::string& path);

}  // namespace ppos::analysis
