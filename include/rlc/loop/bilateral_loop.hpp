// BilateralControlLoop: both legs in one control period, on one gait clock,
// one PLC command block and one feedback block. Leg 0 of the blocks is the
// left leg (phase φ), leg 1 the right leg (phase φ + right_phase_offset,
// default half a cycle). Each leg has its own controller, solver, rope
// geometry and supervisor (LegChannel); the period is that of ControlLoop:
//
//   1. read_feedback (one block, both legs)
//   2–3. each leg: its feedback check and the supervisor on its feedback
//        → EITHER LEG SAFE: BOTH LEGS SAFE, before any controller runs, so
//        the other leg's learned state (k̂, L̂) is untouched
//   4–5. each leg: controller and tensions
//   6. each leg: the supervisor on its command → either safe: both safe
//   7. write_command: mode torque, sequence + 1, both legs enabled, both legs'
//      tensions, the fault bits of both
//   8. the gait clock advances by dt
//
// Why both: a patient cannot walk on one driven leg, so a fault on either leg
// stops the gait on both (every rope of both legs at T_min, the preload). A
// fault a supervisor latches on one leg is latched on the other in the same
// period (on_other_leg_fault, when the supervisor has it), and both need a
// fault reset. A failure after the controllers ran (tensions, on_command)
// cannot undo that period's learning step on either leg — as for one leg.
//
// step() is noexcept and allocation-free; the constructor validates and may
// throw ConfigError naming the field ("bilateral.left." / "bilateral.right.").
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/tension_result.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/loop/control_loop.hpp"
#include "rlc/loop/leg_channel.hpp"
#include "rlc/loop/loop_clock.hpp"
#include "rlc/loop/loop_report.hpp"
#include "rlc/loop/supervisor_hook.hpp"
#include "rlc/trajectory/phase_clock.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/status.hpp"

#include <Eigen/Core>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>

namespace rlc {

inline constexpr int kLeftLeg = leg_index(LegSide::kLeft);    ///< leg 0 of the blocks
inline constexpr int kRightLeg = leg_index(LegSide::kRight);  ///< leg 1

template <typename Scalar>
struct BilateralLoopConfig : ControlLoopConfig<Scalar> {
  /// Phase of the right leg minus the left leg's, cycles, in [0, 1).
  Scalar right_phase_offset{Scalar(0.5)};

  void validate() const {
    ControlLoopConfig<Scalar>::validate();
    if (!(right_phase_offset >= Scalar(0) && right_phase_offset < Scalar(1)))
      detail::throw_config_error("bilateral.right_phase_offset", right_phase_offset,
                                 "must lie in [0, 1)");
  }
};

/// One period of both legs: a LoopReport per leg ([left, right]; each with
/// its own phase, cycle, feedback, torques and tensions) and the period's
/// overall outcome.
template <typename Scalar>
struct BilateralReport {
  std::array<LoopReport<Scalar>, kMaxLegs> leg{};
  LoopStatus status{LoopStatus::kOk};  ///< the first failure (left's, then right's)
  bool safe_output{false};             ///< both legs got the safe output
  int failed_leg{-1};                  ///< the leg whose failure made both safe (−1: none)
  std::chrono::nanoseconds step_time{0};
};

/// A pair of per-leg components.
template <typename Left, typename Right = Left>
struct LegPair {
  Left& left;
  Right& right;
};

template <typename LeftController, typename RightController, typename TensionSolver,
          typename Transport, typename Supervisor = SimulationOnlyNoSupervisor>
class BilateralControlLoop {
 public:
  using Scalar = typename LeftController::Vector::Scalar;
  using Report = BilateralReport<Scalar>;
  using Config = BilateralLoopConfig<Scalar>;
  using Geometry = RopeGeometry<Scalar, kRopesPerLeg>;
  using Limits = TensionLimits<Scalar, kRopesPerLeg>;
  using Joints = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;

  static_assert(std::is_same_v<Scalar, typename RightController::Vector::Scalar>,
                "both legs' controllers use the same Scalar");
  static_assert(PlcTransport<Transport, Scalar>, "Transport must satisfy PlcTransport");
  static_assert(!(kDrivesHardware<Transport> &&
                  std::is_same_v<Supervisor, SimulationOnlyNoSupervisor>),
                "a transport that drives hardware needs a safety supervisor");

  /// Validates config, both geometries and both solvers' limits (ConfigError
  /// naming the leg and the field). Both trajectories must share the gait ω.
  BilateralControlLoop(LeftController& left, RightController& right,
                       LegPair<const TensionSolver> solvers, Transport& transport,
                       const std::array<Geometry, kMaxLegs>& geometry,
                       const Config& config = Config{},
                       std::array<Supervisor, kMaxLegs> supervisors = {})
      : transport_(transport),
        cfg_(validated(config, left, right)),
        left_(relayed("bilateral.left.",
                      [&] {
                        return Left(left, solvers.left, geometry[0],
                                    solver_limits(solvers.left, config.tension_limits),
                                    config.safe_on_infeasible, std::move(supervisors[0]), kLeftLeg);
                      })),
        right_(relayed("bilateral.right.",
                       [&] {
                         return Right(right, solvers.right, geometry[1],
                                      solver_limits(solvers.right, config.tension_limits),
                                      config.safe_on_infeasible, std::move(supervisors[1]),
                                      kRightLeg);
                       })),
        clock_(Scalar(left.trajectory().omega_rad_s()), config.speed_factor,
               config.max_speed_factor, config.max_speed_change_per_s, config.start_phase) {}

  [[nodiscard]] Report step() noexcept {
    const auto now = TransportClock::now();
    return step(now + cfg_.io_timeout, now + 2 * cfg_.io_timeout);
  }

  [[nodiscard]] Report step(Deadline read_deadline, Deadline write_deadline) noexcept {
    const auto t0 = TransportClock::now();
    Report b;
    const ClockStatus ramp_status = clock_.begin_period(cfg_.dt_s);
    const GaitPhaseClock<Scalar>& clock = clock_.clock();
    const std::array<Scalar, kMaxLegs> offset{Scalar(0), cfg_.right_phase_offset};
    for (int i = 0; i < kMaxLegs; ++i) {
      auto& r = b.leg[std::size_t(i)];
      r.clock_status = ramp_status;
      r.period = period_;
      r.cycle = clock.cycle_at_offset(offset[std::size_t(i)]);
      r.phase = clock.phase_at_offset(offset[std::size_t(i)]);
      r.time_s = clock.elapsed_s();
    }

    // 1. Feedback, one block for both legs.
    const TransportStatus read = transport_.read_feedback(scratch_, read_deadline);
    const auto t1 = TransportClock::now();
    if (read == TransportStatus::kOk) feedback_ = scratch_;
    // The first command continues the PLC's sequence (an earlier session's echo).
    if (!written_ && read == TransportStatus::kOk) sequence_ = feedback_.sequence_echo;
    for (auto& r : b.leg) {
      r.read_status = read;
      r.read_time = t1 - t0;
    }

    // 2–3. Each leg's checks and supervisor; either safe → both, before control.
    left_.review_feedback(context(read, b.leg[0]), b.leg[0]);
    right_.review_feedback(context(read, b.leg[1]), b.leg[1]);
    both_safe_if_either(b, false);

    // 4–6. Controllers, tensions, supervisors on the commands.
    const std::int32_t next_sequence =
        static_cast<std::int32_t>(static_cast<std::uint32_t>(sequence_) + 1u);
    left_.control(b.leg[0]);
    right_.control(b.leg[1]);
    both_safe_if_either(b, false);
    left_.review_command(period_, next_sequence, b.leg[0]);
    right_.review_command(period_, next_sequence, b.leg[1]);
    both_safe_if_either(b, true);
    latch_both_if_either();

    // 7. Command: both legs on one block.
    command_.mode = mode_;
    command_.watchdog_ms = cfg_.command_watchdog_ms;
    command_.sequence = next_sequence;
    command_.leg_enable_mask = 0x3u;
    command_.fault_bits = left_.fault_bits() | right_.fault_bits();
    command_.tension_n[0] = b.leg[0].tension_n;
    command_.tension_n[1] = b.leg[1].tension_n;
    command_.apply_at_cycle = feedback_.cycle_counter;  // at once (a PredictingTransport times it)
    const auto t2 = TransportClock::now();
    const TransportStatus write = transport_.write_command(command_, write_deadline);
    const auto t3 = TransportClock::now();
    sequence_ = next_sequence;
    written_ = true;
    for (auto& r : b.leg) {
      r.write_status = write;
      r.write_time = t3 - t2;
      r.sequence = next_sequence;
      if (write != TransportStatus::kOk && r.status == LoopStatus::kOk)
        r.status = LoopStatus::kWriteFailed;
    }
    left_.on_write(write, b.leg[0]);
    right_.on_write(write, b.leg[1]);
    latch_both_if_either();

    // 8. Time passes.
    const ClockStatus advanced = clock_.end_period(cfg_.dt_s);
    for (auto& r : b.leg) record_clock(r, advanced);
    ++period_;
    b.status = b.leg[0].status != LoopStatus::kOk ? b.leg[0].status : b.leg[1].status;
    b.safe_output = b.leg[0].safe_output && b.leg[1].safe_output;
    b.step_time = TransportClock::now() - t0;
    for (auto& r : b.leg) r.step_time = b.step_time;
    return b;
  }

  /// As ControlLoop::set_target_speed: both legs walk on the one clock.
  [[nodiscard]] ClockStatus set_target_speed(Scalar speed_factor) noexcept {
    return clock_.set_target_speed(speed_factor);
  }
  Scalar target_speed() const noexcept { return clock_.target_speed(); }

  GaitPhaseClock<Scalar>& clock() noexcept { return clock_.clock(); }
  const GaitPhaseClock<Scalar>& clock() const noexcept { return clock_.clock(); }
  const Config& config() const noexcept { return cfg_; }
  Transport& transport() noexcept { return transport_; }
  auto& left() noexcept { return left_; }
  auto& right() noexcept { return right_; }
  const auto& left() const noexcept { return left_; }
  const auto& right() const noexcept { return right_; }
  void set_mode(PlcMode mode) noexcept { mode_ = mode; }
  PlcMode mode() const noexcept { return mode_; }
  const BasicFeedbackBlock<Scalar>& feedback() const noexcept { return feedback_; }
  const BasicCommandBlock<Scalar>& command() const noexcept { return command_; }
  std::uint64_t periods() const noexcept { return period_; }

 private:
  using Left = LegChannel<LeftController, TensionSolver, Supervisor>;
  using Right = LegChannel<RightController, TensionSolver, Supervisor>;

  static const Config& validated(const Config& c, const LeftController& l,
                                 const RightController& r) {
    c.validate();
    const double wl = double(l.trajectory().omega_rad_s());
    const double wr = double(r.trajectory().omega_rad_s());
    if (!(wl == wr))
      detail::throw_config_error("bilateral.right.trajectory.omega_rad_s", wr,
                                 "must equal the left leg's gait omega (one gait clock)");
    return c;
  }
  /// Runs make(); a ConfigError is re-thrown with the leg's prefix.
  template <class Make>
  static auto relayed(const char* prefix, Make&& make) {
    try {
      return make();
    } catch (const ConfigError& e) {  // "rlc: field = value: reason" → "rlc: <prefix>field …"
      std::string m = e.what();
      const std::string head = "rlc: ";
      m.insert(m.rfind(head, 0) == 0 ? head.size() : 0, prefix);
      throw ConfigError(m);
    }
  }

  PeriodContext<Scalar> context(TransportStatus read, const LoopReport<Scalar>& r) const noexcept {
    PeriodContext<Scalar> p;
    p.period = period_;
    p.read_status = read;
    p.block = &feedback_;
    p.sequence_sent = sequence_;
    p.written = written_;
    p.max_sequence_lag = cfg_.max_sequence_lag;
    p.input.phase = r.phase;
    p.input.speed_factor = clock_.clock().speed_factor();
    p.input.time_s = r.time_s;
    p.input.dt_s = cfg_.dt_s;
    return p;
  }

  /// Either leg safe → the other too (failed_leg records which came first).
  /// `tensions_final`: review_command has run, so the T_min output is set here.
  void both_safe_if_either(Report& b, bool tensions_final) noexcept {
    auto& l = b.leg[0];
    auto& r = b.leg[1];
    if (l.safe_output == r.safe_output) return;
    if (b.failed_leg < 0) b.failed_leg = l.safe_output ? kLeftLeg : kRightLeg;
    if (l.safe_output) {
      if (tensions_final)
        right_.force_safe(r, LoopStatus::kOtherLegFault);
      else
        Right::fail(r, LoopStatus::kOtherLegFault);
    } else {
      if (tensions_final)
        left_.force_safe(l, LoopStatus::kOtherLegFault);
      else
        Left::fail(l, LoopStatus::kOtherLegFault);
    }
  }

  void latch_both_if_either() noexcept {
    if constexpr (requires(Supervisor & s) {
                    { s.faulted() } -> std::convertible_to<bool>;
                    s.on_other_leg_fault(0);
                  }) {
      const bool l = left_.supervisor().faulted(), r = right_.supervisor().faulted();
      if (l && !r) (void)right_.supervisor().on_other_leg_fault(kLeftLeg);
      if (r && !l) (void)left_.supervisor().on_other_leg_fault(kRightLeg);
    }
  }

  Transport& transport_;
  Config cfg_;
  Left left_;
  Right right_;
  LoopClock<Scalar> clock_;
  BasicFeedbackBlock<Scalar> feedback_{};
  BasicFeedbackBlock<Scalar> scratch_{};
  BasicCommandBlock<Scalar> command_{};
  std::int32_t sequence_{0};
  bool written_{false};
  std::uint64_t period_{0};
  PlcMode mode_{PlcMode::kTorque};
};

}  // namespace rlc
