// The command-line convention of every example (CLI11, Debian libcli11-dev):
// `--help` prints the options with their ranges on stdout and exits 0; a bad
// flag or value prints one line on stderr and exits 2 (kUsageExit). Values are
// typed ("--samples 5x" is refused) and range-checked (nan too).
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>

namespace rlc::examples {

/// Exit code of a refused command line, scenario or output path.
inline constexpr int kUsageExit = 2;

/// Thrown for a bad flag combination found after parsing; main() exits 2.
struct UsageError {
  std::string message;
};

/// `[lo, hi]` check for a number; unlike CLI::Range it refuses nan.
template <typename T>
CLI::Validator in_range(T lo, T hi) {
  std::ostringstream desc;
  desc << "in [" << lo << ", " << hi << "]";
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        T v{};
        if (!CLI::detail::lexical_cast(text, v)) return "'" + text + "' is not a number";
        if (!(v >= lo && v <= hi)) {
          std::ostringstream out;
          out << text << " is outside [" << lo << ", " << hi << "]";
          return out.str();
        }
        return {};
      },
      desc.str());
}

/// Sets `value` from `opt` when the flag was given.
template <typename T, typename U>
void override_from(const CLI::Option* opt, const U& flag_value, T& value) {
  if (opt->count() > 0) value = static_cast<T>(flag_value);
}

/// The parser of one example. After parse(), `exit_code` is set when main()
/// must return at once (help printed, or a usage error reported).
class Cli {
 public:
  Cli(std::string program, std::string description)
      : program_(std::move(program)), app_(std::move(description), program_) {
    app_.set_help_flag("-h,--help", "print this help and exit");
  }

  CLI::App& app() { return app_; }
  const std::string& program() const { return program_; }

  /// Parses; returns std::nullopt to go on, or the exit code to return.
  std::optional<int> parse(int argc, char** argv) {
    try {
      app_.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      std::fputs(app_.help().c_str(), stdout);
      return 0;
    } catch (const CLI::ParseError& e) {
      return usage_error(e.what());
    }
    return std::nullopt;
  }

  /// One line on stderr; the exit code of a usage error.
  int usage_error(const std::string& message) const {
    std::fprintf(stderr, "%s: %s (see --help)\n", program_.c_str(), message.c_str());
    return kUsageExit;
  }

 private:
  std::string program_;
  CLI::App app_;
};

}  // namespace rlc::examples
