// ControlLoop: one control period of the rope-driven leg per step() —
// feedback from the PLC, joint-space controller (eq. 19), bounded tension
// distribution on A′(θ) (eqs. 20–22, docs/design.md §4), command to the PLC.
//
//   1. read_feedback (deadline)
//   2. basic checks (FeedbackCheck): transport status (the codec already
//      refuses a bad layout version, mode, leg mask or non-finite REAL:
//      kBadBlock), sequence echo (= the sequence written last period, or at
//      most max_sequence_lag behind), leg 0 valid, no PLC fault, finite θ, θ̇
//   3. supervisor.on_feedback(θ, θ̇ and θ_d, the controller's reference at the
//      period's phase and speed) → may choose the safe output
//   4. controller.update(gait clock, θ, θ̇, dt)
//   5. A′(θ) at the measured posture, solver.solve(A′, τ)
//   6. supervisor.on_command → may choose the safe output
//   7. write_command: the mode (set_mode, default torque), sequence + 1,
//      watchdog_ms, leg 0 enabled, tensions of leg 0 (leg 1 zero), fault_bits
//      from the supervisor; then
//      supervisor.on_write(write status) when the supervisor has it
//   8. the gait clock advances by dt (time passes whatever happened)
// A supervisor decision with freeze_learning (3, 6, 7) is applied by the loop:
// controller.set_learning_frozen(true) (JointController).
//
// Gait speed: set_target_speed(s) changes the speed at most
// max_speed_change_per_s (default 0.2 per 30 s, GaitSpeedRamp), applied at
// the start of each period; φ never jumps, so what was learned stays aligned.
// A step in speed is a step in the velocity asked of the patient's legs; the
// rate limit also lets the learner follow the speed-dependent part of the
// dynamics (bound tested in tests/safety). clock().set_speed(s) is the
// immediate change, for tests.
//
// SAFE OUTPUT (any failure in 2–6): every rope of leg 0 at T_min (the lower
// tension limit, the preload), still in torque mode, the heartbeat still
// counting. A failure before step 4 skips the controller, so the learned
// state (k̂, L̂) is untouched for that period; a controller fault leaves it
// untouched by the controller's own contract. Only a failure after the
// controller ran (tension fault, on_command) cannot undo that period's
// learning step. Whatever is written lies in [T_min, T_max]: the loop checks
// the solver's tensions and falls back to the safe output otherwise.
//
// An infeasible torque (TensionStatus::kInfeasible: τ outside the torque
// polygon) is not a failure by default: the solver's in-bound tensions that
// come closest to τ are written (safe_on_infeasible = true makes it one).
//
// step() is noexcept and allocation-free (fixed-size Eigen types only); the
// constructor validates and may throw ConfigError. The loop holds references
// to the controller, the solver and the transport (they must outlive it) and
// owns the supervisor.
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/rope_kinematics.hpp"
#include "rlc/cable/tension_result.hpp"
#include "rlc/control/joint_controller.hpp"
#include "rlc/control/types.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/loop/leg_channel.hpp"
#include "rlc/loop/loop_clock.hpp"
#include "rlc/loop/loop_report.hpp"
#include "rlc/loop/supervisor_hook.hpp"
#include "rlc/trajectory/phase_clock.hpp"
#include "rlc/trajectory/speed_ramp.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/status.hpp"

#include <Eigen/Core>

#include <chrono>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <string_view>
#include <type_traits>

namespace rlc {

template <typename Scalar>
struct ControlLoopConfig {
  Scalar dt_s{Scalar(0.001)};  ///< control period (s)
  Scalar speed_factor{1};      ///< initial gait speed × nominal
  Scalar max_speed_factor{2};
  /// Largest change of the speed factor per second by set_target_speed (> 0).
  Scalar max_speed_change_per_s{GaitSpeedRamp<Scalar>::kDefaultRatePerS};
  Scalar start_phase{0};  ///< gait phase of the first period
  /// Deadline of each transport call when step() is called without one.
  std::chrono::nanoseconds io_timeout{std::chrono::microseconds(900)};
  /// Sequence echo may lag the last sequence written by this many periods
  /// (0: must be equal; a PLC slower than the loop needs ≥ 1).
  int max_sequence_lag{0};
  /// How long the PLC may trust each command (ms, 1..1000): written into the
  /// command block, the PLC's watchdog time (docs/s7-data-blocks.md).
  std::uint16_t command_watchdog_ms{100};
  bool safe_on_infeasible{false};  ///< treat TensionStatus::kInfeasible as a failure
  /// Limits for solvers without limits() (BoundedTensionSolver brings its own).
  TensionLimits<Scalar, kRopesPerLeg> tension_limits{};

  void validate() const {
    require_positive("loop.dt_s", dt_s);
    require_positive("loop.max_speed_factor", max_speed_factor);
    require_in_range("loop.speed_factor", speed_factor, Scalar(0), max_speed_factor);
    require_positive("loop.max_speed_change_per_s", max_speed_change_per_s);
    require_in_range("loop.start_phase", start_phase, Scalar(0), Scalar(1));
    if (io_timeout.count() <= 0)
      detail::throw_config_error("loop.io_timeout_ns", io_timeout.count(), "must be > 0");
    if (max_sequence_lag < 0)
      detail::throw_config_error("loop.max_sequence_lag", max_sequence_lag, "must be >= 0");
    if (command_watchdog_ms < 1 || command_watchdog_ms > 1000)
      detail::throw_config_error("loop.command_watchdog_ms", command_watchdog_ms,
                                 "must lie in [1, 1000]");
    tension_limits.validate();
  }
};

/// `Controller`: a JointController (control/joint_controller.hpp) for 2 joints
/// (RepetitiveLearningController, PdController, ComputedTorqueController).
/// `TensionSolver`: solve(A′, τ) → TensionResult<Scalar, kRopesPerLeg> (cable/).
/// `Transport`: PlcTransport<Scalar> (S7Transport, SimulatedPlc).
/// `Supervisor`: LoopSupervisor<Scalar> (supervisor_hook.hpp).
template <typename Controller, typename TensionSolver, typename Transport,
          typename Supervisor = SimulationOnlyNoSupervisor>
class ControlLoop {
 public:
  using Scalar = typename Controller::Vector::Scalar;
  using Joints = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;
  using Ropes = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  using Structure = Eigen::Matrix<Scalar, 2, kRopesPerLeg>;
  using Report = LoopReport<Scalar>;
  using Config = ControlLoopConfig<Scalar>;
  using Geometry = RopeGeometry<Scalar, kRopesPerLeg>;
  using Limits = TensionLimits<Scalar, kRopesPerLeg>;

  // Controller, solver and supervisor are checked by LegChannel.
  static_assert(PlcTransport<Transport, Scalar>, "Transport must satisfy PlcTransport");
  static_assert(!(kDrivesHardware<Transport> &&
                  std::is_same_v<Supervisor, SimulationOnlyNoSupervisor>),
                "a transport that drives hardware needs a safety supervisor: run it in a "
                "TherapySession (rlc/session/)");

  /// Validates config and geometry (throws ConfigError naming the field).
  ControlLoop(Controller& controller, const TensionSolver& solver, Transport& transport,
              const Geometry& geometry, const Config& config = Config{},
              Supervisor supervisor = Supervisor{})
      : transport_(transport),
        cfg_(validated(geometry, config)),
        channel_(controller, solver, geometry, solver_limits(solver, config.tension_limits),
                 config.safe_on_infeasible, std::move(supervisor), 0),
        clock_(Scalar(controller.trajectory().omega_rad_s()), config.speed_factor,
               config.max_speed_factor, config.max_speed_change_per_s, config.start_phase) {}

  /// One control period with io_timeout from now as the deadline of each call.
  [[nodiscard]] Report step() noexcept {
    const auto now = TransportClock::now();
    return step(now + cfg_.io_timeout, now + 2 * cfg_.io_timeout);
  }

  /// One control period: read before `read_deadline`, write before `write_deadline`.
  [[nodiscard]] Report step(Deadline read_deadline, Deadline write_deadline) noexcept {
    const auto t0 = TransportClock::now();
    Report r;
    r.clock_status = clock_.begin_period(cfg_.dt_s);
    const GaitPhaseClock<Scalar>& clock = clock_.clock();
    r.period = period_;
    r.cycle = clock.cycle();
    r.phase = clock.phase();
    r.time_s = clock.elapsed_s();

    // 1. Feedback.
    r.read_status = transport_.read_feedback(scratch_, read_deadline);
    const auto t1 = TransportClock::now();
    r.read_time = t1 - t0;
    if (r.read_status == TransportStatus::kOk) feedback_ = scratch_;
    // The first command continues the PLC's sequence (an earlier session's
    // echo), so the PLC and the echo check see one heartbeat, never a restart.
    if (!written_ && r.read_status == TransportStatus::kOk) sequence_ = feedback_.sequence_echo;

    // 2–6. The leg: checks, supervisor, controller, tensions, supervisor.
    const std::int32_t next_sequence =
        static_cast<std::int32_t>(static_cast<std::uint32_t>(sequence_) + 1u);
    channel_.review_feedback(context(r.read_status), r);
    channel_.control(r);
    channel_.review_command(period_, next_sequence, r);

    // 7. Command.
    command_.mode = mode_;
    command_.watchdog_ms = cfg_.command_watchdog_ms;
    command_.sequence = next_sequence;
    command_.leg_enable_mask = 1u;
    command_.fault_bits = channel_.fault_bits();
    command_.tension_n[0] = r.tension_n;
    command_.tension_n[1].setZero();
    command_.apply_at_cycle = feedback_.cycle_counter;  // at once (a PredictingTransport times it)
    const auto t2 = TransportClock::now();
    r.write_status = transport_.write_command(command_, write_deadline);
    const auto t3 = TransportClock::now();
    r.write_time = t3 - t2;
    r.sequence = next_sequence;
    sequence_ = next_sequence;
    written_ = true;
    if (r.write_status != TransportStatus::kOk && r.status == LoopStatus::kOk)
      r.status = LoopStatus::kWriteFailed;
    // Command heartbeat: its verdict shows in the next on_feedback; a freeze applies now.
    channel_.on_write(r.write_status, r);

    // 8. Time passes.
    record_clock(r, clock_.end_period(cfg_.dt_s));
    ++period_;
    r.step_time = TransportClock::now() - t0;
    return r;
  }

  /// New gait speed factor, reached at max_speed_change_per_s from the next
  /// period on (file comment). kInvalidSpeed (nothing changes) unless finite
  /// and in [0, max_speed_factor].
  [[nodiscard]] ClockStatus set_target_speed(Scalar speed_factor) noexcept {
    return clock_.set_target_speed(speed_factor);
  }
  /// The speed factor set_target_speed is heading for.
  Scalar target_speed() const noexcept { return clock_.target_speed(); }

  /// The gait clock (phase, cycle, time; clock().set_speed(s) changes the
  /// speed at once — prefer set_target_speed).
  GaitPhaseClock<Scalar>& clock() noexcept { return clock_.clock(); }
  const GaitPhaseClock<Scalar>& clock() const noexcept { return clock_.clock(); }
  Supervisor& supervisor() noexcept { return channel_.supervisor(); }
  const Supervisor& supervisor() const noexcept { return channel_.supervisor(); }
  Controller& controller() noexcept { return channel_.controller(); }
  Transport& transport() noexcept { return transport_; }
  const Config& config() const noexcept { return cfg_; }
  const Geometry& geometry() const noexcept { return channel_.geometry(); }
  /// Tension limits in force: the safe output is limits().min_n.
  const Limits& limits() const noexcept { return channel_.limits(); }
  /// Mode written with every command from the next period on (default torque;
  /// a session writes idle until the PLC is ready and at its end).
  void set_mode(PlcMode mode) noexcept { mode_ = mode; }
  PlcMode mode() const noexcept { return mode_; }
  /// Last good feedback block and the last command written.
  const BasicFeedbackBlock<Scalar>& feedback() const noexcept { return feedback_; }
  const BasicCommandBlock<Scalar>& command() const noexcept { return command_; }
  std::uint64_t periods() const noexcept { return period_; }

 private:
  static const Config& validated(const Geometry& g, const Config& c) {
    g.validate();
    c.validate();
    return c;
  }
  PeriodContext<Scalar> context(TransportStatus read) const noexcept {
    PeriodContext<Scalar> p;
    p.period = period_;
    p.read_status = read;
    p.block = &feedback_;
    p.sequence_sent = sequence_;
    p.written = written_;
    p.max_sequence_lag = cfg_.max_sequence_lag;
    p.input = control_input<Scalar, kJointsPerLeg>(clock_.clock(), Joints::Zero(), Joints::Zero(),
                                                   cfg_.dt_s);
    return p;
  }

  Transport& transport_;
  Config cfg_;
  LegChannel<Controller, TensionSolver, Supervisor> channel_;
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
