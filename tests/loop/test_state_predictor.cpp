// PredictingTransport against an independent leg: SimulatedPlc's own plant
// (its RK4, its disturbance) is the truth the prediction must meet; the
// observer must find a disturbance the predictor was never told.
#include <rlc/loop/state_predictor.hpp>
#include <rlc/transport/s7/s7_transport.hpp>
#include <rlc/virtual_plc/simulated_plc.hpp>

#include "alloc_counter.hpp"
#include "config_error.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace {

using Disturbance = rlc::PeriodicStepDisturbance<double>;
using Plc = rlc::SimulatedPlc<double, Disturbance>;
using Predicting = rlc::PredictingTransport<Plc>;

static_assert(rlc::PlcTransport<Predicting, double>);
static_assert(!rlc::kDrivesHardware<Predicting>);
static_assert(rlc::kDrivesHardware<rlc::PredictingTransport<rlc::S7Transport>>,
              "a predictor in front of the robot's PLC still needs the session's supervisor");

// A constant D (duty 1) or none.
Disturbance constant_disturbance(double hip_nm, double knee_nm) {
  Disturbance::Parameters p;
  p.amplitude_nm << hip_nm, knee_nm;
  p.duty_fraction = 1.0;
  return Disturbance(p);
}

rlc::SimulatedPlcConfig<double> leg_config() {
  rlc::SimulatedPlcConfig<double> c;
  c.period_s = 0.001;
  c.initial_position_rad << 0.2, 0.4;
  c.initial_velocity_rad_s << -0.5, 1.0;
  return c;
}

rlc::StatePredictorConfig<double> predictor_config(double horizon_s) {
  const auto leg = leg_config();
  rlc::StatePredictorConfig<double> c;
  c.leg = leg.leg;
  c.geometry = leg.geometry;
  c.preload_n = leg.preload_n;
  c.plc_cycle_s = 0.001;  // SimulatedPlc: one cycle per read
  c.horizon_s = horizon_s;
  return c;
}

// Torque mode with tensions that move both joints.
rlc::BasicCommandBlock<double> command(std::int32_t sequence) {
  rlc::BasicCommandBlock<double> c;
  c.mode = rlc::PlcMode::kTorque;
  c.sequence = sequence;
  c.leg_enable_mask = 1u;
  c.tension_n[0] << 60, 20, 35, 80, 15, 50;
  return c;
}

TEST(StatePredictor, ZeroHorizonPassesEveryBlockBitForBit) {
  Plc a(leg_config()), b(leg_config());
  Predicting p(a, predictor_config(0));
  for (std::int32_t k = 1; k <= 200; ++k) {
    rlc::BasicFeedbackBlock<double> fa, fb;
    ASSERT_EQ(p.read_feedback(fa, rlc::Deadline{}), rlc::TransportStatus::kOk);
    ASSERT_EQ(b.read_feedback(fb, rlc::Deadline{}), rlc::TransportStatus::kOk);
    ASSERT_EQ(std::memcmp(fa.leg[0].joint_angle_rad.data(), fb.leg[0].joint_angle_rad.data(),
                          2 * sizeof(double)),
              0);
    ASSERT_EQ(std::memcmp(fa.leg[0].joint_velocity_rad_s.data(),
                          fb.leg[0].joint_velocity_rad_s.data(), 2 * sizeof(double)),
              0);
    ASSERT_EQ(p.write_command(command(k), rlc::Deadline{}), rlc::TransportStatus::kOk);
    ASSERT_EQ(b.write_command(command(k), rlc::Deadline{}), rlc::TransportStatus::kOk);
  }
}

// The leg h later with the same tensions held: the truth is a second stand-in
// run h periods further.
void expect_prediction_meets_the_leg(const Disturbance& d, int warmup, double tol_rad,
                                     double tol_rad_s) {
  constexpr int kAhead = 8;  // 8 ms
  Plc plc(leg_config(), d), truth(leg_config(), d);
  Predicting p(plc, predictor_config(kAhead * 0.001));
  rlc::BasicFeedbackBlock<double> predicted, later;
  for (std::int32_t k = 1; k <= warmup; ++k) {
    ASSERT_EQ(p.write_command(command(k), rlc::Deadline{}), rlc::TransportStatus::kOk);
    ASSERT_EQ(truth.write_command(command(k), rlc::Deadline{}), rlc::TransportStatus::kOk);
    ASSERT_EQ(p.read_feedback(predicted, rlc::Deadline{}), rlc::TransportStatus::kOk);
    ASSERT_EQ(truth.read_feedback(later, rlc::Deadline{}), rlc::TransportStatus::kOk);
  }
  for (int i = 0; i < kAhead; ++i)
    ASSERT_EQ(truth.read_feedback(later, rlc::Deadline{}), rlc::TransportStatus::kOk);
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(predicted.leg[0].joint_angle_rad[j], later.leg[0].joint_angle_rad[j], tol_rad) << j;
    EXPECT_NEAR(predicted.leg[0].joint_velocity_rad_s[j], later.leg[0].joint_velocity_rad_s[j],
                tol_rad_s)
        << j;
  }
}

TEST(StatePredictor, MeetsTheLegOneHorizonAheadWithoutDisturbance) {
  // Held tensions are steady after the first period: the observer sees no residual.
  expect_prediction_meets_the_leg(constant_disturbance(0, 0), 50, 2e-5, 2e-3);
}

TEST(StatePredictor, ObserverFindsAConstantDisturbanceAndThePredictionMeetsTheLeg) {
  const Disturbance d = constant_disturbance(4.0, -2.0);
  Plc plc(leg_config(), d);
  Predicting p(plc, predictor_config(0.005));
  rlc::BasicFeedbackBlock<double> fb;
  // 150 ms = 5 observer time constants; the leg swings at up to 4.7 rad/s
  // and the observer's own error on that motion with D = 0 is 0.03 N m.
  for (std::int32_t k = 1; k <= 150; ++k) {
    ASSERT_EQ(p.write_command(command(k), rlc::Deadline{}), rlc::TransportStatus::kOk);
    ASSERT_EQ(p.read_feedback(fb, rlc::Deadline{}), rlc::TransportStatus::kOk);
  }
  // The plant integrates A′T − D: the observer's estimate is D.
  EXPECT_NEAR(p.disturbance_nm()[0], 4.0, 0.1);
  EXPECT_NEAR(p.disturbance_nm()[1], -2.0, 0.05);
  expect_prediction_meets_the_leg(d, 150, 2e-5, 2e-3);
}

TEST(StatePredictor, WithoutTheObserverAConstantDisturbanceBiasesThePrediction) {
  // The same leg and disturbance, the observer made too slow to matter: the
  // prediction misses by about D/M·h — why the observer is there.
  const Disturbance d = constant_disturbance(4.0, -2.0);
  Plc plc(leg_config(), d), truth(leg_config(), d);
  auto cfg = predictor_config(0.008);
  cfg.observer_time_s = 1e9;
  Predicting p(plc, cfg);
  rlc::BasicFeedbackBlock<double> predicted, later;
  for (std::int32_t k = 1; k <= 50; ++k) {
    ASSERT_EQ(p.write_command(command(k), rlc::Deadline{}), rlc::TransportStatus::kOk);
    ASSERT_EQ(truth.write_command(command(k), rlc::Deadline{}), rlc::TransportStatus::kOk);
    ASSERT_EQ(p.read_feedback(predicted, rlc::Deadline{}), rlc::TransportStatus::kOk);
    ASSERT_EQ(truth.read_feedback(later, rlc::Deadline{}), rlc::TransportStatus::kOk);
  }
  for (int i = 0; i < 8; ++i)
    ASSERT_EQ(truth.read_feedback(later, rlc::Deadline{}), rlc::TransportStatus::kOk);
  const double miss =
      (predicted.leg[0].joint_velocity_rad_s - later.leg[0].joint_velocity_rad_s).norm();
  EXPECT_GT(miss, 0.01);  // against ≤ 2e-3 with the observer
}

TEST(StatePredictor, RefusesBadConfigurationNamingTheField) {
  using rlc::test::expect_config_error;
  Plc plc(leg_config());
  auto c = predictor_config(0.2);
  expect_config_error([&] { Predicting p(plc, c); }, "predictor.horizon_s", "0.2");
  c = predictor_config(0.01);
  c.plc_cycle_s = 0;
  expect_config_error([&] { Predicting p(plc, c); }, "predictor.plc_cycle_s", "0");
  c = predictor_config(0.01);
  c.observer_time_s = -1;
  expect_config_error([&] { Predicting p(plc, c); }, "predictor.observer_time_s", "-1");
}

TEST(StatePredictor, ReadsAndWritesDoNotAllocate) {
  Plc plc(leg_config(), constant_disturbance(1, 1));
  Predicting p(plc, predictor_config(0.012));
  rlc::BasicFeedbackBlock<double> fb;
  std::size_t allocations = 0;
  {
    rlc::test::AllocationCounter counter;
    for (std::int32_t k = 1; k <= 1000; ++k) {
      (void)p.write_command(command(k), rlc::Deadline{});
      (void)p.read_feedback(fb, rlc::Deadline{});
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
