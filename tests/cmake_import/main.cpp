// Built against the *installed* package: proves that find_package(rlc) and the
// umbrella header work outside this source tree, and that the README's tour
// snippets compile and run (keep the two in step).
#include <rlc/rlc.hpp>

#include <cmath>
#include <cstdio>

int main() {
  // Gait trajectory.
  const auto gait = rlc::presets::paper_gait<double>();
  rlc::GaitPhaseClock<double> clock(gait.omega_rad_s());
  if (clock.advance(0.001) != rlc::ClockStatus::kOk) return 1;
  const auto desired = gait.at_phase(clock.phase(), clock.speed_factor());
  const auto rom = rlc::check_range_of_motion(gait, rlc::human_leg_limits<double>());

  // Hat basis.
  rlc::PeriodicHatBasis<double, 20> basis;
  const auto a = basis.active(0.37);
  const auto in_period = basis.integrate(0.37, 3e-4);

  // Controllers.
  using Gait = decltype(gait);
  rlc::RepetitiveLearningController<double, 2, Gait> rlc(gait,
                                                         rlc::presets::tuned_default<double>());
  rlc::PdController<double, 2, Gait> pd(gait, rlc::pd_gains_matching(rlc.gains()));
  rlc::ControlInput<double, 2> in;
  in.dt_s = 0.001;
  in.position_rad = desired.position;
  const auto out = rlc.update(in);

  // Leg model and simulation (one cycle here).
  const rlc::LegModel<double> leg(rlc::LegParameters<double>::from_anthropometry(1.75, 70.0));
  rlc::SimulationSettings<double> settings;
  settings.cycles = 1;
  const auto result =
      rlc::simulate(leg, pd, gait, rlc::PeriodicStepDisturbance<double>{}, settings);

  // Ropes.
  const auto ropes = rlc::RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  const rlc::BoundedTensionSolver<double> solver;
  const auto t = solver.solve(rlc::structure_matrix(ropes, desired.position), out.torque_nm);

  // Loop against the stand-in PLC.
  rlc::SimulatedPlc<double> plc{rlc::SimulatedPlcConfig<double>{}};
  rlc::ControlLoop loop(rlc, solver, plc, ropes);
  const auto report = loop.step();

  std::printf("hip %.4f rad, rom %d, hat sum %.3f, ∫ %.2e, status %d/%d/%d, cycle RMS %.3f deg\n",
              desired.position[0], rom.within, a.weight[0] + a.weight[1], in_period.weight[0],
              static_cast<int>(out.status), static_cast<int>(t.status),
              static_cast<int>(report.status), rlc::rad_to_deg(result.cycles[0].pos_rms_rad[0]));
  const bool ok = std::abs(a.weight[0] + a.weight[1] - 1.0) < 1e-12 && t.exact() &&
                  !rlc::is_fault(out.status) && result.cycles.size() == 1 && !result.diverged &&
                  t.tensions_n.minCoeff() >= 10.0 && t.tensions_n.maxCoeff() <= 400.0;
  return ok ? 0 : 1;
}
