// SessionLeg: what a TherapySession keeps per leg beside its controller and
// solver — whether its feedback was fresh, its per-cycle RMS and tension
// range, the state its last cycle ended in, whether its profile was loaded —
// and its block of the status snapshot.
#pragma once

#include "rlc/core/robot.hpp"
#include "rlc/loop/loop_report.hpp"
#include "rlc/safety/fault.hpp"
#include "rlc/session/cycle_metrics.hpp"
#include "rlc/session/session_state.hpp"
#include "rlc/session/session_status.hpp"
#include "rlc/transport/status.hpp"

#include <Eigen/Core>

#include <cstddef>

namespace rlc {

struct SessionLeg {
  bool fresh_feedback{false};  ///< last period's block was read and this leg passed the checks
  SessionCycleMetrics metrics;
  SessionState last_cycle_state{SessionState::kIdle};
  bool profile_loaded{false};

  /// Whether `r`'s feedback can stand for this leg's posture.
  template <typename Scalar>
  void note_feedback(const LoopReport<Scalar>& r) noexcept {
    fresh_feedback = r.read_status == TransportStatus::kOk && r.position_rad.allFinite();
  }

  /// Adds the period to the cycle metrics; true when it completed a gait
  /// cycle, which then ended in `state`.
  template <typename Scalar>
  bool add(const LoopReport<Scalar>& r, SessionState state) noexcept {
    if (!metrics.add(r)) return false;
    last_cycle_state = state;
    return true;
  }

  /// This leg's block of the snapshot after period `r`; `fault` is its
  /// supervisor's latched fault, `ran` whether any period ran (the tension
  /// range is empty before).
  template <typename Scalar>
  SessionLegStatus status(const LoopReport<Scalar>& r, FaultReason fault, bool ran) const noexcept {
    SessionLegStatus l;
    l.cycle = r.cycle;
    l.phase = double(r.phase);
    l.cycles_completed = metrics.cycles_completed();
    l.last_cycle_rms_rad = metrics.last_rms_rad();
    l.last_cycle_state = last_cycle_state;
    for (std::size_t k = 0; k < std::size_t(kRopesPerLeg); ++k)
      l.tension_n[k] = double(r.tension_n[Eigen::Index(k)]);
    if (ran) {
      l.min_tension_n = metrics.min_tension_n();
      l.max_tension_n = metrics.max_tension_n();
    }
    l.profile_loaded = profile_loaded;
    l.fault_reason = fault;
    l.last_loop_status = r.status;
    return l;
  }
};

}  // namespace rlc
