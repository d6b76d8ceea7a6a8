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
//   7. write_command: mode torque, sequence + 1, leg 0 enabled, tensions of
//      leg 0 (leg 1 zero), fault_bits from the supervisor; then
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
  }
  return "unknown";
}

/// What happened in one period. Joint order [hip, knee]; leg 0.
template <typename Scalar>
struct LoopReport {
  using Joints = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;
  using Ropes = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  using Duration = std::chrono::nanoseconds;

  LoopStatus status{LoopStatus::kOk};
  bool safe_output{false};  ///< the tensions written are the safe output (all T_min)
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
    tension_limits.validate();
  }
};

/// `Controller`: a JointController (control/joint_controller.hpp) for 2 joints
/// (RepetitiveLearningController, PdController, ComputedTorqueController).
/// `TensionSolver`: solve(A′, τ) → TensionResult<Scalar, 6> (cable/).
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

  static_assert(JointController<Controller>, "Controller must satisfy JointController");
  static_assert(Controller::Vector::RowsAtCompileTime == kJointsPerLeg,
                "ControlLoop drives one 2-DOF leg [hip, knee]");
  static_assert(rlc::TensionSolver<TensionSolver, Scalar, kRopesPerLeg>,
                "TensionSolver must provide solve(A', tau) noexcept -> TensionResult");
  static_assert(PlcTransport<Transport, Scalar>, "Transport must satisfy PlcTransport");
  static_assert(LoopSupervisor<Supervisor, Scalar>, "Supervisor must satisfy LoopSupervisor");
  static_assert(!(kDrivesHardware<Transport> &&
                  std::is_same_v<Supervisor, SimulationOnlyNoSupervisor>),
                "a transport that drives hardware needs a safety supervisor: run it in a "
                "TherapySession (rlc/session/)");

  /// Validates config and geometry (throws ConfigError naming the field).
  ControlLoop(Controller& controller, const TensionSolver& solver, Transport& transport,
              const Geometry& geometry, const Config& config = Config{},
              Supervisor supervisor = Supervisor{})
      : controller_(controller),
        solver_(solver),
        transport_(transport),
        geometry_(validated(geometry)),
        cfg_(validated(config)),
        limits_(limits_of(solver, config)),
        supervisor_(std::move(supervisor)),
        clock_(Scalar(controller.trajectory().omega_rad_s()), config.speed_factor,
               config.max_speed_factor),
        speed_ramp_(config.max_speed_change_per_s, config.speed_factor) {
    clock_.reset(cfg_.start_phase);
  }

  /// One control period with io_timeout from now as the deadline of each call.
  [[nodiscard]] Report step() noexcept {
    const auto now = TransportClock::now();
    return step(now + cfg_.io_timeout, now + 2 * cfg_.io_timeout);
  }

  /// One control period: read before `read_deadline`, write before `write_deadline`.
  [[nodiscard]] Report step(Deadline read_deadline, Deadline write_deadline) noexcept {
    const auto t0 = TransportClock::now();
    Report r;
    if (ramping_) {  // this period's speed, at most max_speed_change_per_s · dt from the last
      r.clock_status = speed_ramp_.advance(clock_, cfg_.dt_s);
      ramping_ = !speed_ramp_.settled(clock_);
    }
    r.period = period_;
    r.cycle = clock_.cycle();
    r.phase = clock_.phase();
    r.time_s = clock_.elapsed_s();

    // 1–2. Feedback and the loop's basic checks.
    r.read_status = transport_.read_feedback(scratch_, read_deadline);
    const auto t1 = TransportClock::now();
    r.read_time = t1 - t0;
    if (r.read_status == TransportStatus::kOk) feedback_ = scratch_;
    r.feedback_check = check_feedback(r.read_status);
    const auto& leg = feedback_.leg[0];
    r.position_rad = leg.joint_angle_rad;
    r.velocity_rad_s = leg.joint_velocity_rad_s;
    r.sequence_echo = feedback_.sequence_echo;
    if (r.feedback_check != FeedbackCheck::kOk) fail(r, LoopStatus::kFeedbackFault);

    // 3. Supervisor on the feedback.
    FeedbackReview<Scalar> fr;
    fr.period = period_;
    fr.transport = r.read_status;
    fr.check = r.feedback_check;
    fr.block = &feedback_;
    fr.sequence_sent = sequence_;
    fr.first_period = !written_;
    fr.time_s = r.time_s;
    fr.phase = r.phase;
    fr.speed_factor = clock_.speed_factor();
    fr.dt_s = cfg_.dt_s;
    fr.position_rad = r.position_rad;
    fr.velocity_rad_s = r.velocity_rad_s;
    // The reference, evaluated once: the supervisor's tracking check and the controller share it.
    const auto in =
        control_input<Scalar, kJointsPerLeg>(clock_, r.position_rad, r.velocity_rad_s, cfg_.dt_s);
    const auto desired = controller_.trajectory().at_phase(in.phase, in.speed_factor);
    r.desired_position_rad = desired.position;
    if (fr.position_rad.allFinite()) fr.desired_position_rad = desired.position;
    const SupervisorDecision fd = supervisor_.on_feedback(fr);
    apply(fd, r);
    std::uint32_t fault_bits = fd.command_fault_bits;
    r.supervisor_reason = fd.reason;
    if (fd.verdict != SafetyVerdict::kProceed) fail(r, LoopStatus::kSupervisorFeedback);

    // 4–5. Controller and tensions (only on good feedback).
    Structure a = Structure::Zero();
    bool have_a = false;
    if (!r.safe_output) {
      const auto out = controller_.update(in, desired);
      r.controller_ran = true;
      r.control_status = out.status;
      if (is_fault(out.status)) {
        fail(r, LoopStatus::kControllerFault);
      } else {
        r.torque_nm = out.torque_nm;
        r.e_f_rad = out.e_f_rad;
        RopeState<Scalar, kRopesPerLeg> ropes;
        have_a = evaluate_ropes(geometry_, r.position_rad, ropes) == RopeKinematicsStatus::kOk;
        a = ropes.structure;
        if (!have_a) {
          fail(r, LoopStatus::kTensionFault);
        } else {
          const auto res = solver_.solve(a, r.torque_nm);
          r.tension_status = res.status;
          r.tension_residual_nm = res.residual_nm;
          const bool usable =
              res.exact() || (res.status == TensionStatus::kInfeasible && !cfg_.safe_on_infeasible);
          if (usable && within_limits(res.tensions_n)) {
            r.tension_n = res.tensions_n;
          } else {
            fail(r, LoopStatus::kTensionFault);
          }
        }
      }
    } else if (r.position_rad.allFinite()) {
      // Last known posture: A′ for the achieved-torque diagnostic only.
      RopeState<Scalar, kRopesPerLeg> ropes;
      have_a = evaluate_ropes(geometry_, r.position_rad, ropes) == RopeKinematicsStatus::kOk;
      a = ropes.structure;
    }

    // 6. Supervisor on the command.
    const std::int32_t next_sequence =
        static_cast<std::int32_t>(static_cast<std::uint32_t>(sequence_) + 1u);
    if (r.safe_output) r.tension_n = limits_.min_n;
    CommandReview<Scalar> cr;
    cr.period = period_;
    cr.safe_output = r.safe_output;
    cr.control = r.control_status;
    cr.tension = r.tension_status;
    cr.torque_nm = r.torque_nm;
    cr.achieved_torque_nm = have_a ? Joints(a * r.tension_n) : Joints::Zero();
    cr.tension_n = r.tension_n;
    cr.position_rad = r.position_rad;
    cr.velocity_rad_s = r.velocity_rad_s;
    cr.e_f_rad = r.e_f_rad;
    cr.sequence = next_sequence;
    cr.time_s = r.time_s;
    cr.phase = r.phase;
    const SupervisorDecision cd = supervisor_.on_command(cr);
    fault_bits |= cd.command_fault_bits;
    if (r.supervisor_reason == 0) r.supervisor_reason = cd.reason;
    apply(cd, r);
    if (cd.verdict != SafetyVerdict::kProceed) fail(r, LoopStatus::kSupervisorCommand);
    if (r.safe_output) r.tension_n = limits_.min_n;
    r.achieved_torque_nm = have_a ? Joints(a * r.tension_n) : Joints::Zero();

    // 7. Command.
    command_.mode = PlcMode::kTorque;
    command_.sequence = next_sequence;
    command_.leg_enable_mask = 1u;
    command_.fault_bits = fault_bits;
    command_.tension_n[0] = r.tension_n;
    command_.tension_n[1].setZero();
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
    if constexpr (requires {
                    { supervisor_.on_write(r.write_status) } -> std::same_as<SupervisorDecision>;
                  })
      apply(supervisor_.on_write(r.write_status), r);

    // 8. Time passes.
    if (const ClockStatus cs = clock_.advance(cfg_.dt_s); cs != ClockStatus::kOk) {
      r.clock_status = cs;
      if (r.status == LoopStatus::kOk) r.status = LoopStatus::kClockFault;
    } else if (r.clock_status != ClockStatus::kOk && r.status == LoopStatus::kOk) {
      r.status = LoopStatus::kClockFault;  // the ramp refused this period's speed
    }
    ++period_;
    r.step_time = TransportClock::now() - t0;
    return r;
  }

  /// New gait speed factor, reached at max_speed_change_per_s from the next
  /// period on (file comment). kInvalidSpeed (nothing changes) unless finite
  /// and in [0, max_speed_factor].
  [[nodiscard]] ClockStatus set_target_speed(Scalar speed_factor) noexcept {
    if (!(std::isfinite(speed_factor) && speed_factor >= Scalar(0) &&
          speed_factor <= cfg_.max_speed_factor))
      return ClockStatus::kInvalidSpeed;
    const ClockStatus st = speed_ramp_.set_target(speed_factor);
    ramping_ = !speed_ramp_.settled(clock_);
    return st;
  }
  /// The speed factor set_target_speed is heading for.
  Scalar target_speed() const noexcept { return speed_ramp_.target(); }

  /// The gait clock (phase, cycle, time; clock().set_speed(s) changes the
  /// speed at once — prefer set_target_speed).
  GaitPhaseClock<Scalar>& clock() noexcept { return clock_; }
  const GaitPhaseClock<Scalar>& clock() const noexcept { return clock_; }
  Supervisor& supervisor() noexcept { return supervisor_; }
  const Supervisor& supervisor() const noexcept { return supervisor_; }
  Controller& controller() noexcept { return controller_; }
  Transport& transport() noexcept { return transport_; }
  const Config& config() const noexcept { return cfg_; }
  const Geometry& geometry() const noexcept { return geometry_; }
  /// Tension limits in force: the safe output is limits().min_n.
  const Limits& limits() const noexcept { return limits_; }
  /// Last good feedback block and the last command written.
  const BasicFeedbackBlock<Scalar>& feedback() const noexcept { return feedback_; }
  const BasicCommandBlock<Scalar>& command() const noexcept { return command_; }
  std::uint64_t periods() const noexcept { return period_; }

 private:
  static const Geometry& validated(const Geometry& g) {
    g.validate();
    return g;
  }
  static const Config& validated(const Config& c) {
    c.validate();
    return c;
  }
  static Limits limits_of(const TensionSolver& s, const Config& c) {
    Limits l;
    if constexpr (requires { s.limits(); })
      l = s.limits();
    else
      l = c.tension_limits;
    l.validate();
    return l;
  }

  FeedbackCheck check_feedback(TransportStatus read) const noexcept {
    if (read != TransportStatus::kOk) return FeedbackCheck::kTransportError;
    if (written_) {
      const std::uint32_t lag = static_cast<std::uint32_t>(sequence_) -
                                static_cast<std::uint32_t>(feedback_.sequence_echo);
      if (lag > static_cast<std::uint32_t>(cfg_.max_sequence_lag)) return FeedbackCheck::kStale;
    }
    if ((feedback_.leg_valid_mask & 1u) == 0) return FeedbackCheck::kLegInvalid;
    constexpr std::uint16_t kFaultStatus =
        plc_status::kEmergencyStop | plc_status::kFault | plc_status::kWatchdogExpired;
    if ((feedback_.status_word & kFaultStatus) != 0 || feedback_.fault_bits != 0)
      return FeedbackCheck::kPlcFault;
    const auto& leg = feedback_.leg[0];
    if (!(leg.joint_angle_rad.allFinite() && leg.joint_velocity_rad_s.allFinite()))
      return FeedbackCheck::kNonFinite;
    return FeedbackCheck::kOk;
  }

  bool within_limits(const Ropes& t) const noexcept {
    for (int i = 0; i < kRopesPerLeg; ++i)
      if (!(t[i] >= limits_.min_n[i] && t[i] <= limits_.max_n[i])) return false;
    return true;
  }

  /// The loop applies what the supervisor decided about learning (one way:
  /// the supervisor never touches the controller).
  void apply(const SupervisorDecision& d, Report& r) noexcept {
    if (!d.freeze_learning) return;
    controller_.set_learning_frozen(true);
    r.learning_frozen = true;
  }

  static void fail(Report& r, LoopStatus why) noexcept {
    if (r.status == LoopStatus::kOk) r.status = why;
    r.safe_output = true;
  }

  Controller& controller_;
  const TensionSolver& solver_;
  Transport& transport_;
  Geometry geometry_;
  Config cfg_;
  Limits limits_;
  Supervisor supervisor_;
  GaitPhaseClock<Scalar> clock_;
  GaitSpeedRamp<Scalar> speed_ramp_;
  bool ramping_{false};
  BasicFeedbackBlock<Scalar> feedback_{};
  BasicFeedbackBlock<Scalar> scratch_{};
  BasicCommandBlock<Scalar> command_{};
  std::int32_t sequence_{0};
  bool written_{false};
  std::uint64_t period_{0};
};

}  // namespace rlc
