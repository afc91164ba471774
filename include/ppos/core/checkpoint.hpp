#pragma once
/// @file
/// Checkpoint files: everything needed to evaluate a learner and to resume its training.
///
/// Format, version 2 (version 1 is still read); all integers little-endian:
///
/// | bytes        | content                                                        |
/// |--------------|----------------------------------------------------------------|
/// | 0-7          | magic `PPOSCKPT`                                               |
/// | 8-11         | u32 format version (2)                                         |
/// | 12-19        | u64 payload length in bytes                                    |
/// | 20-27        | u64 FNV-1a hash of the payload                                 |
/// | 28-          | payload                                                        |
///
/// A `u8`, `u64`, `i64` is that integer, an `f64` an IEEE binary64, a `str` a u64 length and
/// that many bytes, a `vec` a u64 count and that many f64 (see BinaryWriter). The payload, in
/// order (sizes in brackets; P_a, P_c: parameter counts of the actor's mean network and of the
/// critic, Mlp's flat layout; N: num_envs):
///
/// | field                              | encoding                                            |
/// |------------------------------------|-----------------------------------------------------|
/// | ppos version that wrote the file   | str                                                 |
/// | metadata                           | u64 count, then (str key, str value) each           |
/// | configuration                      | str, PpoConfig::to_text()                           |
/// | obs_dim, act_dim                   | i64, i64                                            |
/// | action_low, action_high            | vec [act_dim], vec [act_dim]                        |
/// | observation normaliser's epsilon   | f64 (version 2 only)                                |
/// | reward scaler's epsilon            | f64 (version 2 only)                                |
/// | Adam beta1, beta2, epsilon         | f64, f64, f64 (version 2 only)                      |
/// | actor parameters                   | vec [P_a]                                           |
/// | log std                            | vec [act_dim]                                       |
/// | critic parameters                  | vec [P_c]                                           |
/// | observation statistics             | f64 count, vec mean [obs_dim], vec var [obs_dim]    |
/// | return statistics (reward scaler)  | f64 count, vec mean [1], vec var [1]                |
/// | discounted returns in progress     | vec [N]                                             |
/// | Adam step count                    | i64                                                 |
/// | Adam moments, actor                | vec m [P_a], vec v [P_a]                            |
/// | Adam moments, log std              | vec m [act_dim], vec v [act_dim]                    |
/// | Adam moments, critic               | vec m [P_c], vec v [P_c]                            |
/// | env_steps, updates                 | i64, i64                                            |
/// | learning rate                      | f64                                                 |
/// | RNG state (xoshiro256**)           | 4 x u64, u8 has spare normal, f64 spare normal      |
///
/// Version 1 is the same without the five constants; such a file loads with today's defaults
/// for them (LearnerConstants), which are the values the code of version 1 used.
///
/// The partly collected rollout is not stored: a resumed learner starts a fresh rollout. With
/// rollout_episodes, neither are the per-environment caches: the episodes in progress and the
/// ended ones not yet learned from are dropped, and the resumed stream counts episodes from 0.
/// The gradient-step counter (PpoAgent::gradient_steps()) is the Adam step count.

#include <map>
#include <string>

#include "ppos/core/ppo_agent.hpp"

namespace ppos::core {

/// Format version written by save_checkpoint().
constexpr std::uint32_t kCheckpointFormatVersion = 2;
/// Oldest format version load_checkpoint() reads.
constexpr std::uint32_t kOldestReadableCheckpointVersion = 1;

/// Free-form key/value facts stored with a checkpoint (task name, run identity, ...).
using CheckpointMetadata = std::map<std::string, std::string>;

/// A checkpoint read back from disk.
struct LoadedCheckpoint {
  PpoAgent agent;
  CheckpointMetadata metadata;
  std::string ppos_version;  ///< version of the package that wrote it
};

/// Writes `agent` to `path` atomically and durably (write_file_durably(): a temporary file of
/// its own, fsync, rename, directory fsync), so that neither a crash nor a power cut nor a
/// concurrent save leaves a half-written checkpoint under the real name. Throws
/// std::runtime_error naming the file and the step that failed.
void save_checkpoint(const std::string& path, const PpoAgent& agent,
                     const CheckpointMetadata& metadata = {});

/// Reads a checkpoint. A missing, truncated, corrupted (hash mismatch) or otherwise invalid
/// file throws std::runtime_error whose message names the file and what is wrong.
LoadedCheckpoint load_checkpoint(const std::string& path);

/// Replaces `agent` by the checkpoint's learner, which must have the same observation and
/// action dimensions. On any error `agent` is left exactly as it was.
CheckpointMetadata restore_checkpoint(const std::string& path, PpoAgent& agent);

}  // namespace ppos::core
