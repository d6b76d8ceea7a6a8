// DeadlineMonitor: which periods of a paced session were late, and when late
// periods in a row have lasted longer than the session tolerates.
//
// A period is late when it starts more than late_fraction × dt after its
// deadline; deadlines skipped after an overrun count as late periods in a
// row too. More than max_late_s of them in a row (in whole periods, at least
// one period or none at all) asks for the kDeadlineMiss fault. noexcept and
// allocation-free.
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/runtime/fixed_rate_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace rlc {

class DeadlineMonitor {
 public:
  /// `dt_s`: the control period; `max_late_s`: 0 or at least one period
  /// (ConfigError naming session.max_late_s otherwise).
  DeadlineMonitor(double dt_s, double max_late_s, double late_fraction)
      : dt_ns_(std::llround(dt_s * 1e9)),
        late_fraction_(late_fraction),
        max_late_periods_(late_window_periods(max_late_s, dt_s)) {}

  struct Verdict {
    bool late{false};      ///< this period started late, or deadlines were skipped before it
    bool trip{false};      ///< late for longer than max_late_s: latch kDeadlineMiss
    int late_in_a_row{0};  ///< late periods in a row, this one included (the fault's detail)
  };

  /// One period as the runner started it.
  Verdict account(const PeriodInfo& p) noexcept {
    const bool late = double(p.latency.count()) > late_fraction_ * double(dt_ns_);
    max_latency_ns_ = std::max(max_latency_ns_, double(p.latency.count()));
    std::int64_t skipped = 0;
    if (have_deadline_ && p.deadline_ns - last_deadline_ns_ > dt_ns_)
      skipped = (p.deadline_ns - last_deadline_ns_) / dt_ns_ - 1;
    have_deadline_ = true;
    last_deadline_ns_ = p.deadline_ns;
    skipped_deadlines_ += static_cast<std::uint64_t>(skipped);
    consecutive_late_ += static_cast<int>(std::min<std::int64_t>(skipped, 1 << 20));
    if (late) ++consecutive_late_;
    consecutive_late_ = std::min(consecutive_late_, 1 << 30);
    if (late || skipped > 0) ++late_periods_;
    const Verdict v{late || skipped > 0, consecutive_late_ > max_late_periods_, consecutive_late_};
    if (!late) consecutive_late_ = 0;
    return v;
  }

  std::uint64_t late_periods() const noexcept { return late_periods_; }
  std::uint64_t skipped_deadlines() const noexcept { return skipped_deadlines_; }
  /// Late periods in a row, after the last account() (0 once one was on time).
  int consecutive_late() const noexcept { return consecutive_late_; }
  double max_latency_ns() const noexcept { return max_latency_ns_; }
  int max_late_periods() const noexcept { return max_late_periods_; }

 private:
  static int late_window_periods(double max_late_s, double dt_s) {
    require_zero_or_a_period("session.max_late_s", max_late_s, "the loop's dt_s", dt_s);
    return whole_periods(max_late_s, dt_s);
  }

  std::int64_t dt_ns_;
  double late_fraction_;
  int max_late_periods_;
  bool have_deadline_{false};
  std::int64_t last_deadline_ns_{0};
  std::uint64_t late_periods_{0}, skipped_deadlines_{0};
  int consecutive_late_{0};
  double max_latency_ns_{0};
};

}  // namespace rlc
