#include "ppos/analysis/bag_recovery.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <stdexcept>

namespace ppos::analysis {

namespace {

// Record op codes of rosbag format 2.0 (http://wiki.ros.org/Bags/Format/2.0).
constexpr std::uint8_t kOpMessageData = 0x02;
constexpr std::uint8_t kOpFileHeader = 0x03;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpConnection = 0x07;

constexpr char kVersionLine[] = "#ROSBAG V2.0\n";
constexpr std::size_t kVersionLineBytes = sizeof(kVersionLine) - 1;

// Record headers are a few hundred bytes (a connection's message definition is in its data,
// not its header). A larger length is garbage from a damaged file, not an allocation to try.
constexpr std::uint32_t kMaxRecordHeaderBytes = 1u << 20;
// Chunks are 768 KB by default; a decompressed size beyond this is a damaged header.
constexpr std::uint32_t kMaxChunkBytes = 1u << 30;

using Fields = std::map<std::string, std::string>;

std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

/// Parses a record header: fields of a u32 length and "name=value". False when malformed.
bool parse_fields(const std::uint8_t* data, std::size_t size, Fields& fields) {
  std::size_t pos = 0;
  while (pos < size) {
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

std::optional<std::uint8_t> op_of(const Fields& fields) {
  const auto it = fields.find("op");
  if (it == fields.end() || it->second.size() != 1) return std::nullopt;
  return static_cast<std::uint8_t>(it->second[0]);
}

std::optional<std::uint32_t> u32_field(const Fields& fields, const std::string& name) {
  const auto it = fields.find(name);
  if (it == fields.end() || it->second.size() != 4) return std::nullopt;
  return read_u32(reinterpret_cast<const std::uint8_t*>(it->second.data()));
}

struct Connection {
  std::string topic;
  std::string datatype;
  std::string md5sum;
};

/// The scan of one file.
class BagScanner {
 public:
  BagScanner(const std::string& path, const std::set<std::string>& topics)
      : path_(path), topics_(topics), file_(path, std::ios::binary) {
    if (!file_) throw std::runtime_error(path + ": cannot open for reading");
    file_.seekg(0, std::ios::end);
    const std::streamoff size = file_.tellg();
    if (size < 0) throw std::runtime_error(path + ": cannot determine the file size");
    result_.file_bytes = static_cast<std::uint64_t>(size);
  }

  BagRecovery scan() {
    check_version_line();
    std::uint64_t pos = kVersionLineBytes;
    result_.whole_bytes = pos;
    while (pos < result_.file_bytes && read_top_level_record(pos)) {
    }
    return std::move(result_);
  }

 private:
  void check_version_line() {
    std::vector<std::uint8_t> line;
    if (!read_at(0, kVersionLineBytes, line) ||
        std::memcmp(line.data(), kVersionLine, kVersionLineBytes) != 0) {
      if (line.size() >= 12 && std::memcmp(line.data(), "#ROSBAG V1.2", 12) == 0) {
        throw std::runtime_error(path_ + ": rosbag format 1.2 cannot be recovered");
      }
      throw std::runtime_error(path_ + ": not a rosbag file (it does not start with \"" +
                               std::string(kVersionLine, kVersionLineBytes - 1) + "\")");
    }
  }

  /// Reads `n` bytes at `pos`; false (and `out` shorter) when the file ends first.
  bool read_at(std::uint64_t pos, std::uint64_t n, std::vector<std::uint8_t>& out) {
    out.clear();
    if (pos > result_.file_bytes) return false;
    const std::uint64_t available = std::min<std::uint64_t>(n, result_.file_bytes - pos);
    out.resize(available);
    file_.clear();
    file_.seekg(static_cast<std::streamoff>(pos));
    file_.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(available));
    if (static_cast<std::uint64_t>(file_.gcount()) != available) {
      throw std::runtime_error(path_ + ": read error at byte " + std::to_string(pos));
    }
    return available == n;
  }

  void stop(const std::string& reason) { result_.stop_reason = reason; }

  /// Reads the record at `pos` and advances `pos` past it. False when the scan must end.
  bool read_top_level_record(std::uint64_t& pos) {
    std::vector<std::uint8_t> bytes;
    if (!read_at(pos, 4, bytes)) {
      stop("cut inside a record header at byte " + std::to_string(pos));
      return false;
    }
    const std::uint32_t header_length = read_u32(bytes.data());
    if (header_length > kMaxRecordHeaderBytes) {
      stop("damaged record header at byte " + std::to_string(pos));
      return false;
    }
    std::vector<std::uint8_t> header;
    if (!read_at(pos + 4, header_length + 4ull, header)) {
      stop("cut inside a record header at byte " + std::to_string(pos));
      return false;
    }
    Fields fields;
    const std::optional<std::uint8_t> op =
        parse_fields(header.data(), header_length, fields) ? op_of(fields) : std::nullopt;
    if (!op) {
      stop("damaged record header at byte " + std::to_string(pos));
      return false;
    }
    const std::uint32_t data_length = read_u32(header.data() + header_length);
    const std::uint64_t data_pos = pos + 8 + header_length;
    const std::uint64_t end = data_pos + data_length;

    if (*op == kOpChunk) return read_chunk(pos, fields, data_pos, data_length, end, pos);

    if (end > result_.file_bytes) {
      stop("cut inside the record at byte " + std::to_string(pos));
      return false;
    }
    if (*op == kOpFileHeader) {
      const auto encryptor = fields.find("encryptor");
      if (encryptor != fields.end() && !encryptor->second.empty()) {
        throw std::runtime_error(path_ + ": encrypted bag (" + encryptor->second +
                                 ") cannot be recovered");
      }
    } else if (*op == kOpConnection || *op == kOpMessageData) {
      std::vector<std::uint8_t> data;
      read_at(data_pos, data_length, data);
      handle_record(*op, fields, data.data(), data.size());
    }
    // Index data and chunk-info records only locate what the scan finds anyway.
    pos = end;
    result_.whole_bytes = end;
    return true;
  }

  /// A chunk record: whole, cut short, or unterminated (a killed writer leaves its sizes 0).
  bool read_chunk(std::uint64_t chunk_pos, const Fields& fields, std::uint64_t data_pos,
                  std::uint32_t data_length, std::uint64_t end, std::uint64_t& pos) {
    const auto compression_field = fields.find("compression");
    const std::string compression =
        compression_field == fields.end() ? "none" : compression_field->second;
    const std::optional<std::uint32_t> size = u32_field(fields, "size");
    if (!size || *size > kMaxChunkBytes) {
      stop("damaged chunk header at byte " + std::to_string(chunk_pos));
      return false;
    }
    const bool unterminated = data_length == 0 && *size == 0;
    if (!unterminated && end <= result_.file_bytes) {
      std::vector<std::uint8_t> stored;
      read_at(data_pos, data_length, stored);
      std::vector<std::uint8_t> payload;
      if (!decompress(compression, stored, *size, payload)) {
        stop("chunk at byte " + std::to_string(chunk_pos) + " cannot be decompressed (" +
             compression + ")");
        return false;
      }
      const std::size_t used = read_chunk_records(payload);
      if (used != payload.size()) {
        stop("damaged record inside the chunk at byte " + std::to_string(chunk_pos));
        return false;
      }
      ++result_.whole_chunks;
      pos = end;
      result_.whole_bytes = end;
      return true;
    }

    const std::string what = std::string(unterminated ? "unterminated" : "cut") +
                             " chunk at byte " + std::to_string(chunk_pos);
    if (compression != "none") {
      ++result_.dropped_chunks;
      stop(what + " (" + compression + ", cannot be decoded in part) dropped");
      return false;
    }
    std::vector<std::uint8_t> payload;
    read_at(data_pos, result_.file_bytes - data_pos, payload);
    const std::size_t used = read_chunk_records(payload);
    ++result_.partial_chunks;
    result_.whole_bytes = data_pos + used;
    stop(what + " read up to its last whole message");
    return false;
  }

  static bool decompress(const std::string& compression, std::vector<std::uint8_t>& stored,
                         std::uint32_t size, std::vector<std::uint8_t>& payload) {
    if (compression == "none") {
      payload.swap(stored);
      return true;
    }
    payload.resize(size);
    unsigned int produced = size;
    if (compression == "lz4") {
      const int status = roslz4_buffToBuffDecompress(
          reinterpret_cast<char*>(stored.data()), static_cast<unsigned int>(stored.size()),
          reinterpret_cast<char*>(payload.data()), &produced);
      return status == ROSLZ4_OK && produced == size;
    }
    if (compression == "bz2") {
      const int status = BZ2_bzBuffToBuffDecompress(
          reinterpret_cast<char*>(payload.data()), &produced,
          reinterpret_cast<char*>(stored.data()), static_cast<unsigned int>(stored.size()), 0, 0);
      return status == BZ_OK && produced == size;
    }
    return false;
  }

  /// Reads the records of a chunk's payload; returns the bytes up to the last whole one.
  std::size_t read_chunk_records(const std::vector<std::uint8_t>& payload) {
    std::size_t pos = 0;
    while (payload.size() - pos >= 8) {
      const std::uint32_t header_length = read_u32(payload.data() + pos);
      if (header_length > payload.size() - pos - 8) break;
      const std::uint8_t* header = payload.data() + pos + 4;
      const std::uint32_t data_length = read_u32(header + header_length);
      const std::size_t data_pos = pos + 8 + header_length;
      if (data_length > payload.size() - data_pos) break;
      Fields fields;
      if (!parse_fields(header, header_length, fields)) break;
      const std::optional<std::uint8_t> op = op_of(fields);
      if (!op) break;
      handle_record(*op, fields, payload.data() + data_pos, data_length);
      pos = data_pos + data_length;
    }
    return pos;
  }

  void handle_record(std::uint8_t op, const Fields& fields, const std::uint8_t* data,
                     std::size_t size) {
    const std::optional<std::uint32_t> conn = u32_field(fields, "conn");
    if (!conn) return;
    if (op == kOpConnection) {
      Fields connection_header;
      if (!parse_fields(data, size, connection_header)) return;
      Connection& c = connections_[*conn];
      const auto topic = fields.find("topic");
      c.topic = topic != fields.end() ? topic->second : connection_header["topic"];
      c.datatype = connection_header["type"];
      c.md5sum = connection_header["md5sum"];
      return;
    }
    if (op != kOpMessageData) return;
    const auto connection = connections_.find(*conn);
    if (connection == connections_.end()) {
      ++result_.unknown_connection_messages;
      return;
    }
    if (!topics_.empty() && topics_.count(connection->second.topic) == 0) return;
    RawBagMessage message;
    message.topic = connection->second.topic;
    message.datatype = connection->second.datatype;
    message.md5sum = connection->second.md5sum;
    const auto time = fields.find("time");
    if (time != fields.end() && time->second.size() == 8) {
      const auto* t = reinterpret_cast<const std::uint8_t*>(time->second.data());
      message.stamp_sec = read_u32(t);
      message.stamp_nsec = read_u32(t + 4);
    }
    message.data.assign(data, data + size);
    result_.messages.push_back(std::move(message));
  }

  std::string path_;
  std::set<std::string> topics_;
  std::ifstream file_;
  std::map<std::uint32_t, Connection> connections_;
  BagRecovery result_;
};

}  // namespace

BagRecovery recover_bag_messages(const std::string& path, const std::set<std::string>& topics) {
  return BagScanner(path, topics).scan();
}

}  // namespace ppos::analysis
