// Scenario files, part 2 of 3 (use rlc/scenario/toml.hpp): reading —
// each [table] into a fresh Scenario, then Scenario::validate(), whose errors
// are located at their key; parse_scenario and load_scenario.
#pragma once

#include "rlc/core/robot.hpp"
#include "rlc/scenario/toml_walker.hpp"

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

inline const std::string kJoints = "2 numbers [hip, knee]";
inline const std::string kTrackingLimitMoved =
    "moved to safety.max_tracking_error_rad (one home for the tracking-error limit; the "
    "controllers' guard is its largest value)";

inline void read_segment(const Table& t, SegmentOverride& s) {
  t.number("mass_kg", s.mass_kg);
  t.number("length_m", s.length_m);
  t.number("com_m", s.com_m);
  t.number("inertia_com_kgm2", s.inertia_com_kgm2);
}

inline void read_patient(const Table& root, Scenario& s) {
  const auto p = root.table(
      "patient", {"height_m", "mass_kg", "gravity_m_s2", "stiffness_nm_rad", "neutral_angle_rad",
                  "damping_nms_rad", "thigh", "shank", "end_of_range", "left", "right"});
  if (!p) root.missing("patient", "a [patient] table with height_m and mass_kg");
  auto& d = s.patient;
  p->number_required("height_m", d.height_m, "body height in m, 1.0-2.5");
  p->number_required("mass_kg", d.mass_kg, "body mass in kg, 20-200");
  p->number("gravity_m_s2", d.gravity_m_s2);
  p->vector("stiffness_nm_rad", d.stiffness_nm_rad, kJoints);
  p->vector("neutral_angle_rad", d.neutral_angle_rad, kJoints);
  p->vector("damping_nms_rad", d.damping_nms_rad, kJoints);
  for (const auto& [name, seg] : {std::pair{"thigh", &d.thigh}, std::pair{"shank", &d.shank}})
    if (const auto t = p->table(name, {"mass_kg", "length_m", "com_m", "inertia_com_kgm2"}))
      read_segment(*t, *seg);
  for (const auto& [name, side] : {std::pair{"left", &d.left}, std::pair{"right", &d.right}}) {
    const auto t = p->table(
        name, {"height_m", "mass_kg", "stiffness_nm_rad", "damping_nms_rad", "disturbance_scale"});
    if (!t) continue;
    LegSideScenario o;
    double v = 0;
    if (t->number("height_m", v)) o.height_m = v;
    if (t->number("mass_kg", v)) o.mass_kg = v;
    JointVector<double> j;
    if (t->vector("stiffness_nm_rad", j, kJoints)) o.stiffness_nm_rad = j;
    if (t->vector("damping_nms_rad", j, kJoints)) o.damping_nms_rad = j;
    t->number("disturbance_scale", o.disturbance_scale);
    *side = o;
  }
  if (const auto e = p->table("end_of_range",
                              {"enabled", "lower_angle_rad", "upper_angle_rad", "lower_gain_nm",
                               "upper_gain_nm", "lower_rate_per_rad", "upper_rate_per_rad"})) {
    auto& r = d.end_of_range;
    e->boolean("enabled", r.enabled);
    e->vector("lower_angle_rad", r.lower_angle_rad, kJoints);
    e->vector("upper_angle_rad", r.upper_angle_rad, kJoints);
    e->vector("lower_gain_nm", r.lower_gain_nm, kJoints);
    e->vector("upper_gain_nm", r.upper_gain_nm, kJoints);
    e->vector("lower_rate_per_rad", r.lower_rate_per_rad, kJoints);
    e->vector("upper_rate_per_rad", r.upper_rate_per_rad, kJoints);
  }
}

inline void read_trajectory(const Table& root, Scenario& s) {
  const auto t = root.table("trajectory", {"preset", "omega_rad_s", "speed_factor", "hip", "knee"});
  if (!t) return;
  auto& d = s.trajectory;
  t->choice_required(
      "preset", d.source,
      {{"paper", TrajectorySource::kPaper}, {"custom", TrajectorySource::kCoefficients}});
  t->number("omega_rad_s", d.omega_rad_s);
  t->number("speed_factor", d.speed_factor);
  const std::string harmonics =
      "up to " + std::to_string(kScenarioHarmonics) + " numbers (degrees)";
  for (const auto& [name, series] :
       {std::pair{"hip", &d.hip_deg}, std::pair{"knee", &d.knee_deg}}) {
    if (d.source == TrajectorySource::kPaper) {
      t->forbid(name, "only allowed with preset = \"custom\"");
      continue;
    }
    const auto j = t->table(name, {"a0_deg", "a_deg", "b_deg"});
    if (!j) t->missing(name, std::string("[trajectory.") + name + "] with a0_deg, a_deg, b_deg");
    FourierSeries<double, kScenarioHarmonics> f{};
    j->number_required("a0_deg", f.a0, "constant term in degrees");
    std::vector<double> a, b;
    if (!j->numbers("a_deg", a, 0, kScenarioHarmonics, harmonics)) j->missing("a_deg", harmonics);
    if (!j->numbers("b_deg", b, 0, kScenarioHarmonics, harmonics)) j->missing("b_deg", harmonics);
    std::copy(a.begin(), a.end(), f.a.begin());
    std::copy(b.begin(), b.end(), f.b.begin());
    *series = f;
  }
}

inline void read_controller(const Table& root, Scenario& s) {
  const auto c = root.table("controller", {"type", "rlc", "pd"});
  if (!c) return;
  auto& d = s.controller;
  if (!c->text("type", d.type)) c->missing("type", registered_controller_names());
  if (!is_registered_controller(d.type))
    c->fail("type", *c->get("type"),
            "unknown value \"" + d.type + "\" (expected " + registered_controller_names() + ")");
  if (const auto r = c->table("rlc", {"preset",
                                      "lambda",
                                      "kp",
                                      "ks",
                                      "basis_size",
                                      "theta",
                                      "theta_per_function",
                                      "k_max_nm",
                                      "smoothing_per_cycle",
                                      "psi",
                                      "l_max",
                                      "l_initial",
                                      "dead_zone_rad_s",
                                      "robust",
                                      "boundary_layer_rad_s",
                                      "guidance",
                                      "tau_max_nm",
                                      "max_tracking_error_rad",
                                      "max_dt_s",
                                      "freeze_learning_on_saturation",
                                      "learning_lead_s"})) {
    enum class Base { kTuned, kPaper } base = Base::kTuned;
    r->choice("preset", base, {{"tuned_default", Base::kTuned}, {"paper_table2", Base::kPaper}});
    RlcGains<double, 2> g = base == Base::kPaper ? presets::paper_table2<double, 2>()
                                                 : presets::tuned_default<double>();
    r->vector("lambda", g.lambda, kJoints);
    r->vector("kp", g.kp, kJoints);
    r->vector("ks", g.ks, kJoints);
    r->integer("basis_size", g.basis_size);
    r->number("theta", g.theta);
    r->numbers("theta_per_function", g.theta_per_function, 0, kScenarioMaxBasisSize,
               "an array of basis_size numbers (or empty: theta for every function)");
    r->vector("k_max_nm", g.k_max_nm, kJoints);
    r->number("smoothing_per_cycle", g.smoothing_per_cycle);
    r->number("psi", g.psi);
    r->vector("l_max", g.l_max, "4 numbers");
    r->vector("l_initial", g.l_initial, "4 numbers");
    r->number("dead_zone_rad_s", g.dead_zone_rad_s);
    r->choice("robust", g.robust,
              {{"sgn", RobustTerm::kSign}, {"boundary_layer", RobustTerm::kBoundaryLayer}});
    r->number("boundary_layer_rad_s", g.boundary_layer_rad_s);
    r->number("guidance", g.guidance);
    r->vector("tau_max_nm", g.tau_max_nm, kJoints);
    r->forbid("max_tracking_error_rad", kTrackingLimitMoved);
    r->number("max_dt_s", g.max_dt_s);
    r->boolean("freeze_learning_on_saturation", g.freeze_learning_on_saturation);
    r->number("learning_lead_s", g.learning_lead_s);
    d.rlc = g;
  }
  if (const auto p = c->table(
          "pd", {"gains", "kp", "kd", "tau_max_nm", "max_tracking_error_rad", "max_dt_s"})) {
    p->choice_required(
        "gains", d.pd_source,
        {{"matched", PdGainSource::kMatched}, {"explicit", PdGainSource::kExplicit}});
    if (d.pd_source == PdGainSource::kMatched) {
      p->forbid("max_tracking_error_rad", kTrackingLimitMoved);
      for (const auto key : {"kp", "kd", "tau_max_nm", "max_dt_s"})
        p->forbid(key,
                  "only allowed with gains = \"explicit\" (matched gains follow controller.rlc)");
    } else {
      PdGains<double, 2> g{};
      p->vector_required("kp", g.kp, kJoints);
      p->vector_required("kd", g.kd, kJoints);
      p->vector("tau_max_nm", g.tau_max_nm, kJoints);
      p->forbid("max_tracking_error_rad", kTrackingLimitMoved);
      p->number("max_dt_s", g.max_dt_s);
      d.pd = g;
    }
  }
}

inline void read_harmonic_rows(const Table& t, std::string_view key,
                               DisturbanceScenario::Smooth::Coefficients& out) {
  const std::string shape = "[[hip...], [knee...]] with up to " +
                            std::to_string(kScenarioHarmonics) + " numbers per joint";
  const auto* n = t.get(key);
  if (!n) t.missing(key, shape);
  const auto* a = n->as_array();
  if (!a || a->size() != std::size_t(kJointsPerLeg))
    t.fail(
        key, *n,
        "expected " + shape + ", got " + (a ? std::to_string(a->size()) + " rows" : type_name(*n)));
  out.setZero();
  for (int i = 0; i < kJointsPerLeg; ++i) {
    const auto row = t.numbers_of(detail::indexed(t.key_path(key), i),
                                  (*a)[static_cast<std::size_t>(i)], 0, kScenarioHarmonics, shape);
    for (std::size_t k = 0; k < row.size(); ++k) out(i, static_cast<Eigen::Index>(k)) = row[k];
  }
}

inline void read_disturbance(const Table& root, Scenario& s) {
  const auto t = root.table("disturbance", {"type", "step", "smooth", "noise"});
  if (!t) return;
  auto& d = s.disturbance;
  t->choice_required("type", d.type,
                     {{"none", DisturbanceType::kNone},
                      {"step", DisturbanceType::kStep},
                      {"smooth", DisturbanceType::kSmooth}});
  if (d.type == DisturbanceType::kStep) {
    if (const auto st = t->table("step", {"amplitude_nm", "duty_fraction", "start_phase"})) {
      st->vector("amplitude_nm", d.step.amplitude_nm, kJoints);
      st->number("duty_fraction", d.step.duty_fraction);
      st->number("start_phase", d.step.start_phase);
    }
  } else {
    t->forbid("step", "only allowed with type = \"step\"");
  }
  if (d.type == DisturbanceType::kSmooth) {
    const auto sm = t->table("smooth", {"offset_nm", "cos_nm", "sin_nm"});
    if (!sm) t->missing("smooth", "[disturbance.smooth] with offset_nm, cos_nm, sin_nm");
    sm->vector_required("offset_nm", d.smooth.offset_nm, kJoints);
    read_harmonic_rows(*sm, "cos_nm", d.smooth.cos_nm);
    read_harmonic_rows(*sm, "sin_nm", d.smooth.sin_nm);
  } else {
    t->forbid("smooth", "only allowed with type = \"smooth\"");
  }
  if (const auto nz = t->table("noise", {"position_sigma_rad", "velocity_sigma_rad_s", "seed"})) {
    nz->vector("position_sigma_rad", d.noise.position_sigma_rad, kJoints);
    nz->vector("velocity_sigma_rad_s", d.noise.velocity_sigma_rad_s, kJoints);
    nz->integer("seed", d.noise.seed, 0, std::numeric_limits<std::int64_t>::max());
  }
}

/// A number (same for every rope) or 6 numbers.
inline void read_tension(const Table& t, std::string_view key, RopeVector<double>& out) {
  const auto* n = t.get(key);
  if (!n) return;
  if (n->is_array()) {
    const auto v = t.numbers_of(t.key_path(key), *n, kRopesPerLeg, kRopesPerLeg,
                                "a number or 6 numbers (one per rope)");
    for (int i = 0; i < kRopesPerLeg; ++i) out[i] = v[static_cast<std::size_t>(i)];
  } else if (n->is_number()) {
    out.setConstant(to_double(t.context(), t.key_path(key), *n));
  } else {
    t.fail(key, *n, "expected a number or 6 numbers (one per rope), got " + type_name(*n));
  }
}

inline void read_ropes(const Table& root, Scenario& s) {
  const auto t = root.table(
      "ropes", {"geometry", "hip_height_m", "frame_length_m", "frame_width_m", "frame_height_m",
                "min_rope_length_m", "tension_min_n", "tension_max_n", "tension_ref_n", "rope"});
  if (!t) return;
  auto& d = s.ropes;
  t->choice_required(
      "geometry", d.geometry,
      {{"default", RopeGeometrySource::kDefault}, {"explicit", RopeGeometrySource::kExplicit}});
  if (d.geometry == RopeGeometrySource::kDefault) {
    t->number("hip_height_m", d.hip_height_m);
    t->number("frame_length_m", d.frame.length_m);
    t->number("frame_width_m", d.frame.width_m);
    t->number("frame_height_m", d.frame.height_m);
    t->forbid("rope", "only allowed with geometry = \"explicit\"");
  } else {
    for (const auto key : {"hip_height_m", "frame_length_m", "frame_width_m", "frame_height_m"})
      t->forbid(key,
                "only allowed with geometry = \"default\" (explicit anchors are in the hip frame)");
    const auto* n = t->get("rope");
    if (!n) t->missing("rope", "six [[ropes.rope]] tables");
    const auto* a = n->as_array();
    if (!a || !a->is_array_of_tables())
      t->fail("rope", *n, "expected [[ropes.rope]] tables, got " + type_name(*n));
    // Every rope's keys first (a typo in one explains a wrong count), then the count.
    std::vector<Table> tables;
    for (std::size_t i = 0; i < a->size(); ++i)
      tables.emplace_back(
          t->context(), *(*a)[i].as_table(),
          detail::indexed(t->key_path("rope"), static_cast<long long>(i)),
          std::initializer_list<std::string_view>{"anchor_m", "segment", "along_m", "across_m"});
    if (a->size() != std::size_t(kRopesPerLeg))
      t->fail("rope", *n,
              "expected exactly " + std::to_string(kRopesPerLeg) + " ropes, got " +
                  std::to_string(a->size()));
    for (std::size_t i = 0; i < std::size_t(kRopesPerLeg); ++i) {
      const Table& r = tables[i];
      auto& rope = d.ropes[i];
      r.vector_required("anchor_m", rope.anchor_m, "2 numbers [x, y] in m, hip frame");
      r.choice_required("segment", rope.segment,
                        {{"thigh", LegSegment::kThigh}, {"shank", LegSegment::kShank}});
      r.number_required("along_m", rope.along_m, "m from the proximal joint along the segment");
      r.number_required("across_m", rope.across_m, "m across the segment, positive forward");
    }
  }
  t->number("min_rope_length_m", d.min_rope_length_m);
  read_tension(*t, "tension_min_n", d.tension.min_n);
  read_tension(*t, "tension_max_n", d.tension.max_n);
  if (t->get("tension_ref_n")) {
    RopeVector<double> ref = d.tension.mid_n();
    read_tension(*t, "tension_ref_n", ref);
    d.tension.reference_n = ref;
  }
}

inline void read_safety(const Table& root, Scenario& s) {
  const auto t =
      root.table("safety", {"position_lower_rad", "position_upper_rad", "position_margin_rad",
                            "trajectory_tolerance_rad", "max_velocity_rad_s",
                            "max_position_jump_rad", "max_tracking_error_rad", "max_torque_nm",
                            "max_stale_s", "max_stale_periods", "hold_last_command_s",
                            "rope_force_tolerance_n", "rope_force_time_s", "max_write_failure_s",
                            "max_write_failures", "max_infeasible_periods", "check_plc_status"});
  if (!t) return;
  auto& d = s.safety;
  t->vector("position_lower_rad", d.position_limits.lower_rad, kJoints);
  t->vector("position_upper_rad", d.position_limits.upper_rad, kJoints);
  t->vector("position_margin_rad", d.position_margin_rad, kJoints);
  t->number("trajectory_tolerance_rad", d.trajectory_tolerance_rad);
  t->vector("max_velocity_rad_s", d.max_velocity_rad_s, kJoints);
  t->number("max_position_jump_rad", d.max_position_jump_rad);
  t->vector("max_tracking_error_rad", d.max_tracking_error_rad, kJoints);
  t->vector("max_torque_nm", d.max_torque_nm, kJoints);
  t->number("max_stale_s", d.max_stale_s);
  t->forbid("max_stale_periods",
            "moved to safety.max_stale_s (seconds, not periods: the window keeps its time when "
            "simulation.dt_s changes; 2 periods at 1 ms = 0.002)");
  t->number("hold_last_command_s", d.hold_last_command_s);
  t->number("rope_force_tolerance_n", d.rope_force_tolerance_n);
  t->number("rope_force_time_s", d.rope_force_time_s);
  t->number("max_write_failure_s", d.max_write_failure_s);
  t->forbid("max_write_failures",
            "moved to safety.max_write_failure_s (seconds, not a count: the window keeps its "
            "time when simulation.dt_s changes; 2 failures at 1 ms = 0.002)");
  t->integer("max_infeasible_periods", d.max_infeasible_periods);
  t->boolean("check_plc_status", d.check_plc_status);
}

inline void read_loop(const Table& root, Scenario& s) {
  const auto t =
      root.table("loop", {"max_speed_factor", "max_speed_change_per_s", "io_timeout_us",
                          "max_sequence_lag", "command_watchdog_ms", "safe_on_infeasible",
                          "prediction_horizon_s", "plc_cycle_s", "timed_commands"});
  if (!t) return;
  t->number("max_speed_factor", s.loop.max_speed_factor);
  t->number("max_speed_change_per_s", s.loop.max_speed_change_per_s);
  t->integer("io_timeout_us", s.loop.io_timeout_us);
  t->integer("max_sequence_lag", s.loop.max_sequence_lag);
  t->integer("command_watchdog_ms", s.loop.command_watchdog_ms);
  t->boolean("safe_on_infeasible", s.loop.safe_on_infeasible);
  t->number("prediction_horizon_s", s.loop.prediction_horizon_s);
  t->number("plc_cycle_s", s.loop.plc_cycle_s);
  t->boolean("timed_commands", s.loop.timed_commands);
}

inline void read_session(const Table& root, Scenario& s) {
  const auto t =
      root.table("session", {"ramp_s", "guidance", "max_late_s", "late_fraction", "io_periods"});
  if (!t) return;
  t->number("ramp_s", s.session.ramp_s);
  t->number("guidance", s.session.guidance);
  t->number("max_late_s", s.session.max_late_s);
  t->number("late_fraction", s.session.late_fraction);
  t->number("io_periods", s.session.io_periods);
}

inline void read_transport(const Table& root, Scenario& s) {
  const auto t = root.table("transport", {"kind", "s7"});
  if (!t) return;
  auto& d = s.transport;
  t->choice_required("kind", d.kind,
                     {{"stub", TransportKind::kStub}, {"plc", TransportKind::kPlc}});
  const auto s7t = t->table("s7", {"host", "port", "rack", "slot", "connection_type", "local_tsap",
                                   "requested_pdu", "connect_timeout_ms", "stale_reply_timeout_ms",
                                   "auto_reconnect", "reconnect_interval_ms", "command_db",
                                   "command_offset", "feedback_db", "feedback_offset"});
  if (!s7t) {
    if (d.kind == TransportKind::kPlc) t->missing("s7", "[transport.s7] with the PLC host");
    return;
  }
  auto& c = d.s7.client;
  if (!s7t->text("host", c.host) && d.kind == TransportKind::kPlc)
    s7t->missing("host", "IPv4 address or host name of the PLC");
  s7t->integer("port", c.port, 1, 65535);
  s7t->integer("rack", c.rack);
  s7t->integer("slot", c.slot);
  s7t->choice("connection_type", c.connection_type,
              {{"pg", s7::ConnectionType::kPG},
               {"op", s7::ConnectionType::kOP},
               {"basic", s7::ConnectionType::kBasic}});
  s7t->integer("local_tsap", c.local_tsap);
  s7t->integer("requested_pdu", c.requested_pdu);
  std::int64_t ms = 0;
  if (s7t->integer("connect_timeout_ms", ms)) c.connect_timeout = std::chrono::milliseconds(ms);
  if (s7t->integer("stale_reply_timeout_ms", ms))
    c.stale_reply_timeout = std::chrono::milliseconds(ms);
  s7t->boolean("auto_reconnect", c.auto_reconnect);
  if (s7t->integer("reconnect_interval_ms", ms))
    c.reconnect_interval = std::chrono::milliseconds(ms);
  s7t->integer("command_db", d.s7.command_db);
  s7t->integer("command_offset", d.s7.command_offset);
  s7t->integer("feedback_db", d.s7.feedback_db);
  s7t->integer("feedback_offset", d.s7.feedback_offset);
}

inline void read_simulation(const Table& root, Scenario& s) {
  const auto t = root.table("simulation", {"cycles", "dt_s", "output_dir"});
  if (!t) return;
  t->integer("cycles", s.simulation.cycles);
  t->number("dt_s", s.simulation.dt_s);
  t->text("output_dir", s.simulation.output_dir);
}

inline void read_bilateral(const Table& root, Scenario& s) {
  const auto b = root.table("bilateral", {"right_phase_offset"});
  if (!b) return;
  if (!s.is_bilateral())
    root.fail("bilateral", *root.get("bilateral"),
              "only with [patient.left] and [patient.right] (a bilateral scenario)");
  b->number("right_phase_offset", s.bilateral.right_phase_offset);
}

/// Re-throws a ConfigError of Scenario::validate() ("rlc: <path> = <value>:
/// <reason>") as a ScenarioError located at <path> (or its nearest ancestor).
[[noreturn]] inline void relocate(const Context& ctx, const ConfigError& e) {
  const std::string msg = e.what();
  constexpr std::string_view head = "rlc: ";
  const std::size_t eq = msg.find(" = ");
  if (msg.rfind(head, 0) != 0 || eq == std::string::npos) ctx.fail("", {}, msg);
  const std::string path = msg.substr(head.size(), eq - head.size());
  const std::size_t colon = msg.find(": ", eq + 3);
  const std::string value =
      msg.substr(eq + 3, colon == std::string::npos ? std::string::npos : colon - eq - 3);
  const std::string reason = colon == std::string::npos ? "invalid" : msg.substr(colon + 2);
  ctx.fail(path, ctx.locate(path), reason, value);
}

}  // namespace detail::scenario_toml

/// Parses and validates scenario text; `source_name` names it in errors.
/// Throws ScenarioError (and returns nothing) on the first problem.
inline Scenario parse_scenario(std::string_view text, std::string_view source_name = "<string>") {
  using namespace detail::scenario_toml;
  Context ctx{std::string(source_name)};
  toml::table doc;
  try {
    doc = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    ctx.fail("", position_of(e.source()), "TOML syntax error: " + std::string(e.description()));
  }
  Scenario s = Scenario::builtin_default();
  s.description.clear();
  const Table root(
      ctx, doc, "",
      {"format_version", "description", "patient", "trajectory", "controller", "disturbance",
       "ropes", "safety", "loop", "session", "transport", "simulation", "bilateral"});
  int version = 0;
  if (!root.integer("format_version", version, 0, std::numeric_limits<int>::max()))
    root.missing("format_version", "format_version = " + std::to_string(kScenarioFormatVersion));
  if (version != kScenarioFormatVersion)
    root.fail("format_version", *root.get("format_version"),
              "unsupported version " + std::to_string(version) + " (this library reads " +
                  std::to_string(kScenarioFormatVersion) + ")");
  root.text("description", s.description);
  read_patient(root, s);
  read_trajectory(root, s);
  read_controller(root, s);
  read_disturbance(root, s);
  read_ropes(root, s);
  read_safety(root, s);
  read_loop(root, s);
  read_session(root, s);
  read_transport(root, s);
  read_simulation(root, s);
  read_bilateral(root, s);
  try {
    s.validate();
  } catch (const ConfigError& e) {
    relocate(ctx, e);
  }
  return s;
}

/// Reads, parses and validates a scenario file.
inline Scenario load_scenario(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path.string(), 0, 0, "", "cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path.string(), 0, 0, "", "cannot read the scenario file");
  return parse_scenario(text.str(), path.string());
}

}  // namespace rlc
