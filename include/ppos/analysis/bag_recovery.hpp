#pragma once
/// @file
/// Recovery of the messages of a bag that rosbag::Bag cannot open: a recording killed with
/// SIGKILL (an unindexed `.bag.active` file, its last chunk unterminated) or a file cut short
/// (the index at its end, and part of the data, missing).
///
/// rosbag::Bag has no public reindexing, and `rosbag reindex` (Python) drops the whole
/// unterminated last chunk, rewrites the file in place and needs a copy and a Python
/// installation. This scanner instead reads the file front to back as rosbag format 2.0
/// records (file header, chunks, connection and message records; index and chunk-info records
/// are skipped) and returns every whole message of the wanted topics, up to the last whole
/// record:
/// - whole chunks: uncompressed, bz2 or lz4;
/// - a cut or unterminated uncompressed chunk: its whole records (a killed recorder's last
///   chunk has its sizes still 0);
/// - a cut or unterminated compressed chunk cannot be decoded in part and is dropped (rosbag
///   only writes a compressed chunk's data when the chunk is finished, so a killed lz4 recorder
///   loses at most the messages of its last chunk, about 768 KB, anyway).
/// It never reads past a size it has not checked against the file, so any truncation point is
/// safe. It reads one chunk at a time, so its memory use does not grow with the bag.

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace ppos::analysis {

/// One message as stored in the bag: its connection's identity and its serialized bytes.
struct RawBagMessage {
  std::string topic;
  std::string datatype;  ///< e.g. "ppos/Evaluation"
  std::string md5sum;    ///< of the message definition that wrote it
  std::uint32_t stamp_sec = 0;
  std::uint32_t stamp_nsec = 0;
  std::vector<std::uint8_t> data;  ///< ROS serialization of the message
};

/// What a scan found.
struct BagRecovery {
  std::vector<RawBagMessage> messages;  ///< of the wanted topics, in file order
  std::uint64_t file_bytes = 0;         ///< size of the file
  std::uint64_t whole_bytes = 0;        ///< bytes up to the end of the last whole record used
  std::size_t whole_chunks = 0;         ///< chunks read completely
  std::size_t partial_chunks = 0;       ///< cut or unterminated chunks read in part
  std::size_t dropped_chunks = 0;       ///< cut or unterminated compressed chunks skipped
  std::size_t unknown_connection_messages = 0;  ///< messages before their connection record
  std::string stop_reason;  ///< why the scan ended before the end of the file; empty otherwise
};

/// Scans the bag file at `path` and returns the messages of `topics` (all topics when
/// empty). Throws std::runtime_error naming the file when it cannot be read, is not a rosbag
/// (no "#ROSBAG V2.0" line), is of the old 1.2 format, or is encrypted.
BagRecovery recover_bag_messages(const std::string& path, const std::set<std::string>& topics);

}  // namespace ppos::analysis
