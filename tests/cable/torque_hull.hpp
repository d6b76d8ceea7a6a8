// Oracle of the torque polygon, independent of the solver's zonotope code:
// the convex hull of the 2^R corner torques A′T (T_i ∈ {T_min,i, T_max,i}), by
// Andrew's monotone chain. Shared by tests/cable/test_grid.cpp and the
// near-edge benchmark grid (benchmarks/bm_cable.cpp).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace rlc::test {

/// z of (a − o) × (b − o): > 0 when o → a → b turns counter-clockwise.
inline double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

/// Convex hull (counter-clockwise, collinear points dropped) of the corner torques.
template <int Ropes>
std::vector<Eigen::Vector2d> torque_hull(const Eigen::Matrix<double, 2, Ropes>& a,
                                         const Eigen::Matrix<double, Ropes, 1>& lo,
                                         const Eigen::Matrix<double, Ropes, 1>& hi) {
  using V2 = Eigen::Vector2d;
  std::vector<V2> pts;
  for (int code = 0; code < (1 << Ropes); ++code) {
    Eigen::Matrix<double, Ropes, 1> t;
    for (int i = 0; i < Ropes; ++i) t[i] = (code >> i) & 1 ? hi[i] : lo[i];
    pts.push_back(a * t);
  }
  std::sort(pts.begin(), pts.end(), [](const V2& p, const V2& q) {
    return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
  });
  std::vector<V2> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k > 1 ? k - 1 : k);
  return h;
}

}  // namespace rlc::test
