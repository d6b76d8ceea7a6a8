// Scenario files, part 3 of 3 (use rlc/scenario/toml.hpp): writing —
// to_toml, every value explicit and each double in its shortest bit-exact form.
#pragma once

#include "rlc/scenario/scenario.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

static_assert(TOML_EXCEPTIONS, "rlc/scenario/toml.hpp needs toml++ built with exceptions");

namespace rlc {

namespace detail::scenario_toml {

// ---------------------------------------------------------------- writing

/// Shortest decimal that reads back to exactly `v`, always TOML float syntax.
inline std::string toml_float(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

inline std::string toml_string(std::string_view text) {
  std::string s = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        s += "\\\"";
        break;
      case '\\':
        s += "\\\\";
        break;
      case '\n':
        s += "\\n";
        break;
      case '\t':
        s += "\\t";
        break;
      case '\r':
        s += "\\r";
        break;
      default:
        if (c < 0x20 || c == 0x7F) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", c);
          s += buf;
        } else {
          s += ch;
        }
    }
  }
  return s + "\"";
}

template <typename Derived>
std::string toml_array(const Eigen::DenseBase<Derived>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s.append(i ? ", " : "").append(toml_float(v(i)));
  return s + "]";
}

inline std::string toml_array(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s.append(i ? ", " : "").append(toml_float(v[i]));
  return s + "]";
}

template <std::size_t N>
std::string toml_array(const std::array<double, N>& v) {
  return toml_array(std::vector<double>(v.begin(), v.end()));
}

template <typename Derived>
std::string toml_rows(const Eigen::DenseBase<Derived>& m) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < m.rows(); ++i) s.append(i ? ", " : "").append(toml_array(m.row(i)));
  return s + "]";
}

/// Builds the text: "key = value  # comment" lines under "[table]" headers.
class Writer {
 public:
  void comment(std::string_view text) { out_.append("# ").append(text).append("\n"); }
  void table(std::string_view name, std::string_view note = {}) {
    out_.append("\n[").append(name).append("]");
    if (!note.empty()) out_.append("  # ").append(note);
    out_.append("\n");
  }
  void array_table(std::string_view name, std::string_view note = {}) {
    out_.append("\n[[").append(name).append("]]");
    if (!note.empty()) out_.append("  # ").append(note);
    out_.append("\n");
  }
  void key(std::string_view name, const std::string& value, std::string_view note = {}) {
    std::string line = std::string(name) + " = " + value;
    if (!note.empty()) {
      if (line.size() < 40) line.resize(40, ' ');
      line.append("  # ").append(note);
    }
    out_.append(line).append("\n");
  }
  std::string str() && { return std::move(out_); }

 private:
  std::string out_;
};

}  // namespace detail::scenario_toml

/// The scenario as TOML text, every value explicit (the resolved scenario),
/// doubles bit-exact. Throws ConfigError (scenario key path) if `s` is invalid.
inline std::string to_toml(const Scenario& s) {
  using namespace detail::scenario_toml;
  s.validate();
  Writer w;
  w.comment("rlc scenario (TOML). Units are SI and named in the keys; joint order [hip, knee].");
  w.comment("Keys left out take the built-in default; see include/rlc/scenario/toml.hpp.");
  w.key("format_version", std::to_string(kScenarioFormatVersion));
  w.key("description", toml_string(s.description));

  const auto& p = s.patient;
  w.table("patient", "segments from Winter's table (docs/anthropometry.md)");
  w.key("height_m", toml_float(p.height_m), "body height, 1.0-2.5 m");
  w.key("mass_kg", toml_float(p.mass_kg), "body mass, 20-200 kg");
  w.key("gravity_m_s2", toml_float(p.gravity_m_s2));
  w.key("stiffness_nm_rad", toml_array(p.stiffness_nm_rad), "passive stiffness E (eq. 3)");
  w.key("neutral_angle_rad", toml_array(p.neutral_angle_rad), "rest angle of the stiffness");
  w.key("damping_nms_rad", toml_array(p.damping_nms_rad), "viscous damping V (eq. 3)");
  for (const auto& [name, seg] :
       {std::pair{"patient.thigh", &p.thigh}, std::pair{"patient.shank", &p.shank}}) {
    if (!seg->any()) continue;
    w.table(name, "overrides of Winter's table");
    if (seg->mass_kg) w.key("mass_kg", toml_float(*seg->mass_kg));
    if (seg->length_m) w.key("length_m", toml_float(*seg->length_m));
    if (seg->com_m) w.key("com_m", toml_float(*seg->com_m), "from the proximal joint");
    if (seg->inertia_com_kgm2)
      w.key("inertia_com_kgm2", toml_float(*seg->inertia_com_kgm2), "about the COM");
  }
  for (const auto& [name, side] :
       {std::pair{"patient.left", &p.left}, std::pair{"patient.right", &p.right}}) {
    if (!side->has_value()) continue;
    const LegSideScenario& o = **side;
    w.table(name, "this leg of a bilateral patient; keys left out: [patient]'s");
    if (o.height_m) w.key("height_m", toml_float(*o.height_m));
    if (o.mass_kg) w.key("mass_kg", toml_float(*o.mass_kg));
    if (o.stiffness_nm_rad) w.key("stiffness_nm_rad", toml_array(*o.stiffness_nm_rad));
    if (o.damping_nms_rad) w.key("damping_nms_rad", toml_array(*o.damping_nms_rad));
    w.key("disturbance_scale", toml_float(o.disturbance_scale), "x D(phase) on this leg");
  }
  const auto& e = p.end_of_range;
  w.table("patient.end_of_range", "exponential end-of-range moments (Riener & Edrich 1999)");
  w.key("enabled", e.enabled ? "true" : "false");
  w.key("lower_angle_rad", toml_array(e.lower_angle_rad));
  w.key("upper_angle_rad", toml_array(e.upper_angle_rad));
  w.key("lower_gain_nm", toml_array(e.lower_gain_nm));
  w.key("upper_gain_nm", toml_array(e.upper_gain_nm));
  w.key("lower_rate_per_rad", toml_array(e.lower_rate_per_rad));
  w.key("upper_rate_per_rad", toml_array(e.upper_rate_per_rad));

  const auto& t = s.trajectory;
  w.table("trajectory", "desired gait, paper eqs. (1)-(2)");
  w.key("preset", t.source == TrajectorySource::kPaper ? "\"paper\"" : "\"custom\"",
        "paper | custom");
  w.key("omega_rad_s", toml_float(t.omega_rad_s), "fundamental frequency");
  w.key("speed_factor", toml_float(t.speed_factor), "x nominal, (0, loop.max_speed_factor]");
  if (t.source == TrajectorySource::kCoefficients) {
    for (const auto& [name, f] :
         {std::pair{"trajectory.hip", &t.hip_deg}, std::pair{"trajectory.knee", &t.knee_deg}}) {
      w.table(name, "theta = a0 + sum a_n cos(n w t) + b_n sin(n w t), degrees");
      w.key("a0_deg", toml_float(f->a0));
      w.key("a_deg", toml_array(f->a));
      w.key("b_deg", toml_array(f->b));
    }
  }

  const auto& c = s.controller;
  const auto& g = c.rlc;
  w.table("controller");
  w.key("type", "\"" + c.type + "\"", "rlc | pd | computed_torque (scenario/controllers.hpp)");
  w.table("controller.rlc", "eq. (19); every field explicit");
  w.key("lambda", toml_array(g.lambda), "Lambda, 1/s");
  w.key("kp", toml_array(g.kp), "K_p, N m/rad");
  w.key("ks", toml_array(g.ks), "K_s, N m s/rad");
  w.key("basis_size", std::to_string(g.basis_size), "N hat functions (eqs. 13-17)");
  w.key("theta", toml_float(g.theta), "Theta_j (eq. 18)");
  w.key("theta_per_function", toml_array(g.theta_per_function), "empty: theta for every j");
  w.key("k_max_nm", toml_array(g.k_max_nm), "|k_j| bound, N m (inf: none)");
  w.key("smoothing_per_cycle", toml_float(g.smoothing_per_cycle), "Q-filter on k, 0-1 (0: paper)");
  w.key("psi", toml_float(g.psi), "psi (eq. 12)");
  w.key("l_max", toml_array(g.l_max), "L bound (inf: none)");
  w.key("l_initial", toml_array(g.l_initial), "L(0)");
  w.key("dead_zone_rad_s", toml_float(g.dead_zone_rad_s), "on |e_s| in eq. 12 (0: paper)");
  w.key("robust", g.robust == RobustTerm::kSign ? "\"sgn\"" : "\"boundary_layer\"",
        "sgn | boundary_layer");
  w.key("boundary_layer_rad_s", toml_float(g.boundary_layer_rad_s), "epsilon of sat(e_s/epsilon)");
  w.key("guidance", toml_float(g.guidance), "in [0, 1]");
  w.key("tau_max_nm", toml_array(g.tau_max_nm), "torque limit, N m (inf: none)");
  w.key("max_dt_s", toml_float(g.max_dt_s), "longest accepted control period");
  w.key("freeze_learning_on_saturation", g.freeze_learning_on_saturation ? "true" : "false");
  w.key("learning_lead_s", toml_float(g.learning_lead_s), "D-hat read this far ahead (0: paper)");
  w.table("controller.pd", "tau = -Kp e_f - Kd de_f");
  if (c.pd_source == PdGainSource::kMatched) {
    w.key("gains", "\"matched\"", "matched (same linear feedback as the RLC) | explicit");
  } else {
    w.key("gains", "\"explicit\"", "matched (same linear feedback as the RLC) | explicit");
    w.key("kp", toml_array(c.pd.kp), "N m/rad");
    w.key("kd", toml_array(c.pd.kd), "N m s/rad");
    w.key("tau_max_nm", toml_array(c.pd.tau_max_nm));
    w.key("max_dt_s", toml_float(c.pd.max_dt_s));
  }

  const auto& d = s.disturbance;
  w.table("disturbance", "periodic D(phase) of eq. (3), N m");
  w.key("type",
        d.type == DisturbanceType::kNone   ? "\"none\""
        : d.type == DisturbanceType::kStep ? "\"step\""
                                           : "\"smooth\"",
        "none | step | smooth");
  if (d.type == DisturbanceType::kStep) {
    w.table("disturbance.step", "amplitude while phase is in [start, start + duty)");
    w.key("amplitude_nm", toml_array(d.step.amplitude_nm));
    w.key("duty_fraction", toml_float(d.step.duty_fraction));
    w.key("start_phase", toml_float(d.step.start_phase));
  } else if (d.type == DisturbanceType::kSmooth) {
    w.table("disturbance.smooth", "offset + sum cos_n cos(2 pi n phase) + sin_n sin(...)");
    w.key("offset_nm", toml_array(d.smooth.offset_nm));
    w.key("cos_nm", toml_rows(d.smooth.cos_nm), "[[hip...], [knee...]]");
    w.key("sin_nm", toml_rows(d.smooth.sin_nm), "[[hip...], [knee...]]");
  }
  w.table("disturbance.noise", "Gaussian sensor noise; off while every sigma is 0");
  w.key("position_sigma_rad", toml_array(d.noise.position_sigma_rad));
  w.key("velocity_sigma_rad_s", toml_array(d.noise.velocity_sigma_rad_s));
  w.key("seed", std::to_string(d.noise.seed));

  const auto& r = s.ropes;
  w.table("ropes", "six ropes per leg (paper Sec. 2)");
  w.key("geometry", r.geometry == RopeGeometrySource::kDefault ? "\"default\"" : "\"explicit\"",
        "default (scaled to the patient) | explicit");
  if (r.geometry == RopeGeometrySource::kDefault) {
    if (r.hip_height_m)
      w.key("hip_height_m", toml_float(*r.hip_height_m), "above the floor");
    else
      w.comment("hip_height_m: left out = 0.530 x patient height");
    w.key("frame_length_m", toml_float(r.frame.length_m));
    w.key("frame_width_m", toml_float(r.frame.width_m));
    w.key("frame_height_m", toml_float(r.frame.height_m));
  }
  w.key("min_rope_length_m", toml_float(r.min_rope_length_m));
  const auto bound = [](const RopeVector<double>& v) {  // one number when all equal
    for (int i = 1; i < kRopesPerLeg; ++i)
      if (!(v[i] == v[0]) || std::signbit(v[i]) != std::signbit(v[0])) return toml_array(v);
    return toml_float(v[0]);
  };
  w.key("tension_min_n", bound(r.tension.min_n), "N, one number or 6");
  w.key("tension_max_n", bound(r.tension.max_n), "N, one number or 6");
  // Always explicit: a key left out takes the built-in default's 50 N, not the midpoint.
  w.key("tension_ref_n", bound(r.tension.reference()),
        "N, reference tension T_ref (paper: (min + max)/2)");
  if (r.geometry == RopeGeometrySource::kExplicit) {
    for (const auto& rope : r.ropes) {
      w.array_table("ropes.rope");
      w.key("anchor_m", toml_array(rope.anchor_m), "[x, y], hip frame");
      w.key("segment", rope.segment == LegSegment::kThigh ? "\"thigh\"" : "\"shank\"");
      w.key("along_m", toml_float(rope.along_m));
      w.key("across_m", toml_float(rope.across_m));
    }
  }

  const auto& sf = s.safety;
  w.table("safety", "SafetySupervisor limits; its period is simulation.dt_s, its tensions ropes.*");
  w.key("position_lower_rad", toml_array(sf.position_limits.lower_rad), "range of motion");
  w.key("position_upper_rad", toml_array(sf.position_limits.upper_rad));
  w.key("position_margin_rad", toml_array(sf.position_margin_rad), "on measured angles");
  w.key("trajectory_tolerance_rad", toml_float(sf.trajectory_tolerance_rad), "on the desired gait");
  w.key("max_velocity_rad_s", toml_array(sf.max_velocity_rad_s));
  w.key("max_position_jump_rad", toml_float(sf.max_position_jump_rad), "sensor spike");
  w.key("max_tracking_error_rad", toml_array(sf.max_tracking_error_rad));
  w.key("max_torque_nm", toml_array(sf.max_torque_nm));
  w.key("max_stale_s", toml_float(sf.max_stale_s), "bridged feedback gaps (s)");
  w.key("hold_last_command_s", toml_float(sf.hold_last_command_s),
        "missed echo: repeat the last command");
  w.key("rope_force_tolerance_n", toml_float(sf.rope_force_tolerance_n),
        "measured vs commanded rope force");
  w.key("rope_force_time_s", toml_float(sf.rope_force_time_s), "for longer than this: fault");
  w.key("max_write_failure_s", toml_float(sf.max_write_failure_s), "bridged failed writes (s)");
  w.key("max_infeasible_periods", std::to_string(sf.max_infeasible_periods));
  w.key("check_plc_status", sf.check_plc_status ? "true" : "false");

  w.table("loop", "ControlLoop (plc_loop); its period is simulation.dt_s");
  w.key("max_speed_factor", toml_float(s.loop.max_speed_factor), "highest gait speed x nominal");
  w.key("max_speed_change_per_s", toml_float(s.loop.max_speed_change_per_s),
        "set_target_speed rate limit, 1/s");
  w.key("io_timeout_us", std::to_string(s.loop.io_timeout_us), "transport call deadline");
  w.key("max_sequence_lag", std::to_string(s.loop.max_sequence_lag), "periods of PLC echo lag");
  w.key("command_watchdog_ms", std::to_string(s.loop.command_watchdog_ms),
        "the PLC's watchdog time, written with every command");
  w.key("safe_on_infeasible", s.loop.safe_on_infeasible ? "true" : "false",
        "infeasible torque -> safe output");
  w.key("prediction_horizon_s", toml_float(s.loop.prediction_horizon_s),
        "state predicted over the link's delay (0: none)");
  w.key("plc_cycle_s", toml_float(s.loop.plc_cycle_s), "unit of the PLC's cycle counter");
  w.key("timed_commands", s.loop.timed_commands ? "true" : "false",
        "commands name their PLC cycle (apply_at_cycle)");

  w.table("session", "TherapySession (plc_loop; its flags override these)");
  w.key("ramp_s", toml_float(s.session.ramp_s), "soft start / soft stop, s");
  w.key("guidance", toml_float(s.session.guidance), "on the gait, 0..1 (changes are ramped)");
  w.key("max_late_s", toml_float(s.session.max_late_s),
        "late periods in a row tolerated (s; 0 or >= dt_s)");
  w.key("late_fraction", toml_float(s.session.late_fraction),
        "late: started this x dt after its deadline");
  w.key("io_periods", toml_float(s.session.io_periods), "write within this x dt, read within half");

  const auto& tr = s.transport;
  const auto& cl = tr.s7.client;
  w.table("transport");
  w.key("kind", tr.kind == TransportKind::kStub ? "\"stub\"" : "\"plc\"", "stub | plc");
  w.table("transport.s7", "S7 connection and data blocks (the stub stands in for the same PLC)");
  w.key("host", toml_string(cl.host));
  w.key("port", std::to_string(cl.port));
  w.key("rack", std::to_string(cl.rack));
  w.key("slot", std::to_string(cl.slot));
  w.key("connection_type",
        cl.connection_type == s7::ConnectionType::kPG   ? "\"pg\""
        : cl.connection_type == s7::ConnectionType::kOP ? "\"op\""
                                                        : "\"basic\"",
        "pg | op | basic");
  w.key("local_tsap", std::to_string(cl.local_tsap));
  w.key("requested_pdu", std::to_string(cl.requested_pdu));
  w.key("connect_timeout_ms", std::to_string(cl.connect_timeout.count()));
  w.key("stale_reply_timeout_ms", std::to_string(cl.stale_reply_timeout.count()));
  w.key("auto_reconnect", cl.auto_reconnect ? "true" : "false");
  w.key("reconnect_interval_ms", std::to_string(cl.reconnect_interval.count()));
  w.key("command_db", std::to_string(tr.s7.command_db));
  w.key("command_offset", std::to_string(tr.s7.command_offset));
  w.key("feedback_db", std::to_string(tr.s7.feedback_db));
  w.key("feedback_offset", std::to_string(tr.s7.feedback_offset));

  w.table("simulation");
  w.key("cycles", std::to_string(s.simulation.cycles), "gait cycles");
  w.key("dt_s", toml_float(s.simulation.dt_s), "control period = RK4 step");
  w.key("output_dir", toml_string(s.simulation.output_dir));
  if (s.is_bilateral()) {
    w.table("bilateral", "both legs on one gait clock; leg 0 left, leg 1 right");
    w.key("right_phase_offset", toml_float(s.bilateral.right_phase_offset),
          "right phase - left phase, cycles, [0, 1)");
  }
  return std::move(w).str();
}

}  // namespace rlc
