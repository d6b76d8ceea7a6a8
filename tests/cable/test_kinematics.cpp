// Rope kinematics: attachment points follow the shared planar convention,
// A′ = −(∂l/∂q)ᵀ checked by central finite differences, and each column equals
// the moment of a unit rope force about the joints.
#include <rlc/cable/cable.hpp>
#include <rlc/core/math.hpp>
#include <rlc/model/model.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

using rlc::LegSegment;
using rlc::RopeGeometry;

template <typename T>
class KinematicsTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(KinematicsTyped, Scalars);

template <typename S>
Eigen::Matrix<S, 2, 1> random_posture(std::mt19937& rng) {
  std::uniform_real_distribution<double> hip(-30, 120), knee(0, 120);
  return {rlc::deg_to_rad(S(hip(rng))), rlc::deg_to_rad(S(knee(rng)))};
}

// Common rules: knee = L_t(sin q_h, −cos q_h), ankle = knee + L_s(sin(q_h − q_k), −cos(q_h − q_k)).
TYPED_TEST(KinematicsTyped, AttachmentPointsFollowTheLegConvention) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  auto g = RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.93));
  g.ropes[0].along_m = g.thigh_length_m;  // at the knee
  g.ropes[0].across_m = 0;
  g.ropes[4].along_m = g.shank_length_m;  // at the ankle
  g.ropes[4].across_m = 0;
  g.ropes[5].along_m = 0;  // at the knee, 5 cm in front of it
  g.ropes[5].across_m = S(0.05);
  std::mt19937 rng(7);
  for (int k = 0; k < 50; ++k) {
    const V2 q = random_posture<S>(rng);
    const auto p = rlc::rope_attachment_points(g, q);
    const V2 knee(g.thigh_length_m * std::sin(q[0]), -g.thigh_length_m * std::cos(q[0]));
    const S phi = q[0] - q[1];
    const V2 ankle = knee + g.shank_length_m * V2(std::sin(phi), -std::cos(phi));
    // "Forward" of the shank: the downward direction rotated by +90°.
    const V2 front = knee + S(0.05) * V2(std::cos(phi), std::sin(phi));
    EXPECT_NEAR((p.col(0) - knee).norm(), 0, S(1e-6));
    EXPECT_NEAR((p.col(4) - ankle).norm(), 0, S(1e-6));
    EXPECT_NEAR((p.col(5) - front).norm(), 0, S(1e-6));
  }
  // Neutral posture: forward offset is +x.
  const auto p0 = rlc::rope_attachment_points(g, V2::Zero());
  EXPECT_NEAR(p0(0, 5), S(0.05), S(1e-7));
  EXPECT_NEAR(p0(1, 5), -g.thigh_length_m, S(1e-7));
}

TYPED_TEST(KinematicsTyped, StructureMatrixMatchesFiniteDifferencesOfRopeLengths) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  std::mt19937 rng(11);
  // Finite differences in double on a double copy of the geometry: the oracle
  // should not suffer float round-off.
  for (int patient = 0; patient < 3; ++patient) {
    const double h = 1.6 + 0.15 * patient;
    const auto gd = RopeGeometry<double>::default_for(0.245 * h, 0.246 * h, 0.53 * h);
    const auto gs = RopeGeometry<S>::default_for(S(0.245 * h), S(0.246 * h), S(0.53 * h));
    for (int k = 0; k < 200; ++k) {
      const V2 q = random_posture<S>(rng);
      const Eigen::Vector2d qd = q.template cast<double>();
      rlc::RopeState<S, 6> st;
      ASSERT_EQ(rlc::evaluate_ropes(gs, q, st), rlc::RopeKinematicsStatus::kOk);
      const double step = 1e-6;
      for (int j = 0; j < 2; ++j) {
        Eigen::Vector2d qp = qd, qm = qd;
        qp[j] += step;
        qm[j] -= step;
        const Eigen::Matrix<double, 6, 1> dl =
            (rlc::rope_lengths(gd, qp) - rlc::rope_lengths(gd, qm)) / (2 * step);
        for (int i = 0; i < 6; ++i) {
          const double tol = std::is_same_v<S, float> ? 2e-5 : 1e-8;
          EXPECT_NEAR(static_cast<double>(st.structure(j, i)), -dl[i], tol)
              << "rope " << i << " joint " << j;
          EXPECT_EQ(st.length_jacobian(i, j), -st.structure(j, i));
        }
      }
      // Lengths, unit vectors and the lean A′ agree with the full state.
      for (int i = 0; i < 6; ++i) {
        EXPECT_NEAR(st.unit.col(i).norm(), S(1), S(1e-6));
        EXPECT_NEAR((gs.ropes[i].anchor_m - st.attachment_m.col(i)).norm(), st.length_m[i],
                    S(1e-6));
        EXPECT_GT(st.length_m[i], gs.min_rope_length_m);
      }
      EXPECT_TRUE(rlc::structure_matrix(gs, q).isApprox(st.structure));
      EXPECT_TRUE(rlc::rope_lengths(gs, q).isApprox(st.length_m));
    }
  }
}

// Column i of A′ is the torque of a unit pull along u_i: its moment about the
// hip (every rope) and minus its moment about the knee (shank ropes; the knee
// angle is relative and positive backwards). Thigh ropes give no knee torque.
TYPED_TEST(KinematicsTyped, ColumnsAreMomentsOfTheRopeForceAboutTheJoints) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  const auto g = RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.93));
  std::mt19937 rng(3);
  auto cross = [](const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); };
  for (int k = 0; k < 100; ++k) {
    const V2 q = random_posture<S>(rng);
    rlc::RopeState<S, 6> st;
    rlc::evaluate_ropes(g, q, st);
    const V2 knee(g.thigh_length_m * std::sin(q[0]), -g.thigh_length_m * std::cos(q[0]));
    for (int i = 0; i < 6; ++i) {
      const V2 p = st.attachment_m.col(i);
      const V2 f = (g.ropes[i].anchor_m - p).normalized();
      EXPECT_NEAR(st.structure(0, i), cross(p, f), S(1e-5));
      if (g.ropes[i].segment == LegSegment::kThigh) {
        EXPECT_EQ(st.structure(1, i), S(0));
      } else {
        EXPECT_NEAR(st.structure(1, i), -cross(p - knee, f), S(1e-5));
      }
    }
  }
  // Signs at the neutral posture: front thigh ropes flex the hip, rear ones
  // extend it; the front shank rope extends the knee, the rear one flexes it.
  const auto a0 = rlc::structure_matrix(g, V2::Zero());
  EXPECT_GT(a0(0, 0), 0);
  EXPECT_GT(a0(0, 1), 0);
  EXPECT_LT(a0(0, 2), 0);
  EXPECT_LT(a0(0, 3), 0);
  EXPECT_LT(a0(1, 4), 0);
  EXPECT_GT(a0(1, 5), 0);
}

// The ropes and the leg model (rlc/model) must share one kinematic
// convention: attachment points on the segment axes and their Jacobians
// J = ∂p/∂q from the model give the same A′ columns J ᵀu.
TEST(Kinematics, AgreesWithTheLegModel) {
  const auto params = rlc::LegParameters<double>::default_scenario();
  const rlc::LegModel<double> model(params);
  auto g =
      RopeGeometry<double>::default_for(params.thigh.length_m, params.shank.length_m, 0.530 * 1.75);
  for (auto& r : g.ropes) r.across_m = 0;  // the model's points lie on the axes
  g.validate();
  std::mt19937 rng(21);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector2d q = random_posture<double>(rng);
    rlc::RopeState<double, 6> st;
    rlc::evaluate_ropes(g, q, st);
    for (int i = 0; i < 6; ++i) {
      const auto& r = g.ropes[i];
      const bool thigh = r.segment == LegSegment::kThigh;
      const Eigen::Vector2d p =
          thigh ? model.point_on_thigh(q, r.along_m) : model.point_on_shank(q, r.along_m);
      const Eigen::Matrix2d j = thigh ? model.point_on_thigh_jacobian(q, r.along_m)
                                      : model.point_on_shank_jacobian(q, r.along_m);
      EXPECT_NEAR((st.attachment_m.col(i) - p).norm(), 0, 1e-12);
      const Eigen::Vector2d u = (r.anchor_m - p).normalized();
      EXPECT_NEAR((st.structure.col(i) - j.transpose() * u).norm(), 0, 1e-12);
    }
  }
}

TEST(Kinematics, NonFinitePostureGivesInvalidInputAndZeros) {
  const auto g = RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  rlc::RopeState<double, 6> st;
  st.structure.setConstant(5);
  EXPECT_EQ(rlc::evaluate_ropes(g, Eigen::Vector2d(std::nan(""), 0), st),
            rlc::RopeKinematicsStatus::kInvalidInput);
  EXPECT_TRUE(st.structure.isZero(0));
  EXPECT_TRUE(st.length_m.isZero(0));
  EXPECT_TRUE(rlc::structure_matrix(g, Eigen::Vector2d(0, INFINITY)).isZero(0));
}

TEST(Kinematics, ZeroLengthRopeGetsZeroColumnNotNaN) {
  // An unvalidated geometry whose anchor sits on the attachment at q = 0.
  auto g = RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  g.ropes[0].anchor_m << g.ropes[0].across_m, -g.ropes[0].along_m;
  rlc::RopeState<double, 6> st;
  EXPECT_EQ(rlc::evaluate_ropes(g, Eigen::Vector2d::Zero(), st),
            rlc::RopeKinematicsStatus::kZeroLength);
  EXPECT_TRUE(st.structure.allFinite());
  EXPECT_TRUE(st.structure.col(0).isZero(0));
  EXPECT_FALSE(st.structure.col(1).isZero(0));
}

}  // namespace
