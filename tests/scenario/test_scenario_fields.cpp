// The field tables (rlc/scenario/fields.hpp) drive the reader, the writer,
// validation and the key reference: every bound of every table is refused
// just outside it at its own key, every key the writer writes is one the
// reader allows and reads back, and docs/scenario-keys.md is the generated text.
#include <gtest/gtest.h>

#include <rlc/scenario/toml.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace {

using namespace rlc;
namespace sf = rlc::scenario_fields;

const std::string kHead = "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = 70.0\n";

std::string toml_number(double v, bool integral) {
  if (integral) return std::to_string(static_cast<long long>(v));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

/// One value just outside a bound, as the file would hold it.
struct Outside {
  std::string key_path, text;
};

/// Values just outside each finite end of `b` (the end itself when open).
std::vector<double> just_outside(const FieldBound& b, bool integral) {
  std::vector<double> v;
  const auto step = [&](double at) { return integral ? 1.0 : std::max(std::abs(at), 1.0) * 1e-6; };
  if (std::isfinite(b.lo)) v.push_back(b.lo_open ? b.lo : b.lo - step(b.lo));
  if (std::isfinite(b.hi)) v.push_back(b.hi_open ? b.hi : b.hi + step(b.hi));
  return v;
}

/// Every scalar or per-joint field of `walk` with a bound: the file lines
/// that put it just outside, and the key path the error must name.
template <typename Walk>
std::vector<Outside> outside_values(const std::string& table, Walk&& walk) {
  std::vector<Outside> out;
  walk([&](const FieldSpec& f, const auto& member) {
    using V = std::remove_cvref_t<decltype(member)>;
    constexpr bool scalar = std::is_arithmetic_v<V> && !std::is_same_v<V, bool>;
    constexpr bool joints = std::is_same_v<V, JointVector<double>>;
    constexpr bool each = requires {
      member.value.RowsAtCompileTime;
    };  // OneOrEach
    if constexpr (scalar || joints || each) {
      for (const auto* b : {&f.domain, &f.plausible}) {
        if (!*b) continue;
        for (const double x : just_outside(**b, std::is_integral_v<V>)) {
          if (std::is_unsigned_v<V> && x < 0) continue;  // not representable: the reader's type
          const std::string v = toml_number(x, std::is_integral_v<V>);
          const std::string path = table + "." + std::string(f.key);
          out.push_back({joints || each ? path + "[0]" : path,
                         std::string(f.key) + " = " + (joints ? "[" + v + ", " + v + "]" : v)});
        }
      }
    }
  });
  return out;
}

TEST(ScenarioFields, EveryBoundOfEveryTableIsRefusedJustOutsideAtItsKey) {
  const Scenario d = Scenario::builtin_default();
  struct Table {
    std::string path, lines;  // lines that open the table
    std::vector<Outside> values;
  };
  const std::vector<Table> tables = {
      {"patient", "",
       outside_values("patient", [&](auto&& f) { sf::patient_fields(d.patient, f); })},
      {"trajectory", "[trajectory]\npreset = \"paper\"\n",
       outside_values("trajectory", [&](auto&& f) { sf::trajectory_fields(d.trajectory, f); })},
      {"controller.rlc", "[controller]\ntype = \"rlc\"\n[controller.rlc]\n",
       outside_values("controller.rlc", [&](auto&& f) { sf::rlc_fields(d.controller.rlc, f); })},
      {"controller.pd", "[controller]\ntype = \"rlc\"\n[controller.pd]\ngains = \"explicit\"\n",
       outside_values("controller.pd", [&](auto&& f) { sf::pd_fields(d.controller.pd, f); })},
      {"disturbance.step", "[disturbance]\ntype = \"step\"\n[disturbance.step]\n",
       outside_values("disturbance.step",
                      [&](auto&& f) { sf::step_fields(d.disturbance.step, f); })},
      {"disturbance.noise", "[disturbance]\ntype = \"step\"\n[disturbance.noise]\n",
       outside_values("disturbance.noise",
                      [&](auto&& f) { sf::noise_fields(d.disturbance.noise, f); })},
      {"ropes", "[ropes]\ngeometry = \"default\"\n",
       outside_values("ropes",
                      [&](auto&& f) {
                        sf::frame_fields(d.ropes.frame, f);
                        sf::ropes_fields(d.ropes, f);
                      })},
      {"safety", "[safety]\n",
       outside_values("safety", [&](auto&& f) { sf::safety_fields(d.safety, f); })},
      {"loop", "[loop]\n", outside_values("loop", [&](auto&& f) { sf::loop_fields(d.loop, f); })},
      {"transport.s7", "[transport]\nkind = \"stub\"\n[transport.s7]\n",
       outside_values("transport.s7", [&](auto&& f) { sf::s7_fields(d.transport.s7, f); })},
      {"simulation", "[simulation]\n",
       outside_values("simulation", [&](auto&& f) { sf::simulation_fields(d.simulation, f); })},
  };
  int checked = 0;
  for (const auto& t : tables) {
    for (const auto& o : t.values) {
      // The PD's gains are required with gains = "explicit": give the other one.
      std::string extra;
      if (t.path == "controller.pd" && o.text.rfind("kp ", 0) != 0) extra += "kp = [10.0, 10.0]\n";
      if (t.path == "controller.pd" && o.text.rfind("kd ", 0) != 0) extra += "kd = [20.0, 20.0]\n";
      const std::string text = kHead + t.lines + extra + o.text + "\n";
      SCOPED_TRACE(text);
      try {
        (void)parse_scenario(text, "f.toml");
        ADD_FAILURE() << "accepted";
      } catch (const ScenarioError& e) {
        // At its key (the message may be a library check's that comes first).
        EXPECT_EQ(e.key_path(), o.key_path) << e.what();
      }
      ++checked;
    }
  }
  // Every table above has bounds; a table that lost its bounds would shrink this.
  for (const auto& t : tables) EXPECT_FALSE(t.values.empty()) << t.path;
  EXPECT_GE(checked, 50);
}

TEST(ScenarioFields, TheMessageSaysTheBoundAndItsReason) {
  try {
    (void)parse_scenario(kHead + "[simulation]\ndt_s = 0.000005\n", "f.toml");
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.reason(), "must lie in [1e-05, 0.1]: a control period between 10 us and 0.1 s")
        << e.what();
  }
  try {
    (void)parse_scenario(kHead + "[transport]\nkind = \"stub\"\n[transport.s7]\nfeedback_db = 0\n",
                         "f.toml");
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.reason(), "must be >= 1: S7 data blocks are numbered from 1") << e.what();
  }
  // An unbounded limit is accepted where the table says so, and only there.
  const std::string rlc = "[controller]\ntype = \"rlc\"\n[controller.rlc]\n";
  EXPECT_NO_THROW((void)parse_scenario(kHead + rlc + "tau_max_nm = [inf, inf]\n", "f.toml"));
  EXPECT_THROW((void)parse_scenario(kHead + rlc + "lambda = [inf, 1.0]\n", "f.toml"),
               ScenarioError);
}

/// The [table] headers and keys of a written file, as "table.key".
std::set<std::string> written_keys(const std::string& text) {
  std::set<std::string> keys;
  std::istringstream in(text);
  std::string line, table;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      table = line.substr(line.find_first_not_of('['));
      table = table.substr(0, table.find(']'));
      continue;
    }
    keys.insert((table.empty() ? "" : table + ".") + line.substr(0, line.find(" = ")));
  }
  return keys;
}

TEST(ScenarioFields, EveryWrittenKeyIsInItsTableAndReadsBack) {
  // The tables' keys, by table (the ones the writer may write).
  const Scenario d = Scenario::builtin_default();
  std::set<std::string> listed;
  const auto list = [&](const std::string& table, auto walk) {
    walk([&](const FieldSpec& f, auto&&) {
      listed.insert((table.empty() ? "" : table + ".") + std::string(f.key));
    });
  };
  list("", [](auto&& f) { sf::top_fields(f); });
  list("patient", [&](auto&& f) { sf::patient_fields(d.patient, f); });
  list("patient.end_of_range",
       [&](auto&& f) { sf::end_of_range_fields(d.patient.end_of_range, f); });
  list("trajectory", [&](auto&& f) { sf::trajectory_fields(d.trajectory, f); });
  list("controller", [](auto&& f) { sf::controller_fields(f); });
  list("controller.rlc", [&](auto&& f) { sf::rlc_fields(d.controller.rlc, f); });
  list("controller.pd", [&](auto&& f) {
    sf::pd_selector_fields(f);
    sf::pd_fields(d.controller.pd, f);
  });
  list("disturbance", [](auto&& f) { sf::disturbance_fields(f); });
  list("disturbance.step", [&](auto&& f) { sf::step_fields(d.disturbance.step, f); });
  list("disturbance.noise", [&](auto&& f) { sf::noise_fields(d.disturbance.noise, f); });
  list("ropes", [&](auto&& f) {
    sf::ropes_selector_fields(f);
    sf::frame_fields(d.ropes.frame, f);
    sf::ropes_fields(d.ropes, f);
  });
  list("safety", [&](auto&& f) { sf::safety_fields(d.safety, f); });
  list("loop", [&](auto&& f) { sf::loop_fields(d.loop, f); });
  list("session", [&](auto&& f) { sf::session_fields(d.session, f); });
  list("transport", [](auto&& f) { sf::transport_fields(f); });
  list("transport.s7", [&](auto&& f) { sf::s7_fields(d.transport.s7, f); });
  list("simulation", [&](auto&& f) { sf::simulation_fields(d.simulation, f); });
  list("bilateral", [&](auto&& f) { sf::bilateral_fields(d.bilateral, f); });
  for (const Scenario& s : {d, Scenario::builtin_bilateral(), Scenario::paper_table2()}) {
    const std::string text = to_toml(s);
    for (const auto& key : written_keys(text)) {
      if (key.rfind("patient.left", 0) != 0 && key.rfind("patient.right", 0) != 0) {
        EXPECT_TRUE(listed.count(key)) << key << " is written but in no table";
      }
    }
    EXPECT_EQ(to_toml(parse_scenario(text)), text);
  }
  // Every key of the plain tables is written (an explicit value for every default).
  const std::set<std::string> written = written_keys(to_toml(d));
  for (const std::string table : {"safety", "loop", "session", "simulation"})
    for (const auto& key : listed) {
      if (key.rfind(table + ".", 0) == 0 && key.find("max_stale_periods") == std::string::npos &&
          key.find("max_write_failures") == std::string::npos) {
        EXPECT_TRUE(written.count(key)) << key << " is in its table but not written";
      }
    }
}

TEST(ScenarioFields, TheKeyReferenceIsCurrent) {
  const std::filesystem::path path =
      std::filesystem::path(RLC_SCENARIO_DIR) / "../../docs/scenario-keys.md";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path
                  << " missing (write_builtin_scenarios examples/scenarios docs/scenario-keys.md)";
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), scenario_key_reference())
      << "regenerate: write_builtin_scenarios examples/scenarios docs/scenario-keys.md";
  // It names every table and key the reader allows, e.g. ones read by code.
  for (const std::string key : {"`tension_ref_n`", "`host`", "`hip_height_m`", "`format_version`",
                                "`max_stale_periods`", "## [transport.s7]", "## [bilateral]"})
    EXPECT_NE(text.str().find(key), std::string::npos) << key;
}

}  // namespace
