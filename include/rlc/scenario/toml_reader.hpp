// Scenario files (use rlc/scenario/toml.hpp): reading —
// each [table] into a fresh Scenario, then Scenario::validate(), whose errors
// are located at their key; parse_scenario and load_scenario.
#pragma once

#include "rlc/core/robot.hpp"
#include "rlc/scenario/toml_fields.hpp"
#include "rlc/scenario/toml_walker.hpp"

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

namespace detail::scenario_toml {

inline void read_patient(const Table& root, Scenario& s) {
  namespace sf = scenario_fields;
  auto& d = s.patient;
  const auto walk = [&](auto&& f) { sf::patient_fields(d, f); };
  const auto p =
      table_of(root, "patient", walk, {"thigh", "shank", "end_of_range", "left", "right"});
  if (!p) root.missing("patient", "a [patient] table with height_m and mass_kg");
  read_fields(*p, walk);
  for (const auto& entry : {std::pair{"thigh", &d.thigh}, std::pair{"shank", &d.shank}}) {
    SegmentOverride& seg = *entry.second;  // not a binding: clang < 16 cannot capture one
    const auto seg_walk = [&](auto&& f) { sf::segment_fields(seg, f); };
    if (const auto t = table_of(*p, entry.first, seg_walk)) read_fields(*t, seg_walk);
  }
  for (const auto& [name, side] : {std::pair{"left", &d.left}, std::pair{"right", &d.right}}) {
    LegSideScenario o;
    const auto side_walk = [&](auto&& f) { sf::side_fields(o, f); };
    const auto t = table_of(*p, name, side_walk);
    if (!t) continue;
    read_fields(*t, side_walk);
    *side = o;
  }
  const auto eor_walk = [&](auto&& f) { sf::end_of_range_fields(d.end_of_range, f); };
  if (const auto e = table_of(*p, "end_of_range", eor_walk)) read_fields(*e, eor_walk);
}

inline void read_trajectory(const Table& root, Scenario& s) {
  auto& d = s.trajectory;
  const auto walk = [&](auto&& f) { scenario_fields::trajectory_fields(d, f); };
  const auto t = table_of(root, "trajectory", walk, {"hip", "knee"});
  if (!t) return;
  t->choice_required("preset", d.source, kTrajectorySourceNames);
  read_fields(*t, walk);
  const std::string harmonics =
      "up to " + std::to_string(kScenarioHarmonics) + " numbers (degrees)";
  for (const auto& [name, series] :
       {std::pair{"hip", &d.hip_deg}, std::pair{"knee", &d.knee_deg}}) {
    if (d.source == TrajectorySource::kPaper) {
      t->forbid(name, "only allowed with preset = \"custom\"");
      continue;
    }
    const auto j = t->table(name, {"a0_deg", "a_deg", "b_deg"});
    if (!j) t->missing(name, std::string("[trajectory.") + name + "] with a0_deg, a_deg, b_deg");
    FourierSeries<double, kScenarioHarmonics> f{};
    j->number_required("a0_deg", f.a0, "constant term in degrees");
    std::vector<double> a, b;
    if (!j->numbers("a_deg", a, 0, kScenarioHarmonics, harmonics)) j->missing("a_deg", harmonics);
    if (!j->numbers("b_deg", b, 0, kScenarioHarmonics, harmonics)) j->missing("b_deg", harmonics);
    std::copy(a.begin(), a.end(), f.a.begin());
    std::copy(b.begin(), b.end(), f.b.begin());
    *series = f;
  }
}

inline void read_controller(const Table& root, Scenario& s) {
  namespace sf = scenario_fields;
  auto& d = s.controller;
  const auto c =
      table_of(root, "controller", [](auto&& f) { sf::controller_fields(f); }, {"rlc", "pd"});
  if (!c) return;
  if (!c->text("type", d.type)) c->missing("type", registered_controller_names());
  if (!is_registered_controller(d.type))
    c->fail("type", *c->get("type"),
            "unknown value \"" + d.type + "\" (expected " + registered_controller_names() + ")");
  RlcGains<double, 2> g = presets::tuned_default<double>();
  const auto rlc_walk = [&](auto&& f) { sf::rlc_fields(g, f); };
  if (const auto r = table_of(*c, "rlc", rlc_walk)) {
    enum class Base { kTuned, kPaper } base = Base::kTuned;
    static constexpr std::array<ChoiceName<Base>, 2> kBases{
        {{"tuned_default", Base::kTuned}, {"paper_table2", Base::kPaper}}};
    r->choice("preset", base, kBases);
    if (base == Base::kPaper) g = presets::paper_table2<double, 2>();
    read_fields(*r, rlc_walk);
    d.rlc = g;
  }
  PdGains<double, 2> pd{};
  const auto pd_walk = [&](auto&& f) { sf::pd_fields(pd, f); };
  const auto pd_keys = field_keys([&](auto&& f) {
    sf::pd_selector_fields(f);
    sf::pd_fields(pd, f);
  });
  if (const auto p = c->table("pd", pd_keys)) {
    p->choice_required("gains", d.pd_source, kPdGainSourceNames);
    if (d.pd_source == PdGainSource::kMatched)
      forbid_fields(*p, pd_walk,
                    "only allowed with gains = \"explicit\" (matched gains follow controller.rlc)");
    else {
      read_fields(*p, pd_walk);
      d.pd = pd;
    }
  }
}

inline void read_harmonic_rows(const Table& t, std::string_view key,
                               DisturbanceScenario::Smooth::Coefficients& out) {
  const std::string shape = "[[hip...], [knee...]] with up to " +
                            std::to_string(kScenarioHarmonics) + " numbers per joint";
  const auto* n = t.get(key);
  if (!n) t.missing(key, shape);
  const auto* a = n->as_array();
  if (!a || a->size() != std::size_t(kJointsPerLeg))
    t.fail(
        key, *n,
        "expected " + shape + ", got " + (a ? std::to_string(a->size()) + " rows" : type_name(*n)));
  out.setZero();
  for (int i = 0; i < kJointsPerLeg; ++i) {
    const auto row = t.numbers_of(detail::indexed(t.key_path(key), i),
                                  (*a)[static_cast<std::size_t>(i)], 0, kScenarioHarmonics, shape);
    for (std::size_t k = 0; k < row.size(); ++k) out(i, static_cast<Eigen::Index>(k)) = row[k];
  }
}

inline void read_disturbance(const Table& root, Scenario& s) {
  namespace sf = scenario_fields;
  auto& d = s.disturbance;
  const auto t = table_of(root, "disturbance", [](auto&& f) { sf::disturbance_fields(f); },
                          {"step", "smooth", "noise"});
  if (!t) return;
  t->choice_required("type", d.type, kDisturbanceTypeNames);
  const auto step_walk = [&](auto&& f) { sf::step_fields(d.step, f); };
  if (d.type == DisturbanceType::kStep) {
    if (const auto st = table_of(*t, "step", step_walk)) read_fields(*st, step_walk);
  } else {
    t->forbid("step", "only allowed with type = \"step\"");
  }
  const auto smooth_walk = [&](auto&& f) { sf::smooth_fields(d.smooth, f); };
  if (d.type == DisturbanceType::kSmooth) {
    const auto sm = table_of(*t, "smooth", smooth_walk);
    if (!sm) t->missing("smooth", "[disturbance.smooth] with offset_nm, cos_nm, sin_nm");
    read_fields(*sm, smooth_walk);
    read_harmonic_rows(*sm, "cos_nm", d.smooth.cos_nm);
    read_harmonic_rows(*sm, "sin_nm", d.smooth.sin_nm);
  } else {
    t->forbid("smooth", "only allowed with type = \"smooth\"");
  }
  const auto noise_walk = [&](auto&& f) { sf::noise_fields(d.noise, f); };
  if (const auto nz = table_of(*t, "noise", noise_walk)) read_fields(*nz, noise_walk);
}

inline void read_ropes(const Table& root, Scenario& s) {
  namespace sf = scenario_fields;
  auto& d = s.ropes;
  const auto frame_walk = [&](auto&& f) { sf::frame_fields(d.frame, f); };
  const auto walk = [&](auto&& f) { sf::ropes_fields(d, f); };
  const auto t = root.table("ropes", field_keys([&](auto&& f) {
                              sf::ropes_selector_fields(f);
                              frame_walk(f);
                              walk(f);
                            }));
  if (!t) return;
  t->choice_required("geometry", d.geometry, kRopeGeometrySourceNames);
  if (d.geometry == RopeGeometrySource::kDefault) {
    t->number("hip_height_m", d.hip_height_m);
    read_fields(*t, frame_walk);
    t->forbid("rope", "only allowed with geometry = \"explicit\"");
  } else {
    const std::string reason =
        "only allowed with geometry = \"default\" (explicit anchors are in the hip frame)";
    t->forbid("hip_height_m", reason);
    forbid_fields(*t, frame_walk, reason);
    const auto* n = t->get("rope");
    if (!n) t->missing("rope", "six [[ropes.rope]] tables");
    const auto* a = n->as_array();
    if (!a || !a->is_array_of_tables())
      t->fail("rope", *n, "expected [[ropes.rope]] tables, got " + type_name(*n));
    // Every rope's keys first (a typo in one explains a wrong count), then the count.
    const auto rope_keys = field_keys([&](auto&& f) { sf::rope_fields(d.ropes[0], f); });
    std::vector<Table> tables;
    for (std::size_t i = 0; i < a->size(); ++i)
      tables.emplace_back(t->context(), *(*a)[i].as_table(),
                          detail::indexed(t->key_path("rope"), static_cast<long long>(i)),
                          rope_keys);
    if (a->size() != std::size_t(kRopesPerLeg))
      t->fail("rope", *n,
              "expected exactly " + std::to_string(kRopesPerLeg) + " ropes, got " +
                  std::to_string(a->size()));
    for (std::size_t i = 0; i < std::size_t(kRopesPerLeg); ++i)
      read_fields(tables[i], [&](auto&& f) { sf::rope_fields(d.ropes[i], f); });
  }
  read_fields(*t, walk);
  if (t->get("tension_ref_n")) {
    RopeVector<double> ref = d.tension.mid_n();
    read_value(*t, FieldSpec{.key = "tension_ref_n"}, one_or_each(ref));
    d.tension.reference_n = ref;
  }
}

/// A table whose every key is in its field table.
template <typename Walk>
void read_table(const Table& root, std::string_view key, Walk&& walk) {
  if (const auto t = table_of(root, key, walk)) read_fields(*t, walk);
}

inline void read_transport(const Table& root, Scenario& s) {
  namespace sf = scenario_fields;
  auto& d = s.transport;
  const auto t = table_of(root, "transport", [](auto&& f) { sf::transport_fields(f); }, {"s7"});
  if (!t) return;
  t->choice_required("kind", d.kind, kTransportKindNames);
  const auto walk = [&](auto&& f) { sf::s7_fields(d.s7, f); };
  const auto s7t = table_of(*t, "s7", walk);
  if (!s7t) {
    if (d.kind == TransportKind::kPlc) t->missing("s7", "[transport.s7] with the PLC host");
    return;
  }
  if (!s7t->text("host", d.s7.client.host) && d.kind == TransportKind::kPlc)
    s7t->missing("host", "IPv4 address or host name of the PLC");
  read_fields(*s7t, walk);
}

inline void read_bilateral(const Table& root, Scenario& s) {
  const auto walk = [&](auto&& f) { scenario_fields::bilateral_fields(s.bilateral, f); };
  const auto b = table_of(root, "bilateral", walk);
  if (!b) return;
  if (!s.is_bilateral())
    root.fail("bilateral", *root.get("bilateral"),
              "only with [patient.left] and [patient.right] (a bilateral scenario)");
  read_fields(*b, walk);
}

/// Re-throws a ConfigError of Scenario::validate() ("rlc: <path> = <value>:
/// <reason>") as a ScenarioError located at <path> (or its nearest ancestor).
[[noreturn]] inline void relocate(const Context& ctx, const ConfigError& e) {
  const std::string msg = e.what();
  constexpr std::string_view head = "rlc: ";
  const std::size_t eq = msg.find(" = ");
  if (msg.rfind(head, 0) != 0 || eq == std::string::npos) ctx.fail("", {}, msg);
  const std::string path = msg.substr(head.size(), eq - head.size());
  const std::size_t colon = msg.find(": ", eq + 3);
  const std::string value =
      msg.substr(eq + 3, colon == std::string::npos ? std::string::npos : colon - eq - 3);
  const std::string reason = colon == std::string::npos ? "invalid" : msg.substr(colon + 2);
  ctx.fail(path, ctx.locate(path), reason, value);
}

}  // namespace detail::scenario_toml

/// Parses and validates scenario text; `source_name` names it in errors.
/// Throws ScenarioError (and returns nothing) on the first problem.
inline Scenario parse_scenario(std::string_view text, std::string_view source_name = "<string>") {
  using namespace detail::scenario_toml;
  Context ctx{std::string(source_name)};
  toml::table doc;
  try {
    doc = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    ctx.fail("", position_of(e.source()), "TOML syntax error: " + std::string(e.description()));
  }
  Scenario s = Scenario::builtin_default();
  s.description.clear();
  const Table root(
      ctx, doc, "",
      field_keys([](auto&& f) { scenario_fields::top_fields(f); },
                 {"patient", "trajectory", "controller", "disturbance", "ropes", "safety", "loop",
                  "session", "transport", "simulation", "bilateral"}));
  int version = 0;
  if (!root.integer("format_version", version, 0, std::numeric_limits<int>::max()))
    root.missing("format_version", "format_version = " + std::to_string(kScenarioFormatVersion));
  if (version != kScenarioFormatVersion)
    root.fail("format_version", *root.get("format_version"),
              "unsupported version " + std::to_string(version) + " (this library reads " +
                  std::to_string(kScenarioFormatVersion) + ")");
  root.text("description", s.description);
  read_patient(root, s);
  read_trajectory(root, s);
  read_controller(root, s);
  read_disturbance(root, s);
  read_ropes(root, s);
  namespace sf = scenario_fields;
  read_table(root, "safety", [&](auto&& f) { sf::safety_fields(s.safety, f); });
  read_table(root, "loop", [&](auto&& f) { sf::loop_fields(s.loop, f); });
  read_table(root, "session", [&](auto&& f) { sf::session_fields(s.session, f); });
  read_transport(root, s);
  read_table(root, "simulation", [&](auto&& f) { sf::simulation_fields(s.simulation, f); });
  read_bilateral(root, s);
  try {
    s.validate();
  } catch (const ConfigError& e) {
    relocate(ctx, e);
  }
  return s;
}

/// Reads, parses and validates a scenario file.
inline Scenario load_scenario(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path.string(), 0, 0, "", "cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path.string(), 0, 0, "", "cannot read the scenario file");
  return parse_scenario(text.str(), path.string());
}

}  // namespace rlc
