// SessionSupervisors: everything a TherapySession asks of, and does to, its
// legs' safety supervisors, in one place. The loop owns the supervisors (one
// LoopSafetySupervisor per leg) and runs them every period; the session only
// builds them (checked against the loop's period and the solvers' bounds),
// holds, trips and resets them, and reads whether the session is faulted.
#pragma once

#include "rlc/cable/tension_result.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/loop/control_loop.hpp"
#include "rlc/safety/loop_supervisor.hpp"

#include <cmath>
#include <cstdint>
#include <string>

namespace rlc {

/// `Loop`: a ControlLoop whose Supervisor is a LoopSafetySupervisor.
template <typename Loop>
class SessionSupervisors {
 public:
  using Scalar = typename Loop::Scalar;
  using Supervisor = LoopSafetySupervisor<Scalar>;
  using Settings = SupervisorConfig<Scalar, kJointsPerLeg, kRopesPerLeg>;
  static constexpr int kLegs = Loop::kLegs;

  /// Leg `leg`'s supervisor on `reference`, after checking that it judges the
  /// loop's period and the bounds the loop writes within (its preload is the
  /// safe output): one value each. ConfigError naming the field (and the leg
  /// with two). A fault tells the PLC why (signal_plc).
  template <typename Reference, typename Solver>
  static Supervisor make(int leg, const Reference& reference, const Settings& sc,
                         const ControlLoopConfig<Scalar>& lc, const Solver& solver) {
    const std::string prefix = leg_field_prefix(kLegs, leg);
    if (!(std::abs(sc.period_s - lc.dt_s) <= Scalar(1e-9) * lc.dt_s))
      detail::throw_config_error(
          prefix + "supervisor.period_s", sc.period_s,
          "must equal the loop's dt_s (" + std::to_string(double(lc.dt_s)) + ")");
    TensionLimits<Scalar, kRopesPerLeg> limits = lc.tension_limits;
    if constexpr (requires { solver.limits(); }) limits = solver.limits();
    for (int r = 0; r < kRopesPerLeg; ++r) {
      if (sc.tension.min_n[r] != limits.min_n[r])
        detail::throw_config_error(detail::indexed(prefix + "supervisor.tension.min_n", r),
                                   sc.tension.min_n[r],
                                   "must equal the tension solver's T_min (" +
                                       std::to_string(double(limits.min_n[r])) + " N)");
      if (sc.tension.max_n[r] != limits.max_n[r])
        detail::throw_config_error(detail::indexed(prefix + "supervisor.tension.max_n", r),
                                   sc.tension.max_n[r],
                                   "must equal the tension solver's T_max (" +
                                       std::to_string(double(limits.max_n[r])) + " N)");
    }
    return Supervisor(reference, sc, /*signal_plc=*/true);
  }

  explicit SessionSupervisors(Loop& loop) noexcept : loop_(loop) {}

  const Supervisor& leg(int i) const noexcept { return loop_.leg(i).supervisor(); }

  /// Every leg answers the safe output while holding (every check still runs).
  void hold(bool on) noexcept {
    for (int i = 0; i < kLegs; ++i) mut(i).set_hold(on);
  }
  /// A fault of the session's own (missed deadlines, a broken invariant):
  /// `reason` on the first leg, kOtherLegFault on the others at once, as the
  /// loop does in a period. Nothing when already faulted.
  void trip(FaultReason reason, int detail_code) noexcept {
    if (faulted()) return;
    (void)mut(0).trip(reason, detail_code);
    for (int i = 1; i < kLegs; ++i) (void)mut(i).on_other_leg_fault(0);
  }
  /// The operator's stop: every leg latches kExternalStop.
  void trip_every_leg() noexcept {
    for (int i = 0; i < kLegs; ++i) (void)mut(i).trip();
  }
  /// Fault reset of every leg, and of the PLC's latched faults from the
  /// command of `sequence` on (mode fault reset until the PLC took it over).
  void reset(std::int32_t sequence) noexcept {
    for (int i = 0; i < kLegs; ++i) {
      mut(i).reset();
      mut(i).expect_plc_reset(sequence);
    }
  }

  bool faulted() const noexcept {
    for (int i = 0; i < kLegs; ++i)
      if (leg(i).faulted()) return true;
    return false;
  }
  /// The PLC has echoed a command of this session (seen by every leg).
  bool echo_seen() const noexcept {
    for (int i = 0; i < kLegs; ++i)
      if (!leg(i).echo_seen()) return false;
    return true;
  }
  bool plc_reset_pending() const noexcept {
    for (int i = 0; i < kLegs; ++i)
      if (leg(i).plc_reset_pending()) return true;
    return false;
  }
  /// The leg whose fault is the session's: the first latched by a cause of
  /// its own, else the first latched (−1: none).
  int fault_leg() const noexcept {
    int first = -1;
    for (int i = 0; i < kLegs; ++i) {
      if (!leg(i).faulted()) continue;
      if (leg(i).fault().reason != FaultReason::kOtherLegFault) return i;
      if (first < 0) first = i;
    }
    return first;
  }
  /// Feedback blocks refused as torn (one block for every leg: leg 0's count).
  std::uint64_t torn_blocks() const noexcept { return leg(0).core().torn_blocks(); }

 private:
  Supervisor& mut(int i) noexcept { return loop_.leg(i).supervisor(); }
  Loop& loop_;
};

}  // namespace rlc
