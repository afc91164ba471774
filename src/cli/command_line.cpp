// The tools' command lines: CLI11 parses and formats the help; the errors are worded here.

#include "ppos/cli/command_line.hpp"

#include <algorithm>
#include <memory>
#include <sstream>
#include <utility>
#include <vector>

#include "ppos/core/closest_name.hpp"

namespace ppos::cli {

namespace {

/// CLI11's help in the layout of the project's tools: the usage line first, descriptions
/// wrapped beside their flags.
class Formatter : public CLI::Formatter {
 public:
  Formatter(std::string usage, std::size_t width) : usage_(std::move(usage)), width_(width) {}

  std::string make_help(const CLI::App* app, std::string, CLI::AppFormatMode) const override {
    std::string out = "Usage: " + usage_ + "\n";
    if (!app->get_description().empty()) out += app->get_description() + "\n";
    out += groups_text(app);
    if (!app->get_footer().empty()) out += "\n" + app->get_footer() + "\n";
    return out;
  }

  // Each group after one blank line (CLI11's own puts two between groups).
  std::string groups_text(const CLI::App* app) const {
    std::string out;
    for (const std::string& group : app->get_groups()) {
      const std::vector<const CLI::Option*> options =
          app->get_options([&group](const CLI::Option* opt) {
            return opt->get_group() == group && opt->nonpositional();
          });
      if (!group.empty() && !options.empty()) out += make_group(group, false, options);
    }
    return out;
  }

  std::string make_option_desc(const CLI::Option* opt) const override {
    const std::size_t column = get_column_width();
    return wrapped(opt->get_description(), width_ > column + 20 ? width_ - column : 20);
  }

 private:
  std::string usage_;
  std::size_t width_;
};

/// Every long flag of `app`, "--name".
std::vector<std::string> long_flags(const CLI::App& app) {
  std::vector<std::string> out;
  for (const CLI::Option* opt : app.get_options()) {
    for (const std::string& name : opt->get_lnames()) out.push_back("--" + name);
  }
  return out;
}

}  // namespace

std::string wrapped(const std::string& text, std::size_t width) {
  std::istringstream words(text);
  std::string out, line;
  for (std::string w; words >> w;) {
    if (!line.empty() && line.size() + 1 + w.size() > width) {
      out += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + w;
  }
  return out + line;
}

void set_up_help(CLI::App& app, const std::string& usage, std::size_t column, std::size_t width) {
  auto formatter = std::make_shared<Formatter>(usage, width);
  formatter->column_width(column);
  app.formatter(formatter);
  // Set last, so that it is listed last.
  app.set_help_flag("-h,--help", "this text");
}

std::string parse(CLI::App& app, int argc, const char* const* argv) {
  // CLI11 takes the words last first. `--flag=` (an empty value) becomes `--flag ""`: CLI11 2.1
  // drops an empty inline value and would take the next word as the flag's value.
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    const CLI::Option* opt =
        word.size() > 3 && word.rfind("--", 0) == 0 && word.find('=') == word.size() - 1
            ? app.get_option_no_throw(word.substr(0, word.size() - 1))
            : nullptr;
    if (opt != nullptr && opt->get_expected_min() > 0) {
      args.push_back(word.substr(0, word.size() - 1));
      args.emplace_back();
    } else if (opt != nullptr) {
      // CLI11 would read a switch's empty value as the switch alone.
      const std::string flag = word.substr(0, word.size() - 1);
      throw UsageError(word + " has no value: give " + flag + " alone" +
                       (opt->get_disable_flag_override()
                            ? std::string()
                            : ", or " + flag + "=true or " + flag + "=false"));
    } else {
      args.push_back(word);
    }
  }
  std::reverse(args.begin(), args.end());
  app.allow_extras();  // worded below, with the closest flag's name
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp&) {
    return app.help();
  } catch (const CLI::ArgumentMismatch& e) {
    // "--epochs: 1 required VALUE missing", "no-figures was given a disallowed flag override"
    const std::string message = e.what();
    const auto ends_with = [&](const std::string& tail) {
      return message.size() > tail.size() &&
             message.compare(message.size() - tail.size(), tail.size(), tail) == 0;
    };
    const std::size_t colon = message.find(": ");
    if (colon != std::string::npos && ends_with(" missing")) {
      throw UsageError(message.substr(0, colon) + " needs a value");
    }
    const std::string override_tail = " was given a disallowed flag override";
    if (ends_with(override_tail)) {
      throw UsageError("--" + message.substr(0, message.size() - override_tail.size()) +
                       " takes no value");
    }
    throw UsageError(message);
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  // CLI11 keeps the "--" that ends the flags among the words it did not take.
  std::vector<std::string> extra = app.remaining();
  extra.erase(std::remove(extra.begin(), extra.end(), "--"), extra.end());
  if (!extra.empty()) {
    const std::string& word = extra.front();
    if (word.size() > 1 && word[0] == '-') {
      const std::string flag = word.substr(0, word.find('='));
      throw UsageError("unknown flag '" + flag + "' (did you mean " +
                       core::closest_name(flag, long_flags(app)) + "?)");
    }
    throw UsageError("unexpected argument '" + word + "'");
  }
  return "";
}

}  // namespace ppos::cli
