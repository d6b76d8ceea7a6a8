// rlc's leg model (eq. 3) against MuJoCo as the oracle: the compiled MJCF has
// the patient's inertials, MuJoCo's frames follow rlc's planar convention, and
// M(θ), C(θ,θ̇)θ̇ + G(θ) and the forward dynamics agree to 1e-9 relative over
// random postures and velocities in the range of motion.
#include <gtest/gtest.h>

#include <rlc/model/model.hpp>
#include <rlc/mujoco/mujoco.hpp>
#include <rlc/sim/rk4.hpp>

#include "alloc_counter.hpp"
#include "common.hpp"

#include <cmath>

namespace {

using rlc::test::kRelTol;
using rlc::test::near_rel;
using Vec2 = Eigen::Vector2d;

TEST(MujocoMjcf, CompiledModelCarriesThePatientsInertialsAndOptions) {
  const auto p = rlc::test::default_leg();
  const rlc::MujocoLegPlant<> plant(p);
  const mjModel* m = plant.model();
  ASSERT_EQ(m->nq, 2);
  ASSERT_EQ(m->nv, 2);
  ASSERT_EQ(m->nbody, 3);  // world, thigh, shank
  EXPECT_EQ(m->ntendon, 0);
  EXPECT_EQ(m->nu, 0);
  const rlc::SegmentParameters<double>* seg[3] = {nullptr, &p.thigh, &p.shank};
  for (int b = 1; b < 3; ++b) {
    EXPECT_DOUBLE_EQ(m->body_mass[b], seg[b]->mass_kg) << b;
    EXPECT_DOUBLE_EQ(m->body_ipos[3 * b + 0], 0.0);
    EXPECT_DOUBLE_EQ(m->body_ipos[3 * b + 2], -seg[b]->com_m);
    // Lateral principal inertia = I_com (the body inertia frame is unrotated).
    EXPECT_DOUBLE_EQ(m->body_inertia[3 * b + 1], seg[b]->inertia_com_kgm2) << b;
    EXPECT_DOUBLE_EQ(m->body_iquat[4 * b + 0], 1.0);
  }
  EXPECT_DOUBLE_EQ(m->body_pos[3 * 2 + 2], -p.thigh.length_m);  // knee below the hip
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.001);
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
  EXPECT_DOUBLE_EQ(m->opt.gravity[2], -p.gravity_m_s2);
  EXPECT_DOUBLE_EQ(m->opt.gravity[0], 0.0);
  EXPECT_TRUE(m->opt.disableflags & mjDSBL_CONTACT);
  for (int j = 0; j < 2; ++j) {
    EXPECT_EQ(m->jnt_type[j], mjJNT_HINGE);
    EXPECT_DOUBLE_EQ(m->jnt_axis[3 * j + 1], j == 0 ? -1.0 : 1.0);
    EXPECT_DOUBLE_EQ(m->jnt_stiffness[j], 0.0);
    EXPECT_DOUBLE_EQ(m->dof_damping[j], 0.0);
    EXPECT_DOUBLE_EQ(m->dof_armature[j], 0.0);
    EXPECT_DOUBLE_EQ(m->dof_frictionloss[j], 0.0);
    EXPECT_EQ(m->jnt_limited[j], 0);
  }
  for (int g = 0; g < m->ngeom; ++g) {
    EXPECT_EQ(m->geom_contype[g], 0);
    EXPECT_EQ(m->geom_conaffinity[g], 0);
  }
}

TEST(MujocoMjcf, BadInputsThrowConfigError) {
  auto p = rlc::test::default_leg();
  p.thigh.inertia_com_kgm2 = 0;  // fine for rlc's validate, not for MuJoCo
  EXPECT_THROW(rlc::make_leg_mjcf(p), rlc::ConfigError);
  p = rlc::test::default_leg();
  p.shank.mass_kg = -1;
  EXPECT_THROW(rlc::make_leg_mjcf(p), rlc::ConfigError);
  p = rlc::test::default_leg();
  const auto other = rlc::RopeGeometry<double>::default_for(0.40, 0.41, 0.93);
  EXPECT_THROW(rlc::make_leg_mjcf(p, &other), rlc::ConfigError);
  rlc::LegMjcfOptions<> o;
  o.integrator = "Verlet";
  EXPECT_THROW(rlc::make_leg_mjcf(p, nullptr, o), rlc::ConfigError);
  o = {};
  o.timestep_s = 0;
  EXPECT_THROW(rlc::make_leg_mjcf(p, nullptr, o), rlc::ConfigError);
  EXPECT_THROW(rlc::load_mjcf_string("<mujoco><worldbody><body></mujoco>"), rlc::ConfigError);
}

// MuJoCo's world positions of the knee, ankle and both COMs, mapped back by
// (x, z) → (x, y), against the convention of the common rules written out by
// hand: knee = L1 (sin q_hip, −cos q_hip), shank angle q_hip − q_knee.
TEST(MujocoLeg, FramesFollowRlcsPlanarConvention) {
  const auto p = rlc::test::default_leg();
  rlc::MujocoLegPlant<> plant(p);
  const mjModel* m = plant.model();
  const int knee = mj_name2id(m, mjOBJ_SITE, "knee_site");
  const int ankle = mj_name2id(m, mjOBJ_SITE, "ankle_site");
  ASSERT_GE(knee, 0);
  ASSERT_GE(ankle, 0);
  const double l1 = p.thigh.length_m, l2 = p.shank.length_m;
  for (const auto& s : rlc::test::random_postures(250)) {
    ASSERT_EQ(plant.set_state(s.q, s.dq), rlc::MujocoStatus::kOk);
    const mjData* d = plant.data();
    const double a = s.q[0] - s.q[1];
    const Vec2 k(l1 * std::sin(s.q[0]), -l1 * std::cos(s.q[0]));
    const Vec2 an = k + l2 * Vec2(std::sin(a), -std::cos(a));
    const Vec2 c1 = k * (p.thigh.com_m / l1);
    const Vec2 c2 = k + (an - k) * (p.shank.com_m / l2);
    const auto check = [&](const mjtNum* xyz, const Vec2& expected, const char* what) {
      EXPECT_NEAR(xyz[0], expected.x(), 1e-12) << what;
      EXPECT_NEAR(xyz[1], 0.0, 1e-15) << what;  // stays in the sagittal plane
      EXPECT_NEAR(xyz[2], expected.y(), 1e-12) << what;
    };
    check(d->site_xpos + 3 * knee, k, "knee");
    check(d->site_xpos + 3 * ankle, an, "ankle");
    check(d->xipos + 3 * 1, c1, "thigh COM");
    check(d->xipos + 3 * 2, c2, "shank COM");
  }
}

TEST(MujocoLeg, MassMatrixEqualsMujocoFullInertia) {
  const auto p = rlc::test::default_leg();
  const rlc::LegModel<double> leg(p);
  rlc::MujocoLegPlant<> plant(p);
  double worst = 0;
  int n = 0;
  for (const auto& s : rlc::test::random_postures(250)) {
    ASSERT_EQ(plant.set_state(s.q, s.dq), rlc::MujocoStatus::kOk);
    const Eigen::Matrix2d mj = plant.mass_matrix();
    const Eigen::Matrix2d rl = leg.mass_matrix(s.q);
    const double floor = rl.cwiseAbs().maxCoeff();  // the off-diagonal may pass through 0
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) {
        EXPECT_TRUE(near_rel(rl(r, c), mj(r, c), kRelTol, 1e-3 * floor))
            << "M(" << r << "," << c << ") at q = " << s.q.transpose();
        worst = std::max(worst, std::abs(rl(r, c) - mj(r, c)) / std::abs(mj(r, c)));
      }
    ++n;
  }
  EXPECT_EQ(n, 250);
  RecordProperty("worst_relative_error", std::to_string(worst));
}

// MuJoCo's qfrc_bias (RNE at θ̈ = 0) = C(θ,θ̇)θ̇ + G(θ) of rlc; E and V are not
// part of MuJoCo's bias (the validation model has no springs or dampers).
TEST(MujocoLeg, BiasForceEqualsCoriolisPlusGravity) {
  const auto p = rlc::test::default_leg();
  const rlc::LegModel<double> leg(p);
  rlc::MujocoLegPlant<> plant(p);
  const double g = p.gravity_m_s2;
  const double gravity_scale =
      g * (p.thigh.mass_kg * p.thigh.com_m + p.shank.mass_kg * (p.thigh.length_m + p.shank.com_m));
  for (const auto& s : rlc::test::random_postures(250)) {
    ASSERT_EQ(plant.set_state(s.q, s.dq), rlc::MujocoStatus::kOk);
    const Vec2 mj = plant.bias_force_nm();
    const Vec2 rl = leg.coriolis_matrix(s.q, s.dq) * s.dq + leg.gravity(s.q);
    const double coriolis_scale =
        p.shank.mass_kg * p.thigh.length_m * p.shank.com_m * s.dq.squaredNorm();
    const double floor = 1e-3 * (gravity_scale + coriolis_scale);
    for (int j = 0; j < 2; ++j)
      EXPECT_TRUE(near_rel(rl[j], mj[j], kRelTol, floor))
          << "joint " << j << " at q = " << s.q.transpose() << ", dq = " << s.dq.transpose();
  }
}

// With τ − E − V − D applied as qfrc_applied, MuJoCo's θ̈ equals rlc's
// forward_dynamics(θ, θ̇, τ − D).
TEST(MujocoLeg, ForwardDynamicsMatchesWithPassiveTermsAsJointForces) {
  const auto p = rlc::test::default_leg();
  const rlc::LegModel<double> leg(p);
  rlc::MujocoLegPlant<> plant(p);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> torque(-40, 40);
  for (const auto& s : rlc::test::random_postures(250, 99u)) {
    const Vec2 tau(torque(rng), torque(rng)), dist(torque(rng) / 8, torque(rng) / 8);
    ASSERT_EQ(plant.set_state(s.q, s.dq), rlc::MujocoStatus::kOk);
    const Vec2 applied = tau - dist - leg.elastic(s.q) - leg.viscous(s.dq);
    for (int j = 0; j < 2; ++j) plant.data()->qfrc_applied[j] = applied[j];
    ASSERT_EQ(plant.forward(), rlc::MujocoStatus::kOk);
    const Vec2 mj = plant.acceleration_rad_s2();
    const Vec2 rl = leg.forward_dynamics(s.q, s.dq, tau - dist);
    const double floor = 1e-3 * rl.cwiseAbs().maxCoeff();
    for (int j = 0; j < 2; ++j)
      EXPECT_TRUE(near_rel(rl[j], mj[j], kRelTol, floor)) << "joint " << j;
  }
}

// MuJoCo's RK4 and rlc's rk4_step integrate the same ODE with the same
// tableau: a 2 s free swing (no E, V, torque) from rest at a flexed posture
// must agree to accumulated round-off.
TEST(MujocoLeg, Rk4FreeSwingAgreesWithRlcsIntegrator) {
  const auto p = rlc::test::default_leg();
  rlc::LegModel<double> leg(p);
  leg.set_elastic_enabled(false);
  leg.set_viscous_enabled(false);
  rlc::MujocoLegPlant<> plant(p);
  rlc::LegModel<double>::State x;
  x << 60 * rlc::test::kDeg, 80 * rlc::test::kDeg, 0.0, 0.0;
  ASSERT_EQ(plant.set_state(x.head<2>(), x.tail<2>()), rlc::MujocoStatus::kOk);
  const auto f = [&](double, const rlc::LegModel<double>::State& s) noexcept {
    return leg.state_derivative(s, Vec2::Zero());
  };
  const double e0 = leg.total_energy(x.head<2>(), x.tail<2>());
  for (int k = 0; k < 2000; ++k) {
    x = rlc::rk4_step(f, x, 0.0, 1e-3);
    ASSERT_EQ(plant.step(Vec2::Zero()), rlc::MujocoStatus::kOk);
  }
  EXPECT_NEAR(plant.time_s(), 2.0, 1e-12);
  // The swing is fast (several rad/s), so the state is a sensitive check.
  EXPECT_GT(x.tail<2>().cwiseAbs().maxCoeff(), 1.0);
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(plant.position_rad()[j], x[j], 1e-9) << j;
    EXPECT_NEAR(plant.velocity_rad_s()[j], x[2 + j], 1e-8) << j;
  }
  // Both conserve energy to RK4's truncation error.
  EXPECT_NEAR(leg.total_energy(plant.position_rad(), plant.velocity_rad_s()), e0,
              1e-6 * std::abs(e0) + 1e-6);
}

TEST(MujocoPlant, StepAndQueriesAllocateNothingAndRejectBadInput) {
  const auto p = rlc::test::default_leg();
  const auto ropes = rlc::test::default_ropes(p);
  rlc::MujocoLegPlant<> plant(p, ropes);
  ASSERT_EQ(plant.set_state(Vec2(0.2, 0.3), Vec2(0.1, -0.2)), rlc::MujocoStatus::kOk);
  const Eigen::Matrix<double, 6, 1> t = Eigen::Matrix<double, 6, 1>::Constant(50);
  double sink = 0;
  {
    rlc::test::AllocationCounter c;
    for (int k = 0; k < 100; ++k) {
      EXPECT_EQ(plant.step(t, Vec2(1.0, -0.5)), rlc::MujocoStatus::kOk);
      EXPECT_EQ(plant.forward(), rlc::MujocoStatus::kOk);
      sink += plant.mass_matrix()(0, 0) + plant.bias_force_nm()[0] +
              plant.structure_matrix()(0, 0) + plant.rope_lengths_m()[0] +
              plant.actuator_force_nm()[1];
    }
    EXPECT_EQ(c.count(), 0u);
  }
  EXPECT_TRUE(std::isfinite(sink));
  const Vec2 q = plant.position_rad(), dq = plant.velocity_rad_s();
  const double t0 = plant.time_s();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(plant.step(t, Vec2(nan, 0)), rlc::MujocoStatus::kInvalidInput);
  Eigen::Matrix<double, 6, 1> bad = t;
  bad[3] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(plant.step(bad, Vec2::Zero()), rlc::MujocoStatus::kInvalidInput);
  EXPECT_EQ(plant.set_state(Vec2(nan, 0), Vec2::Zero()), rlc::MujocoStatus::kInvalidInput);
  EXPECT_EQ(plant.set_timestep(0), rlc::MujocoStatus::kInvalidInput);
  EXPECT_EQ(plant.position_rad(), q);
  EXPECT_EQ(plant.velocity_rad_s(), dq);
  EXPECT_EQ(plant.time_s(), t0);
  EXPECT_DOUBLE_EQ(plant.timestep_s(), 0.001);
}

}  // namespace
