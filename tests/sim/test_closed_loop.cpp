#include <gtest/gtest.h>

#include <rlc/model/model.hpp>
#include <rlc/sim/closed_loop.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include "alloc_counter.hpp"

#include <cmath>
#include <numbers>

namespace {

using Vec2 = Eigen::Vector2d;

// Computed torque with exact knowledge of the plant and the disturbance:
// τ = M θ̈_d + C θ̇_d + G + E + V + D(φ) + PD. With the torque held over each
// 1 ms period the residual error must be tiny — a check of the simulator's
// wiring (signs, phase, hold) against the plant's own inverse dynamics.
struct ComputedTorque {
  const rlc::LegModel<double>* leg;
  const rlc::JointTrajectory<double, 2, 8>* traj;
  rlc::PeriodicStepDisturbance<double> dist;
  rlc::ControlOutput<double, 2> update(const rlc::ControlInput<double, 2>& in) noexcept {
    // Feed-forward at the middle of the period, where a held torque is best.
    const double mid = in.phase + 0.5 * in.dt_s * traj->omega_rad_s() / (2 * std::numbers::pi);
    const auto d = traj->at_phase(mid, in.speed_factor);
    const auto now = traj->at_phase(in.phase, in.speed_factor);
    rlc::ControlOutput<double, 2> out;
    out.torque_nm = leg->inverse_dynamics(d.position, d.velocity, d.acceleration) + dist(mid) -
                    400.0 * (in.position_rad - now.position) -
                    40.0 * (in.velocity_rad_s - now.velocity);
    return out;
  }
};

struct ZeroTorque {
  rlc::ControlOutput<double, 2> update(const rlc::ControlInput<double, 2>&) noexcept { return {}; }
};

TEST(ClosedLoop, ComputedTorqueTracksToHighAccuracy) {
  const auto traj = rlc::presets::paper_gait<double>();
  const rlc::LegModel<double> leg(rlc::LegParameters<double>::default_scenario());
  rlc::PeriodicStepDisturbance<double> dist;
  ComputedTorque ctrl{&leg, &traj, dist};
  rlc::SimulationSettings<double> s;
  s.cycles = 3;
  const auto r = rlc::simulate(leg, ctrl, traj, dist, s);
  ASSERT_FALSE(r.diverged);
  ASSERT_EQ(r.cycles.size(), 3u);
  for (const auto& m : r.cycles) {
    // Period count: T/dt = 3000.6 → every cycle has 3000 or 3001 periods.
    EXPECT_GE(m.periods, 3000);
    EXPECT_LE(m.periods, 3001);
    // The step disturbance switches inside a period twice per cycle: the held
    // torque misses it for < 1 ms, a kick of order 5 N·m·1 ms on ~1 kg·m².
    EXPECT_LT(m.pos_max_rad.maxCoeff(), 1e-4);
  }
}

TEST(ClosedLoop, DisturbanceEntersWithThePaperSign) {
  // Leg hanging at rest at θ = 0 (G = 0, E = 0), no torque, a constant
  // disturbance D = +5 N·m at the hip: eq. (3) gives M θ̈ = τ − G − D, so the
  // hip must accelerate negatively. The "trajectory" stands still; one gait
  // cycle lasts 0.2 s.
  rlc::FourierSeries<double, 8> flat{};
  const rlc::JointTrajectory<double, 2, 8> still({flat, flat}, 2 * std::numbers::pi / 0.2);
  auto params = rlc::LegParameters<double>::default_scenario();
  const rlc::LegModel<double> leg(params);
  struct Hold {
    rlc::ControlOutput<double, 2> update(const rlc::ControlInput<double, 2>&) noexcept {
      return {};
    }
  } hold;
  const auto dist = [](double) { return Vec2(5.0, 0.0); };
  rlc::SimulationSettings<double> s;
  s.cycles = 1;
  double hip_after_01s = 0;
  bool recorded = false;
  rlc::simulate(leg, hold, still, dist, s, nullptr, [&](const rlc::SimulationSample<double>& x) {
    if (!recorded && x.time_s >= 0.1) hip_after_01s = x.position_rad[0], recorded = true;
  });
  ASSERT_TRUE(recorded);
  // From rest at θ = 0 (G = 0, E = 0): θ ≈ −½ (D/M_eff) t² < 0.
  EXPECT_LT(hip_after_01s, -1e-3);
}

TEST(ClosedLoop, LoopAllocatesNothingAfterSetUp) {
  const auto traj = rlc::presets::paper_gait<double>();
  const rlc::LegModel<double> leg(rlc::LegParameters<double>::default_scenario());
  ZeroTorque zero;
  rlc::SimulationSettings<double> s;
  s.cycles = 2;
  std::size_t first = 0, last = 0;
  bool seen = false;
  const auto r = rlc::simulate(leg, zero, traj, rlc::NoDisturbance<double>{}, s, nullptr,
                               [&](const rlc::SimulationSample<double>&) {
                                 last = rlc::test::allocations_on_this_thread();
                                 if (!seen) first = last, seen = true;
                               });
  EXPECT_GT(r.periods, 6000);
  EXPECT_EQ(last - first, 0u);
}

TEST(ClosedLoop, BadSettingsThrow) {
  const auto traj = rlc::presets::paper_gait<double>();
  const rlc::LegModel<double> leg(rlc::LegParameters<double>::default_scenario());
  ZeroTorque zero;
  rlc::SimulationSettings<double> s;
  s.dt_s = 0;
  EXPECT_THROW(rlc::simulate(leg, zero, traj, rlc::NoDisturbance<double>{}, s), rlc::ConfigError);
  s.dt_s = 1e-3;
  s.cycles = 0;
  EXPECT_THROW(rlc::simulate(leg, zero, traj, rlc::NoDisturbance<double>{}, s), rlc::ConfigError);
}

}  // namespace
