// The scenario an example runs: --scenario FILE (or the built-in default),
// then --preset default | paper, which replaces the scenario's RLC gains;
// --validate prints the resolved scenario as TOML and exits 0.
#pragma once

#include "cli.hpp"

#include <rlc/control/presets.hpp>
#include <rlc/scenario/toml.hpp>

#include <cstdio>
#include <string>

namespace rlc::examples {

struct ScenarioChoice {
  Scenario scenario;
  std::string source;  ///< the file, or "builtin"
  std::string preset;  ///< "default", "paper", or "scenario" (a file's own gains)
};

/// --scenario, --validate and (with_preset) --preset on `app`.
class ScenarioOptions {
 public:
  ScenarioOptions(CLI::App& app, bool with_preset) {
    file_opt_ = app.add_option("--scenario", file_,
                               "scenario file (TOML, e.g. examples/scenarios/default.toml); "
                               "the other flags override its values");
    if (with_preset)
      preset_opt_ = app.add_option("--preset", preset_,
                                   "replaces the scenario's RLC gains (paper = Table 2 exactly)")
                        ->check(CLI::IsMember({"default", "paper"}));
    app.add_flag("--validate", validate_,
                 "load the scenario, apply the flags, print the resolved TOML and exit");
  }

  bool validate_only() const { return validate_; }

  ScenarioChoice load() const {
    const bool from_file = file_opt_->count() > 0;
    ScenarioChoice c;
    c.source = from_file ? file_ : "builtin";
    c.scenario = from_file ? load_scenario(c.source) : Scenario::builtin_default();
    c.preset = from_file ? "scenario" : "default";
    if (preset_opt_ && preset_opt_->count() > 0) {
      c.preset = preset_;
      c.scenario.controller.rlc =
          c.preset == "paper" ? presets::paper_table2<double>() : presets::tuned_default<double>();
    }
    return c;
  }

 private:
  std::string file_, preset_;
  bool validate_ = false;
  CLI::Option* file_opt_ = nullptr;
  CLI::Option* preset_opt_ = nullptr;
};

/// --validate: validates `s`, prints it as TOML; the exit code (0).
inline int print_resolved(const Scenario& s) {
  s.validate();
  std::fputs(to_toml(s).c_str(), stdout);
  return 0;
}

}  // namespace rlc::examples
