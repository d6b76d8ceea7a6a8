// Output helpers shared by the examples: JSON of parameters and per-cycle
// metrics (nlohmann/json), a one-cycle recorder, the run watch that reports a
// diverged or faulted run, a per-cycle table.
#pragma once

#include <rlc/control/control.hpp>
#include <rlc/model/model.hpp>
#include <rlc/sim/closed_loop.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <ostream>
#include <string>
#include <utility>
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

/// The run without its per-cycle metrics: "cycles" holds `cycles_placeholder`,
/// which dump_with_cycles() replaces while writing (no JSON tree per cycle).
inline json to_json(const SimulationResult<double>& r, const std::string& cycles_placeholder) {
  return {{"cycles", cycles_placeholder},
          {"fault_periods", r.fault_periods},
          {"saturated_periods", r.saturated_periods},
          {"diverged", r.diverged}};
}

/// Writes `doc.dump(2)` with each placeholder string replaced by the array of
/// its cycles' metrics, formatted exactly as dump(2) would, one cycle at a
/// time: memory does not grow with the number of cycles.
inline void dump_with_cycles(
    std::ostream& out, const json& doc,
    std::initializer_list<std::pair<std::string, const std::vector<CycleMetrics<double>>*>>
        arrays) {
  std::string text = doc.dump(2);
  std::size_t from = 0;
  for (;;) {
    std::size_t at = std::string::npos;
    const std::vector<CycleMetrics<double>>* cycles = nullptr;
    std::size_t length = 0;
    for (const auto& [placeholder, v] : arrays) {
      const std::size_t p = text.find('"' + placeholder + '"', from);
      if (p < at) {
        at = p;
        cycles = v;
        length = placeholder.size() + 2;
      }
    }
    if (at == std::string::npos) break;
    out.write(text.data() + from, static_cast<std::streamsize>(at - from));
    const std::size_t line = text.rfind('\n', at) + 1;
    const std::string indent(text.find_first_not_of(' ', line) - line, ' ');
    if (cycles->empty()) {
      out << "[]";
    } else {
      out << "[\n";
      for (std::size_t c = 0; c < cycles->size(); ++c) {
        std::string item = to_json((*cycles)[c]).dump(2);
        out << indent << "  ";
        for (char ch : item) {
          out << ch;
          if (ch == '\n') out << indent << "  ";
        }
        out << (c + 1 < cycles->size() ? ",\n" : "\n");
      }
      out << indent << ']';
    }
    from = at + length;
  }
  out.write(text.data() + from, static_cast<std::streamsize>(text.size() - from));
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

/// Observer that keeps the samples of one gait cycle only (`cycle`, 0-based),
/// so memory does not grow with the number of cycles simulated.
struct CycleRecorder {
  std::int64_t cycle;
  std::vector<SimulationSample<double>> samples;
  void operator()(const SimulationSample<double>& s) {
    if (s.cycle == cycle) samples.push_back(s);
  }
};

/// Observer that remembers where a run was last and its first fault, for the
/// message of a run that diverged or faulted.
struct RunWatch {
  double last_time_s = 0;
  std::int64_t last_cycle = 0;
  bool faulted = false;
  double fault_time_s = 0;
  std::int64_t fault_cycle = 0;
  ControlStatus fault_status = ControlStatus::kOk;
  void operator()(const SimulationSample<double>& s) {
    last_time_s = s.time_s;
    last_cycle = s.cycle;
    if (!faulted && is_fault(s.status)) {
      faulted = true;
      fault_time_s = s.time_s;
      fault_cycle = s.cycle;
      fault_status = s.status;
    }
  }
};

/// One line on stderr for a run (`who`: "PD", "RLC") that diverged (time,
/// cycle, cause) or faulted (the first fault's time, cycle and status); true
/// when there was a problem.
inline bool report_run_problems(const char* program, const std::string& who,
                                const SimulationResult<double>& r, const RunWatch& w) {
  char fault[160] = "";
  if (w.faulted)
    std::snprintf(fault, sizeof fault,
                  "controller fault '%s' at t = %.4f s (gait cycle %lld), %lld faulted periods",
                  std::string(to_string(w.fault_status)).c_str(), w.fault_time_s,
                  static_cast<long long>(w.fault_cycle + 1),
                  static_cast<long long>(r.fault_periods));
  if (r.diverged) {
    std::fprintf(stderr,
                 "%s: %s run diverged at t = %.4f s (gait cycle %lld): the plant state left the "
                 "finite numbers%s%s%s; nothing written\n",
                 program, who.c_str(), w.last_time_s, static_cast<long long>(w.last_cycle + 1),
                 w.faulted ? " (first " : "", fault, w.faulted ? ")" : "");
    return true;
  }
  if (w.faulted) {
    std::fprintf(stderr, "%s: %s run: %s; nothing written\n", program, who.c_str(), fault);
    return true;
  }
  return false;
}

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
