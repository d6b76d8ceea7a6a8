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

/// The legs a tool runs: one ([patient]), two ([patient.left] and
/// [patient.right]) or either (the gait alone). A scenario the tool cannot
/// honour is refused (exit 2), never run in part.
enum class ScenarioLegs { kOne, kTwo, kEither };

/// --scenario, --validate and (with_preset) --preset on `app`.
class ScenarioOptions {
 public:
  ScenarioOptions(CLI::App& app, bool with_preset, ScenarioLegs legs = ScenarioLegs::kOne)
      : legs_(legs) {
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
    c.scenario = from_file                     ? load_scenario(c.source)
                 : legs_ == ScenarioLegs::kTwo ? Scenario::builtin_bilateral()
                                               : Scenario::builtin_default();
    if (legs_ == ScenarioLegs::kOne && c.scenario.is_bilateral())
      throw UsageError{"'" + c.source +
                       "' is a two-leg scenario ([patient.left] and [patient.right]); this tool "
                       "runs one leg: give a one-leg scenario (both legs: bilateral)"};
    if (legs_ == ScenarioLegs::kTwo && !c.scenario.is_bilateral())
      throw UsageError{"'" + c.source +
                       "' is not a bilateral scenario: it needs [patient.left] and "
                       "[patient.right] (see examples/scenarios/bilateral.toml)"};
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
  ScenarioLegs legs_;
  bool validate_ = false;
  CLI::Option* file_opt_ = nullptr;
  CLI::Option* preset_opt_ = nullptr;
};

/// --height-m and --mass-kg on `app`: the scenario's patient, within Winter's
/// table range; apply() overrides the scenario with the flags given.
class PatientOptions {
 public:
  explicit PatientOptions(CLI::App& app) {
    height_opt_ = app.add_option("--height-m", height_m_, "patient height, m (built-in 1.75)")
                      ->check(in_range(1.0, 2.5));
    mass_opt_ = app.add_option("--mass-kg", mass_kg_, "patient mass, kg (built-in 70)")
                    ->check(in_range(20.0, 200.0));
  }

  void apply(Scenario& s) const {
    override_from(height_opt_, height_m_, s.patient.height_m);
    override_from(mass_opt_, mass_kg_, s.patient.mass_kg);
  }

 private:
  double height_m_ = 0, mass_kg_ = 0;
  const CLI::Option* height_opt_ = nullptr;
  const CLI::Option* mass_opt_ = nullptr;
};

/// --validate: validates `s`, prints it as TOML; the exit code (0).
inline int print_resolved(const Scenario& s) {
  s.validate();
  std::fputs(to_toml(s).c_str(), stdout);
  return 0;
}

}  // namespace rlc::examples
