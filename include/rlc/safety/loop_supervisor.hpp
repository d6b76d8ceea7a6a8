// LoopSafetySupervisor: the SafetySupervisor behind ControlLoop's supervisor
// hook (loop/supervisor_hook.hpp, LoopSupervisor concept).
//
// on_feedback (before the controller): every feedback check of
// SafetySupervisor::check_feedback, with θ_d as the loop hands it over (the
// controller's reference at the period's phase and speed, so a soft-start
// wrapper's blended reference is what the tracking error is measured against;
// the supervisor holds no controller and evaluates no trajectory). The
// loop's own verdict is folded in: kStale counts as no fresh feedback,
// kLegInvalid latches kPlcFault (as do the PLC fault/e-stop/watchdog bits
// behind the loop's kPlcFault), a refused block (kBadBlock: NaN on the wire)
// latches kCorruptFeedback. Periods without fresh feedback inside
// the watchdog window are answered with kSafeOutput (the loop skips the
// controller: nothing is learned from stale data and every rope is at T_min)
// without latching; one more latches kFeedbackTimeout / kFeedbackStale.
//
// on_command (after controller and solver): controller fault status, finite
// torque, |τ| limit, tensions in [T_min, T_max], infeasible-τ window.
//
// Every decision on a latched fault carries freeze_learning (the loop freezes
// the controller: k̂, L̂ keep their values bit for bit) and kLatched — the
// loop then writes every rope at T_min — until reset(). The decision's reason
// is the FaultReason code. command_fault_bits stay 0 unless `signal_plc` is
// set: non-zero bits make the real PLC HOLD rope lengths (docs/s7-data-
// blocks.md) instead of applying the preload that is this project's safe
// output; set it when the PLC's hold is preferred.
//
// on_write (after write_command; ControlLoop calls it every period): the
// command heartbeat — consecutive failed writes latch kCommandHeartbeat (a
// lost command also shows up one period later as a stale echo).
//
// Configuration: the range-of-motion check of the reference is done once, by
// the constructor, on the trajectory passed to it (the controller's).
#pragma once

#include "rlc/loop/supervisor_hook.hpp"
#include "rlc/reference/soft_start.hpp"
#include "rlc/safety/safety_supervisor.hpp"
#include "rlc/trajectory/joint_trajectory.hpp"
#include "rlc/transport/data_blocks.hpp"

#include <cstdint>
#include <string>
#include <type_traits>

namespace rlc {

namespace detail {

template <typename T>
struct is_joint_trajectory : std::false_type {};
template <typename S, int D, int O>
struct is_joint_trajectory<JointTrajectory<S, D, O>> : std::true_type {};

/// Range-of-motion check of a controller's trajectory at configuration:
/// JointTrajectory by check_range_of_motion; a SoftStartTrajectory by its gait
/// and its resting posture (the blend is a convex combination per joint, so it
/// stays within limits when both ends do); anything else by sampling.
template <typename Supervisor, typename Trajectory>
void check_trajectory_range(const Supervisor& sup, const Trajectory& t) {
  if constexpr (is_joint_trajectory<Trajectory>::value) {
    sup.check_trajectory(t);
  } else if constexpr (requires {
                         t.gait();
                         t.rest_position_rad();
                       }) {
    check_trajectory_range(sup, t.gait());
    sup.check_posture("soft_start.rest_position_rad", t.rest_position_rad());
  } else {
    using Scalar = typename Supervisor::Vector::Scalar;
    const auto& c = sup.config();
    constexpr int kSamples = 3600;
    for (int k = 0; k < kSamples; ++k) {
      const Scalar phase = Scalar(k) / Scalar(kSamples);
      const auto q = t.at_phase(phase, Scalar(1)).position;
      for (int i = 0; i < q.size(); ++i)
        if (q[i] < c.position_limits.lower_rad[i] - c.trajectory_tolerance_rad ||
            q[i] > c.position_limits.upper_rad[i] + c.trajectory_tolerance_rad)
          throw_config_error(indexed("supervisor.trajectory.joint", i), q[i],
                             "leaves the range of motion at phase " + std::to_string(phase));
    }
  }
}

constexpr std::uint32_t controller_fault_bits(FaultReason r) noexcept {
  switch (r) {
    case FaultReason::kNone:
      return 0;
    case FaultReason::kPositionLimit:
      return controller_fault::kJointLimit;
    case FaultReason::kTrackingError:
      return controller_fault::kTrackingLimit;
    case FaultReason::kFeedbackStale:
    case FaultReason::kFeedbackTimeout:
      return controller_fault::kFeedbackStale;
    case FaultReason::kTensionInfeasible:
      return controller_fault::kTensionInfeasible;
    case FaultReason::kRopeForce:
      return controller_fault::kRopeForce;
    case FaultReason::kDeadlineMiss:
    case FaultReason::kCommandHeartbeat:
      return controller_fault::kLinkTiming;
    default:
      return controller_fault::kGeneric;
  }
}

}  // namespace detail

template <typename Scalar>
class LoopSafetySupervisor {
 public:
  using Core = SafetySupervisor<Scalar, kJointsPerLeg, kRopesPerLeg>;
  using Config = typename Core::Config;

  /// Validates `config` and refuses (ConfigError) a reference trajectory (the
  /// controller's: JointTrajectory, SoftStartTrajectory, …) outside the range
  /// of motion. Keeps nothing of the trajectory.
  template <typename Trajectory>
  LoopSafetySupervisor(const Trajectory& reference, const Config& config, bool signal_plc = false)
      : core_(config), signal_plc_(signal_plc) {
    detail::check_trajectory_range(core_, reference);
  }

  [[nodiscard]] SupervisorDecision on_feedback(const FeedbackReview<Scalar>& r) noexcept {
    controller_runs_ = false;
    SupervisedFeedback<Scalar, kJointsPerLeg> fb;
    fb.read_status = r.transport;
    fb.stale = r.check == FeedbackCheck::kStale;
    fb.position_rad = r.position_rad;
    fb.velocity_rad_s = r.velocity_rad_s;
    if (r.block) {
      fb.sequence_echo = r.block->sequence_echo;
      fb.plc_mode = r.block->mode;
      // After a fault reset, the PLC's latched bits are still in the blocks it
      // sent before it took the reset over: judged again once it echoes it.
      const bool reset_pending =
          plc_reset_pending_ && static_cast<std::uint32_t>(r.block->sequence_echo) -
                                        static_cast<std::uint32_t>(plc_reset_sequence_) >=
                                    0x80000000u;
      if (!reset_pending) {
        plc_reset_pending_ = false;
        fb.plc_status_word = r.block->status_word;
        fb.plc_fault_bits = r.block->fault_bits;
      }
      if (r.leg >= 0 && r.leg < kMaxLegs) {
        fb.rope_force_n = r.block->leg[std::size_t(r.leg)].rope_force_n;
        fb.rope_count = kRopesPerLeg;
      }
    }
    fb.data_invalid = r.check == FeedbackCheck::kLegInvalid;
    // At rest (hold) nothing is tracked: the posture is its own reference, so a
    // leg resting away from the last reference (e.g. where the previous session
    // left it) is not a tracking error in the first period of the next one.
    fb.desired_position_rad = hold_ ? r.position_rad : r.desired_position_rad;
    SafetyVerdict v = core_.check_feedback(fb);
    if (r.check == FeedbackCheck::kOk && !r.first_period && have_first_sequence_ && r.block &&
        static_cast<std::uint32_t>(r.block->sequence_echo) -
                static_cast<std::uint32_t>(first_sequence_) <
            0x80000000u)
      echo_seen_ = true;
    if ((v == SafetyVerdict::kOk || v == SafetyVerdict::kHoldLast) && hold_)
      v = SafetyVerdict::kSafeOutput;
    controller_runs_ = v == SafetyVerdict::kOk && r.check == FeedbackCheck::kOk;
    return decide(v);
  }

  [[nodiscard]] SupervisorDecision on_command(const CommandReview<Scalar>& c) noexcept {
    core_.on_sequence_sent(c.sequence);
    if (!have_first_sequence_) {
      first_sequence_ = c.sequence;
      have_first_sequence_ = true;
    }
    if (!controller_runs_ || c.controller_skipped || core_.faulted())
      return decide(core_.faulted() ? SafetyVerdict::kLatched : SafetyVerdict::kOk);
    SafetyVerdict v = SafetyVerdict::kOk;
    if (is_fault(c.control)) v = core_.trip(FaultReason::kControllerFault, int(c.control));
    if (v == SafetyVerdict::kOk) v = core_.check_torque(c.torque_nm);
    if (v == SafetyVerdict::kOk) v = core_.check_tensions(c.tension_n, c.tension);
    return decide(v);
  }

  /// The command as written this period (its tensions, for the rope-force check).
  void on_sent(std::int32_t sequence, const Eigen::Matrix<Scalar, kRopesPerLeg, 1>& t) noexcept {
    core_.on_command_sent(sequence, t);
  }

  /// Operator fault reset of the PLC: PLC fault bits in blocks that do not
  /// yet echo `sequence` (the first fault-reset command) are not judged.
  void expect_plc_reset(std::int32_t sequence) noexcept {
    plc_reset_pending_ = true;
    plc_reset_sequence_ = sequence;
  }

  /// A fault reset of the PLC is written but not yet echoed.
  bool plc_reset_pending() const noexcept { return plc_reset_pending_; }

  /// Command heartbeat: the write status of the step that just ended. A
  /// latched fault asks for freeze_learning at once (its safe output follows
  /// from the next period's on_feedback).
  [[nodiscard]] SupervisorDecision on_write(TransportStatus status) noexcept {
    return decide(core_.on_write(status));
  }

  /// Operator stop: latches kExternalStop; the next decision freezes learning
  /// and asks for the safe output (before the controller runs again).
  [[nodiscard]] SafetyVerdict trip() noexcept { return core_.trip(FaultReason::kExternalStop); }
  /// Latches `reason` (e.g. kDeadlineMiss from the session's pacing) with a detail code.
  [[nodiscard]] SafetyVerdict trip(FaultReason reason, int detail_code) noexcept {
    return core_.trip(reason, detail_code);
  }

  /// Bilateral loop: the other leg's supervisor latched a fault; latch here
  /// too (kOtherLegFault, detail = that leg), so both legs stay safe until a
  /// fault reset of both.
  [[nodiscard]] SafetyVerdict on_other_leg_fault(int leg) noexcept {
    return core_.trip(FaultReason::kOtherLegFault, leg);
  }

  /// Hold: answer kSafeOutput (every rope at T_min, controller skipped, no
  /// fault) while every check still runs, so a frozen or failing PLC still
  /// latches. The session holds while idle, done, and until the PLC has echoed
  /// one of its commands (echo_seen()).
  void set_hold(bool hold) noexcept { hold_ = hold; }
  bool holding() const noexcept { return hold_; }
  /// The PLC has echoed a command written through this supervisor's loop
  /// (fresh feedback whose sequence echo is at or after the first sequence
  /// sent): until then the PLC may be frozen, and nothing but the preload
  /// should go out.
  bool echo_seen() const noexcept { return echo_seen_; }

  bool faulted() const noexcept { return core_.faulted(); }
  const FaultRecord<Scalar>& fault() const noexcept { return core_.fault(); }
  Core& core() noexcept { return core_; }
  const Core& core() const noexcept { return core_; }
  /// Clears the latch (SafetySupervisor::reset). Learning stays frozen:
  /// resume it explicitly (or through GaitTransition::sync after a soft start).
  void reset() noexcept { core_.reset(); }

 private:
  SupervisorDecision decide(SafetyVerdict v) noexcept {
    SupervisorDecision d;
    d.verdict = v;
    if (v == SafetyVerdict::kLatched) {
      d.freeze_learning = true;
      d.reason = static_cast<std::uint16_t>(core_.fault().reason);
      if (signal_plc_) d.command_fault_bits = detail::controller_fault_bits(core_.fault().reason);
    }
    return d;
  }

  Core core_;
  bool signal_plc_{false};
  bool controller_runs_{false};
  bool hold_{false};
  bool echo_seen_{false};
  bool have_first_sequence_{false};
  std::int32_t first_sequence_{0};
  bool plc_reset_pending_{false};
  std::int32_t plc_reset_sequence_{0};
};

/// LoopSafetySupervisor sup(controller.trajectory(), config): Scalar from the trajectory.
template <typename Trajectory, typename Config>
LoopSafetySupervisor(const Trajectory&, const Config&, bool = false)
    -> LoopSafetySupervisor<typename Config::Vector::Scalar>;

}  // namespace rlc
