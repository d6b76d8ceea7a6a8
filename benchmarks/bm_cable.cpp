// One six-rope tension solve at gait-like torques: the bounded active-set
// solver, Pott's closed form and the paper's pseudo-inverse (eq. 22). Postures
// and torques come from a pre-generated table (paper gait at random phases;
// leg gravity plus a random disturbance of up to ±25 N·m hip, ±12 N·m knee)
// walked in order, so the branch predictor cannot learn one case. Statistics
// from latency.hpp: 5 repetitions (mean, median, stddev, max) and single-call
// latency counters. BM_TensionSolveBounded also reports worst_solve_ns, its
// slowest single solve over a near-edge grid (near_edge_grid below). Targets:
// BM_TensionSolveBounded median ≤ 250 ns, worst_solve_ns ≤ 1 µs (Release).
#include <benchmark/benchmark.h>

#include "../tests/cable/torque_hull.hpp"  // the polygon oracle of the cable tests
#include "latency.hpp"

#include <rlc/cable/cable.hpp>
#include <rlc/core/math.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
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

using V2 = Eigen::Vector2d;

/// Near-edge grid, the cases where the bounded solver does the most work
/// (tests/cable/test_grid.cpp checks its answers on a denser one; the
/// polygon is its oracle, tests/cable/torque_hull.hpp, at [10 N, 400 N]): 20 × 10
/// postures over the gait's range of motion with slack (hip −25…20°, knee
/// −2…60°), default geometry; at each, τ on every vertex and edge midpoint of
/// the torque polygon and 1e-9, 1e-6, 1e-3, 1 N·m inside and outside (edge
/// normal, or the vertex's outer bisector).
std::vector<CableCase> near_edge_grid() {
  const auto geometry = rlc::RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  constexpr double kOffsets[] = {0, 1e-9, 1e-6, 1e-3, 1};
  std::vector<CableCase> grid;
  for (int ih = 0; ih < 20; ++ih)
    for (int ik = 0; ik < 10; ++ik) {
      const V2 q(rlc::deg_to_rad(-25.0 + 45.0 * ih / 19.0),
                 rlc::deg_to_rad(-2.0 + 62.0 * ik / 9.0));
      const auto a = rlc::structure_matrix(geometry, q);
      const auto hull = rlc::test::torque_hull<6>(a, Eigen::Matrix<double, 6, 1>::Constant(10.0),
                                                  Eigen::Matrix<double, 6, 1>::Constant(400.0));
      const std::size_t n = hull.size();
      for (std::size_t k = 0; k < n; ++k) {
        const V2 p = hull[k], next = hull[(k + 1) % n], prev = hull[(k + n - 1) % n];
        const V2 e = (next - p).normalized(), e_prev = (p - prev).normalized();
        const V2 normal(e.y(), -e.x()), normal_prev(e_prev.y(), -e_prev.x());  // outward
        const V2 bisector = (normal + normal_prev).normalized();
        for (int where = 0; where < 2; ++where) {  // vertex p, midpoint of edge p–next
          const V2 base = where == 0 ? p : V2((p + next) / 2);
          const V2 dir = where == 0 ? bisector : normal;
          for (double off : kOffsets)
            for (int sgn = off == 0 ? 1 : -1; sgn <= 1; sgn += 2)
              grid.push_back({a, base + sgn * off * dir});
        }
      }
    }
  return grid;
}

/// Slowest single solve (ns) over `cases`: each solve timed on its own with
/// steady_clock, best of `passes` per case (a preempted solve is timed again
/// in another pass), the max over cases. Passes walk the whole list rather than
/// repeating a case back to back, so the branch predictor is no better trained
/// than in a control loop. Each problem is copied to the stack before the
/// clock starts: in a control loop A′ and τ are computed just before the
/// solve, so they are in cache, while here the first problem of every pass
/// came from memory after the walk over the 2.4 MB grid (that case alone
/// measured up to ~1.1 µs on the VM against ~0.4–0.5 µs when its data is in
/// cache). Includes the clock reads (~20 ns): an upper bound.
template <typename Solver>
double worst_single_solve_ns(const Solver& solver, const std::vector<CableCase>& cases,
                             int passes = 5) {
  using Clock = std::chrono::steady_clock;
  std::vector<std::int64_t> best(cases.size(), std::numeric_limits<std::int64_t>::max());
  for (int pass = 0; pass < passes; ++pass)
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const CableCase c = cases[k];
      benchmark::DoNotOptimize(c);
      const auto t0 = Clock::now();
      auto res = solver.solve(c.a, c.tau_nm);
      benchmark::DoNotOptimize(res);
      const auto t1 = Clock::now();
      best[k] = std::min<std::int64_t>(
          best[k], std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
    }
  return static_cast<double>(*std::max_element(best.begin(), best.end()));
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
  const auto grid = near_edge_grid();
  state.counters["worst_solve_ns"] = worst_single_solve_ns(solver, grid);
  state.counters["near_edge_cases"] = static_cast<double>(grid.size());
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
