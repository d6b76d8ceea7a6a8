// Control-period cost: RLC (trajectory, errors, eq. 19, eqs. 18 and 12), PD,
// the Fourier trajectory and the hat basis. Each benchmark runs 5 repetitions
// and reports mean, median, stddev and max (worst repetition).
// Target: BM_RlcStep median ≤ 150 ns (Release); BM_RlcStepN flat in N.
#include <benchmark/benchmark.h>

#include "latency.hpp"

#include <rlc/basis/basis.hpp>
#include <rlc/control/control.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace {

using Traj = rlc::JointTrajectory<double, 2, 8>;

using rlc::bench::with_stats;

// 3000 consecutive 1 ms periods along the paper gait (one cycle), measured
// state = desired + a small perturbation, so every branch is the real one.
std::vector<rlc::ControlInput<double, 2>> gait_inputs() {
  const auto traj = rlc::presets::paper_gait<double>();
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 0.01);
  rlc::GaitPhaseClock<double> clock(traj.omega_rad_s());
  std::vector<rlc::ControlInput<double, 2>> inputs;
  for (int k = 0; k < 3000; ++k) {
    rlc::ControlInput<double, 2> in;
    in.phase = clock.phase();
    in.speed_factor = 1;
    in.time_s = clock.elapsed_s();
    in.dt_s = 1e-3;
    const auto d = traj.at_phase(in.phase);
    in.position_rad = d.position + Eigen::Vector2d(noise(rng), noise(rng));
    in.velocity_rad_s = d.velocity + Eigen::Vector2d(noise(rng), noise(rng));
    inputs.push_back(in);
    if (clock.advance(1e-3) != rlc::ClockStatus::kOk) break;
  }
  return inputs;
}

template <typename Controller>
void run_periods(benchmark::State& state, Controller& ctrl) {
  const auto inputs = gait_inputs();
  std::size_t k = 0;
  for (auto _ : state) {
    auto out = ctrl.update(inputs[k]);
    benchmark::DoNotOptimize(out);
    if (++k == inputs.size()) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
  rlc::bench::add_latency_counters(state, [&](int i) {
    auto out = ctrl.update(inputs[static_cast<std::size_t>(i) % inputs.size()]);
    benchmark::DoNotOptimize(out);
  });
}

void BM_RlcStep(benchmark::State& state) {
  rlc::RepetitiveLearningController<double, 2, Traj, rlc::PeriodicHatBasis<double, 20>> ctrl(
      rlc::presets::paper_gait<double>(), rlc::presets::paper_table2<double>());
  run_periods(state, ctrl);
}
BENCHMARK(BM_RlcStep)->Apply(with_stats);

void BM_RlcStepN(benchmark::State& state) {
  auto gains = rlc::presets::paper_table2<double>();
  gains.basis_size = static_cast<int>(state.range(0));
  rlc::RepetitiveLearningController<double, 2, Traj> ctrl(rlc::presets::paper_gait<double>(),
                                                          gains);
  run_periods(state, ctrl);
}
BENCHMARK(BM_RlcStepN)->Arg(10)->Arg(20)->Arg(100)->Arg(1000)->Apply(with_stats);

void BM_PdStep(benchmark::State& state) {
  rlc::PdController<double, 2, Traj> ctrl(
      rlc::presets::paper_gait<double>(),
      rlc::pd_gains_matching(rlc::presets::paper_table2<double>()));
  run_periods(state, ctrl);
}
BENCHMARK(BM_PdStep)->Apply(with_stats);

void BM_FourierTrajectory(benchmark::State& state) {
  const auto traj = rlc::presets::paper_gait<double>();
  double t = 0;
  for (auto _ : state) {
    auto p = traj.evaluate(t);
    benchmark::DoNotOptimize(p);
    t += 1e-3;
    if (t > 3) t = 0;
  }
  state.SetItemsProcessed(state.iterations());
  rlc::bench::add_latency_counters(state, [&](int i) {
    auto p = traj.evaluate(1e-3 * (i % 3000));
    benchmark::DoNotOptimize(p);
  });
}
BENCHMARK(BM_FourierTrajectory)->Apply(with_stats);

void BM_HatBasisActive(benchmark::State& state) {
  const rlc::PeriodicHatBasis<double> basis(static_cast<int>(state.range(0)));
  double phase = 0;
  for (auto _ : state) {
    auto a = basis.active(phase);
    benchmark::DoNotOptimize(a);
    phase += 3.3e-4;
    if (phase >= 1) phase -= 1;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HatBasisActive)->Arg(10)->Arg(20)->Arg(100)->Arg(1000)->Apply(with_stats);

}  // namespace
