// ControlLoop against the stub PLC: the bytes, agreement with the direct
// simulation, the safe output on failures, tension bounds, the supervisor
// hook and the allocation-free step().
#include "loop_fixture.hpp"

#include <gtest/gtest.h>
#include <alloc_counter.hpp>
#include <config_error.hpp>
#include <rlc/sim/closed_loop.hpp>
#include <rlc/transport/s7/big_endian.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace rlc;
using test::LoopScenario;

template <typename S>
using Vec2 = Eigen::Matrix<S, 2, 1>;

/// Per-cycle position RMS of the TRUE plant state against the desired
/// trajectory, sampled at the start of each period (as simulate() does).
template <typename S>
struct CycleRms {
  std::vector<Vec2<S>> rms;
  Vec2<S> sq = Vec2<S>::Zero();
  int n = 0;
  std::int64_t cycle = 0;
  void add(std::int64_t c, const Vec2<S>& e) {
    if (c != cycle) close();
    cycle = c;
    sq += e.cwiseAbs2();
    ++n;
  }
  void close() {
    if (n > 0) rms.push_back((sq / S(n)).cwiseSqrt());
    sq.setZero();
    n = 0;
  }
};

/// Steps the loop until `cycles` gait cycles are complete; `on_step(report)`
/// after every step. Returns the per-cycle RMS of the true state.
template <typename Scenario, typename F>
std::vector<Vec2<typename Scenario::Controller::Vector::Scalar>> run_cycles(Scenario& sc,
                                                                            int cycles,
                                                                            F&& on_step) {
  using S = typename Scenario::Controller::Vector::Scalar;
  CycleRms<S> acc;
  while (sc.loop->clock().cycle() < cycles) {
    const auto r = sc.loop->step();
    // After step k the plant sits at x(t_k): the read integrated up to t_k.
    const auto d = sc.gait.at_phase(r.phase, S(1));
    acc.add(r.cycle, Vec2<S>(sc.plc.position_rad() - d.position));
    on_step(r);
  }
  acc.close();
  return acc.rms;
}

template <typename S>
bool all_at(const Eigen::Matrix<S, 6, 1>& t, S v) {
  return (t.array() == v).all();
}

// 1. What the loop computes is what the PLC side decodes from the DB bytes.
TEST(ControlLoop, TensionsReachThePlcThroughTheBytes) {
  LoopScenario<double> sc;
  int checked = 0;
  run_cycles(sc, 1, [&](const LoopReport<double>& r) {
    ASSERT_EQ(r.status, LoopStatus::kOk) << to_string(r.status);
    const auto& b = sc.plc.command_bytes();
    EXPECT_EQ(be::get_i32(&b[command_layout::kSequence]), r.sequence);
    EXPECT_EQ(be::get_i16(&b[command_layout::kMode]), 1);
    for (int i = 0; i < 6; ++i) {
      const float wire = be::get_f32(&b[command_layout::kLeg0 + 4 * static_cast<std::size_t>(i)]);
      EXPECT_EQ(wire, static_cast<float>(r.tension_n[i]));
      EXPECT_EQ(sc.plc.received_command().tension_n[0][i], double(wire));
      // Rounding to REAL: relative change at most the unit roundoff 2^-24.
      EXPECT_LE(std::abs(double(wire) - r.tension_n[i]), 0x1p-24 * r.tension_n[i]);
    }
    EXPECT_EQ(sc.plc.received_command().sequence, r.sequence);
    // A′T of the solver's tensions is the controller's torque (exact solve).
    EXPECT_TRUE(exact(r.tension_status));
    EXPECT_LE((r.achieved_torque_nm - r.torque_nm).norm(), 1e-9 * (1 + r.torque_nm.norm()));
    ++checked;
  });
  EXPECT_GT(checked, 2900);
}

// 2. Against the direct simulation of the reproduction (simulate(): controller
//    torque applied directly, same gains, same disturbance, same start).
//    The loop differs only by: the solver's A′T = τ (residual ~1e-9 N·m),
//    float32 REALs on the wire (θ quantised to ~3e-8 rad, θ̇ and the tensions
//    to ~6e-8 relative) and A′ evaluated at the measured instead of the true
//    posture (the difference is of the same 1e-8 order). The closed loop is
//    contracting, so these perturbations stay small: observed worst relative
//    per-cycle difference 2e-5. We assert |ΔRMS| ≤ max(0.1 % · RMS, 1e-7 rad)
//    per cycle and joint (the brief's 1 % with a 10× margin to spare).
TEST(ControlLoop, MatchesDirectSimulationOver20Cycles) {
  LoopScenario<double> sc;
  const double t_min = sc.solver.limits().min_n[0], t_max = sc.solver.limits().max_n[0];
  double lo = 1e9, hi = -1e9;
  std::int64_t not_ok = 0;
  const auto loop_rms = run_cycles(sc, 20, [&](const LoopReport<double>& r) {
    lo = std::min(lo, r.tension_n.minCoeff());
    hi = std::max(hi, r.tension_n.maxCoeff());
    not_ok += r.status != LoopStatus::kOk;
  });
  EXPECT_EQ(not_ok, 0);
  EXPECT_GE(lo, t_min);
  EXPECT_LE(hi, t_max);

  LoopScenario<double>::Controller direct(sc.gait, presets::tuned_default<double>());
  const LegModel<double> leg(sc.leg);
  const PeriodicStepDisturbance<double> disturbance;
  SimulationSettings<double> settings;
  settings.cycles = 20;
  const auto sim = simulate(leg, direct, sc.gait, disturbance, settings);
  ASSERT_FALSE(sim.diverged);
  ASSERT_EQ(loop_rms.size(), sim.cycles.size());
  double worst_rel = 0;
  for (std::size_t c = 0; c < loop_rms.size(); ++c) {
    for (int j = 0; j < 2; ++j) {
      const double a = loop_rms[c][j], b = sim.cycles[c].pos_rms_rad[j];
      EXPECT_LE(std::abs(a - b), std::max(1e-3 * b, 1e-7)) << "cycle " << c + 1 << " joint " << j;
      worst_rel = std::max(worst_rel, std::abs(a - b) / b);
    }
  }
  // Learning works through the loop too: last cycle far below the first.
  for (int j = 0; j < 2; ++j) EXPECT_LT(loop_rms.back()[j], 0.2 * loop_rms.front()[j]);
  RecordProperty("worst_relative_rms_difference", std::to_string(worst_rel));
  std::printf("worst relative per-cycle RMS difference loop vs direct: %.3g\n", worst_rel);
}

// Learned state (k̂, L̂) of the RLC controller, for before/after comparisons.
template <typename Controller>
auto learned(const Controller& c) {
  using S = typename Controller::Vector::Scalar;
  return std::make_pair(
      Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>(c.disturbance_learner().coefficients()),
      Eigen::Matrix<S, 4, 1>(c.impedance_law().estimate()));
}

template <typename S>
class ControlLoopFaults : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ControlLoopFaults, Scalars);

// 3. Transport timeout: the safe output (all ropes at T_min) reaches the PLC,
//    learning is unchanged, and the loop recovers.
TYPED_TEST(ControlLoopFaults, TimeoutGivesSafeOutputAndKeepsLearning) {
  using S = TypeParam;
  LoopScenario<S> sc;
  for (int k = 0; k < 1500; ++k) ASSERT_EQ(sc.loop->step().status, LoopStatus::kOk);
  const S t_min = sc.loop->limits().min_n[0];
  const auto before = learned(sc.controller);
  sc.plc.drop_replies(3);
  for (int k = 0; k < 3; ++k) {
    const auto r = sc.loop->step();
    EXPECT_EQ(r.status, LoopStatus::kFeedbackFault);
    EXPECT_EQ(r.read_status, TransportStatus::kTimeout);
    EXPECT_EQ(r.feedback_check, FeedbackCheck::kTransportError);
    EXPECT_TRUE(r.safe_output);
    EXPECT_FALSE(r.controller_ran);
    EXPECT_TRUE(all_at<S>(r.tension_n, t_min));
    EXPECT_TRUE(all_at<S>(sc.plc.applied_tensions_n(), t_min));  // what the PLC applies
    EXPECT_EQ(r.write_status, TransportStatus::kOk);             // heartbeat still sent
  }
  const auto after = learned(sc.controller);
  EXPECT_EQ(before.first, after.first);
  EXPECT_EQ(before.second, after.second);
  const auto r = sc.loop->step();
  EXPECT_EQ(r.status, LoopStatus::kOk);
  EXPECT_TRUE(r.controller_ran);
}

// 4. NaN on the wire: the codec refuses the block, safe output, learning kept.
TYPED_TEST(ControlLoopFaults, NanFeedbackGivesSafeOutput) {
  using S = TypeParam;
  LoopScenario<S> sc;
  for (int k = 0; k < 500; ++k) ASSERT_EQ(sc.loop->step().status, LoopStatus::kOk);
  const auto before = learned(sc.controller);
  sc.plc.inject_nan(1);
  const auto r = sc.loop->step();
  EXPECT_EQ(r.read_status, TransportStatus::kBadBlock);
  EXPECT_EQ(r.status, LoopStatus::kFeedbackFault);
  EXPECT_TRUE(r.safe_output);
  EXPECT_TRUE(all_at<S>(r.tension_n, sc.loop->limits().min_n[0]));
  EXPECT_TRUE(all_at<S>(sc.plc.received_command().tension_n[0], sc.loop->limits().min_n[0]));
  EXPECT_EQ(before.first, learned(sc.controller).first);
  EXPECT_EQ(sc.loop->step().status, LoopStatus::kOk);
}

// 5. Frozen feedback: the echo stops following the heartbeat → stale → safe.
TYPED_TEST(ControlLoopFaults, FrozenFeedbackIsStale) {
  using S = TypeParam;
  LoopScenario<S> sc;
  for (int k = 0; k < 200; ++k) ASSERT_EQ(sc.loop->step().status, LoopStatus::kOk);
  const auto before = learned(sc.controller);
  sc.plc.freeze_feedback(true);
  // Frozen bytes are those of the previous period: their echo is one behind
  // the command written since, and stays there.
  for (int k = 0; k < 5; ++k) {
    const auto r = sc.loop->step();
    EXPECT_EQ(r.feedback_check, FeedbackCheck::kStale) << k;
    EXPECT_TRUE(r.safe_output);
    EXPECT_TRUE(all_at<S>(r.tension_n, sc.loop->limits().min_n[0]));
  }
  EXPECT_EQ(before.first, learned(sc.controller).first);
  sc.plc.freeze_feedback(false);
  EXPECT_EQ(sc.loop->step().status, LoopStatus::kOk);
}

// A fault inside the controller (|e_f| beyond its limit after a 30° spike):
// the controller's own fault → safe output, learning unchanged.
TEST(ControlLoop, ControllerFaultGivesSafeOutput) {
  LoopScenario<double> sc;
  for (int k = 0; k < 300; ++k) ASSERT_EQ(sc.loop->step().status, LoopStatus::kOk);
  const auto before = learned(sc.controller);
  sc.plc.inject_spike(0, deg_to_rad(30.0));  // 0.52 rad > max_tracking_error 0.5 rad
  const auto r = sc.loop->step();
  EXPECT_EQ(r.status, LoopStatus::kControllerFault);
  EXPECT_EQ(r.control_status, ControlStatus::kTrackingErrorLimit);
  EXPECT_TRUE(all_at<double>(r.tension_n, 10.0));
  EXPECT_EQ(before.first, learned(sc.controller).first);
  EXPECT_EQ(sc.loop->step().status, LoopStatus::kOk);
}

// 6. Tensions stay in [T_min, T_max] over a whole run, also under stress:
//    5× disturbance, measurement noise, spikes, NaN, timeouts, frozen feedback.
TEST(ControlLoop, TensionsAlwaysWithinLimits) {
  LoopScenario<double> sc([](SimulatedPlcConfig<double> c) {
    c.noise.position_sigma_rad.setConstant(deg_to_rad(0.1));
    c.noise.velocity_sigma_rad_s.setConstant(deg_to_rad(0.1) * 30);
    return c;
  });
  sc.plc.set_disturbance_scale(5.0);
  const auto& lim = sc.loop->limits();
  std::int64_t steps = 0, safe = 0;
  run_cycles(sc, 3, [&](const LoopReport<double>& r) {
    ++steps;
    safe += r.safe_output;
    for (int i = 0; i < 6; ++i) {
      ASSERT_GE(r.tension_n[i], lim.min_n[i]);
      ASSERT_LE(r.tension_n[i], lim.max_n[i]);
      ASSERT_GE(sc.plc.received_command().tension_n[0][i], lim.min_n[i]);
      ASSERT_LE(sc.plc.received_command().tension_n[0][i], lim.max_n[i]);
    }
    if (steps % 997 == 0) sc.plc.inject_spike(1, deg_to_rad(30.0));
    if (steps % 1499 == 0) sc.plc.inject_nan(2);
    if (steps % 2003 == 0) sc.plc.drop_replies(4);
    if (steps % 3001 == 0) sc.plc.freeze_feedback(true);
    if (steps % 3001 == 5) sc.plc.freeze_feedback(false);
  });
  EXPECT_GT(safe, 0);
  EXPECT_LT(safe, steps / 100);
}

// 7. step() allocates nothing — normal periods and every failure path.
TEST(ControlLoop, StepAllocatesNothing) {
  LoopScenario<double> sc;
  for (int k = 0; k < 10; ++k) (void)sc.loop->step();
  test::AllocationCounter c;
  for (int k = 0; k < 2000; ++k) {
    if (k == 500) sc.plc.drop_replies(2);
    if (k == 700) sc.plc.inject_nan(1);
    if (k == 900) sc.plc.inject_spike(0, 1.0);
    if (k == 1100) sc.plc.freeze_feedback(true);
    if (k == 1105) sc.plc.freeze_feedback(false);
    (void)sc.loop->step();
  }
  EXPECT_EQ(c.count(), 0u);
}

// The supervisor hook: called twice a period, its verdicts give the safe
// output (on_feedback: controller skipped), its fault bits reach the DB bytes.
struct ScriptedSupervisor {
  std::uint64_t deny_feedback_at = ~0ull, deny_command_at = ~0ull;
  std::uint32_t bits = 0;
  int feedback_calls = 0, command_calls = 0;
  bool saw_first_period = false;
  SupervisorDecision on_feedback(const FeedbackReview<double>& f) noexcept {
    ++feedback_calls;
    saw_first_period = saw_first_period || f.first_period;
    SupervisorDecision d;
    if (f.period == deny_feedback_at) {
      d.verdict = SafetyVerdict::kSafeOutput;
      d.reason = 7;
    }
    return d;
  }
  SupervisorDecision on_command(const CommandReview<double>& c) noexcept {
    ++command_calls;
    SupervisorDecision d;
    d.command_fault_bits = bits;
    if (c.period == deny_command_at) {
      d.verdict = SafetyVerdict::kSafeOutput;
      d.reason = 9;
    }
    return d;
  }
};
static_assert(LoopSupervisor<ScriptedSupervisor, double>);

TEST(ControlLoop, SupervisorHook) {
  ScriptedSupervisor sup;
  sup.deny_feedback_at = 100;
  sup.deny_command_at = 200;
  LoopScenario<double, ScriptedSupervisor> sc(nullptr, sup);
  auto& s = sc.loop->supervisor();
  for (std::uint64_t k = 0; k < 300; ++k) {
    if (k == 250) s.bits = controller_fault::kTrackingLimit;
    const auto before = learned(sc.controller);
    const auto r = sc.loop->step();
    if (k == 100) {
      EXPECT_EQ(r.status, LoopStatus::kSupervisorFeedback);
      EXPECT_FALSE(r.controller_ran);
      EXPECT_EQ(r.supervisor_reason, 7);
      EXPECT_EQ(before.first, learned(sc.controller).first);
    } else if (k == 200) {
      EXPECT_EQ(r.status, LoopStatus::kSupervisorCommand);
      EXPECT_TRUE(r.controller_ran);
      EXPECT_EQ(r.supervisor_reason, 9);
    } else if (k < 250) {
      EXPECT_EQ(r.status, LoopStatus::kOk) << k;
    }
    if (k == 100 || k == 200) {
      EXPECT_TRUE(r.safe_output);
      EXPECT_TRUE(all_at<double>(r.tension_n, 10.0));
    }
    if (k == 250) {
      EXPECT_EQ(be::get_u32(&sc.plc.command_bytes()[command_layout::kFaultBits]),
                controller_fault::kTrackingLimit);
    }
  }
  EXPECT_EQ(s.feedback_calls, 300);
  EXPECT_EQ(s.command_calls, 300);
  EXPECT_TRUE(s.saw_first_period);
  // The PLC holds (stub: preload) on non-zero command fault bits and reports
  // it; the loop's checks are about the PLC's faults, not its own bits.
  EXPECT_TRUE(all_at<double>(sc.plc.applied_tensions_n(), 10.0));
}

// One-way data flow: the loop hands the supervisor θ_d (the controller's
// reference at the period's phase and speed) and applies the decision's
// freeze_learning to the controller; the supervisor never sees the controller.
struct FreezingSupervisor {
  std::uint64_t freeze_at = 150;
  double max_desired_mismatch = 0;
  const JointTrajectory<double, 2, 8>* gait = nullptr;
  SupervisorDecision on_feedback(const FeedbackReview<double>& f) noexcept {
    const auto d = gait->at_phase(f.phase, f.speed_factor).position;
    max_desired_mismatch =
        std::max(max_desired_mismatch, (f.desired_position_rad - d).cwiseAbs().maxCoeff());
    SupervisorDecision out;
    out.freeze_learning = f.period == freeze_at;  // proceed, but learn no more
    return out;
  }
  SupervisorDecision on_command(const CommandReview<double>&) noexcept { return {}; }
};

TEST(ControlLoop, SupervisorGetsTheReferenceAndTheLoopAppliesItsFreeze) {
  LoopScenario<double, FreezingSupervisor> sc;
  sc.loop->supervisor().gait = &sc.gait;
  std::pair<Eigen::MatrixXd, Eigen::Vector4d> at_freeze;
  for (std::uint64_t k = 0; k < 400; ++k) {
    const auto r = sc.loop->step();
    EXPECT_EQ(r.status, LoopStatus::kOk) << k;
    EXPECT_EQ(r.learning_frozen, k == 150) << k;
    EXPECT_EQ(sc.controller.learning_frozen(), k >= 150) << k;
    if (k == 150) at_freeze = learned(sc.controller);
  }
  // Frozen from the period of the decision on: k̂, L̂ bit for bit; the torque still flows.
  EXPECT_EQ(learned(sc.controller).first, at_freeze.first);
  EXPECT_EQ(learned(sc.controller).second, at_freeze.second);
  EXPECT_EQ(sc.loop->supervisor().max_desired_mismatch, 0.0);
}

TEST(ControlLoop, RejectsBadConfig) {
  LoopScenario<double> sc;
  ControlLoopConfig<double> cfg;
  cfg.dt_s = 0;
  using Loop = LoopScenario<double>::Loop;
  EXPECT_THROW(Loop(sc.controller, sc.solver, sc.plc, sc.geometry, cfg), ConfigError);
  cfg = {};
  cfg.max_sequence_lag = -1;
  EXPECT_THROW(Loop(sc.controller, sc.solver, sc.plc, sc.geometry, cfg), ConfigError);
  const std::pair<double, const char*> bad_rates[] = {
      {0.0, "0"}, {-0.01, "-0.01"}, {std::nan(""), "nan"}};
  for (const auto& [bad, shown] : bad_rates) {
    cfg = {};
    cfg.max_speed_change_per_s = bad;
    test::expect_config_error(
        [&] { Loop loop(sc.controller, sc.solver, sc.plc, sc.geometry, cfg); },
        "loop.max_speed_change_per_s", shown);
  }
}

// set_target_speed: the speed moves towards the target by exactly
// max_speed_change_per_s · dt per period (oracle: the ramp written out here),
// the phase advances by speed · ω/2π · dt with the speed of that period (no
// jump), and a bad target changes nothing.
TEST(ControlLoop, TargetSpeedIsReachedAtTheRateLimitWithoutAPhaseJump) {
  LoopScenario<double> sc;
  auto& loop = *sc.loop;
  const double dt = loop.config().dt_s, rate = loop.config().max_speed_change_per_s;
  const double hz = sc.gait.omega_rad_s() / (2 * M_PI);
  EXPECT_DOUBLE_EQ(rate, 0.2 / 30);
  for (int k = 0; k < 100; ++k) (void)loop.step();
  ASSERT_EQ(loop.set_target_speed(0.8), ClockStatus::kOk);
  EXPECT_EQ(loop.target_speed(), 0.8);
  double expected_speed = 1.0;
  const int periods = 31000;  // 30 s of ramp, then 1 s at 0.8×
  for (int k = 0; k < periods; ++k) {
    const double phase_before = loop.clock().phase();
    (void)loop.step();
    expected_speed = std::max(0.8, expected_speed - rate * dt);
    ASSERT_NEAR(loop.clock().speed_factor(), expected_speed, 1e-9) << "period " << k;
    double advance = loop.clock().phase() - phase_before;
    if (advance < 0) advance += 1;
    ASSERT_NEAR(advance, loop.clock().speed_factor() * hz * dt, 1e-12) << "period " << k;
  }
  EXPECT_EQ(loop.clock().speed_factor(), 0.8);
  for (const double bad : {std::nan(""), -0.1, 2.5}) {
    EXPECT_EQ(loop.set_target_speed(bad), ClockStatus::kInvalidSpeed) << bad;
    EXPECT_EQ(loop.target_speed(), 0.8);
  }
  (void)loop.step();
  EXPECT_EQ(loop.clock().speed_factor(), 0.8);
}

}  // namespace
