// Scenario::validate(): every library check of every part, relayed to the
// scenario's key paths, the field tables' bounds (fields.hpp) and the checks
// that span keys. Included by scenario.hpp; use that header.
#pragma once

#include "rlc/scenario/fields.hpp"
#include "rlc/scenario/scenario.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>

namespace rlc {

inline void Scenario::validate() const {
  validate_patient();
  validate_trajectory();
  validate_controller();
  validate_disturbance();
  validate_ropes();
  validate_simulation();
  validate_windows();
  validate_safety();
  validate_loop();
  session_config().validate();
  validate_transport();
  validate_plausibility();
}

inline void Scenario::validate_patient() const {
  // Not a structured binding: clang before 16 cannot capture one in a lambda.
  for (const auto& entry :
       {std::pair{"patient.thigh", &patient.thigh}, std::pair{"patient.shank", &patient.shank}}) {
    const SegmentOverride& seg = *entry.second;
    check_fields(entry.first, FieldCheck::kDomain,
                 [&](auto&& f) { scenario_fields::segment_fields(seg, f); });
  }
  const auto leg = leg_parameters();
  detail::relay_config_error({{"", "patient."}}, [&] { leg.validate(); });
  validate_sides();
}

inline void Scenario::validate_sides() const {
  if (patient.left.has_value() != patient.right.has_value()) {
    const char* missing = patient.left ? "patient.right" : "patient.left";
    detail::throw_config_error(missing, "missing",
                               "a bilateral scenario needs both [patient.left] and "
                               "[patient.right]");
  }
  if (!is_bilateral()) return;
  check_fields("bilateral", FieldCheck::kDomain,
               [&](auto&& f) { scenario_fields::bilateral_fields(bilateral, f); });
  for (const LegSide side : {LegSide::kLeft, LegSide::kRight}) {
    const std::string name = "patient." + std::string(to_string(side));
    const LegSideScenario& o = side == LegSide::kLeft ? *patient.left : *patient.right;
    check_fields(name, FieldCheck::kDomain, [&](auto&& f) { scenario_fields::side_fields(o, f); });
    detail::relay_config_error({{"patient.", name + "."}},
                               [&] { leg_scenario(side).validate_leg_only(); });
  }
}

/// A side's patient values (validate_patient and the plausibility bounds of [patient]).
inline void Scenario::validate_leg_only() const {
  validate_patient();
  check_fields("patient", FieldCheck::kPlausible,
               [&](auto&& f) { scenario_fields::patient_fields(patient, f); });
}

inline void Scenario::validate_trajectory() const {
  if (trajectory.source == TrajectorySource::kCoefficients) {
    for (const auto& [name, s] : {std::pair{"trajectory.hip", &trajectory.hip_deg},
                                  std::pair{"trajectory.knee", &trajectory.knee_deg}}) {
      const std::string p(name);
      require_finite(p + ".a0_deg", s->a0);
      for (int n = 0; n < kScenarioHarmonics; ++n) {
        require_finite(detail::indexed(p + ".a_deg", n), s->a[static_cast<std::size_t>(n)]);
        require_finite(detail::indexed(p + ".b_deg", n), s->b[static_cast<std::size_t>(n)]);
      }
    }
  }
  check_fields("trajectory", FieldCheck::kDomain,
               [&](auto&& f) { scenario_fields::trajectory_fields(trajectory, f); });
  detail::relay_config_error({{"trajectory.joint0.coefficients", "trajectory.hip"},
                              {"trajectory.joint1.coefficients", "trajectory.knee"}},
                             [&] { (void)joint_trajectory(); });
}

inline void Scenario::validate_controller() const {
  if (!is_registered_controller(controller.type))
    detail::throw_config_error(
        "controller.type", controller.type,
        "unknown controller (expected " + registered_controller_names() + ")");
  const auto& g = controller.rlc;
  detail::relay_config_error({{"rlc.", "controller.rlc."}}, [&] { g.validate(); });
  // boundary_layer_rad_s is used only with the boundary-layer robust term,
  // but kept sane so that switching `robust` is a one-word edit.
  check_fields("controller.rlc", FieldCheck::kDomain,
               [&](auto&& f) { scenario_fields::rlc_fields(g, f); });
  if (controller.pd_source == PdGainSource::kExplicit)
    detail::relay_config_error({{"pd.", "controller.pd."}}, [&] { controller.pd.validate(); });
  else
    detail::relay_config_error({{"pd.", "controller.rlc."}},
                               [&] { pd_gains_matching(g).validate(); });
}

inline void Scenario::validate_disturbance() const {
  (void)disturbance_model();
  (void)measurement_noise();
  if (disturbance.noise.seed > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    detail::throw_config_error("disturbance.noise.seed", disturbance.noise.seed,
                               "must be < 2^63 (a TOML integer)");
}

inline void Scenario::validate_ropes() const {
  if (ropes.hip_height_m) require_positive("ropes.hip_height_m", *ropes.hip_height_m);
  check_fields("ropes", FieldCheck::kDomain,
               [&](auto&& f) { scenario_fields::frame_fields(ropes.frame, f); });
  for (int i = 0; i < kRopesPerLeg; ++i)
    if (ropes.ropes[static_cast<std::size_t>(i)].segment != LegSegment::kThigh &&
        ropes.ropes[static_cast<std::size_t>(i)].segment != LegSegment::kShank)
      detail::throw_config_error(detail::indexed("ropes.rope", i) + ".segment",
                                 static_cast<int>(ropes.ropes[static_cast<std::size_t>(i)].segment),
                                 "must be thigh or shank");
  (void)rope_geometry();
  detail::relay_config_error({{"tension_limits.min_n", "ropes.tension_min_n"},
                              {"tension_limits.max_n", "ropes.tension_max_n"},
                              {"tension_limits.reference_n", "ropes.tension_ref_n"}},
                             [&] { ropes.tension.validate(); });
}

/// The limits, and the desired gait inside the range of motion (the
/// supervisor refuses it otherwise).
inline void Scenario::validate_safety() const {
  check_fields("safety", FieldCheck::kDomain,
               [&](auto&& f) { scenario_fields::safety_fields(safety, f); });
  detail::relay_config_error(
      {{"supervisor.position_limits.lower_rad", "safety.position_lower_rad"},
       {"supervisor.position_limits.upper_rad", "safety.position_upper_rad"},
       {"supervisor.period_s", "simulation.dt_s"},
       {"tension_limits.min_n", "ropes.tension_min_n"},
       {"tension_limits.max_n", "ropes.tension_max_n"},
       {"tension_limits.reference_n", "ropes.tension_ref_n"},
       {"supervisor.trajectory.joint", "trajectory.joint"},
       {"supervisor.", "safety."}},
      [&] {
        const SafetySupervisor<double, kJointsPerLeg, kRopesPerLeg> supervisor(supervisor_config());
        supervisor.check_trajectory(joint_trajectory());
      });
}

inline void Scenario::validate_loop() const {
  check_fields("loop", FieldCheck::kDomain,
               [&](auto&& f) { scenario_fields::loop_fields(loop, f); });
  if (loop.timed_commands && !(loop.prediction_horizon_s > 0))
    detail::throw_config_error("loop.timed_commands", "true",
                               "needs loop.prediction_horizon_s > 0 (the sample-to-command delay)");
  detail::relay_config_error({{"loop.dt_s", "simulation.dt_s"},
                              {"loop.speed_factor", "trajectory.speed_factor"},
                              {"tension_limits.min_n", "ropes.tension_min_n"},
                              {"tension_limits.max_n", "ropes.tension_max_n"},
                              {"tension_limits.reference_n", "ropes.tension_ref_n"}},
                             [&] { control_loop_config().validate(); });
}

inline void Scenario::validate_transport() const {
  const auto& c = transport.s7.client;
  if (c.host.empty())
    detail::throw_config_error("transport.s7.host", "\"\"",
                               "must name the PLC (IPv4 or host name)");
  if (choice(c.connection_type, kConnectionTypeNames).name().empty())
    detail::throw_config_error("transport.s7.connection_type", static_cast<int>(c.connection_type),
                               "must be " + choice(c.connection_type, kConnectionTypeNames).list());
  const auto& t = transport.s7;
  check_fields("transport.s7", FieldCheck::kDomain,
               [&](auto&& f) { scenario_fields::s7_fields(t, f); });
  if (t.command_offset % 2 != 0)
    detail::throw_config_error("transport.s7.command_offset", t.command_offset, "must be even");
  if (t.feedback_offset % 2 != 0)
    detail::throw_config_error("transport.s7.feedback_offset", t.feedback_offset, "must be even");
}

/// The [safety] windows and the session's late window are set in seconds
/// and counted in periods: under one period is refused (at 10 ms the 1 kHz
/// defaults would bridge nothing).
inline void Scenario::validate_windows() const {
  for (const auto& [key, window_s] : {std::pair{"safety.max_stale_s", safety.max_stale_s},
                                      {"safety.hold_last_command_s", safety.hold_last_command_s},
                                      {"safety.max_write_failure_s", safety.max_write_failure_s},
                                      {"session.max_late_s", session.max_late_s}})
    require_zero_or_a_period(key, window_s, "simulation.dt_s", simulation.dt_s);
}

inline void Scenario::validate_simulation() const {
  check_fields("simulation", FieldCheck::kDomain,
               [&](auto&& f) { scenario_fields::simulation_fields(simulation, f); });
  if (simulation.output_dir.empty())
    detail::throw_config_error("simulation.output_dir", "\"\"", "must name a folder");
  // A period longer than the controllers accept would make every step a fault.
  if (simulation.dt_s > controller.rlc.max_dt_s)
    detail::throw_config_error(
        "simulation.dt_s", simulation.dt_s,
        "exceeds controller.rlc.max_dt_s = " + std::to_string(controller.rlc.max_dt_s) +
            " (every control period would be a fault; the built-in gains were measured "
            "stable up to 10 ms, ARCHITECTURE.md)");
  if (simulation.dt_s > pd_gains().max_dt_s)
    detail::throw_config_error("simulation.dt_s", simulation.dt_s,
                               "exceeds the PD max_dt_s (every control period would be a fault)");
  validate_learning_lead();
}

/// Above 5 ms the torque of a period acts over the whole period after its
/// sample: without reading D-hat about a period ahead, eq. (18) learns out
/// of phase and k-hat drifts (measured: ARCHITECTURE.md, "Learning at a
/// long period").
inline void Scenario::validate_learning_lead() const {
  const double dt = simulation.dt_s, lead = controller.rlc.learning_lead_s;
  if (dt <= kLeadFreePeriodS || controller.rlc.theta == 0) return;
  const double lo = kLeadWindow[0] * dt, hi = kLeadWindow[1] * dt;
  if (lead >= lo - 1e-12 && lead <= hi + 1e-12) return;
  detail::throw_config_error("controller.rlc.learning_lead_s", lead,
                             "must lie in [0.7, 1.2] x simulation.dt_s = [" + std::to_string(lo) +
                                 ", " + std::to_string(hi) +
                                 "] s at a period above 5 ms (else the learned profile drifts)");
}

/// Physical plausibility: values the library accepts as numbers but no
/// patient, drive or PLC can have (a typo, a unit slip). The fixed bounds
/// are the tables' (scenario/fields.hpp, each with its reason); here are
/// those that follow the control period.
inline void Scenario::validate_plausibility() const {
  const auto plausible = [](std::string_view table, auto walk) {
    check_fields(table, FieldCheck::kPlausible, walk);
  };
  plausible("simulation", [&](auto&& f) { scenario_fields::simulation_fields(simulation, f); });
  validate_gait_period();
  plausible("patient", [&](auto&& f) { scenario_fields::patient_fields(patient, f); });
  const auto& g = controller.rlc;
  plausible("controller.rlc", [&](auto&& f) { scenario_fields::rlc_fields(g, f); });
  const double dt = simulation.dt_s;
  // A controller must refuse periods far longer than the loop's; 0.1 s is
  // the slowest loop that can follow a gait.
  const FieldBound period =
      field_bounds::within(dt, 0.1, "the longest accepted period: from simulation.dt_s to 0.1 s");
  detail::check_bound("controller.rlc.max_dt_s", period, g.max_dt_s);
  if (controller.pd_source == PdGainSource::kExplicit) {
    plausible("controller.pd", [&](auto&& f) { scenario_fields::pd_fields(controller.pd, f); });
    detail::check_bound("controller.pd.max_dt_s", period, controller.pd.max_dt_s);
  }
  plausible("disturbance.step",
            [&](auto&& f) { scenario_fields::step_fields(disturbance.step, f); });
  plausible("disturbance.smooth",
            [&](auto&& f) { scenario_fields::smooth_fields(disturbance.smooth, f); });
  const FieldBound load = field_bounds::joint_load();
  for (Eigen::Index j = 0; j < disturbance.smooth.cos_nm.rows(); ++j) {
    detail::check_bound(detail::indexed("disturbance.smooth.cos_nm", j), load,
                        disturbance.smooth.cos_nm.row(j).transpose().eval());
    detail::check_bound(detail::indexed("disturbance.smooth.sin_nm", j), load,
                        disturbance.smooth.sin_nm.row(j).transpose().eval());
  }
  plausible("disturbance.noise",
            [&](auto&& f) { scenario_fields::noise_fields(disturbance.noise, f); });
  plausible("ropes", [&](auto&& f) { scenario_fields::ropes_fields(ropes, f); });
  plausible("ropes", [&](auto&& f) { scenario_fields::frame_fields(ropes.frame, f); });
  plausible("safety", [&](auto&& f) { scenario_fields::safety_fields(safety, f); });
  plausible("loop", [&](auto&& f) { scenario_fields::loop_fields(loop, f); });

  // One data block for both directions would let the feedback read back
  // the command (or the PLC overwrite it).
  if (transport.s7.command_db == transport.s7.feedback_db)
    detail::throw_config_error("transport.s7.feedback_db", transport.s7.feedback_db,
                               "must differ from transport.s7.command_db (one DB per direction)");
}

/// Gait period 2π/(ω·speed): at least 100 control periods (else the gait
/// is sampled too coarsely to track), at most 120 s (no gait is slower).
inline void Scenario::validate_gait_period() const {
  const double min_period_s = 100 * simulation.dt_s, max_period_s = 120.0;
  const double two_pi = 2 * std::numbers::pi;
  detail::check_bound(
      "trajectory.omega_rad_s",
      field_bounds::within(two_pi / max_period_s, two_pi / min_period_s,
                           "the gait period 2 pi/omega must be 100 control periods to 120 s"),
      trajectory.omega_rad_s);
  const double w = trajectory.omega_rad_s;
  detail::check_bound(
      "trajectory.speed_factor",
      field_bounds::within(
          two_pi / (max_period_s * w), two_pi / (min_period_s * w),
          "the gait period 2 pi/(omega speed) must be 100 control periods to 120 s"),
      trajectory.speed_factor);
}

}  // namespace rlc
