// Shared benchmark settings: 5 repetitions reporting mean, median, stddev and
// max (the slowest repetition), plus a worst-case latency measurement of
// single calls for the real-time operations.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

namespace rlc::bench {

inline double max_of(const std::vector<double>& v) {
  return *std::max_element(v.begin(), v.end());
}

inline void with_stats(benchmark::internal::Benchmark* b) {
  b->Repetitions(5)->ReportAggregatesOnly(true)->ComputeStatistics("max", max_of);
}

/// Times `samples` (≥ 100 000) single calls `call(k)` with steady_clock and
/// adds the counters worst_ns, p99.9_ns and p50_ns. Each figure includes the
/// clock read itself (~20 ns), so they are upper bounds on the call.
template <class Call>
void add_latency_counters(benchmark::State& state, Call&& call, int samples = 100000) {
  using Clock = std::chrono::steady_clock;
  std::vector<std::int64_t> ns(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    const auto t0 = Clock::now();
    call(k);
    const auto t1 = Clock::now();
    ns[static_cast<std::size_t>(k)] =
        std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
  }
  std::sort(ns.begin(), ns.end());
  const auto at = [&](double q) {
    return static_cast<double>(ns[static_cast<std::size_t>(q * (samples - 1))]);
  };
  state.counters["worst_ns"] = static_cast<double>(ns.back());
  state.counters["p99.9_ns"] = at(0.999);
  state.counters["p50_ns"] = at(0.5);
}

}  // namespace rlc::bench
