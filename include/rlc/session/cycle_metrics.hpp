// SessionCycleMetrics: what a session reports per gait cycle — the RMS of θ − θ_d per
// joint over each completed cycle (the reference the controller tracked) —
// and the range of every rope tension written so far. noexcept and
// allocation-free: the real-time thread feeds it every period.
#pragma once

#include "rlc/core/robot.hpp"
#include "rlc/loop/loop_report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace rlc {

class SessionCycleMetrics {
 public:
  /// One period's report. True when it begins a new gait cycle after one with
  /// samples: that cycle's RMS is last_rms_rad() from now on.
  template <typename Scalar>
  bool add(const LoopReport<Scalar>& r) noexcept {
    min_tension_n_ = std::min(min_tension_n_, double(r.tension_n.minCoeff()));
    max_tension_n_ = std::max(max_tension_n_, double(r.tension_n.maxCoeff()));
    bool completed = false;
    if (r.cycle != cycle_) {
      if (count_ > 0) {
        for (int j = 0; j < kJointsPerLeg; ++j)
          last_rms_rad_[std::size_t(j)] = std::sqrt(sum_sq_[j] / double(count_));
        ++cycles_completed_;
        completed = true;
      }
      sum_sq_.setZero();
      count_ = 0;
      cycle_ = r.cycle;
    }
    if (r.position_rad.allFinite()) {  // a period without feedback adds no sample
      sum_sq_ += (r.position_rad - r.desired_position_rad).template cast<double>().cwiseAbs2();
      ++count_;
    }
    return completed;
  }

  /// RMS of θ − θ_d (rad) per joint over the last completed cycle.
  const std::array<double, kJointsPerLeg>& last_rms_rad() const noexcept { return last_rms_rad_; }
  std::int64_t cycles_completed() const noexcept { return cycles_completed_; }
  /// Smallest and largest tension written so far, any rope (N); ±inf before any period.
  double min_tension_n() const noexcept { return min_tension_n_; }
  double max_tension_n() const noexcept { return max_tension_n_; }

 private:
  std::int64_t cycle_{0};
  JointVector<double> sum_sq_{JointVector<double>::Zero()};
  std::int64_t count_{0};
  std::array<double, kJointsPerLeg> last_rms_rad_{};
  std::int64_t cycles_completed_{0};
  double min_tension_n_{std::numeric_limits<double>::infinity()};
  double max_tension_n_{-std::numeric_limits<double>::infinity()};
};

}  // namespace rlc
