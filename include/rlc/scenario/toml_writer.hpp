// Scenario files (use rlc/scenario/toml.hpp): writing —
// to_toml, every value explicit and each double in its shortest bit-exact form;
// scenario_key_reference, the text of docs/scenario-keys.md.
#pragma once

#include "rlc/scenario/scenario.hpp"
#include "rlc/scenario/toml_fields.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

static_assert(TOML_EXCEPTIONS, "rlc/scenario/toml.hpp needs toml++ built with exceptions");

namespace rlc {

/// The scenario as TOML text, every value explicit (the resolved scenario),
/// doubles bit-exact. Throws ConfigError (scenario key path) if `s` is invalid.
inline std::string to_toml(const Scenario& s) {
  using namespace detail::scenario_toml;
  namespace sf = scenario_fields;
  s.validate();
  Writer w;
  w.comment("rlc scenario (TOML). Units are SI and named in the keys; joint order [hip, knee].");
  w.comment("Keys left out take the built-in default; see include/rlc/scenario/toml.hpp.");
  w.key("format_version", std::to_string(kScenarioFormatVersion));
  w.key("description", toml_string(s.description));

  const auto& p = s.patient;
  w.table(sf::kPatient);
  write_fields(w, [&](auto&& f) { sf::patient_fields(p, f); });
  // Not structured bindings: clang before 16 cannot capture one in a lambda.
  for (const auto& entry :
       {std::pair{"patient.thigh", &p.thigh}, std::pair{"patient.shank", &p.shank}}) {
    const SegmentOverride& seg = *entry.second;
    if (!seg.any()) continue;
    w.table(entry.first, sf::kSegment.note);
    write_fields(w, [&](auto&& f) { sf::segment_fields(seg, f); });
  }
  for (const auto& entry :
       {std::pair{"patient.left", &p.left}, std::pair{"patient.right", &p.right}}) {
    if (!entry.second->has_value()) continue;
    const LegSideScenario& side = **entry.second;
    w.table(entry.first, sf::kSide.note);
    write_fields(w, [&](auto&& f) { sf::side_fields(side, f); });
  }
  w.table(sf::kEndOfRange);
  write_fields(w, [&](auto&& f) { sf::end_of_range_fields(p.end_of_range, f); });

  const auto& t = s.trajectory;
  w.table(sf::kTrajectory);
  w.key("preset", toml_value(choice(t.source, kTrajectorySourceNames)), "paper | custom");
  write_fields(w, [&](auto&& f) { sf::trajectory_fields(t, f); });
  if (t.source == TrajectorySource::kCoefficients) {
    for (const auto& [name, f] :
         {std::pair{"trajectory.hip", &t.hip_deg}, std::pair{"trajectory.knee", &t.knee_deg}}) {
      w.table(name, sf::kHarmonics.note);
      w.key("a0_deg", toml_float(f->a0));
      w.key("a_deg", toml_array(f->a));
      w.key("b_deg", toml_array(f->b));
    }
  }

  const auto& c = s.controller;
  w.table(sf::kController);
  w.key("type", "\"" + c.type + "\"", "rlc | pd | computed_torque (scenario/controllers.hpp)");
  w.table(sf::kRlc);
  write_fields(w, [&](auto&& f) { sf::rlc_fields(c.rlc, f); });
  w.table(sf::kPd);
  w.key("gains", toml_value(choice(c.pd_source, kPdGainSourceNames)),
        "matched (same linear feedback as the RLC) | explicit");
  if (c.pd_source == PdGainSource::kExplicit)
    write_fields(w, [&](auto&& f) { sf::pd_fields(c.pd, f); });

  const auto& d = s.disturbance;
  w.table(sf::kDisturbance);
  w.key("type", toml_value(choice(d.type, kDisturbanceTypeNames)), "none | step | smooth");
  if (d.type == DisturbanceType::kStep) {
    w.table(sf::kStep);
    write_fields(w, [&](auto&& f) { sf::step_fields(d.step, f); });
  } else if (d.type == DisturbanceType::kSmooth) {
    w.table(sf::kSmooth);
    write_fields(w, [&](auto&& f) { sf::smooth_fields(d.smooth, f); });
    w.key("cos_nm", toml_rows(d.smooth.cos_nm), "[[hip...], [knee...]]");
    w.key("sin_nm", toml_rows(d.smooth.sin_nm), "[[hip...], [knee...]]");
  }
  w.table(sf::kNoise);
  write_fields(w, [&](auto&& f) { sf::noise_fields(d.noise, f); });

  const auto& r = s.ropes;
  w.table(sf::kRopes);
  w.key("geometry", toml_value(choice(r.geometry, kRopeGeometrySourceNames)),
        "default (scaled to the patient) | explicit");
  if (r.geometry == RopeGeometrySource::kDefault) {
    if (r.hip_height_m)
      w.key("hip_height_m", toml_float(*r.hip_height_m), "above the floor");
    else
      w.comment("hip_height_m: left out = 0.530 x patient height");
    write_fields(w, [&](auto&& f) { sf::frame_fields(r.frame, f); });
  }
  write_fields(w, [&](auto&& f) { sf::ropes_fields(r, f); });
  // Always explicit: a key left out takes the built-in default's 50 N, not the midpoint.
  const RopeVector<double> reference = r.tension.reference();
  w.key("tension_ref_n", toml_value(one_or_each(reference)),
        "N, reference tension T_ref (paper: (min + max)/2)");
  if (r.geometry == RopeGeometrySource::kExplicit) {
    for (const auto& rope : r.ropes) {
      w.array_table("ropes.rope");
      write_fields(w, [&](auto&& f) { sf::rope_fields(rope, f); });
    }
  }

  w.table(sf::kSafety);
  write_fields(w, [&](auto&& f) { sf::safety_fields(s.safety, f); });
  w.table(sf::kLoop);
  write_fields(w, [&](auto&& f) { sf::loop_fields(s.loop, f); });
  w.table(sf::kSession);
  write_fields(w, [&](auto&& f) { sf::session_fields(s.session, f); });

  const auto& tr = s.transport;
  w.table(sf::kTransport);
  w.key("kind", toml_value(choice(tr.kind, kTransportKindNames)), "stub | plc");
  w.table(sf::kS7);
  w.key("host", toml_string(tr.s7.client.host));
  write_fields(w, [&](auto&& f) { sf::s7_fields(tr.s7, f); });

  w.table(sf::kSimulation);
  write_fields(w, [&](auto&& f) { sf::simulation_fields(s.simulation, f); });
  if (s.is_bilateral()) {
    w.table(sf::kBilateral);
    write_fields(w, [&](auto&& f) { sf::bilateral_fields(s.bilateral, f); });
  }
  return std::move(w).str();
}

}  // namespace rlc

namespace rlc {

/// The key reference (docs/scenario-keys.md): every table and key of a
/// scenario file from the field tables, with its unit, its built-in default
/// and the checks its value must pass.
inline std::string scenario_key_reference() {
  using namespace detail::scenario_toml;
  namespace sf = scenario_fields;
  const Scenario d = Scenario::builtin_default();
  std::string out =
      "# Scenario keys\n\n"
      "Every key of a scenario file (TOML, `rlc/scenario/toml.hpp`), table by table, as the\n"
      "reader, the writer and `Scenario::validate()` know it: generated from the field tables\n"
      "of `include/rlc/scenario/fields.hpp` by `write_builtin_scenarios` (a test checks that\n"
      "this file is current). *Default* is the built-in default scenario's value; *checked*\n"
      "lists what the value must be (the library's own checks come on top), *plausible* what\n"
      "a patient, drive or PLC can have. Units are SI; joint order [hip, knee].\n";
  const auto cell = [](std::string text) {
    for (std::size_t at = text.find('|'); at != std::string::npos; at = text.find('|', at + 2))
      text.replace(at, 1, "\\|");
    return text;
  };
  const auto table = [&](const TableSpec& t, auto&& walk) {
    out.append("\n## [").append(t.path.empty() ? "top level" : t.path).append("]\n\n");
    if (!t.note.empty()) out.append(t.note).append("\n\n");
    out.append("| key | unit | default | checked | plausible | what |\n");
    out.append("|---|---|---|---|---|---|\n");
    walk([&](const FieldSpec& f, const auto& member) {
      using V = std::remove_cvref_t<decltype(member)>;
      std::string value = "-";
      if constexpr (std::is_same_v<V, Moved>) {
        value = "(moved)";
      } else if constexpr (rlc::detail::is_std_optional<V>::value) {
        value = member ? "`" + toml_value(*member) + "`" : "left out";
      } else if constexpr (!std::is_same_v<V, ByCode>) {
        value = "`" + toml_value(member) + "`";
      }
      if (f.required) value = "required";
      std::string what(f.doc.empty() ? f.note : f.doc);
      out.append("| `").append(f.key).append("` | ").append(cell(std::string(f.unit)));
      out.append(" | ").append(cell(value));
      out.append(" | ").append(f.domain ? cell(f.domain->requirement()) : "");
      out.append(" | ").append(f.plausible ? cell(f.plausible->requirement()) : "");
      out.append(" | ").append(cell(what)).append(" |\n");
    });
  };
  const LegSideScenario side{};
  const RopeAttachment<double> rope{};
  table(sf::kTop, [](auto&& f) { sf::top_fields(f); });
  table(sf::kPatient, [&](auto&& f) { sf::patient_fields(d.patient, f); });
  table(sf::kSegment, [&](auto&& f) { sf::segment_fields(d.patient.thigh, f); });
  table(sf::kSide, [&](auto&& f) { sf::side_fields(side, f); });
  table(sf::kEndOfRange, [&](auto&& f) { sf::end_of_range_fields(d.patient.end_of_range, f); });
  table(sf::kTrajectory, [&](auto&& f) { sf::trajectory_fields(d.trajectory, f); });
  table(sf::kController, [](auto&& f) { sf::controller_fields(f); });
  table(sf::kRlc, [&](auto&& f) { sf::rlc_fields(d.controller.rlc, f); });
  table(sf::kPd, [&](auto&& f) {
    sf::pd_selector_fields(f);
    sf::pd_fields(d.controller.pd, f);
  });
  table(sf::kDisturbance, [](auto&& f) { sf::disturbance_fields(f); });
  table(sf::kStep, [&](auto&& f) { sf::step_fields(d.disturbance.step, f); });
  table(sf::kSmooth, [&](auto&& f) { sf::smooth_fields(d.disturbance.smooth, f); });
  table(sf::kNoise, [&](auto&& f) { sf::noise_fields(d.disturbance.noise, f); });
  table(sf::kRopes, [&](auto&& f) {
    sf::ropes_selector_fields(f);
    sf::frame_fields(d.ropes.frame, f);
    sf::ropes_fields(d.ropes, f);
  });
  table(sf::kRope, [&](auto&& f) { sf::rope_fields(rope, f); });
  table(sf::kSafety, [&](auto&& f) { sf::safety_fields(d.safety, f); });
  table(sf::kLoop, [&](auto&& f) { sf::loop_fields(d.loop, f); });
  table(sf::kSession, [&](auto&& f) { sf::session_fields(d.session, f); });
  table(sf::kTransport, [](auto&& f) { sf::transport_fields(f); });
  table(sf::kS7, [&](auto&& f) { sf::s7_fields(d.transport.s7, f); });
  table(sf::kSimulation, [&](auto&& f) { sf::simulation_fields(d.simulation, f); });
  table(sf::kBilateral, [&](auto&& f) { sf::bilateral_fields(d.bilateral, f); });
  return out;
}

}  // namespace rlc
