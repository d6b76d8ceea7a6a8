// From joint torques to rope tensions (paper eqs. 20–22 and beyond): runs the
// default RLC simulation, then at every control period of the last gait cycle
// solves the six tensions with the chosen bounded solver (--solver: the QP,
// or Pott's improved closed form) about the reference tension T_ref and, for
// comparison, with the paper's pseudo-inverse and the other bounded solver.
// Prints per-rope min/max and writes tensions.csv (plot:
// examples/plots/tensions.gp); --json prints one object.
// The scenario (--scenario FILE, or the built-in default) gives everything
// simulated, the rope geometry and the tension bounds; the flags override it.
#include <rlc/cable/cable.hpp>
#include <rlc/rlc.hpp>
#include <rlc/scenario/toml.hpp>

#include "common/cli.hpp"
#include "common/report.hpp"

#include <filesystem>
#include <fstream>
#include <vector>

using namespace rlc;

int main(int argc, char** argv) try {
  const examples::Flags flags(argc, argv,
                              {{"--scenario", "scenario file (TOML); the flags override it"},
                               {"--cycles", "gait cycles to simulate (default 20)"},
                               {"--out", "output folder (default out)"},
                               {"--height-m", "patient height, 1.0-2.5 m (default 1.75)"},
                               {"--mass-kg", "patient mass, 20-200 kg (default 70)"},
                               {"--t-min-n", "rope preload T_min (default 10 N)"},
                               {"--t-max-n", "drive-unit limit T_max (default 400 N)"},
                               {"--t-ref-n", "reference tension T_ref (default: the scenario's)"},
                               {"--solver", "bounded (the QP, default) | closed_form (Pott)"},
                               {"--json", "(switch) print only one JSON object"}});
  if (flags.help()) {
    flags.print_usage("rope_tensions", "bounded rope tensions over the last gait cycle");
    return 0;
  }
  Scenario sc = flags.has("--scenario") ? load_scenario(flags.text("--scenario", ""))
                                        : Scenario::builtin_default();
  sc.simulation.cycles = flags.integer("--cycles", sc.simulation.cycles, 1, 100000);
  sc.simulation.output_dir = flags.text("--out", sc.simulation.output_dir);
  sc.patient.height_m = flags.number("--height-m", sc.patient.height_m, 1.0, 2.5);
  sc.patient.mass_kg = flags.number("--mass-kg", sc.patient.mass_kg, 20.0, 200.0);
  if (flags.has("--t-min-n"))
    sc.ropes.tension.min_n.setConstant(flags.number("--t-min-n", 10.0, 0.0, 1e4));
  if (flags.has("--t-max-n"))
    sc.ropes.tension.max_n.setConstant(flags.number("--t-max-n", 400.0, 0.0, 1e4));
  if (flags.has("--t-ref-n"))
    sc.ropes.tension.reference_n =
        Eigen::Matrix<double, 6, 1>::Constant(flags.number("--t-ref-n", 50.0, 0.0, 1e4));
  const std::string solver_name = flags.text("--solver", "bounded");
  if (solver_name != "bounded" && solver_name != "closed_form")
    throw examples::UsageError{"--solver = " + solver_name + " is not bounded or closed_form"};
  const bool use_closed_form = solver_name == "closed_form";
  sc.validate();
  const int cycles = sc.simulation.cycles;
  const std::string out_dir = sc.simulation.output_dir;
  const auto limits = sc.tension_limits();
  const bool as_json = flags.has("--json");

  // The scenario's simulation, as in paper_reproduction (default: DESIGN.md §5).
  const auto leg_params = sc.leg_parameters();
  const LegModel<double> leg(leg_params);
  const auto gait = sc.joint_trajectory();
  RepetitiveLearningController<double, 2, decltype(gait)> rlc(gait, sc.rlc_gains());
  const auto settings = sc.simulation_settings();
  auto noise = sc.measurement_noise();
  examples::TraceRecorder trace(
      static_cast<std::size_t>(cycles * gait.period_s() / settings.dt_s / settings.speed_factor) +
      2);
  simulate(leg, rlc, gait, sc.disturbance_model(), settings, noise.enabled() ? &noise : nullptr,
           trace);

  const auto ropes = sc.rope_geometry();
  const BoundedTensionSolver<double> bounded(limits);
  const ClosedFormTensionSolver<double> closed_form(limits);
  const PseudoInverseTensionSolver<double> pinv;
  const auto t_ref = limits.reference();
  auto solve = [&](const auto& a, const auto& tau, bool closed) {
    return closed ? closed_form.solve(a, tau) : bounded.solve(a, tau);
  };

  Eigen::Matrix<double, 6, 1> t_lo = Eigen::Matrix<double, 6, 1>::Constant(1e300);
  Eigen::Matrix<double, 6, 1> t_hi = -t_lo;
  double residual_max = 0, pinv_min = 1e300, pinv_max = -1e300;
  double other_max = -1e300, other_residual_max = 0;  // the other bounded solver
  int samples = 0, other_not_exact = 0, not_exact = 0;
  bool feasible = true;
  std::filesystem::create_directories(out_dir);
  std::ofstream csv(out_dir + "/tensions.csv");
  csv << "phase,hip_nm,knee_nm,t0_n,t1_n,t2_n,t3_n,t4_n,t5_n,pinv0_n,pinv1_n,pinv2_n,pinv3_n,"
         "pinv4_n,pinv5_n,t_min_n,t_max_n,t_ref_n\n";
  for (const auto& s : trace.samples) {
    if (s.cycle != cycles - 1) continue;  // the last gait cycle
    const auto a = structure_matrix(ropes, s.position_rad);
    const auto t = solve(a, s.torque_nm, use_closed_form);
    const auto o = solve(a, s.torque_nm, !use_closed_form);
    const auto p = pinv.solve(a, s.torque_nm);
    ++samples;
    not_exact += !t.exact();
    other_not_exact += !o.exact();
    other_max = std::max(other_max, o.tensions_n.maxCoeff());
    other_residual_max = std::max(other_residual_max, o.residual_nm);
    feasible = feasible && t.exact();
    residual_max = std::max(residual_max, t.residual_nm);
    t_lo = t_lo.cwiseMin(t.tensions_n);
    t_hi = t_hi.cwiseMax(t.tensions_n);
    pinv_min = std::min(pinv_min, p.tensions_n.minCoeff());
    pinv_max = std::max(pinv_max, p.tensions_n.maxCoeff());
    csv << s.phase << ',' << s.torque_nm[0] << ',' << s.torque_nm[1];
    for (int i = 0; i < 6; ++i) csv << ',' << t.tensions_n[i];
    for (int i = 0; i < 6; ++i) csv << ',' << p.tensions_n[i];
    csv << ',' << limits.min_n.minCoeff() << ',' << limits.max_n.maxCoeff() << ',' << t_ref.mean()
        << '\n';
  }

  if (as_json) {
    const char* other_name = use_closed_form ? "bounded" : "closed_form";
    const examples::json j = {
        {"feasible", feasible},
        {"solver", solver_name},
        {"t_min_n", limits.min_n.minCoeff()},
        {"t_max_n", limits.max_n.maxCoeff()},
        {"t_ref_n", std::vector<double>(t_ref.data(), t_ref.data() + 6)},
        {"not_exact_share", samples ? double(not_exact) / samples : 0.0},
        {"min_tension_n", t_lo.minCoeff()},
        {"max_tension_n", t_hi.maxCoeff()},
        {"residual_max_nm", residual_max},
        {"pinv_min_n", pinv_min},
        {"pinv_max_n", pinv_max},
        {"other_solver",
         {{"solver", other_name},
          {"max_tension_n", other_max},
          {"residual_max_nm", other_residual_max},
          {"not_exact_share", samples ? double(other_not_exact) / samples : 0.0}}}};
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("last gait cycle, %s tensions in [%.0f, %.0f] N about T_ref = %.1f N (mean):\n",
              solver_name.c_str(), limits.min_n.minCoeff(), limits.max_n.maxCoeff(), t_ref.mean());
  for (int i = 0; i < 6; ++i) std::printf("  rope %d: %7.2f … %7.2f N\n", i, t_lo[i], t_hi[i]);
  std::printf("feasible at every period: %s, worst torque residual %.3g N·m\n",
              feasible ? "yes" : "NO", residual_max);
  std::printf("the paper's pseudo-inverse (eq. 22) would ask for %.2f … %.2f N\n", pinv_min,
              pinv_max);
  std::printf(
      "%s solver: max tension %.2f N, worst residual %.3g N·m, not exact at %.2f %% of periods\n",
      use_closed_form ? "the bounded (QP)" : "the closed-form", other_max, other_residual_max,
      samples ? 100.0 * other_not_exact / samples : 0.0);
  std::printf("wrote %s/tensions.csv\n", out_dir.c_str());
  return feasible ? 0 : 1;
} catch (const rlc::examples::UsageError& e) {
  std::fprintf(stderr, "rope_tensions: %s (see --help)\n", e.message.c_str());
  return 2;
} catch (const rlc::ConfigError& e) {
  std::fprintf(stderr, "rope_tensions: %s\n", e.what());
  return 2;
}
