// The default scenario's session on the in-process stub PLC (SimulatedPlc of
// the same scenario), and small drivers for the tests.
#pragma once

#include <rlc/rlc.hpp>
#include <rlc/scenario/session.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <type_traits>

namespace rlc::test {

using Plc = SimulatedPlc<double, ScenarioDisturbance>;

inline Scenario session_scenario() {
  Scenario sc = Scenario::builtin_default();
  return sc;
}

/// Short ramps so that the tests run in a few gait cycles.
inline SessionConfig quick_session(double ramp_s = 1.0) {
  SessionConfig c;
  c.ramp_s = ramp_s;
  return c;
}

inline OperatorCommand command(OperatorCommandKind k, double value = 0, std::uint32_t id = 0) {
  return {k, value, id};
}

/// with_session (with_bilateral_session on a two-leg stub) for the
/// scenario's RLC (the body is compiled for it only).
template <typename AnyPlc, typename F>
void with_rlc_session(const Scenario& sc, AnyPlc& plc, const SessionConfig& cfg, F&& f) {
  const auto rlc_only = [&](auto& s) {
    if constexpr (std::remove_reference_t<decltype(s)>::kLearns)
      f(s);
    else
      FAIL() << "controller.type " << sc.controller.type << " is not the RLC";
  };
  if constexpr (AnyPlc::kLegs == 2)
    with_bilateral_session(sc, plc, cfg, rlc_only);
  else
    with_session(sc, plc, cfg, rlc_only);
}

/// Steps until pred(step) holds or `max_periods` ran; returns the periods run
/// (−1 when pred never held).
template <typename Session, typename Pred>
long step_until(Session& s, Pred pred, long max_periods) {
  for (long k = 1; k <= max_periods; ++k)
    if (pred(s.step())) return k;
  return -1;
}

/// Periods stepped until the session reports `state` (−1: not within `max_periods`).
template <typename Session>
long periods_to(Session& s, SessionState state, long max_periods = 200000) {
  return step_until(
      s, [state](const auto& r) { return r.state == state; }, max_periods);
}

/// From idle: one period, the operator's start, then periods until training.
template <typename Session>
[[nodiscard]] bool start_training(Session& s) {
  (void)s.step();
  return s.handle(command(OperatorCommandKind::kStart)) == CommandStatus::kOk &&
         periods_to(s, SessionState::kTraining) > 0;
}

/// A scratch folder removed at the end of the test.
struct ScratchDir {
  std::filesystem::path path;
  explicit ScratchDir(const std::string& name)
      : path(std::filesystem::temp_directory_path() / (name + "." + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& n) const { return (path / n).string(); }
};

}  // namespace rlc::test
