#include "ppos/core/binary_io.hpp"

#include <cstring>
#include <stdexcept>

namespace ppos::core {

namespace {
static_assert(sizeof(double) == 8, "checkpoints assume IEEE-754 binary64 doubles");

template <typename T>
void put(std::string& out, T x) {
  // Little-endian, byte by byte, whatever the host order.
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}
}  // namespace

void BinaryWriter::u8(std::uint8_t x) {
  put(bytes_, x);
}
void BinaryWriter::u32(std::uint32_t x) {
  put(bytes_, x);
}
void BinaryWriter::u64(std::uint64_t x) {
  put(bytes_, x);
}
void BinaryWriter::i64(std::int64_t x) {
  put(bytes_, x);
}
void BinaryWriter::f64(double x) {
  put(bytes_, x);
}
void BinaryWriter::str(const std::string& s) {
  u64(s.size());
  bytes_ += s;
}
void BinaryWriter::vec(const Vector& v) {
  u64(static_cast<std::uint64_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) f64(v(i));
}

BinaryReader::BinaryReader(const std::string& bytes, std::string source)
    : bytes_(bytes), source_(std::move(source)) {}

void BinaryReader::need(std::size_t n, const char* what) {
  if (n > bytes_.size() - offset_) {
    throw std::runtime_error(source_ + ": truncated: " + what + " at byte " +
                             std::to_string(offset_) + " needs " + std::to_string(n) + " bytes, " +
                             std::to_string(bytes_.size() - offset_) + " left");
  }
}

namespace {
template <typename T>
T get(const std::string& bytes, std::size_t offset) {
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    bits |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[offset + i])) << (8 * i);
  T x;
  std::memcpy(&x, &bits, sizeof(T));
  return x;
}
}  // namespace

std::uint8_t BinaryReader::u8() {
  need(1, "u8");
  return get<std::uint8_t>(bytes_, offset_++);
}
std::uint32_t BinaryReader::u32() {
  need(4, "u32");
  const auto x = get<std::uint32_t>(bytes_, offset_);
  offset_ += 4;
  return x;
}
std::uint64_t BinaryReader::u64() {
  need(8, "u64");
  const auto x = get<std::uint64_t>(bytes_, offset_);
  offset_ += 8;
  return x;
}
std::int64_t BinaryReader::i64() {
  need(8, "i64");
  const auto x = get<std::int64_t>(bytes_, offset_);
  offset_ += 8;
  return x;
}
double BinaryReader::f64() {
  need(8, "f64");
  const auto x = get<double>(bytes_, offset_);
  offset_ += 8;
  return x;
}
std::string BinaryReader::str() {
  const std::uint64_t n = u64();
  need(n, "string");
  std::string s = bytes_.substr(offset_, n);
  offset_ += n;
  return s;
}
Vector BinaryReader::vec() {
  const std::uint64_t n = u64();
  // Compare counts, not byte sizes, so that a corrupt length cannot overflow n * 8.
  if (n > (bytes_.size() - offset_) / 8) {
    throw std::runtime_error(source_ + ": truncated: vector of " + std::to_string(n) +
                             " values at byte " + std::to_string(offset_ - 8) +
                             " runs past the end");
  }
  Vector v(static_cast<Eigen::Index>(n));
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = f64();
  return v;
}
Vector BinaryReader::vec(Eigen::Index size, const std::string& what) {
  const std::size_t at = offset_;
  Vector v = vec();
  if (v.size() != size) {
    throw std::runtime_error(source_ + ": " + what + " has " + std::to_string(v.size()) +
                             " values at byte " + std::to_string(at) + ", expected " +
                             std::to_string(size));
  }
  return v;
}

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace ppos::core
