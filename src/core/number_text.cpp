#include "ppos/core/number_text.hpp"

#include <charconv>

namespace ppos::core {

std::string shortest_text(double x) {
  char text[64];  // the longest shortest form of a double is 24 characters
  const std::to_chars_result r = std::to_chars(text, text + sizeof text, x);
  std::string out(text, r.ptr);
  // "%g" style exponents as the rest of the package prints them ("1e-08", not "1e-8").
  const std::size_t e = out.find('e');
  if (e != std::string::npos) {
    const std::size_t digits = out.find_first_of("0123456789", e);
    if (digits != std::string::npos && out.size() - digits == 1) out.insert(digits, "0");
  }
  return out;
}

}  // namespace ppos::core
