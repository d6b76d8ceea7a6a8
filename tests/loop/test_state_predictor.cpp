// PredictingTransport against an independent leg: SimulatedPlc's own plant
// (its RK4, its disturbance) is the truth the prediction must meet; the
// observer must find a disturbance the predictor was never told.
#include <rlc/loop/state_predictor.hpp>
#include <rlc/transport/s7/s7_transport.hpp>
#include <rlc/virtual_plc/simulated_plc.hpp>

#include "alloc_counter.hpp"
#include "config_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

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
  c = predictor_config(0);
  c.timed_commands = true;
  expect_config_error([&] { Predicting p(plc, c); }, "predictor.timed_commands", "true");
}

// --- timed commands: the grid of apply_at_cycle ----------------------------

/// A PLC whose feedback names the cycle the test sets; it keeps what is written.
struct ScriptedPlc {
  std::int32_t cycle{0};
  rlc::BasicCommandBlock<double> written{};
  rlc::TransportStatus read_status{rlc::TransportStatus::kOk};
  rlc::TransportStatus write_command(const rlc::BasicCommandBlock<double>& c, rlc::Deadline) {
    written = c;
    return rlc::TransportStatus::kOk;
  }
  rlc::TransportStatus read_feedback(rlc::BasicFeedbackBlock<double>& f, rlc::Deadline) {
    f = rlc::BasicFeedbackBlock<double>{};
    f.cycle_counter = cycle;
    f.leg_valid_mask = 1u;
    f.leg[0].joint_angle_rad << 0.2, 0.4;
    return read_status;
  }
};

rlc::StatePredictorConfig<double> timed_config(double horizon_s, double period_s, double cycle_s) {
  auto c = predictor_config(horizon_s);
  c.timed_commands = true;
  c.period_s = period_s;
  c.plc_cycle_s = cycle_s;
  return c;
}

/// One period: the PLC at `cycle` is read, then a torque command is written;
/// returns the apply_at_cycle it carried.
std::int32_t period(rlc::PredictingTransport<ScriptedPlc>& p, ScriptedPlc& plc, std::int32_t cycle,
                    std::int32_t sequence) {
  plc.cycle = cycle;
  rlc::BasicFeedbackBlock<double> fb;
  (void)p.read_feedback(fb, rlc::Deadline{});
  (void)p.write_command(command(sequence), rlc::Deadline{});
  return plc.written.apply_at_cycle;
}

// 10 ms periods on a 1 ms PLC cycle, samples jittering by ±2 cycles: every
// command acts exactly 10 cycles after the previous one, the first one
// horizon (5 cycles) after its sample, and the grid never drifts from the
// samples' average by more than a cycle.
TEST(StatePredictorTimed, CommandsActOnePeriodApartWhateverTheSampleJitter) {
  ScriptedPlc plc;
  rlc::PredictingTransport<ScriptedPlc> p(plc, timed_config(0.005, 0.010, 0.001));
  const int jitter[] = {0, 2, -1, 1, -2, 0, 2, 2, -2, 1};
  std::int32_t previous = period(p, plc, 1000, 1);
  EXPECT_EQ(previous, 1005);
  for (int k = 1; k < 500; ++k) {
    const std::int32_t sample = 1000 + 10 * k + jitter[k % 10];
    const std::int32_t apply = period(p, plc, sample, k + 1);
    EXPECT_EQ(apply - previous, 10) << k;
    EXPECT_NEAR(double(apply - (1000 + 10 * k)), 5.0, 1.0) << k;
    previous = apply;
  }
}

// 10 ms on a 4 ms cycle: 2.5 cycles a period, so the spacing alternates 2 and
// 3 and two periods are exactly 5 cycles.
TEST(StatePredictorTimed, AFractionalPeriodAlternatesWholeCycles) {
  ScriptedPlc plc;
  rlc::PredictingTransport<ScriptedPlc> p(plc, timed_config(0.008, 0.010, 0.004));
  std::int32_t previous = period(p, plc, 0, 1);
  EXPECT_EQ(previous, 2);  // 8 ms = 2 cycles after the sample
  for (int k = 1; k < 100; ++k) {
    const std::int32_t apply = period(p, plc, std::int32_t(std::floor(2.5 * k)), k + 1);
    const std::int32_t step = apply - previous;
    EXPECT_TRUE(step == 2 || step == 3) << k << ": " << step;
    if (k % 2 == 0) {
      EXPECT_EQ(apply - 2, 5 * (k / 2)) << k;
    }
    previous = apply;
  }
}

// The PC's and the PLC's clocks differ (here the PLC runs 500 ppm fast, five
// times a poor crystal's): the grid follows by single cycles (25 of them over
// 5000 periods) and keeps the horizon within a cycle and a half.
TEST(StatePredictorTimed, TheGridFollowsADriftingPlcClock) {
  ScriptedPlc plc;
  rlc::PredictingTransport<ScriptedPlc> p(plc, timed_config(0.005, 0.010, 0.001));
  std::int32_t previous = period(p, plc, 0, 1);
  int corrections = 0;
  for (int k = 1; k < 5000; ++k) {
    const auto sample = std::int32_t(std::lround(10.005 * k));
    const std::int32_t apply = period(p, plc, sample, k + 1);
    EXPECT_TRUE(apply - previous == 10 || apply - previous == 11) << k;
    corrections += apply - previous == 11;
    if (k > 200) {
      EXPECT_NEAR(double(apply - sample), 5.0, 1.6) << k;
    }
    previous = apply;
  }
  EXPECT_NEAR(corrections, 25, 1);
}

// A PLC restart (its counter from 0 again) or a skipped period: the grid is
// anchored anew at horizon after the sample; a counter that wraps is no jump.
TEST(StatePredictorTimed, AJumpAnchorsTheGridAnewAndTheWrapIsNoJump) {
  ScriptedPlc plc;
  rlc::PredictingTransport<ScriptedPlc> p(plc, timed_config(0.005, 0.010, 0.001));
  for (int k = 0; k < 20; ++k) (void)period(p, plc, 50000 + 10 * k, k + 1);
  EXPECT_EQ(period(p, plc, 7, 21), 12);   // restart
  EXPECT_EQ(period(p, plc, 17, 22), 22);  // on the new grid
  EXPECT_EQ(period(p, plc, 37, 23), 42);  // a skipped period: anchored again
  constexpr std::int32_t kMax = std::numeric_limits<std::int32_t>::max();
  ScriptedPlc wrap;
  rlc::PredictingTransport<ScriptedPlc> w(wrap, timed_config(0.005, 0.010, 0.001));
  std::int32_t previous = period(w, wrap, kMax - 25, 1);
  for (int k = 1; k < 6; ++k) {
    const auto sample = static_cast<std::int32_t>(std::uint32_t(kMax - 25) + 10u * unsigned(k));
    const std::int32_t apply = period(w, wrap, sample, k + 1);
    EXPECT_EQ(static_cast<std::int32_t>(std::uint32_t(apply) - std::uint32_t(previous)), 10) << k;
    previous = apply;
  }
}

// A read that fails still moves the grid by its period: the next command
// keeps the spacing, though no new sample came.
TEST(StatePredictorTimed, AFailedReadKeepsTheSpacing) {
  ScriptedPlc plc;
  rlc::PredictingTransport<ScriptedPlc> p(plc, timed_config(0.005, 0.010, 0.001));
  std::int32_t previous = period(p, plc, 100, 1);
  plc.read_status = rlc::TransportStatus::kTimeout;
  const std::int32_t apply = period(p, plc, 110, 2);
  EXPECT_EQ(apply - previous, 10);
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
