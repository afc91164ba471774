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
/// Every message, on either path, is read by the definition its connection header recorded
/// (`message_definition`, message_decoder.hpp) and rewritten field by field, by name, as today's
/// type; every length prefix is checked against the message's bytes before anything is
/// allocated. So bags of every past definition of Episode, UpdateStats, Evaluation and RunInfo
/// read, with a warning per topic that names today's fields the recorded definition lacks. Those
/// keep their defaults, and the analysis assumes:
/// - Episode.sim "" (before 0b23f4d, one simulator per trainer): the analysis does not use it;
/// - gradient_steps 0 in Episode, UpdateStats, Evaluation (before fbf4469): the counter did not
///   exist; Table 1 and every statistic use epochs, updates and environment steps, only
///   `--x gradient_steps` curves would lie (all at 0);
/// - RunInfo.budget_unit "" (before fbf4469, the budget was always environment steps) and
///   RunInfo.env_steps / gradient_steps 0 (a run that did not resume): unused by the analysis;
/// - UpdateStats' time breakdown (simulator/acting/updating/evaluating_seconds) 0: unused.
///
/// Throws BagReadError when the file cannot be read or is not a bag, when a topic holds a
/// message type other than the ppos one, when a message does not match the definition it was
/// recorded with (naming the topic and the field: a length prefix beyond the bytes left, bytes
/// left over), when a recorded field cannot become today's (a type change that loses values),
/// or when the run_info message or the evaluations are missing.
RunRecord read_run_record(const std::string& path);

}  // namespace ppos::analysis
