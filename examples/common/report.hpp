// Output helpers shared by the examples: JSON of parameters and per-cycle
// metrics (nlohmann/json), a trace recorder, a per-cycle table.
#pragma once

#include <rlc/control/control.hpp>
#include <rlc/model/model.hpp>
#include <rlc/sim/closed_loop.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <vector>

namespace rlc::examples {

using nlohmann::json;

template <typename Derived>
json to_json_array(const Eigen::MatrixBase<Derived>& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

inline json to_json(const CycleMetrics<double>& m) {
  return {{"pos_rms_rad", to_json_array(m.pos_rms_rad)},
          {"vel_rms_rad_s", to_json_array(m.vel_rms_rad_s)},
          {"pos_max_rad", to_json_array(m.pos_max_rad)},
          {"torque_peak_nm", to_json_array(m.torque_peak_nm)}};
}

inline json to_json(const SimulationResult<double>& r) {
  json cycles = json::array();
  for (const auto& m : r.cycles) cycles.push_back(to_json(m));
  return {{"cycles", cycles},
          {"fault_periods", r.fault_periods},
          {"saturated_periods", r.saturated_periods},
          {"diverged", r.diverged}};
}

inline json to_json(const SegmentParameters<double>& s) {
  return {{"mass_kg", s.mass_kg},
          {"length_m", s.length_m},
          {"com_m", s.com_m},
          {"inertia_com_kgm2", s.inertia_com_kgm2}};
}

inline json to_json(const LegParameters<double>& p) {
  return {{"thigh", to_json(p.thigh)},
          {"shank", to_json(p.shank)},
          {"gravity_m_s2", p.gravity_m_s2},
          {"stiffness_nm_rad", to_json_array(p.stiffness_nm_rad)},
          {"neutral_angle_rad", to_json_array(p.neutral_angle_rad)},
          {"damping_nms_rad", to_json_array(p.damping_nms_rad)},
          {"end_of_range_enabled", p.end_of_range.enabled}};
}

inline json to_json(const RlcGains<double, 2>& g) {
  return {{"lambda", to_json_array(g.lambda)},
          {"kp", to_json_array(g.kp)},
          {"ks", to_json_array(g.ks)},
          {"basis_size", g.basis_size},
          {"theta", g.theta},
          {"k_max_nm", to_json_array(g.k_max_nm)},
          {"psi", g.psi},
          {"h", "1/(1+t)^2"},
          {"l_max", to_json_array(g.l_max)},
          {"l_initial", to_json_array(g.l_initial)},
          {"robust", g.robust == RobustTerm::kSign ? "sgn" : "boundary_layer"},
          {"boundary_layer_rad_s", g.boundary_layer_rad_s},
          {"guidance", g.guidance},
          {"tau_max_nm", to_json_array(g.tau_max_nm)},
          {"max_tracking_error_rad", g.max_tracking_error_rad},
          {"freeze_learning_on_saturation", g.freeze_learning_on_saturation}};
}

inline json to_json(const PdGains<double, 2>& g) {
  return {{"kp", to_json_array(g.kp)},
          {"kd", to_json_array(g.kd)},
          {"tau_max_nm", to_json_array(g.tau_max_nm)},
          {"max_tracking_error_rad", g.max_tracking_error_rad}};
}

/// Observer that keeps every sample (memory reserved up front).
struct TraceRecorder {
  std::vector<SimulationSample<double>> samples;
  explicit TraceRecorder(std::size_t expected) { samples.reserve(expected); }
  void operator()(const SimulationSample<double>& s) { samples.push_back(s); }
};

/// Prints "cycle | PD hip knee | RLC hip knee" position RMS in degrees.
inline void print_cycle_table(const SimulationResult<double>& pd,
                              const SimulationResult<double>& rlc) {
  std::printf("%5s | %-23s | %-23s\n", "", "PD pos RMS [deg]", "RLC pos RMS [deg]");
  std::printf("%5s | %11s %11s | %11s %11s\n", "cycle", "hip", "knee", "hip", "knee");
  for (std::size_t c = 0; c < pd.cycles.size() && c < rlc.cycles.size(); ++c) {
    const auto& p = pd.cycles[c].pos_rms_rad;
    const auto& r = rlc.cycles[c].pos_rms_rad;
    std::printf("%5zu | %11.5f %11.5f | %11.5f %11.5f\n", c + 1, rad_to_deg(p[0]), rad_to_deg(p[1]),
                rad_to_deg(r[0]), rad_to_deg(r[1]));
  }
}

}  // namespace rlc::examples
