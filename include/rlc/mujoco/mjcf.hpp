// MJCF (MuJoCo XML) model of rlc's planar leg and its ropes, for validating
// the leg model (eq. 3) and the rope structure matrix A′ (eqs. 20–21) against
// MuJoCo and for running controllers on a MuJoCo plant. Pure text generation:
// this header does not need MuJoCo.
//
// Convention mapping (rlc → MuJoCo world frame):
//   rlc planar (x forward, y up), hip at the origin  →  MuJoCo (x, z); MuJoCo y
//   is lateral (right-handed: points to the patient's left). Gravity −z.
//   hip joint:  hinge about (0, −1, 0) through the origin, qpos = q_hip
//               (a positive rotation about −y swings the thigh from −z to +x:
//               thigh forward, as rlc's knee = L1 (sin q_hip, −cos q_hip));
//   knee joint: hinge about (0, +1, 0) at the knee, qpos = q_knee (relative),
//               so the shank's absolute angle about −y is q_hip − q_knee.
//   A segment point (along, across) in rlc (along the segment from its proximal
//   joint, across positive forward) sits at (across, 0, −along) in its body.
// Inertials: mass, COM at (0, 0, −com), principal inertia (I, I, ε·I) about the
// COM — only the lateral component I_yy = I_com enters the planar dynamics; I_xx
// = I_com (not ε) keeps MuJoCo's triangle inequality A + B ≥ C.
// Validation model: no joint damping, stiffness, armature or limits (rlc's E and
// V are applied as joint forces), no contacts, RK4, dense Jacobians.
// Ropes: world site anchor_i at (a_x, 0, a_y), site attach_i on the thigh or
// shank, spatial tendon rope_i from anchor_i to attach_i (ten_length = l_i,
// ten_J = ∂l/∂q), motor drive_i on rope_i with gear −1 and ctrlrange [0, T_max]:
// ctrl = tension T_i ≥ 0, joint force −ten_Jᵀ T = A′T (a pull shortens the rope).
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/model/leg_parameters.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <type_traits>

namespace rlc {

/// Options of make_leg_mjcf.
template <int Ropes = 6>
struct LegMjcfOptions {
  std::string model_name{"rlc_leg"};
  double timestep_s{0.001};
  /// MuJoCo integrator name: "RK4" (default), "Euler" or "implicit".
  std::string integrator{"RK4"};
  /// ctrlrange upper bound per rope (N); the lower bound is 0 (ropes only pull).
  Eigen::Matrix<double, Ropes, 1> tension_max_n{Eigen::Matrix<double, Ropes, 1>::Constant(400)};
  /// I_zz = minor_inertia_fraction · I_com (about the segment axis; unused).
  double minor_inertia_fraction{1e-3};
  /// Massless capsules for viewing (contype = conaffinity = 0).
  bool visual_geoms{true};

  /// Throws ConfigError naming the field.
  void validate() const {
    require_positive("mjcf.timestep_s", timestep_s);
    if (integrator != "RK4" && integrator != "Euler" && integrator != "implicit")
      detail::throw_config_error("mjcf.integrator", integrator,
                                 "must be \"RK4\", \"Euler\" or \"implicit\"");
    require_each("mjcf.tension_max_n", tension_max_n,
                 [](const std::string& f, double v) { require_positive(f, v); });
    require_in_range("mjcf.minor_inertia_fraction", minor_inertia_fraction, 1e-9, 1.0);
    for (char c : model_name)
      if (c == '"' || c == '<' || c == '>' || c == '&')
        detail::throw_config_error("mjcf.model_name", model_name, "must not contain \"<>&");
  }
};

namespace detail {

/// 17 significant digits: reads back as the same double.
inline std::string mjcf_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

inline std::string mjcf_vec3(double x, double y, double z) {
  return mjcf_number(x) + " " + mjcf_number(y) + " " + mjcf_number(z);
}

inline std::string mjcf_segment(const SegmentParameters<double>& s, double minor_fraction) {
  const double i = s.inertia_com_kgm2;
  return "<inertial pos=\"" + mjcf_vec3(0, 0, -s.com_m) + "\" mass=\"" + mjcf_number(s.mass_kg) +
         "\" diaginertia=\"" + mjcf_vec3(i, i, minor_fraction * i) + "\"/>\n";
}

}  // namespace detail

/// MJCF text of the leg (and, when `ropes` is given, its ropes, tendons and
/// drives); see the file comment for frames and names. Bodies "thigh",
/// "shank"; joints "hip", "knee"; sites "knee_site", "ankle_site"; rope i:
/// sites "anchor_i", "attach_i", tendon "rope_i", actuator "drive_i".
/// Throws ConfigError for invalid parameters (validated as by LegModel; MuJoCo
/// also needs I_com > 0), an invalid geometry, or segment lengths that differ
/// from the geometry's by more than 1e-9 m.
template <int Ropes>
std::string make_leg_mjcf(const LegParameters<double>& leg,
                          const RopeGeometry<double, Ropes>* ropes,
                          const std::type_identity_t<LegMjcfOptions<Ropes>>& options = {}) {
  using detail::mjcf_number;
  using detail::mjcf_vec3;
  leg.validate();
  options.validate();
  require_positive("thigh.inertia_com_kgm2", leg.thigh.inertia_com_kgm2);
  require_positive("shank.inertia_com_kgm2", leg.shank.inertia_com_kgm2);
  if (ropes) {
    ropes->validate();
    const auto same = [](const char* field, double a, double b) {
      if (!(std::abs(a - b) <= 1e-9))
        detail::throw_config_error(field, a, "differs from the leg parameters' segment length");
    };
    same("rope_geometry.thigh_length_m", ropes->thigh_length_m, leg.thigh.length_m);
    same("rope_geometry.shank_length_m", ropes->shank_length_m, leg.shank.length_m);
  }
  const double l1 = leg.thigh.length_m, l2 = leg.shank.length_m;
  const double radius = 0.04;
  const auto site = [&](const std::string& name, double x, double z) {
    return "<site name=\"" + name + "\" pos=\"" + mjcf_vec3(x, 0, z) + "\" size=\"0.01\"/>\n";
  };
  const auto capsule = [&](double length) -> std::string {
    if (!options.visual_geoms) return {};
    return "<geom type=\"capsule\" fromto=\"" + mjcf_vec3(0, 0, 0) + " " +
           mjcf_vec3(0, 0, -length) + "\" size=\"" + mjcf_number(radius) +
           "\" mass=\"0\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n";
  };
  const auto attachments = [&](LegSegment seg) {
    std::string out;
    if (!ropes) return out;
    for (int i = 0; i < Ropes; ++i) {
      const auto& r = ropes->ropes[static_cast<std::size_t>(i)];
      if (r.segment == seg) out += site("attach_" + std::to_string(i), r.across_m, -r.along_m);
    }
    return out;
  };

  std::string x;
  x.reserve(8192);
  x += "<mujoco model=\"" + options.model_name + "\">\n";
  x += "<compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  x += "<option timestep=\"" + mjcf_number(options.timestep_s) + "\" integrator=\"" +
       options.integrator + "\" gravity=\"" + mjcf_vec3(0, 0, -leg.gravity_m_s2) +
       "\" jacobian=\"dense\">\n<flag contact=\"disable\"/>\n</option>\n";
  x += "<worldbody>\n";
  if (ropes)
    for (int i = 0; i < Ropes; ++i) {
      const auto& a = ropes->ropes[static_cast<std::size_t>(i)].anchor_m;
      x += site("anchor_" + std::to_string(i), a.x(), a.y());
    }
  x += "<body name=\"thigh\" pos=\"0 0 0\">\n";
  x += "<joint name=\"hip\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 -1 0\" limited=\"false\" "
       "damping=\"0\" stiffness=\"0\" armature=\"0\" frictionloss=\"0\"/>\n";
  x += detail::mjcf_segment(leg.thigh, options.minor_inertia_fraction);
  x += capsule(l1);
  x += attachments(LegSegment::kThigh);
  x += "<body name=\"shank\" pos=\"" + mjcf_vec3(0, 0, -l1) + "\">\n";
  x += "<joint name=\"knee\" type=\"hinge\" pos=\"0 0 0\" axis=\"0 1 0\" limited=\"false\" "
       "damping=\"0\" stiffness=\"0\" armature=\"0\" frictionloss=\"0\"/>\n";
  x += detail::mjcf_segment(leg.shank, options.minor_inertia_fraction);
  x += capsule(l2);
  x += site("knee_site", 0, 0);
  x += site("ankle_site", 0, -l2);
  x += attachments(LegSegment::kShank);
  x += "</body>\n</body>\n</worldbody>\n";
  if (ropes) {
    x += "<tendon>\n";
    for (int i = 0; i < Ropes; ++i) {
      const std::string n = std::to_string(i);
      x += "<spatial name=\"rope_" + n + "\" width=\"0.004\"><site site=\"anchor_" + n +
           "\"/><site site=\"attach_" + n + "\"/></spatial>\n";
    }
    x += "</tendon>\n<actuator>\n";
    for (int i = 0; i < Ropes; ++i) {
      const std::string n = std::to_string(i);
      x += "<motor name=\"drive_" + n + "\" tendon=\"rope_" + n +
           "\" gear=\"-1\" ctrllimited=\"true\" ctrlrange=\"0 " +
           mjcf_number(options.tension_max_n[i]) + "\"/>\n";
    }
    x += "</actuator>\n";
  }
  x += "</mujoco>\n";
  return x;
}

/// The leg alone (no sites, tendons or drives for ropes).
template <int Ropes = 6>
std::string make_leg_mjcf(const LegParameters<double>& leg, std::nullptr_t = nullptr,
                          const LegMjcfOptions<Ropes>& options = {}) {
  return make_leg_mjcf<Ropes>(leg, static_cast<const RopeGeometry<double, Ropes>*>(nullptr),
                              options);
}

}  // namespace rlc
