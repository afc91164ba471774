#pragma once
/// @file
/// Checkpoint files: everything needed to evaluate a learner and to resume its training.
///
/// Format, version 1 (all integers little-endian):
///
/// | bytes        | content                                                        |
/// |--------------|----------------------------------------------------------------|
/// | 0-7          | magic `PPOSCKPT`                                               |
/// | 8-11         | u32 format version (1)                                         |
/// | 12-19        | u64 payload length in bytes                                    |
/// | 20-27        | u64 FNV-1a hash of the payload                                 |
/// | 28-          | payload                                                        |
///
/// Payload: str ppos version | u64 number of metadata entries | (str key, str value) each |
/// the learner's state as PpoAgent::serialize() writes it (configuration text, dimensions,
/// action bounds, network parameters, log std, normaliser and reward-scaler statistics, Adam
/// moments and step, counters, learning rate, RNG state). A `str` is a u64 length and bytes, a
/// `vec` a u64 count and that many binary64 values.
///
/// The partly collected rollout is not stored: a resumed learner starts a fresh rollout.

#include <map>
#include <string>

#include "ppos/core/ppo_agent.hpp"

namespace ppos::core {

/// Format version written by save_checkpoint().
constexpr std::uint32_t kCheckpointFormatVersion = 1;

/// Free-form key/value facts stored with a checkpoint (task name, run identity, ...).
using CheckpointMetadata = std::map<std::string, std::string>;

/// A checkpoint read back from disk.
struct LoadedCheckpoint {
  PpoAgent agent;
  CheckpointMetadata metadata;
  std::string ppos_version;  ///< version of the package that wrote it
};

/// Writes `agent` to `path` atomically: to `path.tmp` first, then renamed over `path`, so a
/// crash never leaves a half-written checkpoint under the real name. Throws
/// std::runtime_error naming the file when it cannot be written.
void save_checkpoint(const std::string& path, const PpoAgent& agent,
                     const CheckpointMetadata& metadata = {});

/// Reads a checkpoint. A missing, truncated, corrupted (hash mismatch) or otherwise invalid
/// file throws std::runtime_error whose message names the file and what is wrong.
LoadedCheckpoint load_checkpoint(const std::string& path);

/// Replaces `agent` by the checkpoint's learner, which must have the same observation and
/// action dimensions. On any error `agent` is left exactly as it was.
CheckpointMetadata restore_checkpoint(const std::string& path, PpoAgent& agent);

}  // namespace ppos::core
