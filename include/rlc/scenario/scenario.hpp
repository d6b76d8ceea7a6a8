// Scenario: one validated configuration of a run — patient, gait, controller,
// disturbance, ropes, transport and simulation — aggregating the library's own
// parameter structs, so that a clinic keeps one file per patient and a
// researcher one file per experiment. This header has no dependency beyond the
// library (Eigen); the file format lives in rlc/scenario/toml.hpp.
//
// File format: TOML, read with toml++ (Debian's header-only
// libtomlplusplus-dev). Why TOML and not YAML: comments, typed values
// (integer, float, bool, string; inf and nan are spelled out) and no
// indentation semantics, so a clinician can edit a file by hand without a
// misplaced space changing its meaning; toml++ reports the line and column of
// every node, so an error names file:line:column and the key path.
//
// Units are SI and named in the keys (`mass_kg`, `dt_s`); degrees appear only
// in the trajectory's Fourier coefficients (`a0_deg`), as in the paper's
// eqs. (1)–(2). Joint order [hip, knee]. The scenario is double precision
// (what the examples run); the builders return the library's structs.
//
// The tables' structs are in schema.hpp, each key's bounds in fields.hpp;
// here are the builders and the checks that span keys.
#pragma once

#include "rlc/loop/state_predictor.hpp"
#include "rlc/safety/safety_supervisor.hpp"
#include "rlc/scenario/controllers.hpp"
#include "rlc/scenario/fields.hpp"
#include "rlc/scenario/schema.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

namespace rlc {

namespace detail {

/// One rename of a library field prefix into a scenario key path.
struct FieldRename {
  std::string_view from, to;
};

/// Runs `f`; a ConfigError "rlc: <field> = …" from it is re-thrown with the
/// first matching prefix of <field> renamed (and the same prefix renamed where
/// the reason mentions it), so library checks report scenario key paths.
template <typename F>
void relay_config_error(std::initializer_list<FieldRename> renames, F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    constexpr std::string_view head = "rlc: ";
    std::string msg = e.what();
    if (msg.rfind(head, 0) != 0) throw;
    for (const auto& r : renames) {
      if (msg.compare(head.size(), r.from.size(), r.from) != 0) continue;
      msg.replace(head.size(), r.from.size(), r.to);
      break;
    }
    // The reason may name other fields ("must be greater than tension_limits.min_n[0]").
    const std::size_t field_end = msg.find(" = ", head.size());
    if (field_end != std::string::npos)
      for (const auto& r : renames) {
        if (r.from.empty()) continue;
        for (std::size_t at = msg.find(r.from, field_end); at != std::string::npos;
             at = msg.find(r.from, at + r.to.size()))
          msg.replace(at, r.from.size(), r.to);
      }
    throw ConfigError(msg);
  }
}

}  // namespace detail

/// The whole configuration of a run. Builders return the library's parameter
/// structs; validate() runs every library check plus the scenario's own and
/// names the offending field by its scenario key path ("patient.mass_kg").
struct Scenario {
  std::string description{};
  PatientScenario patient{};
  BilateralScenario bilateral{};
  TrajectoryScenario trajectory{};
  ControllerScenario controller{};
  DisturbanceScenario disturbance{};
  RopesScenario ropes{};
  SafetyScenario safety{};
  LoopScenario loop{};
  SessionScenario session{};
  TransportScenario transport{};
  SimulationScenario simulation{};

  /// What the examples run without a file (docs/design.md §5): patient 1.75 m /
  /// 70 kg, paper gait, presets::tuned_default() with the matched PD, the
  /// periodic step (+5 / −2.5 N·m over the first 60 %), default ropes and
  /// tension bounds [10, 400] N, stub transport, dt = 1 ms, 20 cycles, "out".
  static Scenario builtin_default() {
    Scenario s;
    s.description = "Built-in default (docs/design.md section 5): tuned RLC vs matched PD";
    // T_ref = 50 N per rope: 40 N above the 10 N preload, so the PLC's force
    // loop can undershoot without slackening a rope, and ~300 N of total
    // co-contraction instead of the midpoint's ~1.2 kN on the patient's leg.
    s.ropes.tension.reference_n = RopeVector<double>::Constant(kPatientReferenceTensionN);
    return s;
  }

  /// Both legs of a hemiparetic patient (the bilateral example): the built-in
  /// default on the right leg; on the affected left leg 3× the periodic
  /// disturbance and the segments of a 1.70 m / 65 kg side (asymmetric
  /// geometry); the right leg half a cycle behind the left.
  static Scenario builtin_bilateral() {
    Scenario s = builtin_default();
    s.description = "Hemiparetic patient, both legs: affected left leg with 3x the disturbance";
    LegSideScenario left;
    left.height_m = 1.70;
    left.mass_kg = 65.0;
    left.disturbance_scale = 3.0;
    s.patient.left = left;
    s.patient.right = LegSideScenario{};
    // A 2 s soft start: in a first session (nothing learned) the knee
    // overshoots towards its range-of-motion limit in the first swings, and
    // with the right leg half a cycle on, the default 4 s ramp ends in the
    // right leg's swing and crosses the limit by 0.2 mrad; 2 s keeps both
    // legs at least 1.5 deg inside it (the sweep: ARCHITECTURE.md).
    s.session.ramp_s = 2.0;
    return s;
  }

  /// The default scenario with the paper's Table 2 gains exactly.
  static Scenario paper_table2() {
    Scenario s;
    s.description = "Paper Table 2 gains (Wang, Li & Zhang 2023), default scenario otherwise";
    s.controller.rlc = presets::paper_table2<double, 2>();
    return s;
  }

  /// Both legs given ([patient.left] and [patient.right]).
  bool is_bilateral() const noexcept {
    return patient.left.has_value() && patient.right.has_value();
  }

  /// One leg of a bilateral scenario as a one-leg scenario: [patient] with
  /// that side's values, everything else (gait, gains, ropes, limits) shared;
  /// its rope geometry follows its own segment lengths (the laterally
  /// mirrored frame has the same sagittal anchors). Throws ConfigError when
  /// the scenario is not bilateral.
  Scenario leg_scenario(LegSide side) const {
    if (!is_bilateral())
      detail::throw_config_error("patient." + std::string(to_string(side)), "missing",
                                 "not a bilateral scenario ([patient.left] and [patient.right])");
    Scenario s = *this;
    const LegSideScenario& o = side == LegSide::kLeft ? *patient.left : *patient.right;
    if (o.height_m) s.patient.height_m = *o.height_m;
    if (o.mass_kg) s.patient.mass_kg = *o.mass_kg;
    if (o.stiffness_nm_rad) s.patient.stiffness_nm_rad = *o.stiffness_nm_rad;
    if (o.damping_nms_rad) s.patient.damping_nms_rad = *o.damping_nms_rad;
    s.patient.left.reset();
    s.patient.right.reset();
    return s;
  }
  /// × D(φ) on that leg (1 for a one-leg scenario).
  double disturbance_scale(LegSide side) const {
    const auto& o = side == LegSide::kLeft ? patient.left : patient.right;
    return o ? o->disturbance_scale : 1.0;
  }

  /// Winter segments for the patient, overrides and passive terms applied.
  /// Throws ConfigError for a height or mass outside Winter's table range.
  LegParameters<double> leg_parameters() const {
    LegParameters<double> p;
    detail::relay_config_error({{"", "patient."}}, [&] {
      p = LegParameters<double>::from_anthropometry(patient.height_m, patient.mass_kg);
    });
    patient.thigh.apply_to(p.thigh);
    patient.shank.apply_to(p.shank);
    p.gravity_m_s2 = patient.gravity_m_s2;
    p.stiffness_nm_rad = patient.stiffness_nm_rad;
    p.neutral_angle_rad = patient.neutral_angle_rad;
    p.damping_nms_rad = patient.damping_nms_rad;
    p.end_of_range = patient.end_of_range;
    return p;
  }

  /// Fourier series in degrees actually used (the paper's for kPaper).
  FourierSeries<double, kScenarioHarmonics> hip_series_deg() const {
    return trajectory.source == TrajectorySource::kPaper ? presets::paper_hip_deg<double>()
                                                         : trajectory.hip_deg;
  }
  FourierSeries<double, kScenarioHarmonics> knee_series_deg() const {
    return trajectory.source == TrajectorySource::kPaper ? presets::paper_knee_deg<double>()
                                                         : trajectory.knee_deg;
  }

  /// The desired gait in rad, [hip, knee]; converted exactly as
  /// presets::paper_gait() does, so the paper preset gives the same numbers.
  JointTrajectory<double, 2, kScenarioHarmonics> joint_trajectory() const {
    const double k = deg_to_rad(1.0);
    return JointTrajectory<double, 2, kScenarioHarmonics>(
        {hip_series_deg().scaled(k), knee_series_deg().scaled(k)}, trajectory.omega_rad_s);
  }

  /// The controllers' |e_f| guard (rad): the largest safety.max_tracking_error_rad.
  double tracking_error_guard_rad() const { return safety.max_tracking_error_rad.maxCoeff(); }

  /// controller.rlc with the guard from safety.max_tracking_error_rad.
  RlcGains<double, 2> rlc_gains() const {
    RlcGains<double, 2> g = controller.rlc;
    g.max_tracking_error_rad = tracking_error_guard_rad();
    return g;
  }

  /// The PD baseline: pd_gains_matching(rlc_gains()) or the explicit gains
  /// with the guard from safety.max_tracking_error_rad.
  PdGains<double, 2> pd_gains() const {
    if (controller.pd_source == PdGainSource::kMatched) return pd_gains_matching(rlc_gains());
    PdGains<double, 2> g = controller.pd;
    g.max_tracking_error_rad = tracking_error_guard_rad();
    return g;
  }

  ScenarioDisturbance disturbance_model() const {
    std::optional<ScenarioDisturbance> d;
    detail::relay_config_error({{"step_disturbance.", "disturbance.step."},
                                {"smooth_disturbance.", "disturbance.smooth."}},
                               [&] { d.emplace(disturbance); });
    return *d;
  }

  /// A fresh noise generator (seeded); check enabled() before using it.
  MeasurementNoise<double> measurement_noise() const {
    std::optional<MeasurementNoise<double>> n;
    detail::relay_config_error({{"measurement_noise.", "disturbance.noise."}},
                               [&] { n.emplace(disturbance.noise); });
    return *n;
  }

  double hip_height_m() const {
    return ropes.hip_height_m.value_or(kHipHeightFraction * patient.height_m);
  }

  /// Rope geometry for the patient's thigh and shank lengths.
  RopeGeometry<double, kRopesPerLeg> rope_geometry() const {
    const auto leg = leg_parameters();
    RopeGeometry<double, kRopesPerLeg> g;
    detail::relay_config_error({{"rope_geometry.ropes", "ropes.rope"},
                                {"rope_geometry.frame.", "ropes.frame_"},
                                {"rope_geometry.thigh_length_m", "patient.thigh.length_m"},
                                {"rope_geometry.shank_length_m", "patient.shank.length_m"},
                                {"rope_geometry.", "ropes."}},
                               [&] {
                                 if (ropes.geometry == RopeGeometrySource::kDefault) {
                                   g = RopeGeometry<double, kRopesPerLeg>::default_for(
                                       leg.thigh.length_m, leg.shank.length_m, hip_height_m(),
                                       ropes.frame);
                                 } else {
                                   g.ropes = ropes.ropes;
                                   g.thigh_length_m = leg.thigh.length_m;
                                   g.shank_length_m = leg.shank.length_m;
                                 }
                                 g.min_rope_length_m = ropes.min_rope_length_m;
                                 g.validate();
                               });
    return g;
  }

  TensionLimits<double, kRopesPerLeg> tension_limits() const { return ropes.tension; }

  SimulationSettings<double> simulation_settings() const {
    SimulationSettings<double> s;
    s.dt_s = simulation.dt_s;
    s.cycles = simulation.cycles;
    s.speed_factor = trajectory.speed_factor;
    return s;
  }

  S7TransportConfig s7_transport_config() const { return transport.s7; }

  /// The session's state predictor: the patient's leg, the ropes, the preload
  /// and [loop] prediction_horizon_s, plc_cycle_s, timed_commands.
  StatePredictorConfig<double> predictor_config() const {
    StatePredictorConfig<double> c;
    c.leg = leg_parameters();
    c.geometry = rope_geometry();
    c.preload_n = tension_limits().min_n.minCoeff();
    c.plc_cycle_s = loop.plc_cycle_s;
    c.horizon_s = loop.prediction_horizon_s;
    c.period_s = simulation.dt_s;
    c.timed_commands = loop.timed_commands;
    return c;
  }

  /// ControlLoop configuration: the [loop] settings, dt, speed and tension bounds.
  ControlLoopConfig<double> control_loop_config() const {
    ControlLoopConfig<double> c;
    c.dt_s = simulation.dt_s;
    c.speed_factor = trajectory.speed_factor;
    c.max_speed_factor = loop.max_speed_factor;
    c.max_speed_change_per_s = loop.max_speed_change_per_s;
    c.io_timeout = std::chrono::microseconds(loop.io_timeout_us);
    c.max_sequence_lag = loop.max_sequence_lag;
    c.command_watchdog_ms =
        static_cast<std::uint16_t>(std::clamp(loop.command_watchdog_ms, 0, 65535));
    c.safe_on_infeasible = loop.safe_on_infeasible;
    c.tension_limits = ropes.tension;
    return c;
  }

  /// The [session] settings as a SessionConfig (its run files left empty).
  SessionConfig session_config() const {
    SessionConfig c;
    c.ramp_s = session.ramp_s;
    c.guidance = session.guidance;
    c.max_late_s = session.max_late_s;
    c.late_fraction = session.late_fraction;
    c.io_periods = session.io_periods;
    return c;
  }

  /// safety.max_stale_s in whole periods of simulation.dt_s.
  int stale_window_periods() const { return whole_periods(safety.max_stale_s, simulation.dt_s); }

  /// SafetySupervisor configuration: the [safety] limits, period simulation.dt_s,
  /// tension bounds of [ropes].
  SupervisorConfig<double, kJointsPerLeg, kRopesPerLeg> supervisor_config() const {
    SupervisorConfig<double, kJointsPerLeg, kRopesPerLeg> c;
    c.period_s = simulation.dt_s;
    c.position_limits = safety.position_limits;
    c.position_margin_rad = safety.position_margin_rad;
    c.trajectory_tolerance_rad = safety.trajectory_tolerance_rad;
    c.max_velocity_rad_s = safety.max_velocity_rad_s;
    c.max_position_jump_rad = safety.max_position_jump_rad;
    c.max_tracking_error_rad = safety.max_tracking_error_rad;
    c.max_torque_nm = safety.max_torque_nm;
    c.tension = ropes.tension;
    c.max_stale_periods = stale_window_periods();
    c.max_write_failures = whole_periods(safety.max_write_failure_s, simulation.dt_s);
    c.hold_last_command_s = safety.hold_last_command_s;
    c.rope_force_tolerance_n = safety.rope_force_tolerance_n;
    c.rope_force_time_s = safety.rope_force_time_s;
    c.max_infeasible_periods = safety.max_infeasible_periods;
    c.check_plc_status = safety.check_plc_status;
    return c;
  }

  /// Every check of every part; throws ConfigError naming the scenario key
  /// path (e.g. "controller.rlc.kp[1]", "ropes.tension_max_n[0]"). Defined in
  /// scenario_checks.hpp.
  void validate() const;

 private:
  // The parts of validate(), in its order (scenario_checks.hpp).
  void validate_patient() const;
  void validate_sides() const;
  void validate_leg_only() const;
  void validate_trajectory() const;
  void validate_controller() const;
  void validate_disturbance() const;
  void validate_ropes() const;
  void validate_safety() const;
  void validate_loop() const;
  void validate_transport() const;
  void validate_windows() const;
  void validate_simulation() const;
  void validate_learning_lead() const;
  void validate_plausibility() const;
  void validate_gait_period() const;
  static constexpr double kLeadFreePeriodS = 0.005;
  static constexpr double kLeadWindow[2] = {0.7, 1.2};
};

}  // namespace rlc

#include "rlc/scenario/scenario_checks.hpp"  // Scenario::validate()
