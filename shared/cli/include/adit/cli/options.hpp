#pragma once

// Command-line helpers shared by adit-agent, adit-dispatch and adit-scenario (CLI11): the
// validators whose messages name what is accepted, and one parse step with the exit codes
// every executable uses (0 after --help, 2 for a usage error, 1 for a run error).

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace adit::cli {

/// Exit status of a usage error (bad flag, bad value, unknown option).
inline constexpr int kUsageError = 2;
/// Exit status of a run that failed.
inline constexpr int kRunError = 1;

/// A usage error found after parsing, e.g. a value that only the scenario can check
/// (`--robot` naming no robot of it); the executables print it and exit with kUsageError.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Accepts integers in lo..hi; otherwise "'x' is not an integer in lo..hi".
inline CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range = std::to_string(lo) + ".." + std::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](const std::string& text) -> std::string {
        long long v = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, v);
        if (text.empty() || ec != std::errc{} || ptr != end || v < lo || v > hi) {
          return "'" + text + "' is not an integer in " + range;
        }
        return {};
      },
      range);
}

/// Accepts finite numbers in [lo, hi] (hi may be infinity); otherwise "'x' is not a number
/// in lo..hi" (or "... a number >= lo").
inline CLI::Validator number_in(double lo, double hi) {
  std::ostringstream range;
  if (std::isinf(hi)) {
    range << ">= " << lo;
  } else {
    range << "in " << lo << ".." << hi;
  }
  return CLI::Validator(
      [lo, hi, range = range.str()](const std::string& text) -> std::string {
        std::size_t used = 0;
        double v = std::numeric_limits<double>::quiet_NaN();
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (text.empty() || used != text.size() || !std::isfinite(v) || v < lo || v > hi) {
          return "'" + text + "' is not a number " + range;
        }
        return {};
      },
      "number " + range.str());
}

/// "a, b, c".
inline std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

/// Accepts one of `names`; otherwise "'x' is not one of a, b".
inline CLI::Validator one_of(std::vector<std::string> names) {
  const std::string list = join(names);
  return CLI::Validator(
      [names = std::move(names), list](const std::string& text) -> std::string {
        for (const auto& n : names) {
          if (n == text) return {};
        }
        return "'" + text + "' is not one of " + list;
      },
      "one of " + list);
}

/// Help text where every option says what it accepts and its default:
/// `  --domain N    DDS domain id; accepted: 0..232; default: 0`.
class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_option_opts(const CLI::Option* opt) const override {
    if (opt->get_type_size() == 0) return {};  // a flag
    std::string text = " " + type_of(opt);
    if (opt->get_expected_max() == CLI::detail::expected_max_vector_size) text += " ...";
    if (opt->get_required()) text += " (required)";
    return text;
  }
  std::string make_option_desc(const CLI::Option* opt) const override {
    std::string text = opt->get_description();
    const std::string type = opt->get_type_name();
    if (const auto colon = type.find(':'); colon != std::string::npos) {
      text += "; accepted: " + type.substr(colon + 1);
    }
    if (const std::string d = opt->get_default_str(); !d.empty() && d != "[]")
      text += "; default: " + d;
    return text;
  }

 private:
  // CLI11 appends each validator's description to the type name after a ':'.
  static std::string type_of(const CLI::Option* opt) {
    const std::string type = opt->get_type_name();
    return type.substr(0, type.find(':'));
  }
};

/// An App named `name` (the executable) with the HelpFormatter; add subcommands after.
inline std::unique_ptr<CLI::App> make_app(const std::string& description, const std::string& name) {
  auto app = std::make_unique<CLI::App>(description, name);
  app->formatter(std::make_shared<HelpFormatter>());
  app->option_defaults()->always_capture_default();
  app->allow_extras();  // parse() refuses them itself, naming the first in the order given
  return app;
}

/// Parses `args` (without the program name) into `app`. nullopt: parsed, go on. Otherwise
/// the exit status: 0 after printing the help to `out` (--help), kUsageError after printing
/// the error (naming the option, or the first unknown option or argument) and a hint to
/// `err`.
inline std::optional<int> parse(CLI::App& app, std::span<const std::string> args, std::ostream& out,
                                std::ostream& err) {
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them reversed
  std::string command = app.get_name();
  const auto usage_error = [&](const std::string& what) {
    for (const CLI::App* sub : app.get_subcommands()) command += " " + sub->get_name();
    err << app.get_name() << ": " << what << "\n"
        << "run '" << command << " --help' for the options\n";
    return kUsageError;
  };
  try {
    app.parse(std::move(reversed));
    if (const auto extras = app.remaining(true); !extras.empty()) {
      const std::string& first = extras.front();
      return usage_error((first.rfind('-', 0) == 0 ? "unknown option '" : "unexpected argument '") +
                         first + "'");
    }
    return std::nullopt;
  } catch (const CLI::CallForHelp&) {
    // The top level's help lists the options of every subcommand too.
    out << app.help(
        "", app.get_subcommands().empty() ? CLI::AppFormatMode::All : CLI::AppFormatMode::Normal);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    out << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    return usage_error(e.what());
  }
}

}  // namespace adit::cli
