// BM_SessionPeriod: one period of the therapy session in training — operator
// mailbox, ControlLoop (stub PLC: feedback bytes, RLC, bounded tensions,
// command bytes, the stub's RK4 plant step), supervisor, log push, status
// snapshot. The stub PLC's plant is part of every period here; on the robot
// the S7 round trip takes its place. Arg: the state predictor's horizon (ms;
// 8 = a 2 ms link with a 4 ms PLC cycle: RK4 over 8 ms plus the observer).
#include <benchmark/benchmark.h>

#include "latency.hpp"

#include <rlc/scenario/session.hpp>

#include <filesystem>
#include <string>

namespace {

using rlc::bench::with_stats;

// state.range(0): the state predictor's horizon in ms (0: none).
void BM_SessionPeriod(benchmark::State& state) {
  rlc::Scenario sc = rlc::Scenario::builtin_default();
  sc.loop.prediction_horizon_s = double(state.range(0)) * 1e-3;
  rlc::SimulatedPlc<double, rlc::ScenarioDisturbance> plc(rlc::simulated_plc_config(sc),
                                                          sc.disturbance_model());
  rlc::SessionConfig cfg;
  cfg.ramp_s = 0.5;
  const std::string log =
      (std::filesystem::temp_directory_path() / "rlc_bm_session_log.csv").string();
  cfg.log_path = log;
  cfg.log_capacity = std::size_t(1) << 16;
  rlc::with_session(sc, plc, cfg, [&](auto& s) {
    (void)s.handle({rlc::OperatorCommandKind::kStart, 0, 1});
    while (s.state() != rlc::SessionState::kTraining) (void)s.step();
    for (auto _ : state) benchmark::DoNotOptimize(s.step());
    rlc::bench::add_latency_counters(state, [&](int) { benchmark::DoNotOptimize(s.step()); });
    state.counters["log_dropped"] = double(s.status().log_dropped);
    if (s.state() != rlc::SessionState::kTraining) state.SkipWithError("left training");
    s.close();
  });
  std::filesystem::remove(log);
}
BENCHMARK(BM_SessionPeriod)->Arg(0)->Arg(8)->Apply(with_stats)->Unit(benchmark::kMicrosecond);

}  // namespace
