#pragma once
/// @file
/// Numbers from text, whole or not at all: "1.5" is 1.5, "1.5x" and "" are no number (std::stod
/// alone would take the "1.5" of "1.5x"). For the readers of configuration text (task files,
/// task options, command lines), which word their own errors.

#include <optional>
#include <string>

namespace ppos::core {

/// The finite or infinite double that all of `text` spells (as std::stod reads it), else nullopt;
/// NaN is no number.
std::optional<double> parse_double(const std::string& text);

/// The integer that all of `text` spells, in the range of long, else nullopt.
std::optional<long> parse_long(const std::string& text);

}  // namespace ppos::core
