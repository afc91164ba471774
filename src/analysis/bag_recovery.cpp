#include "ppos/analysis/bag_recovery.hpp"

#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <stdexcept>
#include <vector>

namespace ppos::analysis {

namespace {

// Record op codes of rosbag format 2.0.
constexpr char kOpMessageData = 0x02;
constexpr char kOpFileHeader = 0x03;
constexpr char kOpChunk = 0x05;
constexpr char kOpConnection = 0x07;

constexpr char kVersionLine[] = "#ROSBAG V2.0\n";

using Fields = std::map<std::string, std::string>;

/// One record: `header_length, header fields, data_length, data`, as the file has it.
struct Record {
  Fields header;
  std::uint64_t data_pos = 0;
  std::uint32_t data_length = 0;
};

std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

/// Parses header fields (each a u32 length and "name=value"); false when malformed.
bool parse_fields(const std::uint8_t* data, std::uint64_t size, Fields& fields) {
  for (std::uint64_t pos = 0; pos < size;) {
    if (size - pos < 4) return false;
    const std::uint32_t length = read_u32(data + pos);
    pos += 4;
    if (length > size - pos) return false;
    const char* field = reinterpret_cast<const char*>(data + pos);
    const void* equals = std::memchr(field, '=', length);
    if (equals == nullptr) return false;
    const std::size_t name_length = static_cast<const char*>(equals) - field;
    fields[std::string(field, name_length)] =
        std::string(field + name_length + 1, length - name_length - 1);
    pos += length;
  }
  return true;
}

/// The record at `pos`, if its header and data length lie within `end` and parse. Its data
/// may extend past `end` (a chunk cut short); the caller checks.
std::optional<Record> record_at(const std::vector<std::uint8_t>& bytes, std::uint64_t pos,
                                std::uint64_t end) {
  if (end < pos || end - pos < 4) return std::nullopt;
  const std::uint32_t header_length = read_u32(bytes.data() + pos);
  if (end - pos - 4 < header_length + 4ull) return std::nullopt;
  Record record;
  if (!parse_fields(bytes.data() + pos + 4, header_length, record.header)) return std::nullopt;
  const auto op = record.header.find("op");
  if (op == record.header.end() || op->second.size() != 1) return std::nullopt;
  record.data_pos = pos + 4 + header_length + 4;
  record.data_length = read_u32(bytes.data() + pos + 4 + header_length);
  return record;
}

char op_of(const Record& record) {
  return record.header.at("op")[0];
}

std::optional<std::uint32_t> u32_field(const Fields& fields, const char* name) {
  const auto it = fields.find(name);
  if (it == fields.end() || it->second.size() != 4) return std::nullopt;
  return read_u32(reinterpret_cast<const std::uint8_t*>(it->second.data()));
}

/// The scan of one file.
class Scanner {
 public:
  Scanner(const std::string& path, const RecoveredMessageHandler& on_message)
      : path_(path), on_message_(on_message) {
    std::ifstream file(path, std::ios::binary);
    if (!file) throw std::runtime_error(path + ": cannot open for reading");
    bytes_.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
    if (file.bad()) throw std::runtime_error(path + ": read error");
    scan_.file_bytes = bytes_.size();
  }

  BagScan scan() {
    const std::size_t version_bytes = sizeof(kVersionLine) - 1;
    if (bytes_.size() < version_bytes ||
        std::memcmp(bytes_.data(), kVersionLine, version_bytes) != 0) {
      throw std::runtime_error(path_ + ": not a rosbag file (it does not start with \"" +
                               std::string(kVersionLine, version_bytes - 1) + "\")");
    }
    std::uint64_t pos = version_bytes;
    scan_.whole_bytes = pos;
    while (pos < bytes_.size()) {
      const std::optional<Record> record = record_at(bytes_, pos, bytes_.size());
      if (!record) return stop("cut or damaged record header at byte " + std::to_string(pos));
      const std::uint64_t end = record->data_pos + record->data_length;
      if (op_of(*record) == kOpChunk) {
        if (!read_chunk(pos, *record)) return scan_;
      } else if (end > bytes_.size()) {
        return stop("cut inside the record at byte " + std::to_string(pos));
      } else if (op_of(*record) == kOpFileHeader) {
        const auto encryptor = record->header.find("encryptor");
        if (encryptor != record->header.end() && !encryptor->second.empty()) {
          throw std::runtime_error(path_ + ": encrypted bag (" + encryptor->second +
                                   ") cannot be recovered");
        }
      }
      // Index data, chunk info and the index's copies of the connections locate or repeat
      // what the chunks hold.
      pos = end;
      scan_.whole_bytes = end;
    }
    return scan_;
  }

 private:
  BagScan stop(const std::string& reason) {
    scan_.stop_reason = reason;
    return scan_;
  }

  /// Reads a chunk record at `pos`; false when the scan ends with it. A whole chunk is read
  /// through; a cut one, or one left unterminated by a killed recorder (its sizes still 0), up
  /// to its last whole record.
  bool read_chunk(std::uint64_t pos, const Record& chunk) {
    const auto compression = chunk.header.find("compression");
    if (compression == chunk.header.end() || compression->second != "none") {
      const std::string name =
          compression == chunk.header.end() ? std::string("unknown") : compression->second;
      stop("chunk at byte " + std::to_string(pos) + " is compressed (" + name +
           "); only uncompressed chunks can be recovered");
      return false;
    }
    const std::uint64_t end = chunk.data_pos + chunk.data_length;
    const bool unterminated = chunk.data_length == 0 && u32_field(chunk.header, "size") == 0u;
    const bool whole = !unterminated && end <= bytes_.size();
    const std::uint64_t used = read_chunk_records(chunk.data_pos, whole ? end : bytes_.size());
    if (whole && used == end) {
      scan_.whole_bytes = end;
      return true;
    }
    scan_.whole_bytes = used;
    stop(std::string(whole          ? "damaged"
                     : unterminated ? "unterminated"
                                    : "cut") +
         " chunk at byte " + std::to_string(pos) + " read up to its last whole message");
    return false;
  }

  /// Reads the connection and message records in [pos, end); returns where the last whole
  /// one ends.
  std::uint64_t read_chunk_records(std::uint64_t pos, std::uint64_t end) {
    while (const std::optional<Record> record = record_at(bytes_, pos, end)) {
      if (record->data_length > end - record->data_pos) break;
      const std::optional<std::uint32_t> conn = u32_field(record->header, "conn");
      const std::uint8_t* data = bytes_.data() + record->data_pos;
      if (conn && op_of(*record) == kOpConnection) {
        Fields fields;
        if (!parse_fields(data, record->data_length, fields)) break;
        const auto topic = record->header.find("topic");
        connections_[*conn] = {topic != record->header.end() ? topic->second : fields["topic"],
                               fields["type"], fields["md5sum"], fields["message_definition"]};
      } else if (conn && op_of(*record) == kOpMessageData) {
        const auto connection = connections_.find(*conn);
        if (connection != connections_.end()) {
          on_message_(connection->second, data, record->data_length);
        }
      }
      pos = record->data_pos + record->data_length;
    }
    return pos;
  }

  std::string path_;
  const RecoveredMessageHandler& on_message_;
  std::vector<std::uint8_t> bytes_;
  std::map<std::uint32_t, BagConnection> connections_;
  BagScan scan_;
};

}  // namespace

BagScan scan_uncompressed_bag(const std::string& path, const RecoveredMessageHandler& on_message) {
  return Scanner(path, on_message).scan();
}

}  // namespace ppos::analysis
