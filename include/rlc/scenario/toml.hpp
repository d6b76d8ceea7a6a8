// Scenario files in TOML (toml++): parse_scenario / load_scenario read and
// validate one, to_toml writes one. The only header of the library that
// includes <toml++/toml.h>; link tomlplusplus::tomlplusplus (Debian:
// libtomlplusplus-dev) where it is used.
//
// Reading is strict and all-or-nothing: the file is parsed into a fresh
// Scenario, every key is checked (unknown key anywhere, wrong type, missing
// required value, bad choice, nan), then Scenario::validate() runs every
// library check; the first failure throws ScenarioError naming the file,
// line:column, the key path and the reason, and nothing is returned. Keys that
// a file leaves out take the built-in default's value (Scenario::builtin_default).
//
// Required: `format_version = 1`, [patient] with height_m and mass_kg; in a
// section that is present, its selector (trajectory.preset, controller.type,
// controller.pd.gains, disturbance.type, ropes.geometry, transport.kind); the
// values a selected variant cannot do without (custom coefficients, smooth
// coefficients, six explicit ropes, the PLC host). Tables and keys of a variant
// that is not selected are refused rather than silently ignored. A float key
// accepts an integer (70 for 70.0); an integer key refuses a float. `inf` is
// accepted only where the library allows an unbounded value (k_max_nm, l_max,
// tau_max_nm, max_tracking_error_rad); `nan` never.
//
// Writing (to_toml) gives the resolved scenario with every value explicit and
// each double in its shortest form that reads back bit-exactly
// (std::to_chars), so parse_scenario(to_toml(s)) reproduces s exactly.
//
// The parts: toml_walker.hpp (ScenarioError, the checked walk over the TOML
// tree), toml_fields.hpp (one field read and written), toml_reader.hpp
// (parse_scenario, load_scenario) and toml_writer.hpp (to_toml,
// scenario_key_reference). The reader and writer walk the field tables of
// rlc/scenario/fields.hpp; every key, its unit, default and bounds:
// docs/scenario-keys.md.
#pragma once

#include "rlc/scenario/toml_reader.hpp"
#include "rlc/scenario/toml_walker.hpp"
#include "rlc/scenario/toml_writer.hpp"
