// One six-rope tension solve at gait-like torques: the bounded active-set
// solver, Pott's closed form and the paper's pseudo-inverse (eq. 22). Postures
// and torques come from a pre-generated table (paper gait at random phases;
// leg gravity plus a random disturbance of up to ±25 N·m hip, ±12 N·m knee)
// walked in order, so the branch predictor cannot learn one case. Statistics
// from latency.hpp: 5 repetitions (mean, median, stddev, max) and single-call
// latency counters. Target: BM_TensionSolveBounded median ≤ 250 ns (Release).
#include <benchmark/benchmark.h>

#include "latency.hpp"

#include <rlc/cable/cable.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using rlc::bench::with_stats;

struct CableCase {
  Eigen::Matrix<double, 2, 6> a;
  Eigen::Vector2d tau_nm;
};

std::vector<CableCase> cable_cases() {
  const auto geometry = rlc::RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  const auto gait = rlc::presets::paper_gait<double>();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> phase(0, 1), u(-1, 1);
  std::vector<CableCase> cases(1024);
  for (auto& c : cases) {
    const Eigen::Vector2d q = gait.at_phase(phase(rng)).position;
    // Gravity holding torque of the 70 kg / 1.75 m leg (Winter segments).
    const double phi = q[0] - q[1];
    const double g_hip = 9.81 * (7.0 * 0.186 * std::sin(q[0]) +
                                 4.27 * (0.429 * std::sin(q[0]) + 0.261 * std::sin(phi)));
    const double g_knee = -9.81 * 4.27 * 0.261 * std::sin(phi);
    c.a = rlc::structure_matrix(geometry, q);
    c.tau_nm << g_hip + 25 * u(rng), g_knee + 12 * u(rng);
  }
  return cases;
}

template <typename Solver>
void run_solves(benchmark::State& state, const Solver& solver) {
  const auto cases = cable_cases();
  std::size_t k = 0;
  for (auto _ : state) {
    auto res = solver.solve(cases[k].a, cases[k].tau_nm);
    benchmark::DoNotOptimize(res);
    k = (k + 1) & (cases.size() - 1);
  }
  state.SetItemsProcessed(state.iterations());
  rlc::bench::add_latency_counters(state, [&](int i) {
    const auto& c = cases[static_cast<std::size_t>(i) & (cases.size() - 1)];
    auto res = solver.solve(c.a, c.tau_nm);
    benchmark::DoNotOptimize(res);
  });
}

void BM_TensionSolveBounded(benchmark::State& state) {
  const rlc::BoundedTensionSolver<double> solver;
  run_solves(state, solver);
}
BENCHMARK(BM_TensionSolveBounded)->Apply(with_stats);

void BM_TensionSolveClosedForm(benchmark::State& state) {
  const rlc::ClosedFormTensionSolver<double> solver;
  run_solves(state, solver);
}
BENCHMARK(BM_TensionSolveClosedForm)->Apply(with_stats);

void BM_TensionSolvePinv(benchmark::State& state) {
  const rlc::PseudoInverseTensionSolver<double> solver;
  run_solves(state, solver);
}
BENCHMARK(BM_TensionSolvePinv)->Apply(with_stats);

}  // namespace
