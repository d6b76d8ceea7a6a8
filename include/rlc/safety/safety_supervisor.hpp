// Safety supervisor between controller and transport.
//
// One control period, in this order (the loop calls them):
//   1. check_feedback(sample)  before the controller: PLC status, freshness
//      (watchdog on the sequence echo / failed reads), NaN/Inf, range of
//      motion, velocity, sensor jump, tracking error. A fault found here is
//      found BEFORE the controller runs, so nothing is learned from the bad
//      sample.
//   2. check_command(output)   the controller's status, finite torque, |τ| limit.
//   3. check_tensions(T, s)    T finite and in [T_min, T_max]; τ realisable.
//   4. next_sequence() for the command block, then on_write(status): the
//      command heartbeat (consecutive failed writes).
// Each returns a SafetyVerdict (loop/safety_verdict.hpp): kOk,
// kSafeOutput (no fresh feedback inside the watchdog window: skip the
// controller, write the safe output this period, nothing latched) or kLatched.
//
// A violation LATCHES: the first fault's record is kept, every later call
// returns kLatched, and the output is the safe output — every rope at its
// preload T_min (safe_tensions_n()) and learning frozen (the loop or
// SupervisedController calls freeze_learning()). Only reset() clears it.
//
// All per-period calls are noexcept and allocation-free.
#pragma once

#include "rlc/cable/tension_result.hpp"
#include "rlc/control/types.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/safety/fault.hpp"
#include "rlc/safety/supervisor_config.hpp"
#include "rlc/trajectory/range_of_motion.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/status.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>

namespace rlc {

/// What the supervisor sees of one feedback read.
template <typename Scalar, int Dof>
struct SupervisedFeedback {
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  TransportStatus read_status{TransportStatus::kOk};  ///< result of read_feedback()
  Vector position_rad = Vector::Zero();               ///< measured θ
  Vector velocity_rad_s = Vector::Zero();             ///< measured θ̇
  Vector desired_position_rad = Vector::Zero();       ///< θ_d the controller tracks this period
  std::int32_t sequence_echo{0};                      ///< last command sequence the PLC saw
  /// The caller's own freshness verdict (e.g. ControlLoop's sequence check):
  /// true marks the sample stale whatever the echo says.
  bool stale{false};
  /// The PLC flags this leg's data invalid (leg_valid_mask bit clear).
  bool data_invalid{false};
  std::uint16_t plc_status_word{0};  ///< plc_status bits
  std::uint32_t plc_fault_bits{0};   ///< plc_fault bits
  PlcMode plc_mode{PlcMode::kIdle};  ///< mode the PLC executes
  /// Measured rope forces (N) of this leg; checked against the command the PLC
  /// echoes when `rope_count` > 0 and the PLC executes torque.
  Eigen::Matrix<Scalar, kRopesPerLeg, 1> rope_force_n =
      Eigen::Matrix<Scalar, kRopesPerLeg, 1>::Zero();
  int rope_count{0};
};

template <typename Scalar, int Dof, int Ropes = 6>
class SafetySupervisor {
 public:
  using Config = SupervisorConfig<Scalar, Dof, Ropes>;
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  using Tensions = Eigen::Matrix<Scalar, Ropes, 1>;
  using Feedback = SupervisedFeedback<Scalar, Dof>;
  using Fault = FaultRecord<Scalar>;

  /// Validates `config` (throws ConfigError naming the field).
  explicit SafetySupervisor(const Config& config) : config_(config) {
    config_.validate();
    const double hold =
        std::floor(double(config_.hold_last_command_s) / double(config_.period_s) + 1e-6);
    hold_periods_ = static_cast<int>(std::min(hold, double(config_.max_stale_periods)));
  }

  const Config& config() const noexcept { return config_; }

  // --- configuration-time checks (throw ConfigError) -----------------------

  /// Refuses a trajectory that leaves the range of motion by more than
  /// trajectory_tolerance_rad (check_range_of_motion, 3600 samples a cycle).
  /// The message names the joint, the phase, the value and the limit.
  template <int Order>
  void check_trajectory(const JointTrajectory<Scalar, Dof, Order>& trajectory,
                        int samples = 3600) const {
    JointLimits<Scalar, Dof> widened = config_.position_limits;
    widened.lower_rad.array() -= config_.trajectory_tolerance_rad;
    widened.upper_rad.array() += config_.trajectory_tolerance_rad;
    const auto r = check_range_of_motion(trajectory, widened, samples);
    if (!r.within) {
      const auto& w = r.worst;
      std::string reason = "leaves the range of motion at phase " + std::to_string(w.phase) +
                           " (limit " + std::to_string(w.limit_rad) + " rad incl. tolerance " +
                           std::to_string(config_.trajectory_tolerance_rad) + " rad)";
      detail::throw_config_error(detail::indexed("supervisor.trajectory.joint", w.joint),
                                 w.value_rad, reason);
    }
  }

  /// Refuses a posture (e.g. the resting posture of a soft start) outside the
  /// range of motion (no tolerance).
  void check_posture(const std::string& field, const Vector& position_rad) const {
    for (int i = 0; i < Dof; ++i)
      require_in_range(detail::indexed(field, i), position_rad[i],
                       config_.position_limits.lower_rad[i], config_.position_limits.upper_rad[i]);
  }

  // --- per-period checks (noexcept, no allocation) -------------------------

  /// Step 1: before the controller. Counts the period.
  [[nodiscard]] SafetyVerdict check_feedback(const Feedback& in) noexcept {
    ++period_;
    if (fault_.active()) return SafetyVerdict::kLatched;
    // A block the codec refused is corrupt data, not a timing problem.
    if (in.read_status == TransportStatus::kBadBlock)
      return latch(FaultReason::kCorruptFeedback, -1, Scalar(0), Scalar(0),
                   static_cast<int>(in.read_status));
    const bool read_ok = in.read_status == TransportStatus::kOk;
    if (read_ok && config_.check_plc_status) {
      if (plc_reports_fault(in.plc_status_word, in.plc_fault_bits))
        return latch(FaultReason::kPlcFault, -1, Scalar(in.plc_fault_bits), Scalar(0),
                     static_cast<int>(in.plc_status_word));
    }
    if (read_ok && in.data_invalid)
      return latch(FaultReason::kPlcFault, -1, Scalar(0), Scalar(0), -1);
    // Freshness: a successful read whose echo advanced since the last fresh one.
    bool fresh = read_ok && !in.stale;
    if (fresh && have_echo_) {
      const auto advance =
          static_cast<std::uint32_t>(in.sequence_echo) - static_cast<std::uint32_t>(last_echo_);
      const auto ahead =
          static_cast<std::uint32_t>(last_sent_) - static_cast<std::uint32_t>(in.sequence_echo);
      // Advanced by at least one and not past the last sequence sent (wrap-safe).
      fresh = advance != 0u && advance < 0x80000000u && (!sent_any_ || ahead < 0x80000000u);
    }
    if (!fresh) {
      ++stale_periods_;
      if (in.read_status == TransportStatus::kTornBlock) ++torn_blocks_;
      if (stale_periods_ > config_.max_stale_periods)
        return latch(read_ok ? FaultReason::kFeedbackStale : FaultReason::kFeedbackTimeout, -1,
                     Scalar(stale_periods_), Scalar(config_.max_stale_periods),
                     static_cast<int>(in.read_status));
      return stale_periods_ <= hold_periods_ ? SafetyVerdict::kHoldLast
                                             : SafetyVerdict::kSafeOutput;
    }
    const int elapsed = stale_periods_ + 1;  // periods since the previous fresh sample
    stale_periods_ = 0;
    last_echo_ = in.sequence_echo;
    have_echo_ = true;

    for (int i = 0; i < Dof; ++i)
      if (!std::isfinite(in.position_rad[i]))
        return latch(FaultReason::kNonFiniteFeedback, i, in.position_rad[i], Scalar(0));
    for (int i = 0; i < Dof; ++i)
      if (!std::isfinite(in.velocity_rad_s[i]))
        return latch(FaultReason::kNonFiniteFeedback, Dof + i, in.velocity_rad_s[i], Scalar(0));
    if (const auto v = check_rope_forces(in, elapsed); v != SafetyVerdict::kOk) return v;
    for (int i = 0; i < Dof; ++i) {
      const Scalar lo = config_.position_limits.lower_rad[i] - config_.position_margin_rad[i];
      const Scalar hi = config_.position_limits.upper_rad[i] + config_.position_margin_rad[i];
      if (in.position_rad[i] < lo)
        return latch(FaultReason::kPositionLimit, i, in.position_rad[i], lo);
      if (in.position_rad[i] > hi)
        return latch(FaultReason::kPositionLimit, i, in.position_rad[i], hi);
    }
    for (int i = 0; i < Dof; ++i)
      if (std::abs(in.velocity_rad_s[i]) > config_.max_velocity_rad_s[i])
        return latch(FaultReason::kVelocityLimit, i, in.velocity_rad_s[i],
                     config_.max_velocity_rad_s[i]);
    if (have_previous_) {
      const Scalar window_s = Scalar(elapsed) * config_.period_s;
      for (int i = 0; i < Dof; ++i) {
        const Scalar allowed =
            config_.max_velocity_rad_s[i] * window_s + config_.max_position_jump_rad;
        const Scalar jump = in.position_rad[i] - previous_position_[i];
        if (std::abs(jump) > allowed) return latch(FaultReason::kSensorJump, i, jump, allowed);
      }
    }
    previous_position_ = in.position_rad;
    have_previous_ = true;
    for (int i = 0; i < Dof; ++i) {
      const Scalar e = in.position_rad[i] - in.desired_position_rad[i];
      if (!(std::abs(e) <= config_.max_tracking_error_rad[i]))
        return latch(FaultReason::kTrackingError, i, e, config_.max_tracking_error_rad[i]);
    }
    return SafetyVerdict::kOk;
  }

  /// Step 2: the controller's output.
  [[nodiscard]] SafetyVerdict check_command(const ControlOutput<Scalar, Dof>& out) noexcept {
    if (fault_.active()) return SafetyVerdict::kLatched;
    if (is_fault(out.status))
      return latch(FaultReason::kControllerFault, -1, Scalar(0), Scalar(0),
                   static_cast<int>(out.status));
    return check_torque(out.torque_nm);
  }

  /// Step 2 for a bare torque (N·m).
  [[nodiscard]] SafetyVerdict check_torque(const Vector& torque_nm) noexcept {
    if (fault_.active()) return SafetyVerdict::kLatched;
    for (int i = 0; i < Dof; ++i) {
      if (!std::isfinite(torque_nm[i]))
        return latch(FaultReason::kNonFiniteCommand, i, torque_nm[i], Scalar(0));
      if (std::abs(torque_nm[i]) > config_.max_torque_nm[i])
        return latch(FaultReason::kTorqueLimit, i, torque_nm[i], config_.max_torque_nm[i]);
    }
    return SafetyVerdict::kOk;
  }

  /// Step 3: the tensions about to be sent and the solver's status.
  [[nodiscard]] SafetyVerdict check_tensions(const Tensions& tension_n,
                                             TensionStatus status) noexcept {
    if (fault_.active()) return SafetyVerdict::kLatched;
    for (int r = 0; r < Ropes; ++r) {
      if (!std::isfinite(tension_n[r]))
        return latch(FaultReason::kNonFiniteCommand, Dof + r, tension_n[r], Scalar(0),
                     static_cast<int>(status));
      if (tension_n[r] < config_.tension.min_n[r])
        return latch(FaultReason::kTensionLimit, r, tension_n[r], config_.tension.min_n[r]);
      if (tension_n[r] > config_.tension.max_n[r])
        return latch(FaultReason::kTensionLimit, r, tension_n[r], config_.tension.max_n[r]);
    }
    if (status == TensionStatus::kInvalidInput)
      return latch(FaultReason::kNonFiniteCommand, -1, Scalar(0), Scalar(0),
                   static_cast<int>(status));
    if (exact(status)) {
      infeasible_periods_ = 0;
    } else if (++infeasible_periods_ > config_.max_infeasible_periods) {
      return latch(FaultReason::kTensionInfeasible, -1, Scalar(infeasible_periods_),
                   Scalar(config_.max_infeasible_periods), static_cast<int>(status));
    }
    return SafetyVerdict::kOk;
  }

  /// Step 4a: the command heartbeat — the sequence number of this period's
  /// command block (+1 every call, wraps).
  std::int32_t next_sequence() noexcept {
    last_sent_ = static_cast<std::int32_t>(static_cast<std::uint32_t>(last_sent_) + 1u);
    sent_any_ = true;
    return last_sent_;
  }
  std::int32_t last_sequence() const noexcept { return last_sent_; }
  /// Step 4a when the loop numbers the commands itself (ControlLoop): the
  /// sequence of the command about to be written.
  void on_sequence_sent(std::int32_t sequence) noexcept {
    last_sent_ = sequence;
    sent_any_ = true;
  }

  /// Step 4a′: the tensions of the command with `sequence` as written (the
  /// measured forces are later compared with the command the PLC echoes).
  void on_command_sent(std::int32_t sequence, const Tensions& tension_n) noexcept {
    auto& e = sent_[static_cast<std::uint32_t>(sequence) % kSentHistory];
    e.sequence = sequence;
    e.tension_n = tension_n;
    e.valid = true;
  }

  /// Step 4b: result of write_command(). More than max_write_failures
  /// consecutive failures latch kCommandHeartbeat (safe output next period).
  [[nodiscard]] SafetyVerdict on_write(TransportStatus status) noexcept {
    if (status == TransportStatus::kOk) {
      write_failures_ = 0;
    } else if (++write_failures_ > config_.max_write_failures && !fault_.active()) {
      return latch(FaultReason::kCommandHeartbeat, -1, Scalar(write_failures_),
                   Scalar(config_.max_write_failures), static_cast<int>(status));
    }
    return fault_.active() ? SafetyVerdict::kLatched : SafetyVerdict::kOk;
  }

  /// Latches kExternalStop (or `reason`, with a detail code) unless a fault
  /// is already latched. Returns kLatched.
  [[nodiscard]] SafetyVerdict trip(FaultReason reason = FaultReason::kExternalStop,
                                   int detail_code = 0) noexcept {
    if (!fault_.active()) latch(reason, -1, Scalar(0), Scalar(0), detail_code);
    return SafetyVerdict::kLatched;
  }

  // --- state ---------------------------------------------------------------

  bool faulted() const noexcept { return fault_.active(); }
  const Fault& fault() const noexcept { return fault_; }
  /// The safe output: every rope at its preload T_min (N).
  const Tensions& safe_tensions_n() const noexcept { return config_.tension.min_n; }
  /// Periods seen by check_feedback() since construction (not reset).
  std::int64_t period() const noexcept { return period_; }
  /// Consecutive periods without fresh feedback so far.
  int stale_periods() const noexcept { return stale_periods_; }
  /// Feedback blocks refused as torn (read across a PLC update) so far.
  std::uint64_t torn_blocks() const noexcept { return torn_blocks_; }
  /// Periods without fresh feedback that repeat the last command (hold window).
  int hold_periods() const noexcept { return hold_periods_; }

  /// Clears the latched fault and the watchdog history (the next fresh sample
  /// is the new baseline for the echo and the jump check). Learning stays
  /// frozen: resuming it is the caller's decision (e.g. after a soft start).
  void reset() noexcept {
    fault_ = Fault{};
    stale_periods_ = 0;
    write_failures_ = 0;
    infeasible_periods_ = 0;
    have_echo_ = false;
    have_previous_ = false;
    rope_off_s_.setZero();
  }

 private:
  static constexpr std::uint32_t kSentHistory = 256;  ///< commands remembered for the force check
  struct SentCommand {
    std::int32_t sequence{0};
    Tensions tension_n = Tensions::Zero();
    bool valid{false};
  };

  /// Measured force against the echoed command's tension, per rope.
  SafetyVerdict check_rope_forces(const Feedback& in, int elapsed) noexcept {
    if (in.rope_count <= 0 || in.plc_mode != PlcMode::kTorque) {
      rope_off_s_.setZero();
      return SafetyVerdict::kOk;
    }
    const auto& e = sent_[static_cast<std::uint32_t>(in.sequence_echo) % kSentHistory];
    if (!e.valid || e.sequence != in.sequence_echo) return SafetyVerdict::kOk;
    const int n = in.rope_count < Ropes ? in.rope_count : Ropes;
    for (int r = 0; r < n; ++r) {
      const Scalar off = std::abs(in.rope_force_n[r] - e.tension_n[r]);
      rope_off_s_[r] = off > config_.rope_force_tolerance_n
                           ? rope_off_s_[r] + Scalar(elapsed) * config_.period_s
                           : Scalar(0);
      if (rope_off_s_[r] > config_.rope_force_time_s)
        return latch(FaultReason::kRopeForce, r, in.rope_force_n[r], e.tension_n[r]);
    }
    return SafetyVerdict::kOk;
  }

  SafetyVerdict latch(FaultReason reason, int index, Scalar value, Scalar limit,
                      int detail_code = 0) noexcept {
    fault_.reason = reason;
    fault_.index = index;
    fault_.value = value;
    fault_.limit = limit;
    fault_.period = period_;
    fault_.detail = detail_code;
    return SafetyVerdict::kLatched;
  }

  Config config_;
  Fault fault_{};
  std::int64_t period_{0};
  int stale_periods_{0};
  int write_failures_{0};
  int infeasible_periods_{0};
  std::int32_t last_echo_{0};
  std::int32_t last_sent_{0};
  bool have_echo_{false};
  bool sent_any_{false};
  bool have_previous_{false};
  Vector previous_position_ = Vector::Zero();
  int hold_periods_{0};
  std::uint64_t torn_blocks_{0};
  std::array<SentCommand, kSentHistory> sent_{};
  Tensions rope_off_s_ = Tensions::Zero();  ///< time each rope has been off its command (s)
};

}  // namespace rlc
