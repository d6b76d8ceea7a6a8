// Rope kinematics of the planar leg (paper eqs. 20–21 reduced to joint space,
// docs/design.md §4). q = [q_hip, q_knee] (rad), knee relative:
//
//   knee      = L_t (sin q_hip, −cos q_hip)
//   thigh pt  = along·e(q_hip) + across·n(q_hip)
//   shank pt  = knee + along·e(φ) + across·n(φ),   φ = q_hip − q_knee
//   e(a) = (sin a, −cos a) (down the segment), n(a) = (cos a, sin a) (forward)
//
//   l_i = ‖a_i − p_i‖,  u_i = (a_i − p_i)/l_i,  J_i = ∂p_i/∂q (2×2)
//   τ = A′(q) T,  column i of A′ = J_iᵀ u_i = −(∂l_i/∂q)ᵀ
//
// A rope on the shank produces torque at both joints. All functions are
// noexcept, fixed-size and allocation-free.
#pragma once

#include "rlc/cable/rope_geometry.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <string_view>
#include <type_traits>

namespace rlc {

enum class RopeKinematicsStatus : std::uint8_t {
  kOk = 0,
  kInvalidInput,  ///< non-finite posture: outputs zeroed
  kZeroLength,    ///< some rope has (numerically) zero length: its u_i and column are zero
};

[[nodiscard]] constexpr std::string_view to_string(RopeKinematicsStatus s) noexcept {
  switch (s) {
    case RopeKinematicsStatus::kOk:
      return "ok";
    case RopeKinematicsStatus::kInvalidInput:
      return "invalid_input";
    case RopeKinematicsStatus::kZeroLength:
      return "zero_length";
  }
  return "unknown";
}

/// Everything about the ropes at one posture.
template <typename Scalar, int Ropes = 6>
struct RopeState {
  Eigen::Matrix<Scalar, 2, Ropes> attachment_m;     ///< p_i(q), hip frame
  Eigen::Matrix<Scalar, Ropes, 1> length_m;         ///< l_i
  Eigen::Matrix<Scalar, 2, Ropes> unit;             ///< u_i, from p_i towards a_i
  Eigen::Matrix<Scalar, Ropes, 2> length_jacobian;  ///< ∂l/∂q (m/rad)
  Eigen::Matrix<Scalar, 2, Ropes> structure;        ///< A′ (N·m per N = m)
  RopeKinematicsStatus status{RopeKinematicsStatus::kOk};
};

namespace detail {

/// p_i(q) and J_i = ∂p_i/∂q for one rope.
template <typename Scalar>
void rope_attachment(const RopeAttachment<Scalar>& r, Scalar thigh_length_m, Scalar q_hip,
                     Scalar q_knee, Eigen::Matrix<Scalar, 2, 1>& p,
                     Eigen::Matrix<Scalar, 2, 2>& jac) noexcept {
  using std::cos;
  using std::sin;
  if (r.segment == LegSegment::kThigh) {
    const Scalar s = sin(q_hip), c = cos(q_hip);
    p << r.along_m * s + r.across_m * c, -r.along_m * c + r.across_m * s;
    // ∂p/∂q_hip = perp(p) = (−p_y, p_x); thigh points ignore the knee.
    jac << -p.y(), Scalar(0), p.x(), Scalar(0);
  } else {
    const Scalar s1 = sin(q_hip), c1 = cos(q_hip);
    const Scalar phi = q_hip - q_knee;
    const Scalar s = sin(phi), c = cos(phi);
    const Scalar wx = r.along_m * s + r.across_m * c;  // shank offset from the knee
    const Scalar wy = -r.along_m * c + r.across_m * s;
    p << thigh_length_m * s1 + wx, -thigh_length_m * c1 + wy;
    // ∂p/∂q_hip = perp(p) (whole leg rotates), ∂p/∂q_knee = −perp(w).
    jac << -p.y(), wy, p.x(), -wx;
  }
}

}  // namespace detail

/// Attachment points p_i(q) (columns, m).
template <typename Scalar, int Ropes>
Eigen::Matrix<Scalar, 2, Ropes> rope_attachment_points(
    const RopeGeometry<Scalar, Ropes>& g,
    const std::type_identity_t<Eigen::Matrix<Scalar, 2, 1>>& q_rad) noexcept {
  Eigen::Matrix<Scalar, 2, Ropes> out;
  Eigen::Matrix<Scalar, 2, 1> p;
  Eigen::Matrix<Scalar, 2, 2> jac;
  for (int i = 0; i < Ropes; ++i) {
    detail::rope_attachment(g.ropes[static_cast<std::size_t>(i)], g.thigh_length_m, q_rad[0],
                            q_rad[1], p, jac);
    out.col(i) = p;
  }
  return out;
}

/// Rope lengths l_i(q) = ‖a_i − p_i(q)‖ (m).
template <typename Scalar, int Ropes>
Eigen::Matrix<Scalar, Ropes, 1> rope_lengths(
    const RopeGeometry<Scalar, Ropes>& g,
    const std::type_identity_t<Eigen::Matrix<Scalar, 2, 1>>& q_rad) noexcept {
  const auto p = rope_attachment_points(g, q_rad);
  Eigen::Matrix<Scalar, Ropes, 1> l;
  for (int i = 0; i < Ropes; ++i)
    l[i] = (g.ropes[static_cast<std::size_t>(i)].anchor_m - p.col(i)).norm();
  return l;
}

/// Full rope state at posture q: p_i, l_i, u_i, ∂l/∂q and A′ (eq. 21 in joint
/// space). Non-finite q → kInvalidInput with every output zero. A rope shorter
/// than 1e3·eps·(|a_i|+|p_i|) gets u_i = 0 and a zero column (kZeroLength);
/// a validated geometry never reaches that.
template <typename Scalar, int Ropes>
RopeKinematicsStatus evaluate_ropes(const RopeGeometry<Scalar, Ropes>& g,
                                    const std::type_identity_t<Eigen::Matrix<Scalar, 2, 1>>& q_rad,
                                    RopeState<Scalar, Ropes>& out) noexcept {
  if (!q_rad.allFinite()) {
    out.attachment_m.setZero();
    out.length_m.setZero();
    out.unit.setZero();
    out.length_jacobian.setZero();
    out.structure.setZero();
    return out.status = RopeKinematicsStatus::kInvalidInput;
  }
  RopeKinematicsStatus status = RopeKinematicsStatus::kOk;
  Eigen::Matrix<Scalar, 2, 1> p;
  Eigen::Matrix<Scalar, 2, 2> jac;
  for (int i = 0; i < Ropes; ++i) {
    const auto& r = g.ropes[static_cast<std::size_t>(i)];
    detail::rope_attachment(r, g.thigh_length_m, q_rad[0], q_rad[1], p, jac);
    const Eigen::Matrix<Scalar, 2, 1> d = r.anchor_m - p;
    const Scalar l = d.norm();
    out.attachment_m.col(i) = p;
    out.length_m[i] = l;
    const Scalar tiny = Scalar(1000) * Eigen::NumTraits<Scalar>::epsilon() *
                        (r.anchor_m.norm() + p.norm() + Scalar(1));
    if (!(l > tiny)) {
      out.unit.col(i).setZero();
      out.length_jacobian.row(i).setZero();
      out.structure.col(i).setZero();
      status = RopeKinematicsStatus::kZeroLength;
      continue;
    }
    const Eigen::Matrix<Scalar, 2, 1> u = d / l;
    out.unit.col(i) = u;
    const Eigen::Matrix<Scalar, 2, 1> col = jac.transpose() * u;  // J_iᵀ u_i
    out.structure.col(i) = col;
    out.length_jacobian.row(i) = -col.transpose();
  }
  return out.status = status;
}

/// A′(q) only (2×Ropes), τ = A′ T — the real-time call. Non-finite q gives a
/// zero matrix; a zero-length rope a zero column (as evaluate_ropes).
template <typename Scalar, int Ropes>
Eigen::Matrix<Scalar, 2, Ropes> structure_matrix(
    const RopeGeometry<Scalar, Ropes>& g,
    const std::type_identity_t<Eigen::Matrix<Scalar, 2, 1>>& q_rad) noexcept {
  Eigen::Matrix<Scalar, 2, Ropes> a = Eigen::Matrix<Scalar, 2, Ropes>::Zero();
  if (!q_rad.allFinite()) return a;
  Eigen::Matrix<Scalar, 2, 1> p;
  Eigen::Matrix<Scalar, 2, 2> jac;
  for (int i = 0; i < Ropes; ++i) {
    const auto& r = g.ropes[static_cast<std::size_t>(i)];
    detail::rope_attachment(r, g.thigh_length_m, q_rad[0], q_rad[1], p, jac);
    const Eigen::Matrix<Scalar, 2, 1> d = r.anchor_m - p;
    const Scalar l = d.norm();
    const Scalar tiny = Scalar(1000) * Eigen::NumTraits<Scalar>::epsilon() *
                        (r.anchor_m.norm() + p.norm() + Scalar(1));
    if (l > tiny) a.col(i) = jac.transpose() * (d / l);
  }
  return a;
}

}  // namespace rlc
