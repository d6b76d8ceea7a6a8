// Bad scenario files: each is refused with its own message — file, the line of
// the offending key (or of the table missing it), the key path and the reason —
// and nothing is applied.
#include "compare.hpp"

#include <gtest/gtest.h>

#include <rlc/scenario/toml.hpp>

#include <string>
#include <vector>

namespace {

using namespace rlc;

const std::string kPatient = "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = 70.0\n";

struct BadFile {
  const char* name;
  std::string text;
  std::string key_path;  ///< expected ScenarioError::key_path() (exact)
  std::string reason;    ///< substring of what()
  std::string at;        ///< the error's line is the first line containing this
};

const std::vector<BadFile>& bad_files() {
  static const std::vector<BadFile> files = {
      {"unknown_top_level_key", "format_version = 1\ncolour = \"red\"\n" + kPatient.substr(19),
       "colour", "unknown key; allowed in the top level", "colour"},
      {"unknown_key_in_patient_before_missing_value",
       "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kgg = 70.0\n", "patient.mass_kgg",
       "did you mean 'mass_kg'?", "mass_kgg"},
      {"unknown_nested_key",
       kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\nthetta = 5.0\n",
       "controller.rlc.thetta", "did you mean 'theta'?", "thetta"},
      {"unknown_key_in_array_of_tables",
       kPatient + "[ropes]\ngeometry = \"explicit\"\n[[ropes.rope]]\nanchor = [0.8, -0.2]\n",
       "ropes.rope[0].anchor", "unknown key (did you mean 'anchor_m'?)", "anchor ="},
      {"wrong_type_string_for_number",
       "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = \"seventy\"\n", "patient.mass_kg",
       "expected a number, got a string", "mass_kg"},
      {"wrong_type_float_for_integer",
       kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\nbasis_size = 20.5\n",
       "controller.rlc.basis_size", "expected an integer, got a float", "basis_size"},
      {"wrong_type_scalar_for_table", "format_version = 1\npatient = 5\n", "patient",
       "expected a table, got an integer", "patient"},
      {"wrong_array_length", kPatient + "stiffness_nm_rad = [5.0]\n", "patient.stiffness_nm_rad",
       "expected 2 numbers [hip, knee], got 1 element", "stiffness_nm_rad"},
      {"negative_mass", "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = -70.0\n",
       "patient.mass_kg", "must lie in [20, 200]", "mass_kg"},
      {"height_out_of_range", "format_version = 1\n[patient]\nheight_m = 3\nmass_kg = 70.0\n",
       "patient.height_m", "must lie in [1, 2.5]", "height_m"},
      {"basis_size_zero",
       kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\nbasis_size = 0\n",
       "controller.rlc.basis_size", "must be >= 1", "basis_size"},
      {"smoothing_above_one",
       kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\nsmoothing_per_cycle = 1.5\n",
       "controller.rlc.smoothing_per_cycle", "must lie in [0, 1]", "smoothing_per_cycle"},
      {"negative_dead_zone",
       kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\ndead_zone_rad_s = -0.1\n",
       "controller.rlc.dead_zone_rad_s", "must be >= 0", "dead_zone_rad_s"},
      {"negative_gain",
       kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\nkp = [10.0, -1.0]\n",
       "controller.rlc.kp[1]", "must be >= 0", "kp ="},
      {"tension_bounds_reversed",
       kPatient + "[ropes]\ngeometry = \"default\"\ntension_min_n = 400.0\ntension_max_n = 10.0\n",
       "ropes.tension_max_n[0]", "must be greater than ropes.tension_min_n[0]", "tension_max_n"},
      {"nan_value", kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\ntheta = nan\n",
       "controller.rlc.theta", "nan is not a valid value here", "theta"},
      {"inf_where_finite_required", kPatient + "gravity_m_s2 = inf\n", "patient.gravity_m_s2",
       "must be a finite number", "gravity_m_s2"},
      {"negative_inf_bound",
       kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\nk_max_nm = [-inf, 30.0]\n",
       "controller.rlc.k_max_nm[0]", "must be > 0 (+inf: no bound)", "k_max_nm"},
      {"missing_required_height", "format_version = 1\n[patient]\nmass_kg = 70.0\n",
       "patient.height_m", "missing required value (body height", "[patient]"},
      {"missing_patient", "format_version = 1\n", "patient", "missing required value",
       "format_version"},
      {"missing_format_version", "[patient]\nheight_m = 1.75\nmass_kg = 70.0\n", "format_version",
       "missing required value", "[patient]"},
      {"unsupported_format_version",
       "format_version = 2\n[patient]\nheight_m = 1.75\nmass_kg = 70.0\n", "format_version",
       "unsupported version 2", "format_version"},
      {"missing_selector", kPatient + "[disturbance]\n[disturbance.step]\nduty_fraction = 0.5\n",
       "disturbance.type", "missing required value (none | step | smooth)", "[disturbance]"},
      {"bad_enum_string", kPatient + "[disturbance]\ntype = \"sine\"\n", "disturbance.type",
       "unknown value \"sine\" (expected none | step | smooth)", "type"},
      {"unknown_controller", kPatient + "[controller]\ntype = \"mpc\"\n", "controller.type",
       "unknown value \"mpc\" (expected rlc | pd | computed_torque)", "type"},
      {"controller_type_not_a_string", kPatient + "[controller]\ntype = 3\n", "controller.type",
       "expected a string", "type"},
      {"bad_enum_robust_term",
       kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\nrobust = \"tanh\"\n",
       "controller.rlc.robust", "expected sgn | boundary_layer", "robust"},
      {"variant_table_not_selected",
       kPatient + "[disturbance]\ntype = \"none\"\n[disturbance.step]\nduty_fraction = 0.5\n",
       "disturbance.step", "only allowed with type = \"step\"", "[disturbance.step]"},
      {"matched_pd_with_explicit_gains",
       kPatient +
           "[controller]\ntype = \"pd\"\n[controller.pd]\ngains = \"matched\"\nkp = [30.0, 30.0]\n",
       "controller.pd.kp", "only allowed with gains = \"explicit\"", "kp ="},
      {"explicit_pd_without_kd",
       kPatient + "[controller]\ntype = \"pd\"\n[controller.pd]\ngains = \"explicit\"\nkp = [30.0, "
                  "30.0]\n",
       "controller.pd.kd", "missing required value", "[controller.pd]"},
      {"custom_trajectory_without_knee",
       kPatient + "[trajectory]\npreset = \"custom\"\n[trajectory.hip]\na0_deg = 0\na_deg = "
                  "[]\nb_deg = []\n",
       "trajectory.knee", "missing required value", "[trajectory]"},
      {"too_many_harmonics",
       kPatient + "[trajectory]\npreset = \"custom\"\n[trajectory.hip]\na0_deg = 0\n"
                  "a_deg = [1, 2, 3, 4, 5, 6, 7, 8, 9]\nb_deg = []\n",
       "trajectory.hip.a_deg", "up to 8 numbers (degrees), got 9 elements", "a_deg"},
      {"duty_fraction_above_one",
       kPatient + "[disturbance]\ntype = \"step\"\n[disturbance.step]\nduty_fraction = 1.5\n",
       "disturbance.step.duty_fraction", "must lie in [0, 1]", "duty_fraction"},
      {"negative_noise_sigma",
       kPatient + "[disturbance]\ntype = \"step\"\n[disturbance.noise]\nvelocity_sigma_rad_s = "
                  "[0.0, -0.1]\n",
       "disturbance.noise.velocity_sigma_rad_s[1]", "must be >= 0", "velocity_sigma_rad_s"},
      {"negative_seed",
       kPatient + "[disturbance]\ntype = \"step\"\n[disturbance.noise]\nseed = -1\n",
       "disturbance.noise.seed", "must lie in [0, 9223372036854775807]", "seed"},
      {"five_explicit_ropes",
       kPatient + "[ropes]\ngeometry = \"explicit\"\n" +
           [] {
             std::string r;
             for (int i = 0; i < 5; ++i)
               r += "[[ropes.rope]]\nanchor_m = [0.8, -0.2]\nsegment = \"thigh\"\n"
                    "along_m = 0.2\nacross_m = 0.05\n";
             return r;
           }(),
       "ropes.rope", "expected exactly 6 ropes, got 5", "[[ropes.rope]]"},
      {"hip_height_with_explicit_geometry",
       kPatient + "[ropes]\ngeometry = \"explicit\"\nhip_height_m = 0.9\n", "ropes.hip_height_m",
       "only allowed with geometry = \"default\"", "hip_height_m"},
      {"hip_height_puts_anchor_below_floor",
       kPatient + "[ropes]\ngeometry = \"default\"\nhip_height_m = 0.3\n",
       "ropes.rope[1].anchor_m.y", "anchor outside the frame", "[ropes]"},
      {"plc_without_host", kPatient + "[transport]\nkind = \"plc\"\n[transport.s7]\nport = 102\n",
       "transport.s7.host", "missing required value", "[transport.s7]"},
      {"port_out_of_range",
       kPatient + "[transport]\nkind = \"stub\"\n[transport.s7]\nport = 70000\n",
       "transport.s7.port", "must lie in [1, 65535], got 70000", "port ="},
      {"rack_out_of_range", kPatient + "[transport]\nkind = \"stub\"\n[transport.s7]\nrack = 9\n",
       "transport.s7.rack", "must lie in [0, 7]", "rack"},
      {"odd_db_offset",
       kPatient + "[transport]\nkind = \"stub\"\n[transport.s7]\ncommand_offset = 3\n",
       "transport.s7.command_offset", "must be even", "command_offset"},
      {"dt_above_controller_limit", kPatient + "[simulation]\ndt_s = 0.05\n", "simulation.dt_s",
       "exceeds controller.rlc.max_dt_s", "dt_s"},
      {"zero_cycles", kPatient + "[simulation]\ncycles = 0\n", "simulation.cycles", "must be >= 1",
       "cycles"},
      {"l_initial_above_l_max",
       kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\nl_max = [1.0, 1.0, 1.0, 1.0]\n"
                  "l_initial = [2.0, 0.0, 0.0, 0.0]\n",
       "controller.rlc.l_initial[0]", "must not exceed l_max", "l_initial"},
      {"zero_speed", kPatient + "[trajectory]\npreset = \"paper\"\nspeed_factor = 0\n",
       "trajectory.speed_factor", "must lie in (0, 10]", "speed_factor"},
      {"trajectory_outside_range_of_motion",
       kPatient + "[trajectory]\npreset = \"custom\"\n[trajectory.hip]\na0_deg = 0\na_deg = [20]\n"
                  "b_deg = []\n[trajectory.knee]\na0_deg = -5\na_deg = [20]\nb_deg = []\n",
       "trajectory.joint[1]", "leaves the range of motion", "[trajectory]"},
      {"safety_limits_reversed",
       kPatient + "[safety]\nposition_lower_rad = [0.5, 0.0]\nposition_upper_rad = [0.2, 2.0]\n",
       "safety.position_lower_rad[0]", "must be below the upper limit", "position_lower_rad"},
      {"safety_zero_velocity_limit", kPatient + "[safety]\nmax_velocity_rad_s = [4.0, 0.0]\n",
       "safety.max_velocity_rad_s[1]", "must be > 0", "max_velocity_rad_s"},
      {"zero_speed_change_rate", kPatient + "[loop]\nmax_speed_change_per_s = 0.0\n",
       "loop.max_speed_change_per_s", "must be > 0", "max_speed_change_per_s"},
      {"negative_sequence_lag", kPatient + "[loop]\nmax_sequence_lag = -1\n",
       "loop.max_sequence_lag", "must be >= 0", "max_sequence_lag"},
      {"prediction_horizon_above_100_ms", kPatient + "[loop]\nprediction_horizon_s = 0.1001\n",
       "loop.prediction_horizon_s", "must lie in [0, 0.1]", "prediction_horizon_s"},
      {"negative_prediction_horizon", kPatient + "[loop]\nprediction_horizon_s = -0.001\n",
       "loop.prediction_horizon_s", "-0.001", "prediction_horizon_s"},
      {"zero_plc_cycle", kPatient + "[loop]\nplc_cycle_s = 0.0\n", "loop.plc_cycle_s",
       "must be > 0", "plc_cycle_s"},
      {"zero_session_ramp", kPatient + "[session]\nramp_s = 0.0\n", "session.ramp_s", "must be > 0",
       "ramp_s"},
      {"session_guidance_above_one", kPatient + "[session]\nguidance = 1.0000001\n",
       "session.guidance", "must lie in [0, 1]", "guidance"},
      {"negative_session_guidance", kPatient + "[session]\nguidance = -0.0000001\n",
       "session.guidance", "must lie in [0, 1]", "guidance"},
      {"session_late_above_a_minute", kPatient + "[session]\nmax_late_s = 60.001\n",
       "session.max_late_s", "must lie in [0, 60]", "max_late_s"},
      {"session_late_under_a_period", kPatient + "[session]\nmax_late_s = 0.0009\n",
       "session.max_late_s", "shorter than one period", "max_late_s"},
      {"zero_late_fraction", kPatient + "[session]\nlate_fraction = 0.0\n", "session.late_fraction",
       "must lie in (0, 1]", "late_fraction"},
      {"late_fraction_above_one", kPatient + "[session]\nlate_fraction = 1.0000001\n",
       "session.late_fraction", "must lie in (0, 1]", "late_fraction"},
      {"zero_io_periods", kPatient + "[session]\nio_periods = 0.0\n", "session.io_periods",
       "must lie in (0, 100]", "io_periods"},
      {"negative_learning_lead",
       kPatient + "[controller]\ntype = \"rlc\"\n[controller.rlc]\nlearning_lead_s = -0.01\n",
       "controller.rlc.learning_lead_s", "-0.01", "learning_lead_s"},
      {"speed_above_loop_maximum",
       kPatient +
           "[trajectory]\npreset = \"paper\"\nspeed_factor = 3.0\n[loop]\nmax_speed_factor = 2.5\n",
       "trajectory.speed_factor", "must lie in [0, 2.5]", "speed_factor"},
      {"toml_syntax_error", "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = \n", "",
       "TOML syntax error", "mass_kg"},
      {"duplicate_key", kPatient + "mass_kg = 71.0\n", "", "TOML syntax error", "mass_kg = 71"},
  };
  return files;
}

int line_of(const std::string& text, const std::string& marker) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

TEST(ScenarioErrors, AtLeastFifteenBadFiles) {
  EXPECT_GE(bad_files().size(), 15u);
}

TEST(ScenarioErrors, EachBadFileGivesItsOwnMessageAndNothingIsApplied) {
  for (const auto& bad : bad_files()) {
    SCOPED_TRACE(bad.name);
    const std::string source = std::string(bad.name) + ".toml";
    // The target keeps what it had: parse_scenario returns a Scenario or throws.
    Scenario target = Scenario::paper_table2();
    const std::string before = to_toml(target);
    try {
      target = parse_scenario(bad.text, source);
      ADD_FAILURE() << "accepted:\n" << bad.text;
    } catch (const ScenarioError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.key_path(), bad.key_path) << what;
      EXPECT_NE(what.find(bad.reason), std::string::npos) << what;
      EXPECT_EQ(what.rfind(source + ":", 0), 0u) << what;
      EXPECT_EQ(e.line(), line_of(bad.text, bad.at)) << what;
      EXPECT_GE(e.column(), 1) << what;
      if (!bad.key_path.empty()) {
        EXPECT_NE(what.find(": " + bad.key_path), std::string::npos) << what;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a ScenarioError: " << e.what();
    }
    EXPECT_EQ(to_toml(target), before);
    rlc::test::same(target, Scenario::paper_table2(), "target");
  }
}

TEST(ScenarioErrors, ScenarioErrorIsAConfigError) {
  EXPECT_THROW((void)parse_scenario("format_version = 1\n", "x.toml"), ConfigError);
}

TEST(ScenarioErrors, ColumnPointsAtTheValue) {
  const std::string text = "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg   =   -5.0\n";
  try {
    (void)parse_scenario(text, "col.toml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.column(), 15);  // "mass_kg   =   " is 14 characters
    EXPECT_EQ(e.value(), "-5");
    EXPECT_EQ(std::string(e.what()).rfind("col.toml:4:15: patient.mass_kg = -5: ", 0), 0u)
        << e.what();
  }
}

}  // namespace
