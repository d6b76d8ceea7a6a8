// Field-by-field, bit-exact comparison of scenarios and of the library
// structs they build (a double equals another only when its 64 bits do, so
// -0.0 ≠ +0.0 and every rounding difference shows).
#pragma once

#include <gtest/gtest.h>

#include <rlc/scenario/scenario.hpp>

#include <bit>
#include <cstdint>
#include <optional>
#include <string>
#include <tuple>

namespace rlc::test {

inline void same(double a, double b, const std::string& what) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a), std::bit_cast<std::uint64_t>(b))
      << what << ": " << a << " vs " << b;
}

template <typename T>
requires(std::is_integral_v<T> || std::is_enum_v<T>) void same(T a, T b, const std::string& what) {
  EXPECT_EQ(a, b) << what;
}

inline void same(const std::string& a, const std::string& b, const std::string& what) {
  EXPECT_EQ(a, b) << what;
}

template <typename Derived>
void same(const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Derived>& b,
          const std::string& what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      same(a(i, j), b(i, j), what + "(" + std::to_string(i) + "," + std::to_string(j) + ")");
}

inline void same(const std::optional<double>& a, const std::optional<double>& b,
                 const std::string& what) {
  ASSERT_EQ(a.has_value(), b.has_value()) << what;
  if (a) same(*a, *b, what);
}

template <typename T>
void same(const std::vector<T>& a, const std::vector<T>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) same(a[i], b[i], what + "[" + std::to_string(i) + "]");
}

template <int Order>
void same(const FourierSeries<double, Order>& a, const FourierSeries<double, Order>& b,
          const std::string& what) {
  same(a.a0, b.a0, what + ".a0");
  for (int k = 0; k < Order; ++k) {
    same(a.a[k], b.a[k], what + ".a[" + std::to_string(k) + "]");
    same(a.b[k], b.b[k], what + ".b[" + std::to_string(k) + "]");
  }
}

inline void same(const SegmentParameters<double>& a, const SegmentParameters<double>& b,
                 const std::string& w) {
  same(a.mass_kg, b.mass_kg, w + ".mass_kg");
  same(a.length_m, b.length_m, w + ".length_m");
  same(a.com_m, b.com_m, w + ".com_m");
  same(a.inertia_com_kgm2, b.inertia_com_kgm2, w + ".inertia_com_kgm2");
}

inline void same(const EndOfRangeParameters<double>& a, const EndOfRangeParameters<double>& b,
                 const std::string& w) {
  same(a.enabled, b.enabled, w + ".enabled");
  same(a.lower_angle_rad, b.lower_angle_rad, w + ".lower_angle_rad");
  same(a.upper_angle_rad, b.upper_angle_rad, w + ".upper_angle_rad");
  same(a.lower_gain_nm, b.lower_gain_nm, w + ".lower_gain_nm");
  same(a.upper_gain_nm, b.upper_gain_nm, w + ".upper_gain_nm");
  same(a.lower_rate_per_rad, b.lower_rate_per_rad, w + ".lower_rate_per_rad");
  same(a.upper_rate_per_rad, b.upper_rate_per_rad, w + ".upper_rate_per_rad");
}

inline void same(const LegParameters<double>& a, const LegParameters<double>& b,
                 const std::string& w) {
  same(a.thigh, b.thigh, w + ".thigh");
  same(a.shank, b.shank, w + ".shank");
  same(a.gravity_m_s2, b.gravity_m_s2, w + ".gravity_m_s2");
  same(a.stiffness_nm_rad, b.stiffness_nm_rad, w + ".stiffness_nm_rad");
  same(a.neutral_angle_rad, b.neutral_angle_rad, w + ".neutral_angle_rad");
  same(a.damping_nms_rad, b.damping_nms_rad, w + ".damping_nms_rad");
  same(a.end_of_range, b.end_of_range, w + ".end_of_range");
}

inline void same(const RlcGains<double, 2>& a, const RlcGains<double, 2>& b, const std::string& w) {
  same(a.lambda, b.lambda, w + ".lambda");
  same(a.kp, b.kp, w + ".kp");
  same(a.ks, b.ks, w + ".ks");
  same(a.basis_size, b.basis_size, w + ".basis_size");
  same(a.theta, b.theta, w + ".theta");
  same(a.theta_per_function, b.theta_per_function, w + ".theta_per_function");
  same(a.k_max_nm, b.k_max_nm, w + ".k_max_nm");
  same(a.smoothing_per_cycle, b.smoothing_per_cycle, w + ".smoothing_per_cycle");
  same(a.psi, b.psi, w + ".psi");
  same(a.dead_zone_rad_s, b.dead_zone_rad_s, w + ".dead_zone_rad_s");
  same(a.l_max, b.l_max, w + ".l_max");
  same(a.l_initial, b.l_initial, w + ".l_initial");
  same(a.robust, b.robust, w + ".robust");
  same(a.boundary_layer_rad_s, b.boundary_layer_rad_s, w + ".boundary_layer_rad_s");
  same(a.guidance, b.guidance, w + ".guidance");
  same(a.tau_max_nm, b.tau_max_nm, w + ".tau_max_nm");
  same(a.max_tracking_error_rad, b.max_tracking_error_rad, w + ".max_tracking_error_rad");
  same(a.max_dt_s, b.max_dt_s, w + ".max_dt_s");
  same(a.freeze_learning_on_saturation, b.freeze_learning_on_saturation,
       w + ".freeze_learning_on_saturation");
  same(a.learning_lead_s, b.learning_lead_s, w + ".learning_lead_s");
}

inline void same(const PdGains<double, 2>& a, const PdGains<double, 2>& b, const std::string& w) {
  same(a.kp, b.kp, w + ".kp");
  same(a.kd, b.kd, w + ".kd");
  same(a.tau_max_nm, b.tau_max_nm, w + ".tau_max_nm");
  same(a.max_tracking_error_rad, b.max_tracking_error_rad, w + ".max_tracking_error_rad");
  same(a.max_dt_s, b.max_dt_s, w + ".max_dt_s");
}

inline void same(const RopeAttachment<double>& a, const RopeAttachment<double>& b,
                 const std::string& w) {
  same(a.anchor_m, b.anchor_m, w + ".anchor_m");
  same(a.segment, b.segment, w + ".segment");
  same(a.along_m, b.along_m, w + ".along_m");
  same(a.across_m, b.across_m, w + ".across_m");
}

inline void same(const RopeGeometry<double, 6>& a, const RopeGeometry<double, 6>& b,
                 const std::string& w) {
  for (std::size_t i = 0; i < 6; ++i)
    same(a.ropes[i], b.ropes[i], w + ".ropes[" + std::to_string(i) + "]");
  same(a.thigh_length_m, b.thigh_length_m, w + ".thigh_length_m");
  same(a.shank_length_m, b.shank_length_m, w + ".shank_length_m");
  same(a.min_rope_length_m, b.min_rope_length_m, w + ".min_rope_length_m");
}

inline void same(const TensionLimits<double, 6>& a, const TensionLimits<double, 6>& b,
                 const std::string& w) {
  same(a.min_n, b.min_n, w + ".min_n");
  same(a.max_n, b.max_n, w + ".max_n");
  same(a.reference(), b.reference(), w + ".reference");
}

inline void same(const SupervisorConfig<double, 2, 6>& a, const SupervisorConfig<double, 2, 6>& b,
                 const std::string& w) {
  same(a.period_s, b.period_s, w + ".period_s");
  same(a.position_limits.lower_rad, b.position_limits.lower_rad, w + ".lower_rad");
  same(a.position_limits.upper_rad, b.position_limits.upper_rad, w + ".upper_rad");
  same(a.position_margin_rad, b.position_margin_rad, w + ".position_margin_rad");
  same(a.trajectory_tolerance_rad, b.trajectory_tolerance_rad, w + ".trajectory_tolerance_rad");
  same(a.max_velocity_rad_s, b.max_velocity_rad_s, w + ".max_velocity_rad_s");
  same(a.max_position_jump_rad, b.max_position_jump_rad, w + ".max_position_jump_rad");
  same(a.max_tracking_error_rad, b.max_tracking_error_rad, w + ".max_tracking_error_rad");
  same(a.max_torque_nm, b.max_torque_nm, w + ".max_torque_nm");
  same(a.tension, b.tension, w + ".tension");
  same(a.max_stale_periods, b.max_stale_periods, w + ".max_stale_periods");
  same(a.max_write_failures, b.max_write_failures, w + ".max_write_failures");
  same(a.max_infeasible_periods, b.max_infeasible_periods, w + ".max_infeasible_periods");
  same(a.check_plc_status, b.check_plc_status, w + ".check_plc_status");
}

inline void same(const ControlLoopConfig<double>& a, const ControlLoopConfig<double>& b,
                 const std::string& w) {
  same(a.dt_s, b.dt_s, w + ".dt_s");
  same(a.speed_factor, b.speed_factor, w + ".speed_factor");
  same(a.max_speed_factor, b.max_speed_factor, w + ".max_speed_factor");
  same(a.start_phase, b.start_phase, w + ".start_phase");
  same(a.io_timeout.count(), b.io_timeout.count(), w + ".io_timeout");
  same(a.max_sequence_lag, b.max_sequence_lag, w + ".max_sequence_lag");
  same(a.safe_on_infeasible, b.safe_on_infeasible, w + ".safe_on_infeasible");
  same(a.tension_limits, b.tension_limits, w + ".tension_limits");
}

inline void same(const S7TransportConfig& a, const S7TransportConfig& b, const std::string& w) {
  same(a.client.host, b.client.host, w + ".host");
  same(a.client.port, b.client.port, w + ".port");
  same(a.client.connection_type, b.client.connection_type, w + ".connection_type");
  same(a.client.rack, b.client.rack, w + ".rack");
  same(a.client.slot, b.client.slot, w + ".slot");
  same(a.client.local_tsap, b.client.local_tsap, w + ".local_tsap");
  same(a.client.requested_pdu, b.client.requested_pdu, w + ".requested_pdu");
  same(a.client.connect_timeout.count(), b.client.connect_timeout.count(), w + ".connect_timeout");
  same(a.client.stale_reply_timeout.count(), b.client.stale_reply_timeout.count(),
       w + ".stale_reply_timeout");
  same(a.client.auto_reconnect, b.client.auto_reconnect, w + ".auto_reconnect");
  same(a.client.reconnect_interval.count(), b.client.reconnect_interval.count(),
       w + ".reconnect_interval");
  same(a.command_db, b.command_db, w + ".command_db");
  same(a.command_offset, b.command_offset, w + ".command_offset");
  same(a.feedback_db, b.feedback_db, w + ".feedback_db");
  same(a.feedback_offset, b.feedback_offset, w + ".feedback_offset");
}

inline void same(const std::optional<LegSideScenario>& a, const std::optional<LegSideScenario>& b,
                 const std::string& w) {
  ASSERT_EQ(a.has_value(), b.has_value()) << w;
  if (!a) return;
  same(a->height_m, b->height_m, w + ".height_m");
  same(a->mass_kg, b->mass_kg, w + ".mass_kg");
  for (const auto& [name, x, y] :
       {std::tuple{".stiffness_nm_rad", &a->stiffness_nm_rad, &b->stiffness_nm_rad},
        std::tuple{".damping_nms_rad", &a->damping_nms_rad, &b->damping_nms_rad}}) {
    ASSERT_EQ(x->has_value(), y->has_value()) << w << name;
    if (x->has_value()) same(**x, **y, w + name);
  }
  same(a->disturbance_scale, b->disturbance_scale, w + ".disturbance_scale");
}

inline void same(const SegmentOverride& a, const SegmentOverride& b, const std::string& w) {
  same(a.mass_kg, b.mass_kg, w + ".mass_kg");
  same(a.length_m, b.length_m, w + ".length_m");
  same(a.com_m, b.com_m, w + ".com_m");
  same(a.inertia_com_kgm2, b.inertia_com_kgm2, w + ".inertia_com_kgm2");
}

/// Every field of two scenarios.
inline void same(const Scenario& a, const Scenario& b, const std::string& w = "scenario") {
  same(a.description, b.description, w + ".description");
  const auto &pa = a.patient, &pb = b.patient;
  same(pa.height_m, pb.height_m, w + ".patient.height_m");
  same(pa.mass_kg, pb.mass_kg, w + ".patient.mass_kg");
  same(pa.thigh, pb.thigh, w + ".patient.thigh");
  same(pa.shank, pb.shank, w + ".patient.shank");
  same(pa.left, pb.left, w + ".patient.left");
  same(pa.right, pb.right, w + ".patient.right");
  same(a.bilateral.right_phase_offset, b.bilateral.right_phase_offset,
       w + ".bilateral.right_phase_offset");
  same(pa.gravity_m_s2, pb.gravity_m_s2, w + ".patient.gravity_m_s2");
  same(pa.stiffness_nm_rad, pb.stiffness_nm_rad, w + ".patient.stiffness_nm_rad");
  same(pa.neutral_angle_rad, pb.neutral_angle_rad, w + ".patient.neutral_angle_rad");
  same(pa.damping_nms_rad, pb.damping_nms_rad, w + ".patient.damping_nms_rad");
  same(pa.end_of_range, pb.end_of_range, w + ".patient.end_of_range");

  const auto &ta = a.trajectory, &tb = b.trajectory;
  same(ta.source, tb.source, w + ".trajectory.source");
  same(ta.hip_deg, tb.hip_deg, w + ".trajectory.hip_deg");
  same(ta.knee_deg, tb.knee_deg, w + ".trajectory.knee_deg");
  same(ta.omega_rad_s, tb.omega_rad_s, w + ".trajectory.omega_rad_s");
  same(ta.speed_factor, tb.speed_factor, w + ".trajectory.speed_factor");

  same(a.controller.type, b.controller.type, w + ".controller.type");
  // The gains as the scenario hands them out (their tracking guard comes from [safety]).
  same(a.rlc_gains(), b.rlc_gains(), w + ".controller.rlc");
  same(a.controller.pd_source, b.controller.pd_source, w + ".controller.pd_source");
  same(a.pd_gains(), b.pd_gains(), w + ".controller.pd");

  const auto &da = a.disturbance, &db = b.disturbance;
  same(da.type, db.type, w + ".disturbance.type");
  same(da.step.amplitude_nm, db.step.amplitude_nm, w + ".disturbance.step.amplitude_nm");
  same(da.step.duty_fraction, db.step.duty_fraction, w + ".disturbance.step.duty_fraction");
  same(da.step.start_phase, db.step.start_phase, w + ".disturbance.step.start_phase");
  same(da.smooth.offset_nm, db.smooth.offset_nm, w + ".disturbance.smooth.offset_nm");
  same(da.smooth.cos_nm, db.smooth.cos_nm, w + ".disturbance.smooth.cos_nm");
  same(da.smooth.sin_nm, db.smooth.sin_nm, w + ".disturbance.smooth.sin_nm");
  same(da.noise.position_sigma_rad, db.noise.position_sigma_rad, w + ".noise.position_sigma_rad");
  same(da.noise.velocity_sigma_rad_s, db.noise.velocity_sigma_rad_s,
       w + ".noise.velocity_sigma_rad_s");
  same(da.noise.seed, db.noise.seed, w + ".noise.seed");

  const auto &ra = a.ropes, &rb = b.ropes;
  same(ra.geometry, rb.geometry, w + ".ropes.geometry");
  same(ra.hip_height_m, rb.hip_height_m, w + ".ropes.hip_height_m");
  same(ra.frame.length_m, rb.frame.length_m, w + ".ropes.frame.length_m");
  same(ra.frame.width_m, rb.frame.width_m, w + ".ropes.frame.width_m");
  same(ra.frame.height_m, rb.frame.height_m, w + ".ropes.frame.height_m");
  same(ra.min_rope_length_m, rb.min_rope_length_m, w + ".ropes.min_rope_length_m");
  for (std::size_t i = 0; i < 6; ++i)
    same(ra.ropes[i], rb.ropes[i], w + ".ropes.rope[" + std::to_string(i) + "]");
  same(ra.tension, rb.tension, w + ".ropes.tension");

  const auto &sa = a.safety, &sb = b.safety;
  same(sa.position_limits.lower_rad, sb.position_limits.lower_rad, w + ".safety.lower_rad");
  same(sa.position_limits.upper_rad, sb.position_limits.upper_rad, w + ".safety.upper_rad");
  same(sa.position_margin_rad, sb.position_margin_rad, w + ".safety.position_margin_rad");
  same(sa.trajectory_tolerance_rad, sb.trajectory_tolerance_rad, w + ".safety.trajectory_tol");
  same(sa.max_velocity_rad_s, sb.max_velocity_rad_s, w + ".safety.max_velocity_rad_s");
  same(sa.max_position_jump_rad, sb.max_position_jump_rad, w + ".safety.max_position_jump_rad");
  same(sa.max_tracking_error_rad, sb.max_tracking_error_rad, w + ".safety.max_tracking_error");
  same(sa.max_torque_nm, sb.max_torque_nm, w + ".safety.max_torque_nm");
  same(sa.max_stale_s, sb.max_stale_s, w + ".safety.max_stale_s");
  same(sa.max_write_failure_s, sb.max_write_failure_s, w + ".safety.max_write_failure_s");
  same(sa.max_infeasible_periods, sb.max_infeasible_periods, w + ".safety.max_infeasible");
  same(sa.check_plc_status, sb.check_plc_status, w + ".safety.check_plc_status");

  same(a.loop.max_speed_factor, b.loop.max_speed_factor, w + ".loop.max_speed_factor");
  same(a.loop.max_speed_change_per_s, b.loop.max_speed_change_per_s,
       w + ".loop.max_speed_change_per_s");
  same(a.loop.io_timeout_us, b.loop.io_timeout_us, w + ".loop.io_timeout_us");
  same(a.loop.max_sequence_lag, b.loop.max_sequence_lag, w + ".loop.max_sequence_lag");
  same(a.loop.safe_on_infeasible, b.loop.safe_on_infeasible, w + ".loop.safe_on_infeasible");
  same(a.loop.prediction_horizon_s, b.loop.prediction_horizon_s, w + ".loop.prediction_horizon_s");
  same(a.loop.plc_cycle_s, b.loop.plc_cycle_s, w + ".loop.plc_cycle_s");
  same(a.loop.timed_commands, b.loop.timed_commands, w + ".loop.timed_commands");
  same(a.loop.command_watchdog_ms, b.loop.command_watchdog_ms, w + ".loop.command_watchdog_ms");
  same(a.session.ramp_s, b.session.ramp_s, w + ".session.ramp_s");
  same(a.session.guidance, b.session.guidance, w + ".session.guidance");
  same(a.session.max_late_s, b.session.max_late_s, w + ".session.max_late_s");
  same(a.session.late_fraction, b.session.late_fraction, w + ".session.late_fraction");
  same(a.session.io_periods, b.session.io_periods, w + ".session.io_periods");

  same(a.transport.kind, b.transport.kind, w + ".transport.kind");
  same(a.transport.s7, b.transport.s7, w + ".transport.s7");

  same(a.simulation.dt_s, b.simulation.dt_s, w + ".simulation.dt_s");
  same(a.simulation.cycles, b.simulation.cycles, w + ".simulation.cycles");
  same(a.simulation.output_dir, b.simulation.output_dir, w + ".simulation.output_dir");
}

}  // namespace rlc::test
