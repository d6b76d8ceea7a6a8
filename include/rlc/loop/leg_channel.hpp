// LegChannel: one leg's part of a control period — the leg's feedback check,
// the supervisor on its feedback, controller (eq. 19), bounded tensions on
// A′(θ) (eqs. 20–22), the supervisor on its command. ControlLoop drives one
// channel, BilateralControlLoop two on the same command block; the block-level
// work (read, sequence, write, gait clock) stays in the loop.
//
// The three stages are separate calls so that a loop with two legs can decide
// "either leg safe → both legs safe" after every leg's feedback stage and
// before any controller runs (the other leg's learned state is then untouched).
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/rope_kinematics.hpp"
#include "rlc/cable/tension_result.hpp"
#include "rlc/control/joint_controller.hpp"
#include "rlc/control/types.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/loop/loop_report.hpp"
#include "rlc/loop/supervisor_hook.hpp"
#include "rlc/trajectory/phase_clock.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/status.hpp"

#include <Eigen/Core>

#include <concepts>
#include <cstdint>
#include <utility>

namespace rlc {

/// What the loop knows about the block and the period before a leg looks at it.
template <typename Scalar>
struct PeriodContext {
  std::uint64_t period{0};
  TransportStatus read_status{TransportStatus::kOk};
  const BasicFeedbackBlock<Scalar>* block{nullptr};  ///< last good block
  std::int32_t sequence_sent{0};                     ///< last sequence written
  bool written{false};                               ///< a command was written before
  int max_sequence_lag{0};
  ControlInput<Scalar, kJointsPerLeg> input{};  ///< phase, speed, time, dt of this leg
};

/// The loop's own checks of a block for `leg`, the first failure wins:
/// transport, stale echo, leg not valid, PLC fault, non-finite θ or θ̇.
template <typename Scalar>
[[nodiscard]] FeedbackCheck check_leg_feedback(const PeriodContext<Scalar>& p, int leg) noexcept {
  if (p.read_status != TransportStatus::kOk) return FeedbackCheck::kTransportError;
  const BasicFeedbackBlock<Scalar>& fb = *p.block;
  if (p.written) {
    const std::uint32_t lag =
        static_cast<std::uint32_t>(p.sequence_sent) - static_cast<std::uint32_t>(fb.sequence_echo);
    if (lag > static_cast<std::uint32_t>(p.max_sequence_lag)) return FeedbackCheck::kStale;
  }
  if ((fb.leg_valid_mask & (1u << leg)) == 0) return FeedbackCheck::kLegInvalid;
  if (plc_reports_fault(fb.status_word, fb.fault_bits)) return FeedbackCheck::kPlcFault;
  const auto& l = fb.leg[static_cast<std::size_t>(leg)];
  if (!(l.joint_angle_rad.allFinite() && l.joint_velocity_rad_s.allFinite()))
    return FeedbackCheck::kNonFinite;
  return FeedbackCheck::kOk;
}

/// The tension limits in force: the solver's own (BoundedTensionSolver), else `fallback`.
template <typename TensionSolver, typename Limits>
Limits solver_limits(const TensionSolver& solver, const Limits& fallback) {
  if constexpr (requires { solver.limits(); })
    return solver.limits();
  else
    return fallback;
}

template <typename Controller, typename TensionSolver, typename Supervisor>
class LegChannel {
 public:
  using Scalar = typename Controller::Vector::Scalar;
  using Joints = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;
  using Ropes = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  using Structure = Eigen::Matrix<Scalar, 2, kRopesPerLeg>;
  using Report = LoopReport<Scalar>;
  using Geometry = RopeGeometry<Scalar, kRopesPerLeg>;
  using Limits = TensionLimits<Scalar, kRopesPerLeg>;

  static_assert(JointController<Controller>, "Controller must satisfy JointController");
  static_assert(Controller::Vector::RowsAtCompileTime == kJointsPerLeg,
                "a leg channel drives one 2-DOF leg [hip, knee]");
  static_assert(rlc::TensionSolver<TensionSolver, Scalar, kRopesPerLeg>,
                "TensionSolver must provide solve(A', tau) noexcept -> TensionResult");
  static_assert(LoopSupervisor<Supervisor, Scalar>, "Supervisor must satisfy LoopSupervisor");

  /// `leg`: index in the blocks (0 or 1). Validates geometry and limits.
  LegChannel(Controller& controller, const TensionSolver& solver, const Geometry& geometry,
             const Limits& limits, bool safe_on_infeasible, Supervisor supervisor, int leg)
      : controller_(controller),
        solver_(solver),
        geometry_(validated(geometry)),
        limits_(validated(limits)),
        safe_on_infeasible_(safe_on_infeasible),
        supervisor_(std::move(supervisor)),
        leg_(leg) {
    if (leg < 0 || leg >= kMaxLegs) detail::throw_config_error("loop.leg", leg, "must be 0 or 1");
  }

  /// Steps 2–3: the leg's feedback check, θ_d at this leg's phase, the
  /// supervisor on the feedback. Fills r's feedback fields.
  void review_feedback(const PeriodContext<Scalar>& p, Report& r) noexcept {
    fault_bits_ = 0;
    have_a_ = false;
    a_.setZero();
    r.feedback_check = check_leg_feedback(p, leg_);
    const auto& leg = p.block->leg[static_cast<std::size_t>(leg_)];
    r.position_rad = leg.joint_angle_rad;
    r.velocity_rad_s = leg.joint_velocity_rad_s;
    r.sequence_echo = p.block->sequence_echo;
    // No fresh feedback (a failed or torn read, a stale echo): the supervisor
    // decides between repeating the last command and the safe output.
    const bool no_fresh = r.feedback_check == FeedbackCheck::kTransportError ||
                          r.feedback_check == FeedbackCheck::kStale;
    if (r.feedback_check != FeedbackCheck::kOk && !no_fresh) fail(r, LoopStatus::kFeedbackFault);

    FeedbackReview<Scalar> fr;
    fr.period = p.period;
    fr.leg = leg_;
    fr.transport = p.read_status;
    fr.check = r.feedback_check;
    fr.block = p.block;
    fr.sequence_sent = p.sequence_sent;
    fr.first_period = !p.written;
    fr.time_s = r.time_s;
    fr.phase = r.phase;
    fr.speed_factor = p.input.speed_factor;
    fr.dt_s = p.input.dt_s;
    fr.position_rad = r.position_rad;
    fr.velocity_rad_s = r.velocity_rad_s;
    // The reference, evaluated once: the supervisor's tracking check and the controller share it.
    input_ = p.input;
    input_.position_rad = r.position_rad;
    input_.velocity_rad_s = r.velocity_rad_s;
    desired_ = controller_.trajectory().at_phase(input_.phase, input_.speed_factor);
    r.desired_position_rad = desired_.position;
    if (fr.position_rad.allFinite()) fr.desired_position_rad = desired_.position;
    const SupervisorDecision fd = supervisor_.on_feedback(fr);
    apply(fd, r);
    fault_bits_ = fd.command_fault_bits;
    r.supervisor_reason = fd.reason;
    if (fd.verdict == SafetyVerdict::kHoldLast && !r.safe_output && have_last_) {
      r.held_last = true;
      return;
    }
    if (no_fresh) fail(r, LoopStatus::kFeedbackFault);
    if (fd.verdict != SafetyVerdict::kOk) fail(r, LoopStatus::kSupervisorFeedback);
  }

  /// Steps 4–5: controller and tensions, only when r is not already safe.
  void control(Report& r) noexcept {
    if (r.held_last && !r.safe_output) {
      r.tension_n = last_tensions_n_;  // the last command that passed the supervisor
      if (r.position_rad.allFinite()) {
        RopeState<Scalar, kRopesPerLeg> ropes;
        have_a_ = evaluate_ropes(geometry_, r.position_rad, ropes) == RopeKinematicsStatus::kOk;
        a_ = ropes.structure;
      }
    } else if (!r.safe_output) {
      const auto out = controller_.update(input_, desired_);
      r.controller_ran = true;
      r.control_status = out.status;
      if (is_fault(out.status)) {
        fail(r, LoopStatus::kControllerFault);
      } else {
        r.torque_nm = out.torque_nm;
        r.e_f_rad = out.e_f_rad;
        RopeState<Scalar, kRopesPerLeg> ropes;
        have_a_ = evaluate_ropes(geometry_, r.position_rad, ropes) == RopeKinematicsStatus::kOk;
        a_ = ropes.structure;
        if (!have_a_) {
          fail(r, LoopStatus::kTensionFault);
        } else {
          const auto res = solver_.solve(a_, r.torque_nm);
          r.tension_status = res.status;
          r.tension_residual_nm = res.residual_nm;
          const bool usable =
              res.exact() || (res.status == TensionStatus::kInfeasible && !safe_on_infeasible_);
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
      have_a_ = evaluate_ropes(geometry_, r.position_rad, ropes) == RopeKinematicsStatus::kOk;
      a_ = ropes.structure;
    }
  }

  /// Step 6: the supervisor on the command about to be written; the tensions
  /// in r are final afterwards (T_min on every rope when safe).
  void review_command(std::uint64_t period, std::int32_t next_sequence, Report& r) noexcept {
    if (r.safe_output) r.tension_n = limits_.min_n;
    CommandReview<Scalar> cr;
    cr.period = period;
    cr.safe_output = r.safe_output;
    cr.controller_skipped = !r.controller_ran && r.status == LoopStatus::kOtherLegFault;
    cr.control = r.control_status;
    cr.tension = r.tension_status;
    cr.torque_nm = r.torque_nm;
    cr.achieved_torque_nm = have_a_ ? Joints(a_ * r.tension_n) : Joints::Zero();
    cr.tension_n = r.tension_n;
    cr.position_rad = r.position_rad;
    cr.velocity_rad_s = r.velocity_rad_s;
    cr.e_f_rad = r.e_f_rad;
    cr.sequence = next_sequence;
    cr.time_s = r.time_s;
    cr.phase = r.phase;
    const SupervisorDecision cd = supervisor_.on_command(cr);
    fault_bits_ |= cd.command_fault_bits;
    if (r.supervisor_reason == 0) r.supervisor_reason = cd.reason;
    apply(cd, r);
    if (cd.verdict != SafetyVerdict::kOk) fail(r, LoopStatus::kSupervisorCommand);
    finish(r);
    if (!r.safe_output && !r.held_last) {
      last_tensions_n_ = r.tension_n;
      have_last_ = true;
    }
  }

  /// The safe output on this leg (e.g. because the other leg failed): T_min
  /// everywhere, first failure `why` unless one is already recorded.
  void force_safe(Report& r, LoopStatus why) noexcept {
    fail(r, why);
    finish(r);
  }

  /// The hold window starts over (e.g. after the safe output): nothing to repeat.
  void forget_last_command() noexcept { have_last_ = false; }

  /// After the write: the command heartbeat, when the supervisor has one.
  void on_write(TransportStatus status, Report& r) noexcept {
    if (r.safe_output) have_last_ = false;  // a hold never repeats an older command over T_min
    if constexpr (requires { supervisor_.on_sent(r.sequence, r.tension_n); })
      supervisor_.on_sent(r.sequence, r.tension_n);
    if constexpr (requires {
                    { supervisor_.on_write(status) } -> std::same_as<SupervisorDecision>;
                  })
      apply(supervisor_.on_write(status), r);
  }

  /// Fault bits for the command block from this period's supervisor decisions.
  std::uint32_t fault_bits() const noexcept { return fault_bits_; }
  int leg() const noexcept { return leg_; }
  Supervisor& supervisor() noexcept { return supervisor_; }
  const Supervisor& supervisor() const noexcept { return supervisor_; }
  Controller& controller() noexcept { return controller_; }
  const Controller& controller() const noexcept { return controller_; }
  const Geometry& geometry() const noexcept { return geometry_; }
  const Limits& limits() const noexcept { return limits_; }

  static void fail(Report& r, LoopStatus why) noexcept {
    if (r.status == LoopStatus::kOk) r.status = why;
    r.safe_output = true;
    r.held_last = false;
  }

 private:
  static const Geometry& validated(const Geometry& g) {
    g.validate();
    return g;
  }
  static const Limits& validated(const Limits& l) {
    l.validate();
    return l;
  }

  void finish(Report& r) noexcept {
    if (r.safe_output) r.tension_n = limits_.min_n;
    r.achieved_torque_nm = have_a_ ? Joints(a_ * r.tension_n) : Joints::Zero();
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

  Controller& controller_;
  const TensionSolver& solver_;
  Geometry geometry_;
  Limits limits_;
  bool safe_on_infeasible_;
  Supervisor supervisor_;
  int leg_;
  ControlInput<Scalar, kJointsPerLeg> input_{};
  decltype(std::declval<const Controller&>().trajectory().at_phase(Scalar{}, Scalar{})) desired_{};
  Structure a_{Structure::Zero()};
  bool have_a_{false};
  std::uint32_t fault_bits_{0};
  Ropes last_tensions_n_{Ropes::Zero()};
  bool have_last_{false};
};

}  // namespace rlc
