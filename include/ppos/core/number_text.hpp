#pragma once
/// @file
/// Doubles as text for configuration: the shortest decimal that reads back as the same double
/// (0.3 is "0.3", not "0.29999999999999999"), so that a value given in a file, on a command
/// line or through the parameter server prints as the user wrote it wherever it is recorded
/// (run info, progress files, checkpoints), and every reader of the text gets the same double.

#include <string>

namespace ppos::core {

/// The shortest round-trip decimal of `x` (std::to_chars), e.g. "0.3", "5", "1e-08", "inf".
std::string shortest_text(double x);

}  // namespace ppos::core
