// One 3 s gait cycle (3000 periods at 1 kHz) of the closed loop: RLC (tuned
// default preset, N = 100) on the RK4 leg plant with the step disturbance.
// This is what a gain-tuning sweep pays per simulated cycle.
#include <benchmark/benchmark.h>

#include "latency.hpp"

#include <rlc/control/control.hpp>
#include <rlc/model/model.hpp>
#include <rlc/sim/sim.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <algorithm>
#include <vector>

namespace {

void BM_SimulateCycle(benchmark::State& state) {
  const auto gait = rlc::presets::paper_gait<double>();
  using Gait = decltype(gait);
  const rlc::LegModel<double> leg(rlc::LegParameters<double>::default_scenario());
  const rlc::PeriodicStepDisturbance<double> disturbance;
  rlc::RepetitiveLearningController<double, 2, Gait> rlc(gait,
                                                         rlc::presets::tuned_default<double>());
  rlc::SimulationSettings<double> settings;
  settings.cycles = 1;
  std::int64_t periods = 0;
  for (auto _ : state) {
    const auto result = rlc::simulate(leg, rlc, gait, disturbance, settings);
    periods += result.periods;
    benchmark::DoNotOptimize(result.cycles.front().pos_rms_rad);
  }
  state.counters["periods_per_cycle"] =
      benchmark::Counter(static_cast<double>(periods) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_SimulateCycle)->Unit(benchmark::kMillisecond)->Apply(rlc::bench::with_stats);

}  // namespace
