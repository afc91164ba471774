#pragma once
/// @file
/// "Did you mean ...?": the nearest of a list of known names to a misspelled one, for the
/// errors of the configuration (PpoConfig::set) and of the nodes' parameters.

#include <cstddef>
#include <string>
#include <vector>

namespace ppos::core {

/// Levenshtein distance: the number of single-character insertions, deletions and
/// substitutions that turn `a` into `b`.
std::size_t edit_distance(const std::string& a, const std::string& b);

/// The entry of `known` nearest to `name` by edit_distance (the first of equals, in the
/// order given); empty if `known` is empty.
std::string closest_name(const std::string& name, const std::vector<std::string>& known);

}  // namespace ppos::core
