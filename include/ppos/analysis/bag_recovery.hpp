#pragma once
/// @file
/// The messages of a training bag that rosbag cannot open: a recording killed with SIGKILL (an
/// unindexed `NAME.bag.active`, its last chunk unterminated) or a file cut short (its index,
/// and part of its data, missing).
///
/// Why not rosbag itself: rosbag's C++ Bag::open throws on an unindexed or truncated bag ("Bag
/// unindexed") and has no reindexing. The Python `rosbag reindex` (run on a copy, then read
/// with rosbag::View) keeps only terminated chunks: it drops the chunk the recorder was
/// writing when it was killed, and a chunk cut by the end of the file. train.launch records
/// uncompressed 4 KB chunks, written to the file message by message; the dropped chunk holds
/// the most recent messages (a HalfCheetah run killed after 60 s: reindex kept 6 of its 12
/// evaluations, this scan all 12; its complete bag cut in half: 154 messages against 181), and
/// with the default 768 KB chunk it is the whole run.
///
/// So this reads rosbag format 2.0 (http://wiki.ros.org/Bags/Format/2.0) only as far as the
/// recorder writes it: uncompressed chunks, whole, cut or unterminated, up to their last whole
/// message record. A compressed chunk ends the scan (its data cannot be decoded in part, and a
/// complete lz4 or bz2 bag is read by rosbag anyway). Every size is checked against the file,
/// so any truncation point is safe. The file is read into memory whole (a 250k-step
/// HalfCheetah run is 85 KB).

#include <cstdint>
#include <functional>
#include <string>

namespace ppos::analysis {

/// The connection (topic and message type) a recovered message was recorded on.
struct BagConnection {
  std::string topic;
  std::string datatype;            ///< e.g. "ppos/Evaluation"
  std::string md5sum;              ///< of the message definition that wrote it
  std::string message_definition;  ///< its full text (the layout of the message's bytes)
};

/// Called for every whole message record, in file order, with its ROS serialization (untrusted
/// bytes: read them with message_decoder.hpp, which checks every length).
using RecoveredMessageHandler = std::function<void(const BagConnection& connection,
                                                   const std::uint8_t* data, std::uint32_t size)>;

/// How far a scan got.
struct BagScan {
  std::uint64_t file_bytes = 0;   ///< size of the file
  std::uint64_t whole_bytes = 0;  ///< bytes up to the end of the last whole record read
  std::string stop_reason;        ///< why the scan ended before the end of the file, if it did
};

/// Scans the bag file at `path` and hands every whole message to `on_message`. Throws
/// std::runtime_error naming the file when it cannot be read, is not a rosbag of format 2.0
/// (no "#ROSBAG V2.0" line), or is encrypted.
BagScan scan_uncompressed_bag(const std::string& path, const RecoveredMessageHandler& on_message);

}  // namespace ppos::analysis
