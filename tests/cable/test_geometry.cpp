// Rope geometry: the default layout and the validation of bad geometry.
#include <rlc/cable/cable.hpp>

#include <gtest/gtest.h>

#include <string>

namespace {

using rlc::ConfigError;
using rlc::LegSegment;
using rlc::RopeGeometry;

template <typename T>
class GeometryTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(GeometryTyped, Scalars);

// Paper Section 2: three ropes from the front posts, three from the rear; four
// on the thigh, two on the shank; anchors on the 1600 × 2350 mm frame.
TYPED_TEST(GeometryTyped, DefaultLayoutMatchesThePaper) {
  using S = TypeParam;
  const S hip_height = S(0.530) * S(1.75);
  const auto g = RopeGeometry<S>::default_for(S(0.429), S(0.431), hip_height);
  int front = 0, rear = 0, thigh = 0, shank = 0, front_thigh = 0, front_shank = 0;
  for (const auto& r : g.ropes) {
    const bool is_front = r.anchor_m.x() > 0;
    EXPECT_NEAR(std::abs(r.anchor_m.x()), S(0.8), S(1e-6));
    EXPECT_GE(r.anchor_m.y(), -hip_height);           // above the floor
    EXPECT_LE(r.anchor_m.y(), S(2.35) - hip_height);  // below the top of the frame
    front += is_front;
    rear += !is_front;
    thigh += r.segment == LegSegment::kThigh;
    shank += r.segment == LegSegment::kShank;
    front_thigh += is_front && r.segment == LegSegment::kThigh;
    front_shank += is_front && r.segment == LegSegment::kShank;
    // Front ropes sit on the front of the leg, rear ropes on the back.
    EXPECT_EQ(r.across_m > 0, is_front);
  }
  EXPECT_EQ(front, 3);
  EXPECT_EQ(rear, 3);
  EXPECT_EQ(thigh, 4);
  EXPECT_EQ(shank, 2);
  EXPECT_EQ(front_thigh, 2);  // two flexors and two extensors at the hip
  EXPECT_EQ(front_shank, 1);  // one extensor and one flexor at the knee
}

TYPED_TEST(GeometryTyped, DefaultScalesWithSegmentLengths) {
  using S = TypeParam;
  const auto a = RopeGeometry<S>::default_for(S(0.40), S(0.41), S(0.85));
  const auto b = RopeGeometry<S>::default_for(S(0.46), S(0.47), S(0.99));
  for (std::size_t i = 0; i < a.ropes.size(); ++i) {
    const S la = a.ropes[i].segment == LegSegment::kThigh ? a.thigh_length_m : a.shank_length_m;
    const S lb = b.ropes[i].segment == LegSegment::kThigh ? b.thigh_length_m : b.shank_length_m;
    EXPECT_NEAR(a.ropes[i].along_m / la, b.ropes[i].along_m / lb, S(1e-5)) << i;
    EXPECT_NEAR(a.ropes[i].across_m / la, b.ropes[i].across_m / lb, S(1e-5)) << i;
    EXPECT_LE(a.ropes[i].along_m, la);
    EXPECT_GE(a.ropes[i].along_m, S(0));
  }
}

template <typename F>
std::string config_error_message(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Geometry, ValidationNamesTheBadField) {
  const auto good = RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  EXPECT_NO_THROW(good.validate());

  auto g = good;
  g.ropes[2].anchor_m.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(config_error_message([&] { g.validate(); }).find("ropes[2].anchor_m.x"),
            std::string::npos);

  g = good;
  g.ropes[1].along_m = g.thigh_length_m + 0.01;  // beyond the knee
  EXPECT_NE(config_error_message([&] { g.validate(); }).find("ropes[1].along_m"),
            std::string::npos);

  g = good;
  g.ropes[4].along_m = -0.01;  // above the knee on the shank
  EXPECT_NE(config_error_message([&] { g.validate(); }).find("ropes[4].along_m"),
            std::string::npos);

  g = good;
  g.ropes[5].across_m = std::numeric_limits<double>::infinity();
  EXPECT_NE(config_error_message([&] { g.validate(); }).find("ropes[5].across_m"),
            std::string::npos);

  g = good;  // anchor exactly at the neutral attachment point
  g.ropes[0].anchor_m << g.ropes[0].across_m, -g.ropes[0].along_m;
  EXPECT_NE(config_error_message([&] { g.validate(); }).find("ropes[0].anchor_m"),
            std::string::npos);

  g = good;  // anchor the shank point can reach in some posture
  g.ropes[4].anchor_m << 0.0, -0.5;
  EXPECT_NE(config_error_message([&] { g.validate(); }).find("ropes[4].anchor_m"),
            std::string::npos);

  g = good;
  g.thigh_length_m = 0;
  EXPECT_NE(config_error_message([&] { g.validate(); }).find("thigh_length_m"), std::string::npos);

  EXPECT_THROW(RopeGeometry<double>::default_for(-0.4, 0.43, 0.93), ConfigError);
  EXPECT_THROW(RopeGeometry<double>::default_for(0.4, 0.43, 2.5), ConfigError);  // above frame
  EXPECT_NE(config_error_message([] {
              RopeGeometry<double>::default_for(0.43, 0.43, 0.5);
            }).find("anchor_m.y"),
            std::string::npos);  // shank anchors would be below the floor
}

TEST(Geometry, TensionLimitsValidation) {
  EXPECT_NO_THROW(rlc::TensionLimits<double>::common(10, 400));
  EXPECT_THROW(rlc::TensionLimits<double>::common(-1, 400), ConfigError);
  EXPECT_NO_THROW(rlc::TensionLimits<double>::common(50, 50));  // pinned ropes
  EXPECT_THROW(rlc::TensionLimits<double>::common(50, 49), ConfigError);
  EXPECT_THROW(rlc::TensionLimits<double>::common(10, std::numeric_limits<double>::infinity()),
               ConfigError);
  rlc::TensionLimits<double> l;
  l.max_n[3] = 5;  // below min_n[3] = 10
  EXPECT_NE(config_error_message([&] { l.validate(); }).find("max_n[3]"), std::string::npos);
  EXPECT_THROW(rlc::BoundedTensionSolver<double>{l}, ConfigError);
  rlc::BoundedTensionSolver<double>::Options o;
  o.rank_tolerance = 2;
  EXPECT_THROW((rlc::BoundedTensionSolver<double>{rlc::TensionLimits<double>{}, o}), ConfigError);
  // A reference tension outside its rope's bounds names the rope.
  rlc::TensionLimits<double> r;
  r.reference_n = Eigen::Matrix<double, 6, 1>::Constant(50);
  EXPECT_NO_THROW(r.validate());
  (*r.reference_n)[4] = 401;
  EXPECT_NE(config_error_message([&] { r.validate(); }).find("reference_n[4]"), std::string::npos);
  EXPECT_THROW(rlc::ClosedFormTensionSolver<double>{r}, ConfigError);
  (*r.reference_n)[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(r.validate(), ConfigError);
}

}  // namespace
