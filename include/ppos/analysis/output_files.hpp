#pragma once
/// @file
/// How the tool writes its text outputs (CSV, Markdown, gnuplot scripts).

#include <string>

namespace ppos::analysis {

/// Writes `text` to `path`, creating its parent directories. Throws std::runtime_error
/// naming the file when it cannot be written.
void write_text_file(const std::string& path, const std::string& text);

/// A number as CSV text: 12 significant digits (enough for environment-step counts and
/// returns, without binary noise like 0.30000000000000004), "nan" for NaN, "inf"/"-inf".
std::string csv_number(double value);

/// A p value as the Markdown tables show it: 4 decimals, "< 0.0001" below, "—" for NaN.
std::string format_p_value(double p);

/// `text` as one CSV field: quoted (with doubled quotes) when it holds a comma, quote or
/// line break.
std::string csv_field(const std::string& text);

}  // namespace ppos::analysis
