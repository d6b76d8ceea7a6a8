// The hook between ControlLoop and a safety supervisor.
//
// ControlLoop::step() calls the supervisor two or three times per control
// period, whatever else happened in that period:
//
//   1. on_feedback(FeedbackReview) — after read_feedback and the loop's own
//      basic checks, BEFORE the controller. The review carries θ_d, the
//      controller's reference for this period, evaluated by the loop (the
//      supervisor never sees the controller). Any verdict but kOk here
//      means: the controller is not updated this period (learning untouched)
//      and the safe output is written.
//   2. on_command(CommandReview) — after the controller and the tension
//      solver, BEFORE write_command. A verdict but kOk replaces the
//      output by the safe one; the controller has already taken its learning
//      step for this period (deny in on_feedback when learning must not see
//      the data).
//   3. on_write(TransportStatus) — only if the supervisor has this member:
//      after write_command, with its status (the command heartbeat). Its
//      verdict shows from the next period's on_feedback on; its
//      freeze_learning is applied at once.
//
// Data flows one way: the loop hands the supervisor what it needs, the
// supervisor returns a SupervisorDecision, the loop applies it — including
// freeze_learning, through JointController::set_learning_frozen(true).
//
// The safe output (defined by the loop, not by the supervisor): mode torque,
// every rope of leg 0 at its preload T_min (the tension solver's lower bound),
// the sequence still advancing (heartbeat). The supervisor only decides; it
// never writes tensions itself, so no tension can leave [T_min, T_max].
// A verdict can only make the output safer: when the loop's own checks have
// already chosen the safe output, kOk does not undo that.
//
// Both calls are noexcept and must not allocate or block (real-time path).
// A latched fault is the supervisor's business: it returns kLatched every
// period until its own reset.
#pragma once

#include "rlc/cable/tension_result.hpp"
#include "rlc/control/types.hpp"
#include "rlc/loop/safety_verdict.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/status.hpp"

#include <Eigen/Core>

#include <concepts>
#include <cstdint>
#include <string_view>

namespace rlc {

/// Result of the loop's own basic check of one feedback block.
enum class FeedbackCheck : std::uint8_t {
  kOk = 0,
  kTransportError,  ///< read_feedback did not return kOk (block not updated)
  kStale,           ///< sequence_echo ≠ the sequence written last period
  kLegInvalid,      ///< leg 0 not flagged valid in leg_valid_mask
  kNonFinite,       ///< NaN/Inf in leg 0's joint angles or velocities
  kPlcFault,        ///< PLC reports a fault or emergency stop (status_word bits 3/4)
};

[[nodiscard]] constexpr std::string_view to_string(FeedbackCheck c) noexcept {
  switch (c) {
    case FeedbackCheck::kOk:
      return "ok";
    case FeedbackCheck::kTransportError:
      return "transport_error";
    case FeedbackCheck::kStale:
      return "stale";
    case FeedbackCheck::kLegInvalid:
      return "leg_invalid";
    case FeedbackCheck::kNonFinite:
      return "non_finite";
    case FeedbackCheck::kPlcFault:
      return "plc_fault";
  }
  return "unknown";
}

/// What a supervisor returns from each call.
struct SupervisorDecision {
  /// kOk: go on as the loop decided; otherwise write the safe output.
  SafetyVerdict verdict{SafetyVerdict::kOk};
  /// Freeze the controller's learning (k̂, L̂ keep their values) from now on;
  /// the loop applies it. Resuming is the caller's decision, never the loop's.
  bool freeze_learning{false};
  /// controller_fault bits OR-ed into the command's fault_bits this period.
  /// Non-zero asks the PLC to hold (docs/s7-data-blocks.md); 0 = none.
  std::uint32_t command_fault_bits{0};
  /// Supervisor-defined reason code, copied into LoopReport (0 = none).
  std::uint16_t reason{0};
};

/// Input of on_feedback: one period's feedback, as read and checked by the loop.
/// Leg 0 is the controlled leg. Joint order [hip, knee].
template <typename Scalar>
struct FeedbackReview {
  using Joints = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;
  std::uint64_t period{0};                          ///< step() count before this one
  int leg{0};                                       ///< this leg's index in the blocks
  TransportStatus transport{TransportStatus::kOk};  ///< result of read_feedback
  FeedbackCheck check{FeedbackCheck::kOk};          ///< the loop's own verdict on the block
  /// Decoded block: the one just read when transport == kOk, else the last good one.
  const BasicFeedbackBlock<Scalar>* block{nullptr};
  std::int32_t sequence_sent{0};  ///< sequence of the last command written (0 before the first)
  bool first_period{true};        ///< nothing written yet: sequence_echo not checked
  Scalar time_s{0};               ///< gait clock elapsed time (s)
  Scalar phase{0};                ///< gait phase φ ∈ [0, 1) at the start of the period
  Scalar speed_factor{1};         ///< gait speed × nominal
  Scalar dt_s{0};                 ///< control period (s)
  Joints position_rad{Joints::Zero()};    ///< leg 0 θ from the block (as received)
  Joints velocity_rad_s{Joints::Zero()};  ///< leg 0 θ̇ from the block (as received)
  /// θ_d: the controller's reference at this phase and speed (its trajectory,
  /// e.g. a soft start's blend); zero when θ is not finite.
  Joints desired_position_rad{Joints::Zero()};
};

/// Input of on_command: the output the loop is about to write.
template <typename Scalar>
struct CommandReview {
  using Joints = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;
  using Ropes = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  std::uint64_t period{0};
  /// True when the loop (its checks, the controller, the solver or on_feedback)
  /// has already chosen the safe output for this period.
  bool safe_output{false};
  /// The loop skipped the controller although on_feedback allowed it (a
  /// bilateral loop whose other leg failed): nothing of the controller's to check.
  bool controller_skipped{false};
  ControlStatus control{ControlStatus::kOk};            ///< controller status (if it ran)
  TensionStatus tension{TensionStatus::kInvalidInput};  ///< solver status (if it ran)
  Joints torque_nm{Joints::Zero()};                     ///< controller torque τ requested
  Joints achieved_torque_nm{Joints::Zero()};            ///< A′T of the tensions below
  Ropes tension_n{Ropes::Zero()};                       ///< tensions of leg 0 about to be written
  Joints position_rad{Joints::Zero()};                  ///< measured θ used this period
  Joints velocity_rad_s{Joints::Zero()};                ///< measured θ̇ used this period
  Joints e_f_rad{Joints::Zero()};  ///< θ − θ_e (controller's, zero if it did not run)
  std::int32_t sequence{0};        ///< sequence of the command about to be written
  Scalar time_s{0};
  Scalar phase{0};
};

/// A supervisor ControlLoop can call (both members noexcept, no allocation).
template <typename S, typename Scalar>
concept LoopSupervisor = requires(S& s, const FeedbackReview<Scalar>& f,
                                  const CommandReview<Scalar>& c) {
  { s.on_feedback(f) }
  noexcept->std::same_as<SupervisorDecision>;
  { s.on_command(c) }
  noexcept->std::same_as<SupervisorDecision>;
};

/// No supervisor: allows everything (the loop's own checks still apply). For
/// simulations and tests only: ControlLoop refuses it, at compile time, with a
/// transport that drives hardware (kDrivesHardware, e.g. S7Transport); on a
/// robot the loop runs inside a TherapySession (session/), always supervised.
struct SimulationOnlyNoSupervisor {
  template <typename Scalar>
  SupervisorDecision on_feedback(const FeedbackReview<Scalar>&) noexcept {
    return {};
  }
  template <typename Scalar>
  SupervisorDecision on_command(const CommandReview<Scalar>&) noexcept {
    return {};
  }
};

static_assert(LoopSupervisor<SimulationOnlyNoSupervisor, double> &&
              LoopSupervisor<SimulationOnlyNoSupervisor, float>);

/// True for a transport that reaches real hardware (it declares
/// `static constexpr bool kDrivesHardware = true`).
template <typename Transport>
inline constexpr bool kDrivesHardware = requires {
  requires Transport::kDrivesHardware;
};

}  // namespace rlc
