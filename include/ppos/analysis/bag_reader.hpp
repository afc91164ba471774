#pragma once
/// @file
/// Reading one training bag into a RunRecord: the only part of the analysis that knows rosbag.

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
/// An intact bag is read with rosbag::Bag and rosbag::View. When rosbag cannot open or read it
/// (unindexed `.bag.active` left by a killed recorder, file cut short), the bag is recovered
/// with recover_bag_messages() up to its last whole message, and a warning in
/// RunRecord::warnings says so and how much was lost. When `path` does not exist but
/// `path.active` does (what `rosbag record -O path` leaves when killed), that file is read.
///
/// Throws BagReadError when the file cannot be read or is not a bag, when a topic holds a
/// message type other than the ppos one (or a ppos type of another definition), or when the
/// run_info message or the evaluations are missing.
RunRecord read_run_record(const std::string& path);

}  // namespace ppos::analysis
