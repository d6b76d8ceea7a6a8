// ControlLoop: one control period of the rope-driven legs per step() —
// feedback from the PLC, joint-space controller (eq. 19), bounded tension
// distribution on A′(θ) (eqs. 20–22, docs/design.md §4), command to the PLC.
// `Legs` legs (1 or 2, core/robot.hpp) share one gait clock, one command block
// and one feedback block; leg i is leg i of the blocks (0 left, 1 right) and
// walks at phase φ + its offset (the right leg: right_phase_offset, default
// half a cycle). Each leg has its own controller, solver, rope geometry and
// supervisor (LegChannel). One period:
//
//   1. read_feedback (deadline), one block for every leg
//   2. each leg's basic checks (FeedbackCheck): transport status (the codec
//      already refuses a bad layout version, mode, leg mask or non-finite
//      REAL: kBadBlock), sequence echo (= the sequence written last period, or
//      at most max_sequence_lag behind), the leg valid, no PLC fault, finite θ, θ̇
//   3. each leg's supervisor.on_feedback(θ, θ̇ and θ_d, the controller's
//      reference at the leg's phase and speed) → may choose the safe output
//   4. each leg's controller.update(gait clock, θ, θ̇, dt)
//   5. A′(θ) at the measured posture, solver.solve(A′, τ)
//   6. each leg's supervisor.on_command → may choose the safe output
//   7. write_command: the mode (set_mode, default torque), sequence + 1,
//      watchdog_ms, the legs enabled, their tensions (other legs zero), the
//      fault bits of every leg; then supervisor.on_write(write status) when
//      the supervisor has it
//   8. the gait clock advances by dt (time passes whatever happened)
// A supervisor decision with freeze_learning (3, 6, 7) is applied by the loop:
// controller.set_learning_frozen(true) (JointController).
//
// ANY LEG SAFE → EVERY LEG SAFE, in the same period: a patient cannot walk on
// one driven leg. It is decided after 3, before any controller runs (the other
// leg's learned state k̂, L̂ stays untouched), and again after 5 and 6; a fault
// one supervisor latches is latched on the others in that period
// (on_other_leg_fault, when the supervisor has it), and each needs its reset.
//
// Gait speed: set_target_speed(s) changes the speed at most
// max_speed_change_per_s (default 0.2 per 30 s, GaitSpeedRamp), applied at
// the start of each period; φ never jumps, so what was learned stays aligned.
// A step in speed is a step in the velocity asked of the patient's legs; the
// rate limit also lets the learner follow the speed-dependent part of the
// dynamics (bound tested in tests/safety). clock().set_speed(s) is the
// immediate change, for tests.
//
// SAFE OUTPUT (any failure in 2–6): every rope at T_min (the lower tension
// limit, the preload), still in torque mode, the heartbeat still counting. A
// failure before step 4 skips the controllers, so the learned state (k̂, L̂) is
// untouched for that period; a controller fault leaves it untouched by the
// controller's own contract. Only a failure after the controllers ran (tension
// fault, on_command) cannot undo that period's learning step. Whatever is
// written lies in [T_min, T_max]: the loop checks the solver's tensions and
// falls back to the safe output otherwise.
//
// An infeasible torque (TensionStatus::kInfeasible: τ outside the torque
// polygon) is not a failure by default: the solver's in-bound tensions that
// come closest to τ are written (safe_on_infeasible = true makes it one).
//
// step() is noexcept and allocation-free (fixed-size Eigen types only); the
// constructor validates and may throw ConfigError (with two legs, naming the
// leg: "bilateral.left." / "bilateral.right."). The loop holds references to
// the controllers, the solvers and the transport (they must outlive it) and
// owns the supervisors.
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/rope_kinematics.hpp"
#include "rlc/cable/tension_result.hpp"
#include "rlc/control/joint_controller.hpp"
#include "rlc/control/types.hpp"
#include "rlc/core/robot.hpp"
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

#include <array>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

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
  /// Two legs: phase of the right leg minus the left leg's, cycles, in [0, 1).
  Scalar right_phase_offset{Scalar(0.5)};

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
    if (!(right_phase_offset >= Scalar(0) && right_phase_offset < Scalar(1)))
      detail::throw_config_error("bilateral.right_phase_offset", right_phase_offset,
                                 "must lie in [0, 1)");
  }
};

/// `Controller`: a JointController (control/joint_controller.hpp) for 2 joints
/// (RepetitiveLearningController, PdController, ComputedTorqueController).
/// `TensionSolver`: solve(A′, τ) → TensionResult<Scalar, kRopesPerLeg> (cable/).
/// `Transport`: PlcTransport<Scalar> (S7Transport, SimulatedPlc).
/// `Supervisor`: LoopSupervisor<Scalar> (supervisor_hook.hpp).
/// `Legs`: 1 or 2. step() returns the leg's LoopReport with one leg, a
/// LegsReport (one LoopReport per leg) with two.
template <typename Controller, typename TensionSolver, typename Transport,
          typename Supervisor = SimulationOnlyNoSupervisor, int Legs = 1>
class ControlLoop {
 public:
  using Scalar = typename Controller::Vector::Scalar;
  using Joints = JointVector<Scalar>;
  using Ropes = RopeVector<Scalar>;
  using Structure = Eigen::Matrix<Scalar, 2, kRopesPerLeg>;
  using LegReport = LoopReport<Scalar>;
  using Report = std::conditional_t<Legs == 1, LegReport, LegsReport<Scalar, Legs>>;
  using Config = ControlLoopConfig<Scalar>;
  using Geometry = RopeGeometry<Scalar, kRopesPerLeg>;
  using Limits = TensionLimits<Scalar, kRopesPerLeg>;
  using Channel = LegChannel<Controller, TensionSolver, Supervisor>;
  using Controllers = std::array<std::reference_wrapper<Controller>, Legs>;
  using Solvers = std::array<std::reference_wrapper<const TensionSolver>, Legs>;
  static constexpr int kLegs = Legs;

  // Controller, solver and supervisor are checked by LegChannel.
  static_assert(Legs >= 1 && Legs <= kMaxLegs, "the blocks carry 1 or 2 legs");
  static_assert(PlcTransport<Transport, Scalar>, "Transport must satisfy PlcTransport");
  static_assert(!(kDrivesHardware<Transport> &&
                  std::is_same_v<Supervisor, SimulationOnlyNoSupervisor>),
                "a transport that drives hardware needs a safety supervisor: run it in a "
                "TherapySession (rlc/session/)");

  /// Every leg: leg i's controller, solver, geometry and supervisor. Validates
  /// config, geometries and the solvers' limits (ConfigError naming the leg
  /// and the field); the legs' trajectories must share the gait ω.
  ControlLoop(Controllers controllers, Solvers solvers, Transport& transport,
              const std::array<Geometry, Legs>& geometry, const Config& config = Config{},
              std::array<Supervisor, Legs> supervisors = {})
      : transport_(transport),
        cfg_(validated(config, controllers)),
        legs_(make_channels(controllers, solvers, geometry, config, supervisors)),
        clock_(Scalar(controllers[0].get().trajectory().omega_rad_s()), config.speed_factor,
               config.max_speed_factor, config.max_speed_change_per_s, config.start_phase) {}

  /// One leg (leg 0 of the blocks).
  ControlLoop(Controller& controller, const TensionSolver& solver, Transport& transport,
              const Geometry& geometry, const Config& config = Config{},
              Supervisor supervisor = Supervisor{}) requires(Legs == 1)
      : ControlLoop({std::ref(controller)}, {std::cref(solver)}, transport, {geometry}, config,
                    {std::move(supervisor)}) {}

  /// One control period with io_timeout from now as the deadline of each call.
  [[nodiscard]] Report step() noexcept {
    const auto now = TransportClock::now();
    return step(now + cfg_.io_timeout, now + 2 * cfg_.io_timeout);
  }

  /// One control period: read before `read_deadline`, write before `write_deadline`.
  [[nodiscard]] Report step(Deadline read_deadline, Deadline write_deadline) noexcept {
    const auto t0 = TransportClock::now();
    LegsReport<Scalar, Legs> b;
    const ClockStatus ramp_status = clock_.begin_period(cfg_.dt_s);
    const GaitPhaseClock<Scalar>& clock = clock_.clock();
    for (int i = 0; i < Legs; ++i) {
      auto& r = b.leg[std::size_t(i)];
      r.clock_status = ramp_status;
      r.period = period_;
      r.cycle = clock.cycle_at_offset(phase_offset(i));
      r.phase = clock.phase_at_offset(phase_offset(i));
      r.time_s = clock.elapsed_s();
    }

    // 1. Feedback, one block for every leg.
    const TransportStatus read = transport_.read_feedback(scratch_, read_deadline);
    const auto t1 = TransportClock::now();
    if (read == TransportStatus::kOk) feedback_ = scratch_;
    // The first command continues the PLC's sequence (an earlier session's
    // echo), so the PLC and the echo check see one heartbeat, never a restart.
    if (!written_ && read == TransportStatus::kOk) sequence_ = feedback_.sequence_echo;
    for (auto& r : b.leg) {
      r.read_status = read;
      r.read_time = t1 - t0;
    }

    // 2–3. Each leg's checks and supervisor; any safe → all, before control.
    for (int i = 0; i < Legs; ++i)
      leg(i).review_feedback(context(read, b.leg[std::size_t(i)]), b.leg[std::size_t(i)]);
    every_leg_safe_if_any(b, false);

    // 4–6. Controllers, tensions, supervisors on the commands.
    const std::int32_t next_sequence =
        static_cast<std::int32_t>(static_cast<std::uint32_t>(sequence_) + 1u);
    for (int i = 0; i < Legs; ++i) leg(i).control(b.leg[std::size_t(i)]);
    every_leg_safe_if_any(b, false);
    for (int i = 0; i < Legs; ++i)
      leg(i).review_command(period_, next_sequence, b.leg[std::size_t(i)]);
    every_leg_safe_if_any(b, true);
    latch_every_leg_if_any();

    // 7. Command: every leg on one block.
    command_.mode = mode_;
    command_.watchdog_ms = cfg_.command_watchdog_ms;
    command_.sequence = next_sequence;
    command_.leg_enable_mask = (1u << Legs) - 1u;
    command_.fault_bits = 0;
    for (int i = 0; i < kMaxLegs; ++i) {
      if (i < Legs) {
        command_.fault_bits |= leg(i).fault_bits();
        command_.tension_n[std::size_t(i)] = b.leg[std::size_t(i)].tension_n;
      } else {
        command_.tension_n[std::size_t(i)].setZero();
      }
    }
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
    // Command heartbeat: its verdict shows in the next on_feedback; a freeze applies now.
    for (int i = 0; i < Legs; ++i) leg(i).on_write(write, b.leg[std::size_t(i)]);
    latch_every_leg_if_any();

    // 8. Time passes.
    const ClockStatus advanced = clock_.end_period(cfg_.dt_s);
    for (auto& r : b.leg) record_clock(r, advanced);
    ++period_;
    b.safe_output = true;
    for (const auto& r : b.leg) {
      if (b.status == LoopStatus::kOk) b.status = r.status;
      b.safe_output = b.safe_output && r.safe_output;
    }
    b.step_time = TransportClock::now() - t0;
    for (auto& r : b.leg) r.step_time = b.step_time;
    if constexpr (Legs == 1)
      return b.leg[0];
    else
      return b;
  }

  /// New gait speed factor, reached at max_speed_change_per_s from the next
  /// period on (file comment). kInvalidSpeed (nothing changes) unless finite
  /// and in [0, max_speed_factor]. Every leg walks on the one clock.
  [[nodiscard]] ClockStatus set_target_speed(Scalar speed_factor) noexcept {
    return clock_.set_target_speed(speed_factor);
  }
  /// The speed factor set_target_speed is heading for.
  Scalar target_speed() const noexcept { return clock_.target_speed(); }

  /// The gait clock (phase, cycle, time; clock().set_speed(s) changes the
  /// speed at once — prefer set_target_speed).
  GaitPhaseClock<Scalar>& clock() noexcept { return clock_.clock(); }
  const GaitPhaseClock<Scalar>& clock() const noexcept { return clock_.clock(); }
  /// Leg i's channel (its controller, supervisor, geometry and limits).
  Channel& leg(int i) noexcept { return legs_[std::size_t(i)]; }
  const Channel& leg(int i) const noexcept { return legs_[std::size_t(i)]; }
  Supervisor& supervisor() noexcept requires(Legs == 1) { return legs_[0].supervisor(); }
  const Supervisor& supervisor() const noexcept requires(Legs == 1) {
    return legs_[0].supervisor();
  }
  Controller& controller() noexcept requires(Legs == 1) { return legs_[0].controller(); }
  const Geometry& geometry() const noexcept requires(Legs == 1) { return legs_[0].geometry(); }
  /// Tension limits in force: the safe output is limits().min_n.
  const Limits& limits() const noexcept requires(Legs == 1) { return legs_[0].limits(); }
  Transport& transport() noexcept { return transport_; }
  const Transport& transport() const noexcept { return transport_; }
  const Config& config() const noexcept { return cfg_; }
  /// Mode written with every command from the next period on (default torque;
  /// a session writes idle until the PLC is ready and at its end).
  void set_mode(PlcMode mode) noexcept { mode_ = mode; }
  PlcMode mode() const noexcept { return mode_; }
  /// Last good feedback block and the last command written.
  const BasicFeedbackBlock<Scalar>& feedback() const noexcept { return feedback_; }
  const BasicCommandBlock<Scalar>& command() const noexcept { return command_; }
  std::uint64_t periods() const noexcept { return period_; }

 private:
  static const Config& validated(const Config& c, const Controllers& controllers) {
    c.validate();
    const double w0 = double(controllers[0].get().trajectory().omega_rad_s());
    for (int i = 1; i < Legs; ++i) {
      const double w = double(controllers[std::size_t(i)].get().trajectory().omega_rad_s());
      if (!(w == w0))
        detail::throw_config_error(leg_prefix(i) + "trajectory.omega_rad_s", w,
                                   "must equal the left leg's gait omega (one gait clock)");
    }
    return c;
  }
  static std::string leg_prefix(int i) { return leg_field_prefix(Legs, i); }
  static std::array<Channel, Legs> make_channels(const Controllers& controllers,
                                                 const Solvers& solvers,
                                                 const std::array<Geometry, Legs>& geometry,
                                                 const Config& c,
                                                 std::array<Supervisor, Legs>& supervisors) {
    return per_leg<Legs>([&](int i) {
      const auto k = std::size_t(i);
      return relayed(i, [&] {
        return Channel(controllers[k].get(), solvers[k].get(), geometry[k],
                       solver_limits(solvers[k].get(), c.tension_limits), c.safe_on_infeasible,
                       std::move(supervisors[k]), i);
      });
    });
  }
  /// Runs make(); with two legs a ConfigError is re-thrown naming the leg.
  template <class Make>
  static auto relayed(int i, Make&& make) {
    if constexpr (Legs == 1) {
      (void)i;
      return make();
    } else {
      try {
        return make();
      } catch (const ConfigError& e) {  // "rlc: field = value: reason" → "rlc: <prefix>field …"
        std::string m = e.what();
        const std::string head = "rlc: ";
        m.insert(m.rfind(head, 0) == 0 ? head.size() : 0, leg_prefix(i));
        throw ConfigError(m);
      }
    }
  }

  Scalar phase_offset(int i) const noexcept {
    return i == leg_index(LegSide::kRight) ? cfg_.right_phase_offset : Scalar(0);
  }

  PeriodContext<Scalar> context(TransportStatus read, const LegReport& r) const noexcept {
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

  /// Any leg safe → every leg (failed_leg records the first).
  /// `tensions_final`: review_command has run, so the T_min output is set here.
  void every_leg_safe_if_any(LegsReport<Scalar, Legs>& b, bool tensions_final) noexcept {
    if constexpr (Legs > 1) {
      int first = -1;
      bool all = true;
      for (int i = 0; i < Legs; ++i) {
        const bool safe = b.leg[std::size_t(i)].safe_output;
        if (safe && first < 0) first = i;
        all = all && safe;
      }
      if (first < 0 || all) return;
      if (b.failed_leg < 0) b.failed_leg = first;
      for (int i = 0; i < Legs; ++i) {
        auto& r = b.leg[std::size_t(i)];
        if (r.safe_output) continue;
        if (tensions_final)
          leg(i).force_safe(r, LoopStatus::kOtherLegFault);
        else
          Channel::fail(r, LoopStatus::kOtherLegFault);
      }
    } else {
      (void)b;
      (void)tensions_final;
    }
  }

  /// A fault latched on one leg is latched on the others in the same period.
  void latch_every_leg_if_any() noexcept {
    if constexpr (Legs > 1 && requires(Supervisor & s) {
                    { s.faulted() } -> std::convertible_to<bool>;
                    s.on_other_leg_fault(0);
                  }) {
      std::array<bool, Legs> faulted{};
      int first = -1;
      for (int i = 0; i < Legs; ++i) {
        faulted[std::size_t(i)] = leg(i).supervisor().faulted();
        if (faulted[std::size_t(i)] && first < 0) first = i;
      }
      if (first < 0) return;
      for (int i = 0; i < Legs; ++i)
        if (!faulted[std::size_t(i)]) (void)leg(i).supervisor().on_other_leg_fault(first);
    }
  }

  Transport& transport_;
  Config cfg_;
  std::array<Channel, Legs> legs_;
  LoopClock<Scalar> clock_;
  BasicFeedbackBlock<Scalar> feedback_{};
  BasicFeedbackBlock<Scalar> scratch_{};
  BasicCommandBlock<Scalar> command_{};
  std::int32_t sequence_{0};
  bool written_{false};
  std::uint64_t period_{0};
  PlcMode mode_{PlcMode::kTorque};
};

/// Both legs of the blocks: the same loop.
template <typename Controller, typename TensionSolver, typename Transport,
          typename Supervisor = SimulationOnlyNoSupervisor>
using BilateralControlLoop = ControlLoop<Controller, TensionSolver, Transport, Supervisor, 2>;

}  // namespace rlc
