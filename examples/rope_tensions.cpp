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
#include "common/main.hpp"
#include "common/output.hpp"
#include "common/report.hpp"
#include "common/scenario_flags.hpp"

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

using namespace rlc;

namespace {

int run(int argc, char** argv) {
  examples::Cli cli("rope_tensions", "bounded rope tensions over the last gait cycle");
  auto& app = cli.app();
  examples::ScenarioOptions scenario_options(app, /*with_preset=*/false);
  int cycles_flag = 0;
  std::string out_flag;
  double t_min_flag = 0, t_max_flag = 0;
  bool as_json = false;
  const auto* cycles_opt =
      app.add_option("--cycles", cycles_flag,
                     "gait cycles to simulate (default: the scenario's, built-in 20); only the "
                     "last is kept, so memory does not grow with it")
          ->check(examples::in_range(1, 100000));
  const auto* out_opt =
      app.add_option("--out", out_flag, "output folder (default: the scenario's, built-in out)");
  const examples::PatientOptions patient_options(app);
  const auto* t_min_opt =
      app.add_option("--t-min-n", t_min_flag, "rope preload T_min, N (default 10)")
          ->check(examples::in_range(0.0, 1e4));
  const auto* t_max_opt =
      app.add_option("--t-max-n", t_max_flag, "drive-unit limit T_max, N (default 400)")
          ->check(examples::in_range(0.0, 1e4));
  double t_ref_flag = 0;
  const auto* t_ref_opt =
      app.add_option("--t-ref-n", t_ref_flag,
                     "reference tension T_ref, N (default: the scenario's, built-in 50)")
          ->check(examples::in_range(0.0, 1e4));
  std::string solver_name = "bounded";
  app.add_option("--solver", solver_name, "bounded (the QP, default) | closed_form (Pott)")
      ->check(CLI::IsMember({"bounded", "closed_form"}));
  app.add_flag("--json", as_json, "print only one JSON object");
  if (const auto code = cli.parse(argc, argv)) return *code;
  const bool use_closed_form = solver_name == "closed_form";

  Scenario sc = scenario_options.load().scenario;
  examples::override_from(cycles_opt, cycles_flag, sc.simulation.cycles);
  examples::override_from(out_opt, out_flag, sc.simulation.output_dir);
  patient_options.apply(sc);
  if (*t_min_opt) sc.ropes.tension.min_n.setConstant(t_min_flag);
  if (*t_max_opt) sc.ropes.tension.max_n.setConstant(t_max_flag);
  if (*t_ref_opt) sc.ropes.tension.reference_n = RopeVector<double>::Constant(t_ref_flag);
  if (scenario_options.validate_only()) return examples::print_resolved(sc);
  examples::prepare_output_dir(sc.simulation.output_dir);
  sc.validate();
  const int cycles = sc.simulation.cycles;
  const std::string out_dir = sc.simulation.output_dir;
  const auto limits = sc.tension_limits();

  // The scenario's simulation, as in paper_reproduction (default: docs/design.md §5).
  const auto leg_params = sc.leg_parameters();
  const LegModel<double> leg(leg_params);
  const auto gait = sc.joint_trajectory();
  RepetitiveLearningController<double, 2, decltype(gait)> rlc(gait, sc.rlc_gains());
  const auto settings = sc.simulation_settings();
  auto noise = sc.measurement_noise();
  examples::CycleRecorder trace{cycles - 1, {}};  // the last gait cycle only
  examples::RunWatch watch;
  const auto result = simulate(leg, rlc, gait, sc.disturbance_model(), settings,
                               noise.enabled() ? &noise : nullptr, [&](const auto& s) {
                                 watch(s);
                                 trace(s);
                               });
  if (examples::report_run_problems("rope_tensions", "RLC", result, watch)) return 1;

  const auto ropes = sc.rope_geometry();
  const BoundedTensionSolver<double> bounded(limits);
  const ClosedFormTensionSolver<double> closed_form(limits);
  const PseudoInverseTensionSolver<double> pinv;
  const auto t_ref = limits.reference();
  auto solve = [&](const auto& a, const auto& tau, bool closed) {
    return closed ? closed_form.solve(a, tau) : bounded.solve(a, tau);
  };

  RopeVector<double> t_lo = RopeVector<double>::Constant(1e300);
  RopeVector<double> t_hi = -t_lo;
  double residual_max = 0, pinv_min = 1e300, pinv_max = -1e300;
  double other_max = -1e300, other_residual_max = 0;  // the other bounded solver
  int samples = 0, other_not_exact = 0, not_exact = 0;
  bool feasible = true;
  examples::AtomicFile csv_file(std::filesystem::path(out_dir) / "tensions.csv");
  std::ostream& csv = csv_file.stream();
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

  examples::publish_all({&csv_file});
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
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main("rope_tensions", [&] { return run(argc, argv); });
}
