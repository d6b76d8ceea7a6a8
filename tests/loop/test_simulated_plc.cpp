// SimulatedPlc: the bytes, the plant period, the modes and the fault hooks.
#include "loop_fixture.hpp"

#include <gtest/gtest.h>
#include <alloc_counter.hpp>
#include <rlc/sim/rk4.hpp>
#include <rlc/transport/s7/big_endian.hpp>

#include <cmath>
#include <cstring>

namespace {

using namespace rlc;

template <typename S>
class SimulatedPlcTest : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(SimulatedPlcTest, Scalars);

template <typename S>
SimulatedPlcConfig<S> scenario_config() {
  return test::LoopScenario<S>::plc_config(presets::paper_gait<S>());
}

template <typename S>
BasicCommandBlock<S> torque_command(std::int32_t seq, std::initializer_list<double> t) {
  BasicCommandBlock<S> c;
  c.mode = PlcMode::kTorque;
  c.sequence = seq;
  c.leg_enable_mask = 1;
  int i = 0;
  for (double v : t) c.tension_n[0][i++] = S(v);
  return c;
}

// Reads REAL i of leg 0's tensions straight from the DB bytes at the
// documented offset (16 + 4 i, big-endian binary32), independent of decode().
float tension_on_wire(const CommandBuffer& b, int i) {
  const std::size_t o = 16 + 4 * static_cast<std::size_t>(i);
  const std::uint32_t u = (std::uint32_t{b[o]} << 24) | (std::uint32_t{b[o + 1]} << 16) |
                          (std::uint32_t{b[o + 2]} << 8) | std::uint32_t{b[o + 3]};
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

TYPED_TEST(SimulatedPlcTest, CommandGoesThroughTheDbBytes) {
  using S = TypeParam;
  SimulatedPlc<S> plc(scenario_config<S>());
  const auto cmd = torque_command<S>(77, {12.5, 100, 399.75, 10, 250.125, 33});
  ASSERT_EQ(plc.write_command(cmd, Deadline{}), TransportStatus::kOk);
  const auto& b = plc.command_bytes();
  // Header fields at the documented offsets.
  EXPECT_EQ(b[0], 0x00);
  EXPECT_EQ(b[1], 0x03);  // layout version 3
  EXPECT_EQ(b[3], 0x01);  // mode torque
  EXPECT_EQ(b[7], 77);    // sequence (low byte of the DINT)
  EXPECT_EQ(b[9], 0x01);  // leg 0 enabled
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(tension_on_wire(b, i), static_cast<float>(cmd.tension_n[0][i])) << i;
    EXPECT_EQ(plc.received_command().tension_n[0][i], S(static_cast<float>(cmd.tension_n[0][i])));
    // All within [10, 400]: applied as received.
    EXPECT_EQ(plc.applied_tensions_n()[i], plc.received_command().tension_n[0][i]);
  }
  EXPECT_EQ(plc.received_command().sequence, 77);
  EXPECT_FALSE(plc.setpoint_clamped());

  BasicFeedbackBlock<S> fb;
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_EQ(fb.sequence_echo, 77);
  EXPECT_EQ(fb.mode, PlcMode::kTorque);
  EXPECT_EQ(fb.leg_valid_mask, 1u);
  EXPECT_NE(fb.status_word & plc_status::kTorqueActive, 0u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(fb.leg[0].rope_force_n[i], plc.applied_tensions_n()[i]);
}

TYPED_TEST(SimulatedPlcTest, ClampsSetpointsToPreloadAndDriveLimit) {
  using S = TypeParam;
  SimulatedPlc<S> plc(scenario_config<S>());
  ASSERT_EQ(plc.write_command(torque_command<S>(1, {0, 5, 450, 1000, 200, 400}), Deadline{}),
            TransportStatus::kOk);
  const double expect[6] = {10, 10, 400, 400, 200, 400};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(plc.applied_tensions_n()[i], S(expect[i])) << i;
  EXPECT_TRUE(plc.setpoint_clamped());
  BasicFeedbackBlock<S> fb;
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_NE(fb.status_word & plc_status::kSetpointClamped, 0u);

  // Idle, hold, fault bits and a disabled leg: every rope at the preload.
  for (int variant = 0; variant < 4; ++variant) {
    auto c = torque_command<S>(2 + variant, {300, 300, 300, 300, 300, 300});
    if (variant == 0) c.mode = PlcMode::kIdle;
    if (variant == 1) c.mode = PlcMode::kHold;
    if (variant == 2) c.fault_bits = controller_fault::kGeneric;
    if (variant == 3) c.leg_enable_mask = 0;
    ASSERT_EQ(plc.write_command(c, Deadline{}), TransportStatus::kOk);
    for (int i = 0; i < 6; ++i) EXPECT_EQ(plc.applied_tensions_n()[i], S(10)) << variant;
  }
  // A command that does not encode is refused, nothing taken over.
  auto bad = torque_command<S>(9, {100, 100, 100, 100, 100, 100});
  bad.tension_n[0][2] = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(plc.write_command(bad, Deadline{}), TransportStatus::kBadBlock);
  EXPECT_EQ(plc.received_command().sequence, 5);
}

// One read = one PLC period: the leg integrated by RK4 with τ = A′(θ)T − D(φ),
// checked against a hand-wired RK4 of the leg model (same held torque).
TYPED_TEST(SimulatedPlcTest, ReadIntegratesOnePeriodWithRopeTorque) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  using State = typename LegModel<S>::State;
  const auto cfg = scenario_config<S>();
  SimulatedPlc<S> plc(cfg);
  BasicFeedbackBlock<S> fb;
  // Before any command: no time passes.
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_EQ(plc.state(),
            (State() << cfg.initial_position_rad, cfg.initial_velocity_rad_s).finished());

  const auto cmd = torque_command<S>(1, {150, 40, 60, 200, 120, 30});
  ASSERT_EQ(plc.write_command(cmd, Deadline{}), TransportStatus::kOk);
  const State x0 = plc.state();
  const Eigen::Matrix<S, 6, 1> t = plc.applied_tensions_n();
  const V2 tau = structure_matrix(cfg.geometry, V2(x0.template head<2>())) * t;
  const LegModel<S> leg(cfg.leg);
  const PeriodicStepDisturbance<S> d;
  const S rate = cfg.omega_rad_s / (S(2) * kPi<S>);
  const auto f = [&](S s, const State& x) { return leg.state_derivative(x, tau - d(rate * s)); };
  const State expected = rk4_step(f, x0, S(0), cfg.period_s);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  const S tol = std::is_same_v<S, float> ? S(1e-5) : S(1e-12);
  EXPECT_LE((plc.state() - expected).cwiseAbs().maxCoeff(), tol);
  EXPECT_NEAR(plc.clock().elapsed_s(), cfg.period_s, tol);
  // The feedback carries the new state as REALs and the rope lengths ‖a − p‖.
  for (int j = 0; j < 2; ++j) {
    EXPECT_EQ(fb.leg[0].joint_angle_rad[j], S(static_cast<float>(plc.state()[j])));
    EXPECT_EQ(fb.leg[0].joint_velocity_rad_s[j], S(static_cast<float>(plc.state()[2 + j])));
  }
  const V2 q = plc.position_rad();
  const V2 knee(cfg.geometry.thigh_length_m * std::sin(q[0]),
                -cfg.geometry.thigh_length_m * std::cos(q[0]));
  for (int i = 0; i < 6; ++i) {
    const auto& r = cfg.geometry.ropes[static_cast<std::size_t>(i)];
    const S a = r.segment == LegSegment::kThigh ? q[0] : q[0] - q[1];
    const V2 base = r.segment == LegSegment::kThigh ? V2::Zero() : knee;
    const V2 p = base + r.along_m * V2(std::sin(a), -std::cos(a)) +
                 r.across_m * V2(std::cos(a), std::sin(a));
    EXPECT_NEAR(fb.leg[0].rope_length_m[i], (r.anchor_m - p).norm(), S(2e-6)) << i;
  }
  EXPECT_EQ(fb.cycle_counter, 2);
}

TYPED_TEST(SimulatedPlcTest, FaultHooks) {
  using S = TypeParam;
  SimulatedPlc<S> plc(scenario_config<S>());
  BasicFeedbackBlock<S> fb, before;
  ASSERT_EQ(plc.write_command(torque_command<S>(1, {100, 100, 100, 100, 100, 100}), Deadline{}),
            TransportStatus::kOk);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);

  // Dropped reply: kTimeout, caller's block untouched, plant moved on.
  before = fb;
  const auto x_before = plc.state();
  plc.drop_replies(1);
  EXPECT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kTimeout);
  EXPECT_EQ(fb.cycle_counter, before.cycle_counter);
  EXPECT_NE(plc.state(), x_before);
  EXPECT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);

  // NaN on the wire: the codec refuses the block (kBadBlock), untouched.
  before = fb;
  plc.inject_nan(1);
  EXPECT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kBadBlock);
  EXPECT_EQ(fb.cycle_counter, before.cycle_counter);
  EXPECT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);

  // Spike: one block only, on the chosen joint.
  const S spike = deg_to_rad(S(30));
  plc.inject_spike(1, spike);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_NEAR(fb.leg[0].joint_angle_rad[1] - plc.position_rad()[1], spike, S(1e-5));
  EXPECT_NEAR(fb.leg[0].joint_angle_rad[0], plc.position_rad()[0], S(1e-6));
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_NEAR(fb.leg[0].joint_angle_rad[1], plc.position_rad()[1], S(1e-6));

  // Frozen feedback: echo, counter and data stop changing while commands go on.
  plc.freeze_feedback(true);
  before = fb;
  for (int k = 2; k < 6; ++k) {
    ASSERT_EQ(plc.write_command(torque_command<S>(k, {90, 90, 90, 90, 90, 90}), Deadline{}),
              TransportStatus::kOk);
    ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
    EXPECT_EQ(fb.sequence_echo, before.sequence_echo);
    EXPECT_EQ(fb.cycle_counter, before.cycle_counter);
    EXPECT_EQ(fb.leg[0].joint_angle_rad, before.leg[0].joint_angle_rad);
  }
  plc.freeze_feedback(false);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_EQ(fb.sequence_echo, 5);

  // Dropped command: kTimeout, not taken over.
  plc.drop_commands(1);
  EXPECT_EQ(plc.write_command(torque_command<S>(6, {50, 50, 50, 50, 50, 50}), Deadline{}),
            TransportStatus::kTimeout);
  EXPECT_EQ(plc.received_command().sequence, 5);
}

// The disturbance scale acts on the plant: with D scaled by 0 the leg follows
// the undisturbed dynamics (checked against a second stub with a zero
// disturbance model).
TYPED_TEST(SimulatedPlcTest, DisturbanceScale) {
  using S = TypeParam;
  SimulatedPlc<S> scaled(scenario_config<S>());
  SimulatedPlc<S, NoDisturbance<S>> none(scenario_config<S>());
  SimulatedPlc<S> nominal(scenario_config<S>());
  scaled.set_disturbance_scale(S(0));
  BasicFeedbackBlock<S> fb;
  const auto cmd = torque_command<S>(1, {100, 100, 100, 100, 100, 100});
  for (auto* p : {&scaled, &nominal})
    ASSERT_EQ(p->write_command(cmd, Deadline{}), TransportStatus::kOk);
  ASSERT_EQ(none.write_command(cmd, Deadline{}), TransportStatus::kOk);
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(scaled.read_feedback(fb, Deadline{}), TransportStatus::kOk);
    ASSERT_EQ(none.read_feedback(fb, Deadline{}), TransportStatus::kOk);
    ASSERT_EQ(nominal.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  }
  EXPECT_EQ(scaled.state(), none.state());
  EXPECT_GT((nominal.state() - none.state()).norm(), S(1e-5));
}

TEST(SimulatedPlc, MeasurementNoiseHasTheConfiguredSpread) {
  auto cfg = scenario_config<double>();
  cfg.noise.position_sigma_rad << 1e-3, 2e-3;
  SimulatedPlc<double> plc(cfg);
  BasicFeedbackBlock<double> fb;
  double sum[2] = {0, 0}, sq[2] = {0, 0};
  const int n = 4000;
  for (int k = 0; k < n; ++k) {  // no command: the leg stays at the initial posture
    ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
    for (int j = 0; j < 2; ++j) {
      const double e = fb.leg[0].joint_angle_rad[j] - plc.position_rad()[j];
      sum[j] += e;
      sq[j] += e * e;
    }
  }
  for (int j = 0; j < 2; ++j) {
    const double sigma = cfg.noise.position_sigma_rad[j];
    EXPECT_NEAR(sum[j] / n, 0.0, 4 * sigma / std::sqrt(double(n)));
    EXPECT_NEAR(std::sqrt(sq[j] / n), sigma, 0.05 * sigma);
  }
}

TEST(SimulatedPlc, RejectsBadConfig) {
  auto cfg = scenario_config<double>();
  cfg.period_s = 0;
  EXPECT_THROW(SimulatedPlc<double>{cfg}, ConfigError);
  cfg = scenario_config<double>();
  cfg.max_tension_n = 5;  // below the preload
  EXPECT_THROW(SimulatedPlc<double>{cfg}, ConfigError);
  cfg = scenario_config<double>();
  cfg.substeps = 0;
  EXPECT_THROW(SimulatedPlc<double>{cfg}, ConfigError);
}

TEST(SimulatedPlc, WriteAndReadAllocateNothing) {
  auto cfg = scenario_config<double>();
  cfg.noise.position_sigma_rad << 1e-3, 1e-3;
  SimulatedPlc<double> plc(cfg);
  BasicFeedbackBlock<double> fb;
  const auto cmd = torque_command<double>(1, {100, 100, 100, 100, 100, 100});
  test::AllocationCounter c;
  for (int k = 0; k < 200; ++k) {
    auto ck = cmd;
    ck.sequence = k;
    (void)plc.write_command(ck, Deadline{});
    (void)plc.read_feedback(fb, Deadline{});
  }
  EXPECT_EQ(c.count(), 0u);
}

}  // namespace
