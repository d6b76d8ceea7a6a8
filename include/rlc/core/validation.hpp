// Configuration-time validation helpers: each throws std::invalid_argument
// with a message that names the offending field and its value. Use them in
// constructors and configure(); never in the real-time path.
#pragma once

#include "rlc/core/math.hpp"

#include <Eigen/Core>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rlc {

/// Error thrown for a bad configuration value. what() reads
/// "rlc: <field> = <value>: <reason>".
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

namespace detail {

template <typename T>
[[noreturn]] void throw_config_error(std::string_view field, const T& value,
                                     std::string_view reason) {
  std::ostringstream os;
  os.precision(17);
  os << "rlc: " << field << " = " << value << ": " << reason;
  throw ConfigError(os.str());
}

/// "name[i]". (Built by append: GCC 12 -O2 warns falsely, -Wrestrict, on
/// "literal" + std::to_string(i).)
inline std::string indexed(std::string_view name, long long i) {
  return std::string(name).append("[").append(std::to_string(i)).append("]");
}

}  // namespace detail

/// Throws unless `value` is finite.
template <typename T>
void require_finite(std::string_view field, T value) {
  if (!std::isfinite(static_cast<double>(value)))
    detail::throw_config_error(field, value, "must be a finite number");
}

/// Throws unless `value` is finite and > 0.
template <typename T>
void require_positive(std::string_view field, T value) {
  require_finite(field, value);
  if (!(value > T(0))) detail::throw_config_error(field, value, "must be > 0");
}

/// Throws unless `value` is finite and >= 0.
template <typename T>
void require_non_negative(std::string_view field, T value) {
  require_finite(field, value);
  if (!(value >= T(0))) detail::throw_config_error(field, value, "must be >= 0");
}

/// Throws unless lo <= value <= hi (and value finite).
template <typename T>
void require_in_range(std::string_view field, T value, T lo, T hi) {
  require_finite(field, value);
  if (!(value >= lo && value <= hi)) {
    std::ostringstream reason;
    reason << "must lie in [" << lo << ", " << hi << "]";
    detail::throw_config_error(field, value, reason.str());
  }
}

/// A time window counted in whole periods (whole_periods): 0 (none) or at
/// least one period of `period_s` (named `period_field`). A shorter window
/// would bridge no period, so it is refused rather than read as 0.
inline void require_zero_or_a_period(std::string_view field, double window_s,
                                     std::string_view period_field, double period_s) {
  if (window_s > 0 && period_s > 0 && whole_periods(window_s, period_s) == 0) {
    std::ostringstream reason;
    reason << "is shorter than one period (" << period_field << " = " << period_s
           << " s) and would bridge none; use 0 for none or at least " << period_s;
    detail::throw_config_error(field, window_s, reason.str());
  }
}

/// Applies `check` to every coefficient of an Eigen expression, naming the
/// element as field[i] (or field(i,j) for matrices).
template <typename Derived, typename Check>
void require_each(std::string_view field, const Derived& m, Check check) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      std::ostringstream name;
      name << field;
      if (m.cols() == 1) name << '[' << i << ']';
      else name << '(' << i << ',' << j << ')';
      check(name.str(), m(i, j));
    }
}

}  // namespace rlc
