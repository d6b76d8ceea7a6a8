// Random tension problems for the cable tests: structure matrices from the
// default geometry (random patients, postures in the gait range or the whole
// range of motion) or random matrices; torques spread over feasible and
// infeasible regions and near the boundary of the achievable torque polygon;
// common or random per-rope tension limits.
#pragma once

#include <rlc/cable/cable.hpp>
#include <rlc/core/math.hpp>

#include <Eigen/Core>

#include <random>

namespace rlc::test {

struct TensionProblem {
  Eigen::Matrix<double, 2, 6> a;
  Eigen::Vector2d tau_nm;
  Eigen::Matrix<double, 6, 1> min_n, max_n;
  int kind{0};  ///< 0 default patient, 1 random patient, 2 random matrix
};

class ProblemGenerator {
 public:
  explicit ProblemGenerator(unsigned seed) : rng_(seed) {}

  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }

  Eigen::Vector2d posture() {
    if (uniform(0, 1) < 0.6)  // gait range, with some slack
      return {deg_to_rad(uniform(-25, 20)), deg_to_rad(uniform(-2, 60))};
    return {deg_to_rad(uniform(-30, 120)), deg_to_rad(uniform(0, 120))};  // range of motion
  }

  TensionProblem next() {
    TensionProblem p;
    const double u = uniform(0, 1);
    if (u < 0.45) {
      p.kind = 0;
      p.a = structure_matrix(default_geometry_, posture());
    } else if (u < 0.8) {
      p.kind = 1;
      const double h = uniform(1.6, 1.9);
      const auto g = RopeGeometry<double>::default_for(0.245 * h, 0.246 * h, 0.530 * h);
      p.a = structure_matrix(g, posture());
    } else {
      p.kind = 2;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 6; ++j) p.a(i, j) = uniform(-0.7, 0.7);
    }
    if (uniform(0, 1) < 0.5) {
      p.min_n.setConstant(10);
      p.max_n.setConstant(400);
    } else {
      for (int i = 0; i < 6; ++i) {
        p.min_n[i] = uniform(0, 60);
        p.max_n[i] = p.min_n[i] + uniform(40, 450);
      }
    }
    const double t = uniform(0, 1);
    if (t < 0.6) {
      p.tau_nm << uniform(-130, 130), uniform(-60, 60);
    } else {
      // Near a vertex of the achievable polygon: T = T_m + s·(±h), s ≈ 1.
      const Eigen::Matrix<double, 6, 1> mid = (p.min_n + p.max_n) / 2,
                                        half = (p.max_n - p.min_n) / 2;
      Eigen::Matrix<double, 6, 1> tv;
      const double s = uniform(0.9, 1.1);
      for (int i = 0; i < 6; ++i) tv[i] = mid[i] + s * (uniform(0, 1) < 0.5 ? -1 : 1) * half[i];
      p.tau_nm = p.a * tv;
    }
    return p;
  }

 private:
  std::mt19937_64 rng_;
  RopeGeometry<double> default_geometry_ = RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
};

}  // namespace rlc::test
