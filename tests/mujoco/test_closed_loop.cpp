// RLC (presets::tuned_default) with the bounded tension solver against the
// MuJoCo plant, tensions on the tendons and −E − V − D as joint forces, 20 gait
// cycles at 1 kHz — against the same controller on rlc's own plant
// (rlc::simulate, torque applied directly). RLC must converge on both: the
// final-cycle position RMS on MuJoCo within 2× of the rlc-plant result.
#include <gtest/gtest.h>

#include <rlc/cable/cable.hpp>
#include <rlc/control/control.hpp>
#include <rlc/model/model.hpp>
#include <rlc/mujoco/mujoco.hpp>
#include <rlc/sim/sim.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include "alloc_counter.hpp"
#include "common.hpp"

#include <cstdio>

namespace {

using Gait = rlc::JointTrajectory<double, 2, 8>;
using Rlc = rlc::RepetitiveLearningController<double, 2, Gait>;

TEST(MujocoClosedLoop, RlcConvergesOnTheMujocoPlantAsOnRlcsPlant) {
  const auto gait = rlc::presets::paper_gait<double>();
  const auto params = rlc::test::default_leg();
  const auto ropes = rlc::test::default_ropes(params);
  const rlc::LegModel<double> leg(params);
  const rlc::PeriodicStepDisturbance<double> disturbance;
  const rlc::BoundedTensionSolver<double> solver;  // [10, 400] N per rope
  rlc::SimulationSettings<double> settings;        // 1 ms, 20 cycles
  ASSERT_EQ(settings.cycles, 20);

  Rlc on_rlc(gait, rlc::presets::tuned_default<double>());
  const auto ref = rlc::simulate(leg, on_rlc, gait, disturbance, settings);

  rlc::MujocoLegPlant<> plant(params, ropes);
  Rlc on_mujoco(gait, rlc::presets::tuned_default<double>());
  double max_tension = 0, min_tension = 1e9;
  const auto mj =
      rlc::simulate_on_mujoco(plant, on_mujoco, gait, disturbance, solver, settings,
                              [&](const rlc::MujocoSimulationSample<6>& s) {
                                max_tension = std::max(max_tension, s.tensions_n.maxCoeff());
                                min_tension = std::min(min_tension, s.tensions_n.minCoeff());
                              });

  ASSERT_FALSE(ref.diverged);
  ASSERT_FALSE(mj.diverged);
  ASSERT_EQ(mj.cycles.size(), 20u);
  EXPECT_EQ(mj.fault_periods, 0);
  EXPECT_EQ(mj.mujoco_warnings, 0);
  // The rope polygon covers every torque RLC asks for: τ = A′T exactly.
  EXPECT_EQ(mj.inexact_tension_periods, 0);
  EXPECT_LT(mj.max_torque_residual_nm, 1e-9);
  EXPECT_GE(min_tension, 10.0 - 1e-9);
  EXPECT_LE(max_tension, 400.0 + 1e-9);

  const auto& first_mj = mj.cycles.front().pos_rms_rad;
  const auto& last_mj = mj.cycles.back().pos_rms_rad;
  const auto& first_ref = ref.cycles.front().pos_rms_rad;
  const auto& last_ref = ref.cycles.back().pos_rms_rad;
  for (int j = 0; j < 2; ++j) {
    std::printf(
        "joint %d: final-cycle RMS  rlc plant %.3e rad, MuJoCo plant %.3e rad "
        "(first cycle %.3e / %.3e)\n",
        j, last_ref[j], last_mj[j], first_ref[j], first_mj[j]);
    // Within 2× of the rlc-plant result, either way.
    EXPECT_LE(last_mj[j], 2.0 * last_ref[j]) << "joint " << j;
    EXPECT_GE(last_mj[j], 0.5 * last_ref[j]) << "joint " << j;
    // And it did converge: learning cut the error substantially.
    EXPECT_LT(last_mj[j], 0.5 * first_mj[j]) << "joint " << j;
  }
}

TEST(MujocoClosedLoop, LoopAllocatesNothingAfterSetUp) {
  const auto gait = rlc::presets::paper_gait<double>();
  const auto params = rlc::test::default_leg();
  rlc::MujocoLegPlant<> plant(params, rlc::test::default_ropes(params));
  Rlc ctrl(gait, rlc::presets::tuned_default<double>());
  rlc::SimulationSettings<double> settings;
  settings.cycles = 1;
  std::size_t first = 0, last = 0;
  bool seen = false;
  const auto r = rlc::simulate_on_mujoco(plant, ctrl, gait, rlc::PeriodicStepDisturbance<double>{},
                                         rlc::BoundedTensionSolver<double>{}, settings,
                                         [&](const rlc::MujocoSimulationSample<6>&) {
                                           last = rlc::test::allocations_on_this_thread();
                                           if (!seen) first = last, seen = true;
                                         });
  EXPECT_GT(r.periods, 3000);
  EXPECT_EQ(last - first, 0u);
}

TEST(MujocoClosedLoop, BadSettingsAndPlantWithoutRopesThrow) {
  const auto gait = rlc::presets::paper_gait<double>();
  const auto params = rlc::test::default_leg();
  Rlc ctrl(gait, rlc::presets::tuned_default<double>());
  const rlc::BoundedTensionSolver<double> solver;
  rlc::MujocoLegPlant<> bare(params);
  rlc::SimulationSettings<double> s;
  s.cycles = 1;
  EXPECT_THROW(rlc::simulate_on_mujoco(bare, ctrl, gait, rlc::NoDisturbance<double>{}, solver, s),
               rlc::ConfigError);
  rlc::MujocoLegPlant<> plant(params, rlc::test::default_ropes(params));
  s.dt_s = -1;
  EXPECT_THROW(rlc::simulate_on_mujoco(plant, ctrl, gait, rlc::NoDisturbance<double>{}, solver, s),
               rlc::ConfigError);
}

}  // namespace
