// The controller registry: the names `controller.type` accepts and how a
// scenario builds each controller (a JointController, control/). Adding a
// controller: its header in control/ plus ONE line in kControllers below; the
// TOML reader, Scenario::validate and plc_loop follow from this list.
#pragma once

#include "rlc/control/computed_torque_controller.hpp"
#include "rlc/control/pd_controller.hpp"
#include "rlc/control/rlc_controller.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/model/leg_model.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>

namespace rlc {

/// One registered controller: its `controller.type` name, a display label and
/// make(scenario, trajectory) → the controller (by value).
template <typename Make>
struct ControllerEntry {
  std::string_view name;
  std::string_view label;
  Make make;
};
template <typename Make>
ControllerEntry(std::string_view, std::string_view, Make) -> ControllerEntry<Make>;

namespace detail {
template <typename T>
using trajectory_of = std::remove_cvref_t<T>;
}  // namespace detail

// clang-format off
inline constexpr std::tuple kControllers{
  ControllerEntry{"rlc", "RLC", [](const auto& s, const auto& gait) {
    return RepetitiveLearningController<double, 2, detail::trajectory_of<decltype(gait)>>(gait, s.rlc_gains()); }},
  ControllerEntry{"pd", "PD", [](const auto& s, const auto& gait) {
    return PdController<double, 2, detail::trajectory_of<decltype(gait)>>(gait, s.pd_gains()); }},
  ControllerEntry{"computed_torque", "computed torque", [](const auto& s, const auto& gait) {
    return ComputedTorqueController<double, 2, detail::trajectory_of<decltype(gait)>, LegModel<double>>(gait, LegModel<double>(s.leg_parameters()), computed_torque_gains_matching(s.rlc_gains())); }},
};
// clang-format on

/// True when `name` is a registered controller.type.
[[nodiscard]] inline bool is_registered_controller(std::string_view name) noexcept {
  return std::apply([&](const auto&... e) { return ((e.name == name) || ...); }, kControllers);
}

/// "rlc | pd | …": the registered names, for messages.
inline std::string registered_controller_names() {
  std::string list;
  std::apply(
      [&](const auto&... e) { ((list.append(list.empty() ? "" : " | ").append(e.name)), ...); },
      kControllers);
  return list;
}

/// Display label of a registered name ("RLC", "PD", …); the name itself otherwise.
[[nodiscard]] inline std::string_view controller_label(std::string_view name) noexcept {
  std::string_view label = name;
  std::apply([&](const auto&... e) { ((e.name == name ? (label = e.label, 0) : 0), ...); },
             kControllers);
  return label;
}

/// Calls f(entry) with the registry entry `scenario.controller.type` names
/// and returns what f returns (f must return the same type for every entry).
/// ConfigError for an unknown name.
template <typename ScenarioT, typename F>
auto with_controller_entry(const ScenarioT& scenario, F&& f) {
  const std::string& name = scenario.controller.type;
  if (!is_registered_controller(name))
    detail::throw_config_error(
        "controller.type", name,
        "unknown controller (expected " + registered_controller_names() + ")");
  using Result = decltype(f(std::get<0>(kControllers)));
  if constexpr (std::is_void_v<Result>) {
    std::apply([&](const auto&... e) { ((e.name == name ? (f(e), 0) : 0), ...); }, kControllers);
  } else {
    std::optional<Result> result;
    std::apply([&](const auto&... e) { ((e.name == name ? (result.emplace(f(e)), 0) : 0), ...); },
               kControllers);
    return std::move(*result);
  }
}

/// Builds the controller `scenario.controller.type` names on `trajectory` and
/// calls f(controller); returns what f returns. ConfigError for an unknown name.
template <typename ScenarioT, typename Trajectory, typename F>
bool with_controller(const ScenarioT& scenario, const Trajectory& trajectory, F&& f) {
  return with_controller_entry(scenario, [&](const auto& entry) -> bool {
    auto controller = entry.make(scenario, trajectory);
    return f(controller);
  });
}

}  // namespace rlc
