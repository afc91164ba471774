#include "ppos/core/parse_number.hpp"

#include <cmath>
#include <stdexcept>

namespace ppos::core {

std::optional<double> parse_double(const std::string& text) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size() || std::isnan(value)) return std::nullopt;
  return value;
}

std::optional<long> parse_long(const std::string& text) {
  std::size_t used = 0;
  long value = 0;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != text.size()) return std::nullopt;
  return value;
}

}  // namespace ppos::core
