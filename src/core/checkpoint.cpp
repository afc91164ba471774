#include "ppos/core/checkpoint.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "ppos/core/binary_io.hpp"
#include "ppos/core/durable_file.hpp"

namespace ppos::core {

namespace {
constexpr char kMagic[8] = {'P', 'P', 'O', 'S', 'C', 'K', 'P', 'T'};
constexpr std::size_t kHeaderBytes = 28;
/// Far above any learner's state (Humanoid with 2 x 1024 hidden units is about 60 MB): a
/// larger file is refused before it is read into memory.
constexpr std::uintmax_t kMaxCheckpointBytes = std::uintmax_t{1} << 30;
}  // namespace

void save_checkpoint(const std::string& path, const PpoAgent& agent,
                     const CheckpointMetadata& metadata) {
  BinaryWriter payload;
  payload.str(PPOS_VERSION);
  payload.u64(metadata.size());
  for (const auto& [key, value] : metadata) {
    payload.str(key);
    payload.str(value);
  }
  agent.serialize(payload);

  BinaryWriter header;
  header.u32(kCheckpointFormatVersion);
  header.u64(payload.bytes().size());
  header.u64(fnv1a64(payload.bytes()));

  std::string bytes(kMagic, sizeof(kMagic));
  bytes += header.bytes();
  bytes += payload.bytes();
  try {
    write_file_durably(path, bytes);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("checkpoint ") + e.what());
  }
}

LoadedCheckpoint load_checkpoint(const std::string& path) {
  // Checked before opening: opening a FIFO blocks until a writer comes, and reading a device
  // or a huge file would not end or fill the memory.
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status)) {
    throw std::runtime_error("checkpoint '" + path + "': is a directory, not a checkpoint file");
  }
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw std::runtime_error("checkpoint '" + path +
                             "': not a regular file (a FIFO, socket or device); not read");
  }
  if (std::filesystem::is_regular_file(status)) {
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > kMaxCheckpointBytes) {
      throw std::runtime_error("checkpoint '" + path + "': file is " + std::to_string(size) +
                               " bytes, more than the " + std::to_string(kMaxCheckpointBytes) +
                               " a checkpoint may have; not read");
    }
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("checkpoint '" + path + "': cannot open file");
  std::stringstream content;
  content << in.rdbuf();
  const std::string bytes = content.str();
  const std::string source = "checkpoint '" + path + "'";
  if (bytes.size() < kHeaderBytes) {
    throw std::runtime_error(source + ": file is " + std::to_string(bytes.size()) +
                             " bytes, shorter than the " + std::to_string(kHeaderBytes) +
                             "-byte header");
  }
  if (bytes.compare(0, sizeof(kMagic), kMagic, sizeof(kMagic)) != 0) {
    throw std::runtime_error(source + ": not a ppos checkpoint (bad magic)");
  }
  const std::string header_bytes = bytes.substr(sizeof(kMagic), kHeaderBytes - sizeof(kMagic));
  BinaryReader header(header_bytes, source);
  const std::uint32_t version = header.u32();
  if (version < kOldestReadableCheckpointVersion || version > kCheckpointFormatVersion) {
    throw std::runtime_error(source + ": format version " + std::to_string(version) +
                             " is not supported (this build reads versions " +
                             std::to_string(kOldestReadableCheckpointVersion) + " to " +
                             std::to_string(kCheckpointFormatVersion) + ")");
  }
  const std::uint64_t length = header.u64();
  const std::uint64_t hash = header.u64();
  if (length != bytes.size() - kHeaderBytes) {
    throw std::runtime_error(source + ": truncated or padded: header says " +
                             std::to_string(length) + " payload bytes, file has " +
                             std::to_string(bytes.size() - kHeaderBytes));
  }
  const std::string payload_bytes = bytes.substr(kHeaderBytes);
  if (fnv1a64(payload_bytes) != hash) {
    throw std::runtime_error(source + ": corrupted (payload hash does not match the header)");
  }
  BinaryReader payload(payload_bytes, source);
  std::string ppos_version = payload.str();
  CheckpointMetadata metadata;
  const std::uint64_t entries = payload.u64();
  for (std::uint64_t k = 0; k < entries; ++k) {
    std::string key = payload.str();
    metadata[key] = payload.str();
  }
  PpoAgent agent = PpoAgent::deserialize(payload, version);
  if (!payload.at_end()) {
    throw std::runtime_error(source + ": " +
                             std::to_string(payload_bytes.size() - payload.offset()) +
                             " unexpected bytes after the learner state");
  }
  return LoadedCheckpoint{std::move(agent), std::move(metadata), std::move(ppos_version)};
}

CheckpointMetadata restore_checkpoint(const std::string& path, PpoAgent& agent) {
  LoadedCheckpoint loaded = load_checkpoint(path);
  if (loaded.agent.obs_dim() != agent.obs_dim() || loaded.agent.act_dim() != agent.act_dim()) {
    throw std::runtime_error(
        "checkpoint '" + path + "': dimensions obs " + std::to_string(loaded.agent.obs_dim()) +
        " / act " + std::to_string(loaded.agent.act_dim()) +
        " do not match the running learner's obs " + std::to_string(agent.obs_dim()) + " / act " +
        std::to_string(agent.act_dim()));
  }
  agent = std::move(loaded.agent);
  return std::move(loaded.metadata);
}

}  // namespace ppos::core
