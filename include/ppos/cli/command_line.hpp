#pragma once
/// @file
/// The command-line tools' flags through CLI11 (libcli11-dev), one way for all of them: the help
/// text generated from the options ("Usage: ..." first, each flag's description wrapped beside
/// it), `--flag value` and `--flag=value`, an unknown flag named with the closest known one, and
/// every error a cli::UsageError naming the flag. Values are taken as text and converted by each
/// tool's own checks, which keep their meaning and wording (CLI11's own conversions would read
/// "010" as octal and a double through a long double, which may round it otherwise).

#include <CLI/CLI.hpp>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace ppos::cli {

/// A command line that cannot be used; what() says why, naming the flag.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Sets up `app`'s help: "Usage: <usage>", the app's description, its options by group (each
/// "  --flag VALUE" beside its description, wrapped to lines of at most `width` characters after
/// a column of `column`), its footer; `-h, --help` last ("this text"). Call it after adding the
/// options. A value option's "VALUE" is its type name (Option::type_name).
void set_up_help(CLI::App& app, const std::string& usage, std::size_t column = 25,
                 std::size_t width = 100);

/// Parses `argv` (argv[0] is the program) with `app`. Returns app.help() when -h or --help is
/// given (nothing else is checked then), else "". Throws UsageError: an unknown flag ("unknown
/// flag '--epoch' (did you mean --epochs?)"), a flag without its value ("--epochs needs a
/// value"), a word that no positional option takes ("unexpected argument 'x'"), CLI11's other
/// refusals in its words. `--flag=` gives a value option the value "" (CLI11 2.1 alone would
/// take the next word as its value) and is an error for a switch. The caller checks the values
/// afterwards: CLI11 runs options' callbacks before it looks for --help.
std::string parse(CLI::App& app, int argc, const char* const* argv);

/// `text` broken at spaces into lines of at most `width` characters, joined by '\n'.
std::string wrapped(const std::string& text, std::size_t width);

}  // namespace ppos::cli
