#include "ppos/analysis/message_decoder.hpp"

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>

namespace ppos::analysis {

namespace {

/// "header.frame_id", "items[2].x": where in the message a field is.
std::string path_of(const std::string& prefix, const std::string& name) {
  return prefix.empty() ? name : prefix + "." + name;
}

std::string describe(const std::string& path, const FieldSchema& field) {
  return "field " + path + " (" + field.type_text + ")";
}

/// Reads the bytes of one message, never past its end.
class Reader {
 public:
  Reader(const MessageDefinition& definition, const std::uint8_t* data, std::size_t size)
      : definition_(definition), data_(data), size_(size) {}

  DecodedMessage message(const MessageSchema& schema, const std::string& prefix) {
    DecodedMessage m;
    for (const FieldSchema& f : schema.fields) {
      m.fields[f.name] = field(f, path_of(prefix, f.name));
    }
    return m;
  }

  void finish() const {
    if (pos_ != size_) {
      throw DecodeError(std::to_string(size_ - pos_) + " byte(s) left after the last field (" +
                        std::to_string(size_) + " bytes, the definition describes " +
                        std::to_string(pos_) + ")");
    }
  }

 private:
  std::size_t left() const { return size_ - pos_; }

  /// Throws unless `bytes` are left; says which field needed them.
  void need(std::uint64_t bytes, const std::string& path, const FieldSchema& field,
            const std::string& what) const {
    if (bytes > left()) {
      throw DecodeError(describe(path, field) + ": " + what + " need(s) " + std::to_string(bytes) +
                        " bytes, " + std::to_string(left()) + " are left");
    }
  }

  std::uint64_t unsigned_bytes(std::uint32_t n) {
    std::uint64_t x = 0;
    for (std::uint32_t k = 0; k < n; ++k) x |= static_cast<std::uint64_t>(data_[pos_ + k]) << 8 * k;
    pos_ += n;
    return x;
  }

  std::uint32_t length(const std::string& path, const FieldSchema& field) {
    need(4, path, field, "its length prefix");
    return static_cast<std::uint32_t>(unsigned_bytes(4));
  }

  /// One element of a fixed-size builtin type; its bytes are there.
  void number(FieldType type, std::vector<DecodedNumber>& out) {
    const auto sign_extend = [](std::uint64_t x, int bits) {
      const std::uint64_t sign = std::uint64_t{1} << (bits - 1);
      return static_cast<std::int64_t>((x ^ sign) - sign);
    };
    switch (type) {
      case FieldType::kBool:
      case FieldType::kUint8:
        out.emplace_back(unsigned_bytes(1));
        return;
      case FieldType::kUint16:
        out.emplace_back(unsigned_bytes(2));
        return;
      case FieldType::kUint32:
        out.emplace_back(unsigned_bytes(4));
        return;
      case FieldType::kUint64:
        out.emplace_back(unsigned_bytes(8));
        return;
      case FieldType::kInt8:
        out.emplace_back(sign_extend(unsigned_bytes(1), 8));
        return;
      case FieldType::kInt16:
        out.emplace_back(sign_extend(unsigned_bytes(2), 16));
        return;
      case FieldType::kInt32:
        out.emplace_back(sign_extend(unsigned_bytes(4), 32));
        return;
      case FieldType::kInt64:
        out.emplace_back(static_cast<std::int64_t>(unsigned_bytes(8)));
        return;
      case FieldType::kFloat32: {
        const auto bits = static_cast<std::uint32_t>(unsigned_bytes(4));
        float f;
        std::memcpy(&f, &bits, 4);
        out.emplace_back(static_cast<double>(f));
        return;
      }
      case FieldType::kFloat64: {
        const std::uint64_t bits = unsigned_bytes(8);
        double d;
        std::memcpy(&d, &bits, 8);
        out.emplace_back(d);
        return;
      }
      case FieldType::kTime:
        out.emplace_back(unsigned_bytes(4));
        out.emplace_back(unsigned_bytes(4));
        return;
      case FieldType::kDuration:
        out.emplace_back(sign_extend(unsigned_bytes(4), 32));
        out.emplace_back(sign_extend(unsigned_bytes(4), 32));
        return;
      case FieldType::kString:
      case FieldType::kMessage:
        break;
    }
  }

  DecodedField field(const FieldSchema& f, const std::string& path) {
    DecodedField out;
    out.schema = f;
    std::uint64_t count = 1;
    if (f.array == ArrayKind::kFixed) count = f.fixed_length;
    if (f.array == ArrayKind::kVariable) count = length(path, f);
    // Before anything is allocated: the elements must fit in what is left.
    const std::uint64_t element = f.type == FieldType::kMessage
                                      ? definition_.min_size(f.message_type)
                                  : f.type == FieldType::kString ? 4
                                                                 : fixed_element_size(f.type);
    if (count > 0) {
      const std::uint64_t per = element == 0 ? 1 : element;
      if (count > left() / per) {
        need(count > std::numeric_limits<std::uint64_t>::max() / per
                 ? std::numeric_limits<std::uint64_t>::max()
                 : count * per,
             path, f, std::to_string(count) + " element(s)");
      }
    }
    const auto n = static_cast<std::size_t>(count);
    if (f.type == FieldType::kString) {
      out.strings.reserve(n);
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t chars = length(path, f);
        need(chars, path, f, "a string of " + std::to_string(chars) + " characters");
        out.strings.emplace_back(reinterpret_cast<const char*>(data_ + pos_), chars);
        pos_ += chars;
      }
    } else if (f.type == FieldType::kMessage) {
      const MessageSchema& schema = definition_.schema(f.message_type);
      out.messages.reserve(n);
      for (std::size_t k = 0; k < n; ++k) {
        out.messages.push_back(message(
            schema, f.array == ArrayKind::kScalar ? path : path + "[" + std::to_string(k) + "]"));
      }
    } else {
      out.numbers.reserve(f.type == FieldType::kTime || f.type == FieldType::kDuration ? 2 * n : n);
      for (std::size_t k = 0; k < n; ++k) number(f.type, out.numbers);
    }
    return out;
  }

  const MessageDefinition& definition_;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

bool is_integer(FieldType t) {
  return t == FieldType::kBool || t == FieldType::kInt8 || t == FieldType::kUint8 ||
         t == FieldType::kInt16 || t == FieldType::kUint16 || t == FieldType::kInt32 ||
         t == FieldType::kUint32 || t == FieldType::kInt64 || t == FieldType::kUint64;
}

bool is_float(FieldType t) {
  return t == FieldType::kFloat32 || t == FieldType::kFloat64;
}

/// The values of an integer type.
struct IntegerRange {
  std::int64_t min = 0;
  std::uint64_t max = 0;
};

IntegerRange range_of(FieldType t) {
  using std::numeric_limits;
  switch (t) {
    case FieldType::kBool:
      return {0, 1};
    case FieldType::kInt8:
      return {numeric_limits<std::int8_t>::min(), numeric_limits<std::int8_t>::max()};
    case FieldType::kUint8:
      return {0, numeric_limits<std::uint8_t>::max()};
    case FieldType::kInt16:
      return {numeric_limits<std::int16_t>::min(), numeric_limits<std::int16_t>::max()};
    case FieldType::kUint16:
      return {0, numeric_limits<std::uint16_t>::max()};
    case FieldType::kInt32:
      return {numeric_limits<std::int32_t>::min(), numeric_limits<std::int32_t>::max()};
    case FieldType::kUint32:
      return {0, numeric_limits<std::uint32_t>::max()};
    case FieldType::kInt64:
      return {numeric_limits<std::int64_t>::min(), numeric_limits<std::int64_t>::max()};
    default:
      return {0, numeric_limits<std::uint64_t>::max()};
  }
}

bool fits(const DecodedNumber& x, const IntegerRange& range) {
  if (const auto* u = std::get_if<std::uint64_t>(&x)) return *u <= range.max;
  const std::int64_t s = std::get<std::int64_t>(x);
  return s >= range.min && (s < 0 || static_cast<std::uint64_t>(s) <= range.max);
}

/// Writes messages of one definition.
class Writer {
 public:
  explicit Writer(const MessageDefinition& definition) : definition_(definition) {}

  void message(const MessageSchema& schema, const DecodedMessage* value,
               const std::string& prefix) {
    for (const FieldSchema& f : schema.fields) {
      const DecodedField* recorded = nullptr;
      if (value != nullptr) {
        const auto it = value->fields.find(f.name);
        if (it != value->fields.end()) recorded = &it->second;
      }
      field(f, recorded, path_of(prefix, f.name));
    }
  }

  std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  void put(std::uint64_t x, std::uint32_t n) {
    for (std::uint32_t k = 0; k < n; ++k) bytes_.push_back(static_cast<std::uint8_t>(x >> 8 * k));
  }

  [[noreturn]] static void refuse(const std::string& path, const FieldSchema& today,
                                  const FieldSchema& recorded, const std::string& why) {
    throw DecodeError("field " + path + ": recorded as " + recorded.type_text + ", today " +
                      today.type_text + ": " + why);
  }

  /// How many elements today's field gets from `recorded` (nullptr: the default).
  std::size_t count(const FieldSchema& f, const DecodedField* recorded, const std::string& path) {
    if (recorded == nullptr) {
      // The default: a fixed array of defaults, an empty variable array (a field added to a
      // message, such as Episode.parameter_values, is empty in an older bag), one value.
      if (f.array == ArrayKind::kFixed) return f.fixed_length;
      return f.array == ArrayKind::kVariable ? 0 : 1;
    }
    const FieldSchema& r = recorded->schema;
    if ((f.array == ArrayKind::kScalar) != (r.array == ArrayKind::kScalar)) {
      refuse(path, f, r, "an array and a single value do not convert");
    }
    const bool times = r.type == FieldType::kTime || r.type == FieldType::kDuration;
    const std::size_t n = r.type == FieldType::kString    ? recorded->strings.size()
                          : r.type == FieldType::kMessage ? recorded->messages.size()
                          : times                         ? recorded->numbers.size() / 2
                                                          : recorded->numbers.size();
    if (f.array == ArrayKind::kFixed && n != f.fixed_length) {
      refuse(path, f, r, std::to_string(n) + " elements for " + std::to_string(f.fixed_length));
    }
    return n;
  }

  void field(const FieldSchema& f, const DecodedField* recorded, const std::string& path) {
    const std::size_t n = count(f, recorded, path);
    if (f.array == ArrayKind::kVariable) put(n, 4);
    const FieldSchema* r = recorded != nullptr ? &recorded->schema : nullptr;
    if (f.type == FieldType::kMessage) {
      if (r != nullptr && r->type != FieldType::kMessage) refuse(path, f, *r, "not a message");
      const MessageSchema& schema = definition_.schema(f.message_type);
      for (std::size_t k = 0; k < n; ++k) {
        message(schema, r != nullptr ? &recorded->messages[k] : nullptr,
                f.array == ArrayKind::kScalar ? path : path + "[" + std::to_string(k) + "]");
      }
    } else if (f.type == FieldType::kString) {
      if (r != nullptr && r->type != FieldType::kString) refuse(path, f, *r, "not a string");
      for (std::size_t k = 0; k < n; ++k) {
        const std::string empty;
        const std::string& s = r != nullptr ? recorded->strings[k] : empty;
        put(s.size(), 4);
        bytes_.insert(bytes_.end(), s.begin(), s.end());
      }
    } else if (f.type == FieldType::kTime || f.type == FieldType::kDuration) {
      if (r != nullptr && r->type != f.type) refuse(path, f, *r, "not the same kind of time");
      for (std::size_t k = 0; k < 2 * n; ++k) {
        const DecodedNumber zero = std::uint64_t{0};
        const DecodedNumber& x = r != nullptr ? recorded->numbers[k] : zero;
        std::visit([&](auto v) { put(static_cast<std::uint64_t>(v), 4); }, x);
      }
    } else {
      if (r != nullptr && !is_integer(r->type) && !is_float(r->type)) {
        refuse(path, f, *r, "not a number");
      }
      for (std::size_t k = 0; k < n; ++k) {
        const DecodedNumber zero = std::uint64_t{0};
        number(f, r, r != nullptr ? recorded->numbers[k] : zero, path);
      }
    }
  }

  /// One number of today's type `f` from `x`, recorded as `r` (nullptr: a default).
  void number(const FieldSchema& f, const FieldSchema* r, const DecodedNumber& x,
              const std::string& path) {
    if (is_float(f.type)) {
      const double d = std::visit([](auto v) { return static_cast<double>(v); }, x);
      if (f.type == FieldType::kFloat64) {
        std::uint64_t bits;
        std::memcpy(&bits, &d, 8);
        put(bits, 8);
      } else {
        const auto single = static_cast<float>(d);
        std::uint32_t bits;
        std::memcpy(&bits, &single, 4);
        put(bits, 4);
      }
      return;
    }
    if (std::holds_alternative<double>(x))
      refuse(path, f, *r, "a float does not become an integer");
    if (!fits(x, range_of(f.type))) {
      refuse(path, f, *r,
             std::visit([](auto v) { return std::to_string(v); }, x) + " is out of its range");
    }
    std::visit([&](auto v) { put(static_cast<std::uint64_t>(v), fixed_element_size(f.type)); }, x);
  }

  const MessageDefinition& definition_;
  std::vector<std::uint8_t> bytes_;
};

bool same_fields(const MessageDefinition& a, const MessageDefinition& b) {
  const std::function<bool(const MessageSchema&, const MessageSchema&)> same =
      [&](const MessageSchema& x, const MessageSchema& y) {
        if (x.fields.size() != y.fields.size()) return false;
        for (std::size_t k = 0; k < x.fields.size(); ++k) {
          const FieldSchema& f = x.fields[k];
          const FieldSchema& g = y.fields[k];
          if (f.name != g.name || f.type != g.type || f.array != g.array ||
              f.fixed_length != g.fixed_length) {
            return false;
          }
          if (f.type == FieldType::kMessage &&
              !same(a.schema(f.message_type), b.schema(g.message_type))) {
            return false;
          }
        }
        return true;
      };
  return same(a.main(), b.main());
}

}  // namespace

DecodedMessage decode_message(const MessageDefinition& definition, const std::uint8_t* data,
                              std::size_t size) {
  Reader reader(definition, data, size);
  DecodedMessage message = reader.message(definition.main(), "");
  reader.finish();
  return message;
}

std::vector<std::uint8_t> encode_message(const MessageDefinition& definition,
                                         const DecodedMessage& message) {
  Writer writer(definition);
  writer.message(definition.main(), &message, "");
  return writer.take();
}

MessageTranscoder::MessageTranscoder(const std::string& type,
                                     const std::string& recorded_definition,
                                     const std::string& today_definition)
    : recorded_(MessageDefinition::parse(type, recorded_definition)),
      today_(MessageDefinition::parse(type, today_definition)),
      missing_(fields_missing_from(today_, recorded_)),
      same_layout_(same_fields(today_, recorded_)) {}

std::vector<std::uint8_t> MessageTranscoder::transcode(const std::uint8_t* data,
                                                       std::size_t size) const {
  return encode_message(today_, decode_message(recorded_, data, size));
}

}  // namespace ppos::analysis
