#pragma once
/// @file
/// Little-endian binary encoding with bounds-checked reading, for checkpoints.

#include <cstdint>
#include <string>
#include <vector>

#include "ppos/core/types.hpp"

namespace ppos::core {

/// Appends values to a byte string.
class BinaryWriter {
 public:
  void u8(std::uint8_t x);
  void u32(std::uint32_t x);
  void u64(std::uint64_t x);
  void i64(std::int64_t x);
  void f64(double x);
  /// Length (u64) then bytes.
  void str(const std::string& s);
  /// Length (u64) then values.
  void vec(const Vector& v);
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads what BinaryWriter wrote. Every read checks the remaining length and throws
/// std::runtime_error naming `source` and the offset when the data ends early or a length is
/// implausible.
class BinaryReader {
 public:
  BinaryReader(const std::string& bytes, std::string source);
  std::uint8_t u8();
  std::uint32_t u32();
  std::uint64_t u64();
  std::int64_t i64();
  double f64();
  std::string str();
  Vector vec();
  /// A vector that must have `size` values; throws naming `what` otherwise.
  Vector vec(Eigen::Index size, const std::string& what);
  std::size_t offset() const { return offset_; }
  /// Bytes not read yet.
  std::size_t remaining() const { return bytes_.size() - offset_; }
  bool at_end() const { return offset_ == bytes_.size(); }
  const std::string& source() const { return source_; }

 private:
  void need(std::size_t n, const char* what);
  const std::string& bytes_;
  std::string source_;
  std::size_t offset_ = 0;
};

/// FNV-1a, 64 bits: detects corruption of checkpoint payloads.
std::uint64_t fnv1a64(const std::string& bytes);

}  // namespace ppos::core
