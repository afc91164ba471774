#include "ppos/core/number_text.hpp"

#include <charconv>
#include <cstdio>

namespace ppos::core {

std::string shortest_text(double x) {
  char text[64];
  const std::to_chars_result r = std::to_chars(text, text + sizeof text, x);
  if (r.ec != std::errc()) {  // 64 characters hold any double; kept for the contract
    std::snprintf(text, sizeof text, "%.17g", x);
    return text;
  }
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
