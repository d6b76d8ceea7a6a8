// rlc's rope kinematics (eqs. 20–21, docs/design.md §4) against MuJoCo's spatial
// tendons: rope lengths = ten_length, A′(θ) = −ten_Jᵀ, and the drives (motors
// on the tendons, ctrl = tension) apply exactly A′T; they can only pull.
#include <gtest/gtest.h>

#include <rlc/cable/cable.hpp>
#include <rlc/mujoco/mujoco.hpp>

#include "common.hpp"

#include <random>

namespace {

using rlc::test::kRelTol;
using rlc::test::near_rel;
using Vec2 = Eigen::Vector2d;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct Fixture {
  rlc::LegParameters<double> leg = rlc::test::default_leg();
  rlc::RopeGeometry<double> ropes = rlc::test::default_ropes(leg);
  rlc::MujocoLegPlant<> plant{leg, ropes};
};

TEST(MujocoRopes, CompiledModelHasSixPullOnlyDrives) {
  Fixture f;
  const mjModel* m = f.plant.model();
  ASSERT_EQ(m->ntendon, 6);
  ASSERT_EQ(m->nu, 6);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(m->actuator_trntype[i], mjTRN_TENDON);
    EXPECT_EQ(m->actuator_ctrllimited[i], 1);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * i], 0.0);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * i + 1], 400.0);
    EXPECT_EQ(m->tendon_num[i], 2);  // anchor site → attachment site
  }
  // Anchors are world sites at (a_x, 0, a_y).
  for (int i = 0; i < 6; ++i) {
    const int s = mj_name2id(m, mjOBJ_SITE, ("anchor_" + std::to_string(i)).c_str());
    ASSERT_GE(s, 0);
    EXPECT_EQ(m->site_bodyid[s], 0);
    const auto& a = f.ropes.ropes[static_cast<std::size_t>(i)].anchor_m;
    EXPECT_DOUBLE_EQ(f.plant.data()->site_xpos[3 * s + 0], a.x());
    EXPECT_DOUBLE_EQ(f.plant.data()->site_xpos[3 * s + 2], a.y());
  }
}

TEST(MujocoRopes, RopeLengthsEqualTendonLengths) {
  Fixture f;
  for (const auto& s : rlc::test::random_postures(250)) {
    ASSERT_EQ(f.plant.set_state(s.q, s.dq), rlc::MujocoStatus::kOk);
    const Vec6 mj = f.plant.rope_lengths_m();
    const Vec6 rl = rlc::rope_lengths(f.ropes, s.q);
    for (int i = 0; i < 6; ++i)
      EXPECT_TRUE(near_rel(rl[i], mj[i], kRelTol, 0.0))
          << "rope " << i << " at " << s.q.transpose();
  }
}

// Column i of A′ = −(row i of ten_J)ᵀ = −(∂l_i/∂θ)ᵀ.
TEST(MujocoRopes, StructureMatrixIsMinusTendonJacobianTransposed) {
  Fixture f;
  for (const auto& s : rlc::test::random_postures(250)) {
    ASSERT_EQ(f.plant.set_state(s.q, s.dq), rlc::MujocoStatus::kOk);
    const Eigen::Matrix<double, 6, 2> jac = f.plant.tendon_jacobian();
    rlc::RopeState<double> st;
    ASSERT_EQ(rlc::evaluate_ropes(f.ropes, s.q, st), rlc::RopeKinematicsStatus::kOk);
    // Moment arms are of the order of the attachment distance from the hip.
    for (int i = 0; i < 6; ++i) {
      const double floor = 1e-3 * f.ropes.reach_m(i);
      for (int j = 0; j < 2; ++j) {
        EXPECT_TRUE(near_rel(st.structure(j, i), -jac(i, j), kRelTol, floor))
            << "A'(" << j << "," << i << ") at " << s.q.transpose();
        EXPECT_TRUE(near_rel(st.length_jacobian(i, j), jac(i, j), kRelTol, floor));
      }
    }
  }
}

// MuJoCo stores ten_J sparse when opt.jacobian says so; the plant reads both.
TEST(MujocoRopes, SparseTendonJacobianReadsTheSameAsDense) {
  Fixture f;
  for (const auto& s : rlc::test::random_postures(50, 3u)) {
    f.plant.model()->opt.jacobian = mjJAC_DENSE;
    ASSERT_EQ(f.plant.set_state(s.q, s.dq), rlc::MujocoStatus::kOk);
    ASSERT_FALSE(mj_isSparse(f.plant.model()));
    const Eigen::Matrix<double, 6, 2> dense = f.plant.tendon_jacobian();
    f.plant.model()->opt.jacobian = mjJAC_SPARSE;
    ASSERT_EQ(f.plant.set_state(s.q, s.dq), rlc::MujocoStatus::kOk);
    ASSERT_TRUE(mj_isSparse(f.plant.model()));
    EXPECT_TRUE(f.plant.tendon_jacobian().isApprox(dense, 1e-14));
    EXPECT_GT(dense.col(0).cwiseAbs().minCoeff(), 0.0);            // every rope moves with the hip
    EXPECT_EQ(dense.col(1).head<4>(), Vec6::Zero().head<4>());     // thigh ropes ignore the knee
    EXPECT_GT(dense.col(1).tail<2>().cwiseAbs().minCoeff(), 0.0);  // shank ropes do not
  }
}

// With ctrl = T (N), MuJoCo's qfrc_actuator = A′T, and each pulling rope alone
// produces a generalised force that shortens it (∂l_i/∂θ · τ_i < 0).
TEST(MujocoRopes, DriveTorqueEqualsStructureMatrixTimesTensions) {
  Fixture f;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> tension(0, 400);
  for (const auto& s : rlc::test::random_postures(250, 5u)) {
    ASSERT_EQ(f.plant.set_state(s.q, s.dq), rlc::MujocoStatus::kOk);
    Vec6 t;
    for (int i = 0; i < 6; ++i) t[i] = tension(rng);
    for (int i = 0; i < 6; ++i) f.plant.data()->ctrl[i] = t[i];
    ASSERT_EQ(f.plant.forward(), rlc::MujocoStatus::kOk);
    const Vec2 mj = f.plant.actuator_force_nm();
    const Eigen::Matrix<double, 2, 6> a = rlc::structure_matrix(f.ropes, s.q);
    const Vec2 rl = a * t;
    const double floor = 1e-3 * (a.cwiseAbs() * t).maxCoeff();
    for (int j = 0; j < 2; ++j)
      EXPECT_TRUE(near_rel(rl[j], mj[j], kRelTol, floor)) << "joint " << j;
  }
  ASSERT_EQ(f.plant.set_state(Vec2(0.3, 0.4), Vec2::Zero()), rlc::MujocoStatus::kOk);
  const Eigen::Matrix<double, 6, 2> jac = f.plant.tendon_jacobian();
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 6; ++k) f.plant.data()->ctrl[k] = k == i ? 100.0 : 0.0;
    ASSERT_EQ(f.plant.forward(), rlc::MujocoStatus::kOk);
    EXPECT_LT(jac.row(i).dot(f.plant.actuator_force_nm()), 0.0) << "rope " << i;
  }
}

// Ropes only pull: MuJoCo clamps a negative control to 0 and a large one to
// T_max = 400 N.
TEST(MujocoRopes, ControlsAreClampedToPullOnlyRange) {
  Fixture f;
  const Vec2 q(0.1, 0.5);
  ASSERT_EQ(f.plant.set_state(q, Vec2::Zero()), rlc::MujocoStatus::kOk);
  for (int i = 0; i < 6; ++i) f.plant.data()->ctrl[i] = -50.0;
  ASSERT_EQ(f.plant.forward(), rlc::MujocoStatus::kOk);
  EXPECT_EQ(f.plant.actuator_force_nm(), Vec2::Zero());
  for (int i = 0; i < 6; ++i) f.plant.data()->ctrl[i] = 1000.0;
  ASSERT_EQ(f.plant.forward(), rlc::MujocoStatus::kOk);
  const Vec2 expected = rlc::structure_matrix(f.ropes, q) * Vec6::Constant(400.0);
  EXPECT_TRUE(f.plant.actuator_force_nm().isApprox(expected, 1e-12));
}

}  // namespace
