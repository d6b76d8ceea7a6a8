// Both legs: bilateral gait training on one loop, one PLC block, twelve ropes.
// RLC on both legs against the PD baseline on both legs, each run on the
// two-leg stand-in PLC (BilateralSimulatedPlc) through BilateralControlLoop:
// one gait clock, the right leg half a cycle behind the left, each leg its own
// patient side, rope geometry, solver, controller and disturbance. Default: the
// built-in hemiparetic patient (examples/scenarios/bilateral.toml: the
// affected left leg has 3× the periodic disturbance and a 1.70 m / 65 kg side).
//
// Prints the per-cycle table of both legs and writes to --out: summary.json
// (per leg: patient side, disturbance scale, per-cycle metrics of PD and RLC),
// cycles.csv, trace.csv, scenario.toml; examples/plots/bilateral.gp draws one
// RMS plot and one tracking-error plot per leg (scripts/reproduce.sh runs it).
//
// Simulation only: like paper_reproduction it compares the controllers
// without a supervisor (the PD baseline at these gains leaves the range of
// motion the supervisor allows, so a supervised PD run would stop). The same
// loop on an S7Transport does not compile without a supervisor per leg.
#include <rlc/rlc.hpp>
#include <rlc/scenario/session.hpp>
#include <rlc/scenario/toml.hpp>

#include "common/cli.hpp"
#include "common/main.hpp"
#include "common/output.hpp"
#include "common/report.hpp"
#include "common/scenario_flags.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

using namespace rlc;
using rlc::examples::json;

namespace {

constexpr std::array<LegSide, 2> kSides{LegSide::kLeft, LegSide::kRight};
using Plc = BilateralSimulatedPlc<double, ScenarioDisturbance>;

/// Per gait cycle (of the one clock) and leg: RMS of measured θ − θ_d (rad).
using LegCycles = std::array<std::vector<JointVector<double>>, kMaxLegs>;

/// One run of `Controller` on both legs: the cycle RMS of each leg, and every
/// period's θ − θ_d of both legs to `trace` (rows of [left hip, left knee,
/// right hip, right knee]).
template <typename Controller, typename Make>
LegCycles run(const Scenario& sc, Make&& make, std::vector<std::array<double, 4>>& trace) {
  const auto gait = sc.joint_trajectory();
  std::array<Scenario, 2> leg{sc.leg_scenario(LegSide::kLeft), sc.leg_scenario(LegSide::kRight)};
  const double offset = sc.bilateral.right_phase_offset;
  auto plc_config = [&](int i) {
    const double phase = i == 0 ? 0.0 : offset;
    auto c = simulated_plc_config(leg[std::size_t(i)], gait.at_phase(phase, 1.0).position,
                                  gait.at_phase(phase, 1.0).velocity);
    c.start_phase = phase;
    return c;
  };
  Plc plc({plc_config(0), plc_config(1)}, {sc.disturbance_model(), sc.disturbance_model()});
  for (int i = 0; i < 2; ++i)
    plc.leg(i).set_disturbance_scale(sc.disturbance_scale(kSides[std::size_t(i)]));
  Controller left = make(gait), right = make(gait);
  const BoundedTensionSolver<double> solver_l(leg[0].tension_limits()),
      solver_r(leg[1].tension_limits());
  ControlLoopConfig<double> cfg = sc.control_loop_config();
  cfg.right_phase_offset = offset;
  BilateralControlLoop<Controller, BoundedTensionSolver<double>, Plc> loop(
      {left, right}, {solver_l, solver_r}, plc, {leg[0].rope_geometry(), leg[1].rope_geometry()},
      cfg);

  LegCycles rms;
  std::array<JointVector<double>, kMaxLegs> sq{JointVector<double>::Zero(),
                                               JointVector<double>::Zero()};
  int n = 0;
  while (loop.clock().cycle() < sc.simulation.cycles) {
    const std::int64_t cycle = loop.clock().cycle();
    const auto b = loop.step();
    if (b.status != LoopStatus::kOk)
      throw std::runtime_error(
          "period " + std::to_string(b.leg[0].period) + ": " + std::string(to_string(b.status)) +
          " on the " +
          std::string(to_string(kSides[std::size_t(b.failed_leg < 0 ? 0 : b.failed_leg)])) +
          " leg");
    std::array<double, 4> row{};
    for (int i = 0; i < 2; ++i) {
      const auto& r = b.leg[std::size_t(i)];
      const JointVector<double> e = r.position_rad - r.desired_position_rad;
      sq[std::size_t(i)] += e.cwiseAbs2();
      row[std::size_t(2 * i)] = e[0];
      row[std::size_t(2 * i + 1)] = e[1];
    }
    trace.push_back(row);
    ++n;
    if (loop.clock().cycle() != cycle) {  // the period closed a gait cycle
      for (int i = 0; i < 2; ++i) {
        rms[std::size_t(i)].push_back((sq[std::size_t(i)] / double(n)).cwiseSqrt());
        sq[std::size_t(i)].setZero();
      }
      n = 0;
    }
  }
  return rms;
}

int run_example(int argc, char** argv) {
  examples::Cli cli("bilateral", "both legs: RLC vs PD on one loop, one PLC block, 12 ropes");
  auto& app = cli.app();
  examples::ScenarioOptions scenario_options(app, /*with_preset=*/false,
                                             examples::ScenarioLegs::kTwo);
  int cycles_flag = 0;
  std::string out_flag;
  const auto* cycles_opt = app.add_option("--cycles", cycles_flag,
                                          "gait cycles (default: the scenario's, built-in 20); the "
                                          "trace is kept in memory, ~0.2 MB a cycle")
                               ->check(examples::in_range(1, 200));
  const auto* out_opt = app.add_option("--out", out_flag, "output folder (default: out/bilateral)");
  if (const auto code = cli.parse(argc, argv)) return *code;

  examples::ScenarioChoice choice = scenario_options.load();
  Scenario& sc = choice.scenario;
  if (choice.source == "builtin") sc.simulation.output_dir = "out/bilateral";
  examples::override_from(cycles_opt, cycles_flag, sc.simulation.cycles);
  examples::override_from(out_opt, out_flag, sc.simulation.output_dir);
  if (scenario_options.validate_only()) return examples::print_resolved(sc);
  sc.validate();
  const std::string out_dir = sc.simulation.output_dir;
  examples::prepare_output_dir(out_dir);

  using Gait = ScenarioGait;
  std::vector<std::array<double, 4>> pd_trace, rlc_trace;
  const auto pd = run<PdController<double, 2, Gait>>(
      sc, [&](const Gait& g) { return PdController<double, 2, Gait>(g, sc.pd_gains()); }, pd_trace);
  const auto rlc = run<RepetitiveLearningController<double, 2, Gait>>(
      sc,
      [&](const Gait& g) {
        return RepetitiveLearningController<double, 2, Gait>(g, sc.rlc_gains());
      },
      rlc_trace);

  const int cycles = sc.simulation.cycles;
  std::printf("RMS of theta - theta_d per gait cycle (deg): PD | RLC\n");
  std::printf(
      "cycle   left hip   knee  right hip   knee |  left hip     knee  right hip     knee\n");
  for (int c = 0; c < cycles; ++c) {
    const auto k = std::size_t(c);
    std::printf("%5d %10.4f %6.4f %10.4f %6.4f | %9.5f %8.5f %10.5f %8.5f\n", c + 1,
                rad_to_deg(pd[0][k][0]), rad_to_deg(pd[0][k][1]), rad_to_deg(pd[1][k][0]),
                rad_to_deg(pd[1][k][1]), rad_to_deg(rlc[0][k][0]), rad_to_deg(rlc[0][k][1]),
                rad_to_deg(rlc[1][k][0]), rad_to_deg(rlc[1][k][1]));
  }
  json legs;
  for (int i = 0; i < 2; ++i) {
    const auto side = kSides[std::size_t(i)];
    const auto& last_pd = pd[std::size_t(i)].back();
    const auto& last_rlc = rlc[std::size_t(i)].back();
    std::printf(
        "%s leg, cycle %d: RLC %.5f / %.5f deg (hip / knee), PD %.4f / %.4f deg, "
        "RLC/PD %.2f %% / %.2f %%\n",
        std::string(to_string(side)).c_str(), cycles, rad_to_deg(last_rlc[0]),
        rad_to_deg(last_rlc[1]), rad_to_deg(last_pd[0]), rad_to_deg(last_pd[1]),
        100 * last_rlc[0] / last_pd[0], 100 * last_rlc[1] / last_pd[1]);
    const Scenario leg = sc.leg_scenario(side);
    json per_cycle = json::array();
    for (int c = 0; c < cycles; ++c)
      per_cycle.push_back(
          {{"cycle", c + 1},
           {"pd_rms_rad", examples::to_json_array(pd[std::size_t(i)][std::size_t(c)])},
           {"rlc_rms_rad", examples::to_json_array(rlc[std::size_t(i)][std::size_t(c)])}});
    legs[std::string(to_string(side))] = {
        {"block_leg", leg_index(side)},
        {"phase_offset", i == 0 ? 0.0 : sc.bilateral.right_phase_offset},
        {"patient", {{"height_m", leg.patient.height_m}, {"mass_kg", leg.patient.mass_kg}}},
        {"leg", examples::to_json(leg.leg_parameters())},
        {"disturbance_scale", sc.disturbance_scale(side)},
        {"cycles", per_cycle}};
  }
  const std::string toml = to_toml(sc);
  examples::AtomicFile summary(std::filesystem::path(out_dir) / "summary.json");
  summary.stream() << json{{"legs", legs},
                           {"rlc", examples::to_json(sc.rlc_gains())},
                           {"pd", examples::to_json(sc.pd_gains())},
                           {"dt_s", sc.simulation.dt_s},
                           {"scenario", {{"source", choice.source}, {"toml", toml}}}}
                          .dump(2)
                   << '\n';
  examples::AtomicFile table(std::filesystem::path(out_dir) / "cycles.csv");
  table.stream() << "cycle,left_pd_hip_rms_deg,left_pd_knee_rms_deg,left_rlc_hip_rms_deg,"
                    "left_rlc_knee_rms_deg,right_pd_hip_rms_deg,right_pd_knee_rms_deg,"
                    "right_rlc_hip_rms_deg,right_rlc_knee_rms_deg\n";
  for (int c = 0; c < cycles; ++c) {
    table.stream() << c + 1;
    for (int i = 0; i < 2; ++i)
      for (const auto* r : {&pd, &rlc})
        for (int j = 0; j < 2; ++j)
          table.stream() << ',' << rad_to_deg((*r)[std::size_t(i)][std::size_t(c)][j]);
    table.stream() << '\n';
  }
  examples::AtomicFile trace(std::filesystem::path(out_dir) / "trace.csv");
  trace.stream().precision(8);
  trace.stream() << "time_s,left_pd_hip_err_rad,left_pd_knee_err_rad,right_pd_hip_err_rad,"
                    "right_pd_knee_err_rad,left_rlc_hip_err_rad,left_rlc_knee_err_rad,"
                    "right_rlc_hip_err_rad,right_rlc_knee_err_rad\n";
  const std::size_t rows = std::min(pd_trace.size(), rlc_trace.size());
  for (std::size_t k = 0; k < rows; ++k) {
    trace.stream() << double(k) * sc.simulation.dt_s;
    for (const auto* t : {&pd_trace, &rlc_trace})
      for (double v : (*t)[k]) trace.stream() << ',' << v;
    trace.stream() << '\n';
  }
  examples::AtomicFile scenario_file(std::filesystem::path(out_dir) / "scenario.toml");
  scenario_file.stream() << toml;
  examples::publish_all({&summary, &table, &trace, &scenario_file});
  std::printf("wrote %s/summary.json, cycles.csv, trace.csv, scenario.toml\n", out_dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main("bilateral", [&] { return run_example(argc, argv); });
}
