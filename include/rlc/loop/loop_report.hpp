// LoopStatus and LoopReport: what one control period of a loop did, per leg.
#pragma once

#include "rlc/cable/tension_result.hpp"
#include "rlc/control/types.hpp"
#include "rlc/loop/supervisor_hook.hpp"
#include "rlc/trajectory/phase_clock.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/status.hpp"

#include <Eigen/Core>

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace rlc {

/// Outcome of one step(); the first failure of the period wins.
enum class LoopStatus : std::uint8_t {
  kOk = 0,
  kFeedbackFault,       ///< the loop's basic check failed (see LoopReport::feedback_check)
  kSupervisorFeedback,  ///< supervisor.on_feedback chose the safe output
  kControllerFault,     ///< controller status is a fault (is_fault)
  kTensionFault,        ///< A′ not computable, solver failure or tensions out of bounds
  kSupervisorCommand,   ///< supervisor.on_command chose the safe output
  kWriteFailed,         ///< write_command did not return kOk (the output may not have arrived)
  /// The gait clock (or the speed ramp) refused to advance: time stood still
  /// for the next period (LoopReport::clock_status). Not reachable with a
  /// validated dt before 2^53 gait cycles.
  kClockFault,
  /// Two legs: the other leg failed this period, so this leg gets the safe
  /// output too (LegsReport::failed_leg says which one).
  kOtherLegFault,
};

[[nodiscard]] constexpr std::string_view to_string(LoopStatus s) noexcept {
  switch (s) {
    case LoopStatus::kOk:
      return "ok";
    case LoopStatus::kFeedbackFault:
      return "feedback_fault";
    case LoopStatus::kSupervisorFeedback:
      return "supervisor_feedback";
    case LoopStatus::kControllerFault:
      return "controller_fault";
    case LoopStatus::kTensionFault:
      return "tension_fault";
    case LoopStatus::kSupervisorCommand:
      return "supervisor_command";
    case LoopStatus::kWriteFailed:
      return "write_failed";
    case LoopStatus::kClockFault:
      return "clock_fault";
    case LoopStatus::kOtherLegFault:
      return "other_leg_fault";
  }
  return "unknown";
}

/// What happened in one period on one leg. Joint order [hip, knee].
template <typename Scalar>
struct LoopReport {
  using Joints = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;
  using Ropes = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  using Duration = std::chrono::nanoseconds;

  LoopStatus status{LoopStatus::kOk};
  bool safe_output{false};  ///< the tensions written are the safe output (all T_min)
  /// No fresh feedback, inside the hold window: the last supervised command's
  /// tensions were written again (SafetyVerdict::kHoldLast; controller skipped).
  bool held_last{false};
  TransportStatus read_status{TransportStatus::kOk};
  TransportStatus write_status{TransportStatus::kOk};
  FeedbackCheck feedback_check{FeedbackCheck::kOk};
  bool controller_ran{false};
  ControlStatus control_status{ControlStatus::kOk};
  TensionStatus tension_status{TensionStatus::kInvalidInput};
  std::uint16_t supervisor_reason{0};  ///< first non-zero SupervisorDecision::reason (0 = none)
  bool learning_frozen{false};         ///< a supervisor decision froze learning this period
  ClockStatus clock_status{ClockStatus::kOk};  ///< speed ramp, then clock advance

  Ropes tension_n{Ropes::Zero()};             ///< tensions written (N)
  Joints torque_nm{Joints::Zero()};           ///< controller torque τ (zero if it did not run)
  Joints achieved_torque_nm{Joints::Zero()};  ///< A′(θ) T of the tensions written
  Scalar tension_residual_nm{0};              ///< ‖A′T − τ‖ of the solve
  Joints position_rad{Joints::Zero()};        ///< measured θ (the block's, even if stale)
  Joints velocity_rad_s{Joints::Zero()};
  Joints e_f_rad{Joints::Zero()};  ///< controller's θ − θ_e (zero if it did not run)
  Joints desired_position_rad{Joints::Zero()};  ///< θ_d of the controller's reference this period

  std::uint64_t period{0};        ///< index of this step (0-based)
  std::int64_t cycle{0};          ///< gait cycle at the start of the period
  Scalar phase{0};                ///< gait phase at the start of the period
  Scalar time_s{0};               ///< gait clock time at the start of the period
  std::int32_t sequence{0};       ///< sequence of the command written
  std::int32_t sequence_echo{0};  ///< sequence echo of the feedback used

  Duration read_time{0};   ///< in read_feedback
  Duration write_time{0};  ///< in write_command
  Duration step_time{0};   ///< whole step()
  /// Round trip to the PLC this period: read + write.
  Duration round_trip() const noexcept { return read_time + write_time; }
  /// The loop's own work: step − read − write.
  Duration compute_time() const noexcept { return step_time - read_time - write_time; }
};

/// One period of every leg of a loop: a LoopReport per leg (each with its own
/// phase, cycle, feedback, torques and tensions) and the period's outcome.
template <typename Scalar, int Legs>
struct LegsReport {
  std::array<LoopReport<Scalar>, std::size_t(Legs)> leg{};
  LoopStatus status{LoopStatus::kOk};  ///< the first failure, in leg order
  bool safe_output{false};             ///< every leg got the safe output
  int failed_leg{-1};                  ///< the leg whose failure made all safe (−1: none)
  std::chrono::nanoseconds step_time{0};
};

}  // namespace rlc
