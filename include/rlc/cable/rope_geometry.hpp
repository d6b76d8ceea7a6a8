// Planar rope geometry of one leg (paper Section 2, Table 1, Figure 4).
//
// Frame of the leg: sagittal plane, origin at the hip joint, x forward (towards
// the front posts), y up. Each rope runs from a fixed anchor a_i on a frame post
// to an attachment point on the thigh or the shank. The attachment is given in
// segment coordinates: `along_m` from the segment's proximal joint (hip for the
// thigh, knee for the shank) towards its distal end, and `across_m`
// perpendicular to the segment, positive towards the front of the leg (+x when
// the segment hangs vertically).
#pragma once

#include "rlc/core/validation.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <string>

namespace rlc {

/// Leg segment a rope is attached to. A thigh point moves with q_hip only; a
/// shank point with both joints (shank absolute angle q_hip − q_knee).
enum class LegSegment { kThigh, kShank };

/// One rope: anchor on the frame (hip frame, m) and attachment on a segment.
template <typename Scalar>
struct RopeAttachment {
  Eigen::Matrix<Scalar, 2, 1> anchor_m{Eigen::Matrix<Scalar, 2, 1>::Zero()};
  LegSegment segment{LegSegment::kThigh};
  Scalar along_m{0};   ///< from the proximal joint along the segment, in [0, length]
  Scalar across_m{0};  ///< perpendicular offset, positive forward
};

/// The robot frame of paper Table 1 (1600 × 1000 × 2350 mm), as seen from the
/// hip of the patient hanging at its centre. Only the sagittal dimensions matter.
template <typename Scalar>
struct FrameDimensions {
  Scalar length_m{Scalar(1.6)};  ///< front–rear (x); posts at x = ±length/2
  Scalar width_m{Scalar(1.0)};   ///< lateral, unused by the planar model
  Scalar height_m{Scalar(2.35)};
};

/// Rope geometry of one leg: `Ropes` ropes (6 on the robot: three from the
/// front drive units, three from the rear; four on the thigh, two on the shank).
template <typename Scalar, int Ropes = 6>
struct RopeGeometry {
  static_assert(Ropes >= 1, "RopeGeometry needs at least one rope");
  static constexpr int kRopes = Ropes;

  std::array<RopeAttachment<Scalar>, Ropes> ropes{};
  Scalar thigh_length_m{Scalar(0.429)};  ///< hip–knee
  Scalar shank_length_m{Scalar(0.431)};  ///< knee–ankle (shank + foot segment)
  /// Smallest rope length the geometry guarantees over every posture (m).
  Scalar min_rope_length_m{Scalar(0.01)};

  /// Default six-rope layout for a patient with the given thigh and shank
  /// lengths and hip height above the floor (m). Anchors on the frame posts at
  /// x = ±frame.length/2 (±0.8 m); attachments scale with the segments:
  ///
  ///   rope  post   segment  along       across      anchor height y
  ///   0     front  thigh    0.50 L_t    +0.16 L_t   −0.50 L_t           hip flexion
  ///   1     front  thigh    0.90 L_t    +0.12 L_t   −0.90 L_t           hip flexion
  ///   2     rear   thigh    0.50 L_t    −0.16 L_t   −0.50 L_t           hip extension
  ///   3     rear   thigh    0.90 L_t    −0.12 L_t   −0.90 L_t           hip extension
  ///   4     front  shank    0.80 L_s    +0.10 L_s   −L_t − 0.35 L_s     knee extension
  ///   5     rear   shank    0.80 L_s    −0.10 L_s   −L_t − 0.35 L_s     knee flexion
  ///
  /// Thigh ropes are horizontal in the neutral posture (largest hip moment arm);
  /// the shank anchors sit 0.45 L_s above their attachment so the shank ropes
  /// stay near perpendicular to the shank as the knee flexes in swing. Distal
  /// attachments give long moment arms; chosen by scanning attachment and
  /// anchor heights for the largest torque margin over the paper's gait
  /// (what the default patient gets: BENCHMARKS.md; tests/cable check it).
  /// Throws ConfigError for bad lengths or when an anchor would fall outside
  /// the frame (below the floor or above the top).
  static RopeGeometry default_for(Scalar thigh_length_m, Scalar shank_length_m, Scalar hip_height_m,
                                  FrameDimensions<Scalar> frame = {}) requires(Ropes == 6) {
    require_positive("rope_geometry.thigh_length_m", thigh_length_m);
    require_positive("rope_geometry.shank_length_m", shank_length_m);
    require_positive("rope_geometry.hip_height_m", hip_height_m);
    require_positive("rope_geometry.frame.length_m", frame.length_m);
    require_positive("rope_geometry.frame.height_m", frame.height_m);
    if (!(hip_height_m < frame.height_m))
      detail::throw_config_error("rope_geometry.hip_height_m", hip_height_m,
                                 "must be below the top of the frame");
    RopeGeometry g;
    g.thigh_length_m = thigh_length_m;
    g.shank_length_m = shank_length_m;
    const Scalar x_front = frame.length_m / Scalar(2);
    const Scalar lt = thigh_length_m;
    const Scalar ls = shank_length_m;
    auto rope = [](Scalar ax, Scalar ay, LegSegment seg, Scalar along, Scalar across) {
      RopeAttachment<Scalar> r;
      r.anchor_m << ax, ay;
      r.segment = seg;
      r.along_m = along;
      r.across_m = across;
      return r;
    };
    const Scalar t_up = Scalar(0.50) * lt, t_lo = Scalar(0.90) * lt;
    const Scalar s_at = Scalar(0.80) * ls, s_anchor_y = -lt - Scalar(0.35) * ls;
    g.ropes[0] = rope(x_front, -t_up, LegSegment::kThigh, t_up, Scalar(0.16) * lt);
    g.ropes[1] = rope(x_front, -t_lo, LegSegment::kThigh, t_lo, Scalar(0.12) * lt);
    g.ropes[2] = rope(-x_front, -t_up, LegSegment::kThigh, t_up, Scalar(-0.16) * lt);
    g.ropes[3] = rope(-x_front, -t_lo, LegSegment::kThigh, t_lo, Scalar(-0.12) * lt);
    g.ropes[4] = rope(x_front, s_anchor_y, LegSegment::kShank, s_at, Scalar(0.10) * ls);
    g.ropes[5] = rope(-x_front, s_anchor_y, LegSegment::kShank, s_at, Scalar(-0.10) * ls);
    for (int i = 0; i < Ropes; ++i) {
      const Scalar y = g.ropes[static_cast<std::size_t>(i)].anchor_m.y();
      if (!(y >= -hip_height_m && y <= frame.height_m - hip_height_m))
        detail::throw_config_error("rope_geometry.ropes[" + std::to_string(i) + "].anchor_m.y", y,
                                   "anchor outside the frame (floor to top) for this hip height");
    }
    g.validate();
    return g;
  }

  /// Distance from the hip joint that attachment i can reach in any posture.
  Scalar reach_m(int i) const noexcept {
    const auto& r = ropes[static_cast<std::size_t>(i)];
    const Scalar local = std::hypot(r.along_m, r.across_m);
    return r.segment == LegSegment::kThigh ? local : thigh_length_m + local;
  }

  /// Throws ConfigError naming the first bad field: non-finite values,
  /// non-positive segment lengths, attachment beyond its segment
  /// (along ∉ [0, length], |across| > length), or an anchor that the
  /// attachment point could reach (the anchor must lie farther from the hip
  /// than reach_m(i) + min_rope_length_m, so that l_i > 0 in every posture).
  void validate() const {
    require_positive("rope_geometry.thigh_length_m", thigh_length_m);
    require_positive("rope_geometry.shank_length_m", shank_length_m);
    require_positive("rope_geometry.min_rope_length_m", min_rope_length_m);
    for (int i = 0; i < Ropes; ++i) {
      const auto& r = ropes[static_cast<std::size_t>(i)];
      const std::string p = "rope_geometry.ropes[" + std::to_string(i) + "].";
      require_finite(p + "anchor_m.x", r.anchor_m.x());
      require_finite(p + "anchor_m.y", r.anchor_m.y());
      require_finite(p + "along_m", r.along_m);
      require_finite(p + "across_m", r.across_m);
      if (r.segment != LegSegment::kThigh && r.segment != LegSegment::kShank)
        detail::throw_config_error(p + "segment", static_cast<int>(r.segment),
                                   "must be kThigh or kShank");
      const Scalar len = r.segment == LegSegment::kThigh ? thigh_length_m : shank_length_m;
      if (!(r.along_m >= Scalar(0) && r.along_m <= len))
        detail::throw_config_error(p + "along_m", r.along_m,
                                   "attachment must lie on its segment, in [0, segment length]");
      if (!(std::abs(r.across_m) <= len))
        detail::throw_config_error(p + "across_m", r.across_m,
                                   "offset across the segment exceeds the segment length");
      const Scalar anchor_distance = r.anchor_m.norm();
      if (!(anchor_distance > reach_m(i) + min_rope_length_m))
        detail::throw_config_error(
            p + "anchor_m", anchor_distance,
            "anchor (distance from the hip) is within reach of its attachment point: the rope "
            "could have zero length");
    }
  }
};

}  // namespace rlc
