// Fault injection on the simulated loop: ControlLoop + SimulatedPlc (through
// the DB bytes) + BoundedTensionSolver + LoopSafetySupervisor, default
// scenario, tuned RLC. Every test learns for 3 gait cycles first (no alarm
// allowed), then injects one fault and asserts:
//  - detected within one control period: the period the bad data arrives
//    already writes the safe output and does not run the controller; the
//    fault latches in that period, or — for the watchdogs, whose limit is a
//    number of periods — in the period the window expires;
//  - the output goes safe: every rope at T_min, at the PLC too, until reset();
//  - the learned state is unharmed: k̂ and L̂ bit-identical to before the fault;
//  - no tension ever leaves [T_min, T_max] (every command, whole run).
#include <gtest/gtest.h>

#include <rlc/cable/cable.hpp>
#include <rlc/control/control.hpp>
#include <rlc/learning/learned_profile.hpp>
#include <rlc/loop/loop.hpp>
#include <rlc/safety/safety.hpp>
#include <rlc/trajectory/trajectory.hpp>
#include <rlc/virtual_plc/simulated_plc.hpp>

#include "alloc_counter.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

namespace {

template <typename S>
S deg(double d) {
  return S(d * std::numbers::pi / 180.0);
}

// Forwards to the stub PLC; can overwrite the decoded θ with NaN (a transport
// without the codec's REAL check) to reach the supervisor's own NaN check.
template <typename S>
struct CorruptingTransport {
  rlc::SimulatedPlc<S>* plc{nullptr};
  int nan_reads{0};
  int estop_reads{0};    ///< blocks with the emergency-stop status bit
  int invalid_reads{0};  ///< blocks with leg 0 flagged invalid
  rlc::TransportStatus write_command(const rlc::BasicCommandBlock<S>& c, rlc::Deadline d) noexcept {
    return plc->write_command(c, d);
  }
  rlc::TransportStatus read_feedback(rlc::BasicFeedbackBlock<S>& f, rlc::Deadline d) noexcept {
    const auto s = plc->read_feedback(f, d);
    if (s == rlc::TransportStatus::kOk && nan_reads > 0) {
      --nan_reads;
      f.leg[0].joint_angle_rad[1] = std::numeric_limits<S>::quiet_NaN();
    }
    if (s == rlc::TransportStatus::kOk && estop_reads > 0) {
      --estop_reads;
      f.status_word = std::uint16_t(f.status_word | rlc::plc_status::kEmergencyStop);
    }
    if (s == rlc::TransportStatus::kOk && invalid_reads > 0) {
      --invalid_reads;
      f.leg_valid_mask = 0;
    }
    return s;
  }
};

template <typename S>
struct Bench {
  using Gait = rlc::JointTrajectory<S, 2, 8>;
  using Controller = rlc::RepetitiveLearningController<S, 2, Gait>;
  using Solver = rlc::BoundedTensionSolver<S>;
  using Plc = rlc::SimulatedPlc<S>;
  using Transport = CorruptingTransport<S>;
  using Supervisor = rlc::LoopSafetySupervisor<S>;
  using Loop = rlc::ControlLoop<Controller, Solver, Transport, Supervisor>;
  using Report = rlc::LoopReport<S>;

  static rlc::SimulatedPlcConfig<S> plc_config(const Gait& gait) {
    rlc::SimulatedPlcConfig<S> c;
    c.omega_rad_s = gait.omega_rad_s();
    const auto p = gait.at_phase(S(0), S(1));
    c.initial_position_rad = p.position;
    c.initial_velocity_rad_s = p.velocity;
    return c;
  }

  explicit Bench(rlc::SupervisorConfig<S, 2, 6> config = rlc::presets::leg_supervisor<S>())
      : gait(rlc::presets::paper_gait<S>()),
        leg(rlc::LegParameters<S>::default_scenario()),
        geometry(rlc::winter_rope_geometry(leg)),
        controller(gait, rlc::presets::tuned_default<S>()),
        plc(plc_config(gait)),
        transport{&plc, 0},
        loop(std::make_unique<Loop>(controller, solver, transport, geometry,
                                    rlc::ControlLoopConfig<S>{},
                                    Supervisor(controller.trajectory(), config))) {}

  Supervisor& sup() { return loop->supervisor(); }
  const rlc::TensionLimits<S, 6>& limits() const { return loop->limits(); }

  // One period (the loop feeds the heartbeat, on_write, itself) and the
  // [T_min, T_max] audit of what was written and of what the PLC received.
  Report step() {
    const Report r = loop->step();
    const auto& got = plc.received_command().tension_n[0];
    for (int i = 0; i < 6; ++i) {
      in_bounds = in_bounds && r.tension_n[i] >= limits().min_n[i] &&
                  r.tension_n[i] <= limits().max_n[i] && got[i] >= limits().min_n[i] &&
                  got[i] <= limits().max_n[i];
    }
    ++periods;
    return r;
  }

  // Learn for `cycles` gait cycles; no alarm, no safe output allowed.
  void warm_up(int cycles = 3) {
    std::int64_t safe = 0;
    while (loop->clock().cycle() < cycles) safe += step().safe_output;
    ASSERT_EQ(safe, 0);
    ASSERT_FALSE(sup().faulted()) << sup().fault().message();
  }

  // Bit pattern of k̂ and L̂.
  std::vector<unsigned char> learned() const {
    const auto& k = controller.disturbance_learner().coefficients();
    const auto& l = controller.impedance_law().estimate();
    std::vector<unsigned char> b(sizeof(S) * std::size_t(k.size() + 4));
    std::memcpy(b.data(), k.data(), sizeof(S) * std::size_t(k.size()));
    std::memcpy(b.data() + sizeof(S) * std::size_t(k.size()), l.data(), 4 * sizeof(S));
    return b;
  }

  bool all_preload(const Eigen::Matrix<S, 6, 1>& t) const {
    for (int i = 0; i < 6; ++i)
      if (t[i] != limits().min_n[i]) return false;
    return true;
  }

  // After a latched fault: `n` more periods all safe, at the PLC too, the
  // controller never runs, learning frozen and the learned state unchanged.
  void expect_stays_safe(const std::vector<unsigned char>& before, int n = 500) {
    for (int k = 0; k < n; ++k) {
      const auto r = step();
      ASSERT_TRUE(r.safe_output) << k;
      ASSERT_FALSE(r.controller_ran) << k;
      ASSERT_TRUE(all_preload(r.tension_n)) << k;
      ASSERT_TRUE(all_preload(plc.applied_tensions_n())) << k;
      ASSERT_EQ(r.supervisor_reason, std::uint16_t(sup().fault().reason)) << k;
    }
    EXPECT_TRUE(controller.learning_frozen());
    EXPECT_EQ(learned(), before);
    EXPECT_TRUE(in_bounds);
  }

  Gait gait;
  rlc::LegParameters<S> leg;
  rlc::RopeGeometry<S, 6> geometry;
  Controller controller;
  Solver solver{};
  Plc plc;
  Transport transport;
  std::unique_ptr<Loop> loop;
  bool in_bounds = true;
  std::int64_t periods = 0;
};

template <typename T>
class FaultInjection : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(FaultInjection, Scalars);

TYPED_TEST(FaultInjection, NanInThetaOnTheWire) {
  using S = TypeParam;
  Bench<S> b;
  b.warm_up();
  const auto before = b.learned();
  b.plc.inject_nan(1);  // one NaN REAL in the hip angle: the codec refuses the block
  const auto r = b.step();
  EXPECT_EQ(r.read_status, rlc::TransportStatus::kBadBlock);
  EXPECT_TRUE(r.safe_output);
  EXPECT_FALSE(r.controller_ran);
  EXPECT_TRUE(b.all_preload(r.tension_n));
  ASSERT_TRUE(b.sup().faulted());
  EXPECT_EQ(b.sup().fault().reason, rlc::FaultReason::kCorruptFeedback);
  EXPECT_EQ(r.supervisor_reason, std::uint16_t(rlc::FaultReason::kCorruptFeedback));
  EXPECT_EQ(b.learned(), before);
  b.expect_stays_safe(before);  // latched although the next blocks are clean
}

TYPED_TEST(FaultInjection, NanInThetaBehindTheCodec) {
  using S = TypeParam;
  Bench<S> b;
  b.warm_up();
  const auto before = b.learned();
  b.transport.nan_reads = 1;  // a decoded block with NaN in the knee angle
  const auto r = b.step();
  EXPECT_EQ(r.feedback_check, rlc::FeedbackCheck::kNonFinite);
  EXPECT_TRUE(r.safe_output);
  EXPECT_FALSE(r.controller_ran);
  ASSERT_TRUE(b.sup().faulted());
  EXPECT_EQ(b.sup().fault().reason, rlc::FaultReason::kNonFiniteFeedback);
  EXPECT_EQ(b.sup().fault().index, 1);
  b.expect_stays_safe(before);
}

TYPED_TEST(FaultInjection, PlcEmergencyStopOrInvalidLegData) {
  using S = TypeParam;
  for (int which = 0; which < 2; ++which) {
    Bench<S> b;
    b.warm_up();
    const auto before = b.learned();
    if (which == 0)
      b.transport.estop_reads = 1;
    else
      b.transport.invalid_reads = 1;
    const auto r = b.step();
    EXPECT_EQ(r.feedback_check,
              which == 0 ? rlc::FeedbackCheck::kPlcFault : rlc::FeedbackCheck::kLegInvalid);
    EXPECT_TRUE(r.safe_output);
    EXPECT_FALSE(r.controller_ran);
    ASSERT_TRUE(b.sup().faulted());
    EXPECT_EQ(b.sup().fault().reason, rlc::FaultReason::kPlcFault);
    b.expect_stays_safe(before);
  }
}

TYPED_TEST(FaultInjection, FrozenFeedback) {
  using S = TypeParam;
  for (int window : {2, 0}) {  // default watchdog window, and none
    auto cfg = rlc::presets::leg_supervisor<S>();
    cfg.max_stale_periods = window;
    Bench<S> b(cfg);
    b.warm_up();
    const auto before = b.learned();
    b.plc.freeze_feedback(true);
    // Detected in the first frozen period: safe output, controller skipped.
    // The watchdog latches when its window expires (period window + 1).
    for (int p = 1; p <= window + 1; ++p) {
      const auto r = b.step();
      EXPECT_EQ(r.feedback_check, rlc::FeedbackCheck::kStale) << p;
      EXPECT_TRUE(r.safe_output) << p;
      EXPECT_FALSE(r.controller_ran) << p;
      EXPECT_TRUE(b.all_preload(r.tension_n)) << p;
      EXPECT_EQ(b.sup().faulted(), p == window + 1) << "window " << window << " period " << p;
    }
    ASSERT_TRUE(b.sup().faulted());
    EXPECT_EQ(b.sup().fault().reason, rlc::FaultReason::kFeedbackStale);
    EXPECT_EQ(b.learned(), before);
    b.plc.freeze_feedback(false);  // data flows again: still latched
    b.expect_stays_safe(before);
  }
}

TYPED_TEST(FaultInjection, ThirtyDegreeSensorSpike) {
  using S = TypeParam;
  for (int joint : {0, 1}) {
    Bench<S> b;
    b.warm_up();
    const auto before = b.learned();
    b.plc.inject_spike(joint, deg<S>(30));  // one block only
    const auto r = b.step();
    EXPECT_TRUE(r.safe_output);
    EXPECT_FALSE(r.controller_ran);
    EXPECT_TRUE(b.all_preload(r.tension_n));
    ASSERT_TRUE(b.sup().faulted());
    EXPECT_EQ(b.sup().fault().reason, rlc::FaultReason::kSensorJump);
    EXPECT_EQ(b.sup().fault().index, joint);
    EXPECT_NEAR(double(b.sup().fault().value), 30 * std::numbers::pi / 180, 0.01);
    b.expect_stays_safe(before);
  }
}

TYPED_TEST(FaultInjection, TransportTimeouts) {
  using S = TypeParam;
  Bench<S> b;
  b.warm_up();
  const auto before = b.learned();
  b.plc.drop_replies(1000);
  for (int p = 1; p <= 3; ++p) {  // default window: 2 periods bridged
    const auto r = b.step();
    EXPECT_EQ(r.read_status, rlc::TransportStatus::kTimeout);
    EXPECT_TRUE(r.safe_output) << p;  // safe from the first missed reply
    EXPECT_FALSE(r.controller_ran) << p;
    EXPECT_TRUE(b.all_preload(r.tension_n)) << p;
    EXPECT_TRUE(b.all_preload(b.plc.applied_tensions_n())) << p;
    EXPECT_EQ(b.sup().faulted(), p == 3) << p;
  }
  EXPECT_EQ(b.sup().fault().reason, rlc::FaultReason::kFeedbackTimeout);
  EXPECT_EQ(b.sup().fault().detail, int(rlc::TransportStatus::kTimeout));
  b.expect_stays_safe(before);
}

TYPED_TEST(FaultInjection, ShortDropoutIsBridgedAndLearningGoesOn) {
  using S = TypeParam;
  Bench<S> b;
  b.warm_up();
  const auto before = b.learned();
  b.plc.drop_replies(2);  // inside the window: no latch
  for (int p = 0; p < 2; ++p) {
    const auto r = b.step();
    EXPECT_TRUE(r.safe_output);
    EXPECT_FALSE(r.controller_ran);
  }
  EXPECT_EQ(b.learned(), before);
  for (int p = 0; p < 3000; ++p) ASSERT_FALSE(b.step().safe_output) << p;
  EXPECT_FALSE(b.sup().faulted());
  EXPECT_NE(b.learned(), before);  // learning continued
  EXPECT_TRUE(b.in_bounds);
}

// A disturbance 5× the default (+25 / −12.5 N·m over stance, e.g. a foot
// dragging on the belt) with a patient-specific tracking limit of 5°: the
// fault latches in the very period the measured data first crosses a limit.
TYPED_TEST(FaultInjection, DisturbanceFiveTimesTheDefault) {
  using S = TypeParam;
  auto cfg = rlc::presets::leg_supervisor<S>();
  cfg.max_tracking_error_rad.setConstant(deg<S>(5));  // tighter, per patient
  // An untrained controller misses the gait by ~6° in its first cycle: start
  // this patient from the profile of an earlier session instead.
  Bench<S> earlier;
  earlier.warm_up();
  Bench<S> b(cfg);
  rlc::apply_profile(b.controller, rlc::capture_profile(earlier.controller, "patient"));
  b.warm_up(2);
  while (b.loop->clock().phase() > S(0.01)) b.step();  // inject at the start of stance
  b.plc.set_disturbance_scale(S(5));
  // Independent oracle: the first period whose measured data violates a
  // limit (tracking error against the gait, velocity, range of motion with
  // margin), evaluated here from the loop's reports.
  std::int64_t first_violation = -1, detected = -1;
  std::vector<unsigned char> before_detect, after_detect;
  bool ran_at_detection = false;
  for (int p = 0; p < 6000 && detected < 0; ++p) {
    const auto snapshot = b.learned();
    const auto r = b.step();
    const auto desired = b.gait.at_phase(r.phase, S(1)).position;
    bool violation = false;
    for (int i = 0; i < 2; ++i) {
      violation = violation || std::abs(r.position_rad[i] - desired[i]) > deg<S>(5) ||
                  std::abs(r.velocity_rad_s[i]) > cfg.max_velocity_rad_s[i] ||
                  r.position_rad[i] < cfg.position_limits.lower_rad[i] - deg<S>(5) ||
                  r.position_rad[i] > cfg.position_limits.upper_rad[i] + deg<S>(5);
    }
    if (violation && first_violation < 0) first_violation = p;
    if (r.safe_output) {
      detected = p;
      ran_at_detection = r.controller_ran;
      before_detect = snapshot;
      after_detect = b.learned();
    }
  }
  ASSERT_GE(first_violation, 0) << "no limit crossed: the test would prove nothing";
  ASSERT_GE(detected, 0) << "5x disturbance never detected";
  ASSERT_TRUE(b.sup().faulted());
  // Exactly when the data shows it — or earlier if the drives cannot
  // produce the torque (tension infeasibility).
  EXPECT_LE(detected, first_violation);
  const auto reason = b.sup().fault().reason;
  if (reason != rlc::FaultReason::kTensionInfeasible) {
    EXPECT_EQ(detected, first_violation) << b.sup().fault().message();
  }
  EXPECT_TRUE(
      reason == rlc::FaultReason::kTrackingError || reason == rlc::FaultReason::kVelocityLimit ||
      reason == rlc::FaultReason::kPositionLimit || reason == rlc::FaultReason::kTensionInfeasible)
      << b.sup().fault().message();
  // A measurement fault stops the controller before it learns from the bad
  // sample; a command fault follows the period's (valid) learning step.
  if (!ran_at_detection) {
    EXPECT_EQ(after_detect, before_detect);
  }
  std::printf("5x disturbance: detected %lld periods after onset (%s)\n",
              static_cast<long long>(detected), b.sup().fault().message().c_str());
  b.expect_stays_safe(after_detect);
}

// The same disturbance under the default 15° limit is not a limit violation:
// the RLC re-learns it (peak error ~10° in the first cycle, < 2° by the
// third). No false alarm, tensions always within bounds.
TYPED_TEST(FaultInjection, DisturbanceFiveTimesWithinDefaultLimitsIsRelearnedWithoutAlarm) {
  using S = TypeParam;
  Bench<S> b;
  b.warm_up();
  b.plc.set_disturbance_scale(S(5));
  S first = 0, third = 0;
  const auto c0 = b.loop->clock().cycle();
  while (b.loop->clock().cycle() < c0 + 3) {
    const auto cycle = b.loop->clock().cycle();
    const auto r = b.step();
    ASSERT_FALSE(r.safe_output) << b.sup().fault().message();
    const S e = (r.position_rad - b.gait.at_phase(r.phase, S(1)).position).cwiseAbs().maxCoeff();
    if (cycle == c0) first = std::max(first, e);
    if (cycle == c0 + 2) third = std::max(third, e);
  }
  EXPECT_GT(first, deg<S>(5));  // a real upset...
  EXPECT_LT(first, deg<S>(15));
  EXPECT_LT(third, 0.5 * first);  // ...that learning takes out
  EXPECT_TRUE(b.in_bounds);
}

TYPED_TEST(FaultInjection, TrajectoryOutsideTheRangeOfMotionIsRefusedAtConfiguration) {
  using S = TypeParam;
  using Gait = rlc::JointTrajectory<S, 2, 8>;
  using Controller = rlc::RepetitiveLearningController<S, 2, Gait>;
  auto knee = rlc::presets::paper_knee_deg<S>().scaled(deg<S>(1));
  knee.a0 += deg<S>(80);  // knee up to ~131°: beyond 120°
  const Gait bad({rlc::presets::paper_hip_deg<S>().scaled(deg<S>(1)), knee},
                 rlc::presets::kPaperOmegaRadS<S>);
  Controller c(bad, rlc::presets::tuned_default<S>());
  try {
    rlc::LoopSafetySupervisor<S> sup(c.trajectory(), rlc::presets::leg_supervisor<S>());
    ADD_FAILURE() << "trajectory beyond 120 deg knee flexion accepted";
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("supervisor.trajectory.joint[1]"), std::string::npos)
        << e.what();
  }
  // Hip beyond −30° as well; and the soft-start wrapper's resting posture.
  auto hip = rlc::presets::paper_hip_deg<S>().scaled(deg<S>(1));
  hip.a0 -= deg<S>(15);  // hip down to ~−35°
  const Gait bad_hip({hip, rlc::presets::paper_knee_deg<S>().scaled(deg<S>(1))},
                     rlc::presets::kPaperOmegaRadS<S>);
  Controller ch(bad_hip, rlc::presets::tuned_default<S>());
  EXPECT_THROW(rlc::LoopSafetySupervisor<S>(ch.trajectory(), rlc::presets::leg_supervisor<S>()),
               rlc::ConfigError);
  using Soft = rlc::SoftStartTrajectory<S, 2, Gait>;
  rlc::GaitTransition<S> tr(S(3));
  const Eigen::Matrix<S, 2, 1> hyperextended(S(0), -deg<S>(3));
  const Soft soft(rlc::presets::paper_gait<S>(), hyperextended, tr);
  rlc::RepetitiveLearningController<S, 2, Soft> cs(soft, rlc::presets::tuned_default<S>());
  try {
    rlc::LoopSafetySupervisor sup(cs.trajectory(), rlc::presets::leg_supervisor<S>());
    ADD_FAILURE() << "hyperextended resting posture accepted";
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("soft_start.rest_position_rad[1]"), std::string::npos)
        << e.what();
  }
  // The paper gait itself (−0.03° knee at φ ≈ 0.93) passes: documented tolerance.
  Controller good(rlc::presets::paper_gait<S>(), rlc::presets::tuned_default<S>());
  EXPECT_NO_THROW(
      rlc::LoopSafetySupervisor<S>(good.trajectory(), rlc::presets::leg_supervisor<S>()));
}

TYPED_TEST(FaultInjection, LostCommandsTripTheHeartbeat) {
  using S = TypeParam;
  Bench<S> b;
  b.warm_up();
  const auto before = b.learned();
  b.plc.drop_commands(10);
  for (int p = 1; p <= 3; ++p) {
    const auto r = b.step();
    EXPECT_EQ(r.write_status, rlc::TransportStatus::kTimeout);
    EXPECT_EQ(b.sup().faulted(), p == 3) << p;  // 2 failed writes tolerated
  }
  EXPECT_EQ(b.sup().fault().reason, rlc::FaultReason::kCommandHeartbeat);
  // The first lost command had a valid learning step behind it; from the next
  // period on the echo is stale and nothing more is learned.
  const auto at_fault = b.learned();
  (void)before;
  // The stub PLC has no watchdog of its own: until the lost commands are
  // over (7 more) it keeps what it had; the loop writes the safe output.
  for (int p = 0; p < 7; ++p) {
    const auto r = b.step();
    ASSERT_TRUE(r.safe_output);
    ASSERT_TRUE(b.all_preload(r.tension_n));
  }
  b.expect_stays_safe(at_fault);
}

TYPED_TEST(FaultInjection, ResetAfterAFaultResumesControl) {
  using S = TypeParam;
  Bench<S> b;
  b.warm_up();
  b.plc.inject_spike(0, deg<S>(30));
  b.step();
  ASSERT_TRUE(b.sup().faulted());
  const auto frozen = b.learned();
  for (int p = 0; p < 50; ++p) ASSERT_TRUE(b.step().safe_output);
  // Explicit reset (the leg hangs at preload meanwhile; resume learning only
  // once the operator decides, here at once). Tracking restarts from where the
  // leg is: the tracking limit must not be exceeded for that to work, which
  // 50 ms at preload allows.
  b.sup().reset();
  b.controller.resume_learning();
  int safe = 0;
  for (int p = 0; p < 3000; ++p) safe += b.step().safe_output;
  EXPECT_EQ(safe, 0) << b.sup().fault().message();
  EXPECT_NE(b.learned(), frozen);
  EXPECT_TRUE(b.in_bounds);
}

TEST(FaultInjectionLoop, SupervisedStepAllocatesNothing) {
  Bench<double> b;
  for (int k = 0; k < 100; ++k) b.step();
  rlc::test::AllocationCounter counter;
  for (int k = 0; k < 2000; ++k) {
    if (k == 500) b.plc.drop_replies(2);
    if (k == 1500) b.plc.inject_spike(1, 0.5);  // latches; the latched path too
    (void)b.loop->step();
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(b.sup().faulted());
}

}  // namespace
