// The scenario an example runs: --scenario FILE (or the built-in default),
// then --preset default | paper, which replaces the scenario's RLC gains.
#pragma once

#include "cli.hpp"

#include <rlc/control/presets.hpp>
#include <rlc/scenario/toml.hpp>

#include <string>

namespace rlc::examples {

struct ScenarioChoice {
  Scenario scenario;
  std::string source;  ///< the file, or "builtin"
  std::string preset;  ///< "default", "paper", or "scenario" (a file's own gains)
};

inline ScenarioChoice scenario_from_flags(const Flags& flags) {
  const bool from_file = flags.has("--scenario");
  ScenarioChoice c;
  c.source = from_file ? flags.text("--scenario", "") : "builtin";
  c.scenario = from_file ? load_scenario(c.source) : Scenario::builtin_default();
  c.preset = flags.text("--preset", from_file ? "scenario" : "default");
  if (flags.has("--preset")) {
    if (c.preset != "default" && c.preset != "paper")
      throw UsageError{"--preset must be 'default' or 'paper', got '" + c.preset + "'"};
    c.scenario.controller.rlc =
        c.preset == "paper" ? presets::paper_table2<double>() : presets::tuned_default<double>();
  }
  return c;
}

}  // namespace rlc::examples
