// Tiny strict command-line parsing shared by the examples: every flag takes
// one value, numbers must parse completely and lie in range, anything else is
// a usage error (exit code 2).
#pragma once

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <string_view>
#include <system_error>

namespace rlc::examples {

/// Thrown for a bad flag or value; main() prints it with the usage and exits 2.
struct UsageError {
  std::string message;
};

class Flags {
 public:
  /// `known`: flag name → one-line help; "--help" is always known.
  Flags(int argc, char** argv, std::map<std::string, std::string> known)
      : known_(std::move(known)) {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      if (arg == "--help" || arg == "-h") {
        help_ = true;
        continue;
      }
      const auto it = known_.find(arg);
      if (it == known_.end()) throw UsageError{"unknown flag '" + arg + "'"};
      if (it->second.rfind("(switch)", 0) == 0) {
        values_[arg] = "1";
        continue;
      }
      if (i + 1 >= argc) throw UsageError{"flag " + arg + " needs a value"};
      values_[arg] = argv[++i];
    }
  }

  bool help() const { return help_; }
  bool has(const std::string& flag) const { return values_.count(flag) != 0; }

  void print_usage(const char* program, const char* what) const {
    std::printf("%s — %s\n\nflags:\n", program, what);
    for (const auto& [flag, text] : known_) std::printf("  %-14s %s\n", flag.c_str(), text.c_str());
    std::printf("  %-14s %s\n", "--help", "this text");
  }

  std::string text(const std::string& flag, const std::string& fallback) const {
    const auto it = values_.find(flag);
    return it == values_.end() ? fallback : it->second;
  }

  double number(const std::string& flag, double fallback, double lo, double hi) const {
    const auto it = values_.find(flag);
    if (it == values_.end()) return fallback;
    const std::string& s = it->second;
    double v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size())
      throw UsageError{flag + " expects a number, got '" + s + "'"};
    if (!(v >= lo && v <= hi))
      throw UsageError{flag + " = " + s + " is outside [" + trim(lo) + ", " + trim(hi) + "]"};
    return v;
  }

  int integer(const std::string& flag, int fallback, int lo, int hi) const {
    const auto it = values_.find(flag);
    if (it == values_.end()) return fallback;
    const std::string& s = it->second;
    int v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size())
      throw UsageError{flag + " expects a whole number, got '" + s + "'"};
    if (v < lo || v > hi)
      throw UsageError{flag + " = " + s + " is outside [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]"};
    return v;
  }

 private:
  static std::string trim(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }

  std::map<std::string, std::string> known_;
  std::map<std::string, std::string> values_;
  bool help_ = false;
};

}  // namespace rlc::examples
