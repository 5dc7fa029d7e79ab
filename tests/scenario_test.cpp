#include "hjzones/scenario.hpp"

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

namespace fs = std::filesystem;
using hjzones::Accuracy;
using hjzones::Axis;
using hjzones::Completion;
using hjzones::Dissipation;
namespace maneuvers = hjzones::maneuvers;
using hjzones::Scenario;
using hjzones::SpatialScheme;

namespace {

constexpr double pi = std::numbers::pi;

// The exception message of parse_scenario(text, source); fails the test if none is thrown.
std::string parse_error(const std::string& text, const std::string& source = "bad.toml") {
  try {
    hjzones::parse_scenario(text, source);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception for:\n" << text;
  return {};
}

void expect_contains(const std::string& message, const std::vector<std::string>& parts) {
  for (const auto& p : parts)
    EXPECT_NE(message.find(p), std::string::npos) << "'" << message << "' lacks '" << p << "'";
}

void expect_axis(const Axis& a, const std::string& name, const std::string& unit, double lower,
                 double upper, int points, bool periodic) {
  SCOPED_TRACE(name);
  EXPECT_EQ(a.name, name);
  EXPECT_EQ(a.unit, unit);
  EXPECT_DOUBLE_EQ(a.lower, lower);
  EXPECT_DOUBLE_EQ(a.upper, upper);
  EXPECT_EQ(a.points, points);
  EXPECT_EQ(a.periodic, periodic);
}

void expect_limits(const hjzones::systems::VehicleLimits& l, double wheelbase, double accel_min,
                   double accel_max, double steer_max, double speed_min, double speed_max) {
  EXPECT_DOUBLE_EQ(l.wheelbase, wheelbase);
  EXPECT_DOUBLE_EQ(l.accel_min, accel_min);
  EXPECT_DOUBLE_EQ(l.accel_max, accel_max);
  EXPECT_DOUBLE_EQ(l.steer_max, steer_max);
  EXPECT_DOUBLE_EQ(l.speed_min, speed_min);
  EXPECT_DOUBLE_EQ(l.speed_max, speed_max);
}

void expect_default_solver(const Scenario& s) {
  EXPECT_EQ(s.solver.scheme, SpatialScheme::ENO2);
  EXPECT_EQ(s.solver.rk_order, 2);
  EXPECT_DOUBLE_EQ(s.solver.cfl, 0.75);
  EXPECT_EQ(s.solver.dissipation, Dissipation::Godunov);  // every maneuver's default
  EXPECT_EQ(s.solver.threads, 0);
  EXPECT_EQ(s.sweep_collision_times, 10);
  EXPECT_EQ(s.ego_snapshots, 200);
  EXPECT_EQ(s.ego_refinement, 4);
  EXPECT_TRUE(s.cell_margin);
}

}  // namespace

TEST(ScenarioParse, JointAxisNames) {
  EXPECT_EQ(hjzones::joint_axis_names(maneuvers::LaneChange{}),
            (std::vector<std::string>{"x_R", "y_E", "y_C", "psi_E", "psi_C", "v_E", "v_C"}));
  EXPECT_EQ(hjzones::joint_axis_names(maneuvers::Turn{}),
            (std::vector<std::string>{"x_R", "y_R", "psi_E", "psi_C", "v_E", "v_C"}));
}

TEST(ScenarioParse, MinimalTurnGivesTheDocumentedDefaults) {
  const std::string text = "[scenario]\nmaneuver = \"turn\"\n";
  const Scenario s = hjzones::parse_scenario(text, "min.toml");
  EXPECT_EQ(s.source, "min.toml");
  EXPECT_EQ(s.text, text);
  ASSERT_TRUE(std::holds_alternative<maneuvers::Turn>(s.maneuver));
  EXPECT_DOUBLE_EQ(s.horizon, 4.0);
  EXPECT_EQ(s.completion, Completion::ByHorizon);
  EXPECT_DOUBLE_EQ(s.collision_radius, 2.5);
  EXPECT_DOUBLE_EQ(s.safety_buffer, 0.0);
  EXPECT_DOUBLE_EQ(std::get<maneuvers::Turn>(s.maneuver).rail_radius, 20.0);
  EXPECT_DOUBLE_EQ(std::get<maneuvers::Turn>(s.maneuver).target_heading, pi / 2);
  expect_limits(s.ego, 2.8, -6, 3, 0.5, 0, 10);
  expect_limits(s.contender, 2.8, -6, 3, 0.5, 0, 10);
  ASSERT_EQ(s.axes.size(), 6u);
  expect_axis(s.axes[0], "x_R", "m", -48, 72, 31, false);
  expect_axis(s.axes[1], "y_R", "m", -48, 76, 32, false);
  expect_axis(s.axes[2], "psi_E", "rad", -0.8, 2.4, 9, false);
  expect_axis(s.axes[3], "psi_C", "rad", -pi, pi, 12, true);
  expect_axis(s.axes[4], "v_E", "m/s", 0, 10, 4, false);
  expect_axis(s.axes[5], "v_C", "m/s", 0, 10, 4, false);
  EXPECT_EQ(s.axes[3].lower, -pi);  // exactly [-pi, pi)
  EXPECT_EQ(s.axes[3].upper, pi);
  expect_default_solver(s);
  EXPECT_EQ(hjzones::point_count(s.axes), 31 * 32 * 9 * 12 * 4 * 4);
}

TEST(ScenarioParse, MinimalLaneChangeGivesTheDocumentedDefaults) {
  const Scenario s = hjzones::parse_scenario("[scenario]\nmaneuver = \"lane_change\"\n", "m.toml");
  ASSERT_TRUE(std::holds_alternative<maneuvers::LaneChange>(s.maneuver));
  EXPECT_DOUBLE_EQ(s.horizon, 3.0);
  EXPECT_EQ(s.completion, Completion::ByHorizon);
  EXPECT_DOUBLE_EQ(s.collision_radius, 2.5);
  EXPECT_DOUBLE_EQ(std::get<maneuvers::LaneChange>(s.maneuver).target_lane, 3.6);
  EXPECT_DOUBLE_EQ(std::get<maneuvers::LaneChange>(s.maneuver).lane_tolerance, 0.8);
  expect_limits(s.ego, 2.8, -6, 3, 0.5, 0, 15);
  expect_limits(s.contender, 2.8, -6, 3, 0.5, 0, 15);
  ASSERT_EQ(s.axes.size(), 7u);
  expect_axis(s.axes[0], "x_R", "m", -50, 95, 30, false);
  expect_axis(s.axes[1], "y_E", "m", -1.2, 6.0, 7, false);
  expect_axis(s.axes[2], "y_C", "m", -5.4, 9.0, 9, false);
  expect_axis(s.axes[3], "psi_E", "rad", -0.6, 0.6, 5, false);
  expect_axis(s.axes[4], "psi_C", "rad", -pi, pi, 8, true);
  expect_axis(s.axes[5], "v_E", "m/s", 0, 15, 5, false);
  expect_axis(s.axes[6], "v_C", "m/s", 0, 15, 5, false);
  expect_default_solver(s);
  EXPECT_EQ(hjzones::point_count(s.axes), 1890000);
}

TEST(ScenarioParse, EmergencyStopReadsItsTableAndChecksTheStopSpeed) {
  const std::string stop = "[scenario]\nmaneuver = \"emergency_stop\"\n";
  const Scenario d = hjzones::parse_scenario(stop, "e.toml");
  ASSERT_TRUE(std::holds_alternative<maneuvers::EmergencyStop>(d.maneuver));
  EXPECT_DOUBLE_EQ(d.horizon, 3.0);
  EXPECT_EQ(d.solver.dissipation, hjzones::Dissipation::Godunov);  // the maneuver's default
  EXPECT_DOUBLE_EQ(std::get<maneuvers::EmergencyStop>(d.maneuver).stop_speed, 0.5);
  EXPECT_DOUBLE_EQ(std::get<maneuvers::EmergencyStop>(d.maneuver).lane_tolerance, 0.8);
  expect_axis(d.axes[1], "y_E", "m", -1.6, 1.6, 5, false);
  expect_axis(d.axes[2], "y_C", "m", -5.4, 5.4, 7, false);
  const Scenario s = hjzones::parse_scenario(
      stop + "[emergency_stop]\nstop_speed = 1.5\ntolerance = 0.5\n", "e.toml");
  EXPECT_DOUBLE_EQ(std::get<maneuvers::EmergencyStop>(s.maneuver).stop_speed, 1.5);
  EXPECT_DOUBLE_EQ(std::get<maneuvers::EmergencyStop>(s.maneuver).lane_tolerance, 0.5);
  expect_contains(parse_error(stop + "[emergency_stop]\nstop_speed = 0\n"),
                  {"bad.toml:4", "'emergency_stop.stop_speed'", "> 0"});
  expect_contains(parse_error(stop + "[ego]\nspeed_min = 1\n[emergency_stop]\nstop_speed = 1\n"),
                  {"bad.toml:6", "'emergency_stop.stop_speed'", "above ego.speed_min"});
  expect_contains(parse_error(stop + "[emergency_stop]\ntarget_lane = 3\n"),
                  {"bad.toml:4", "'emergency_stop.target_lane'", "unknown key"});
  expect_contains(
      parse_error(stop + "[lane_change]\ntolerance = 1\n"),
      {"bad.toml:3", "[lane_change]", "this scenario's maneuver is \"emergency_stop\""});
}

TEST(ScenarioParse, RightManeuversMirrorTheLateralDefaults) {
  const Scenario t = hjzones::parse_scenario(
      "[scenario]\nmaneuver = \"turn\"\n[turn]\ntarget_heading = -1.5707963267948966\n", "r.toml");
  expect_axis(t.axes[0], "x_R", "m", -48, 72, 31, false);
  expect_axis(t.axes[1], "y_R", "m", -76, 48, 32, false);
  expect_axis(t.axes[2], "psi_E", "rad", -2.4, 0.8, 9, false);
  const Scenario l = hjzones::parse_scenario(
      "[scenario]\nmaneuver = \"lane_change\"\n[lane_change]\ntarget_lane = -3.6\n", "r.toml");
  expect_axis(l.axes[1], "y_E", "m", -6.0, 1.2, 7, false);
  expect_axis(l.axes[2], "y_C", "m", -9.0, 5.4, 9, false);
}

TEST(ScenarioParse, EveryLaneChangeKeyIsRead) {
  const std::string text = R"(# every key, none at its default
[scenario]
maneuver = "lane_change"
horizon = 2.5
completion = "at_horizon"
[collision]
radius = 3
safety_buffer = 0.5
cell_margin = false
[lane_change]
target_lane = 3.5
tolerance = 0.6
[ego]
wheelbase = 2.5
accel_min = -5
accel_max = 2.5
steer_max = 0.4
speed_min = 1
speed_max = 14
[contender]
wheelbase = 3.0
accel_min = -7
accel_max = 4
steer_max = 0.6
speed_min = 2
speed_max = 16
[grid.x_R]
points = 11
lower = -20
upper = 30
[grid.y_E]
points = 12
lower = -1.0
upper = 5.0
[grid.y_C]
points = 13
lower = -4
upper = 8
[grid.psi_E]
points = 6
lower = -0.5
upper = 0.7
[grid.psi_C]
points = 10
[grid.v_E]
points = 7
[grid.v_C]
points = 8
[solver]
accuracy = "high"
scheme = "upwind1"
rk_order = 1
cfl = 0.5
dissipation = "local"
threads = 3
sweep_collision_times = 4
ego_snapshots = 50
ego_refinement = 3
)";
  const Scenario s = hjzones::parse_scenario(text, "all.toml");
  EXPECT_EQ(s.text, text);
  ASSERT_TRUE(std::holds_alternative<maneuvers::LaneChange>(s.maneuver));
  EXPECT_DOUBLE_EQ(s.horizon, 2.5);
  EXPECT_EQ(s.completion, Completion::AtHorizon);
  EXPECT_DOUBLE_EQ(s.collision_radius, 3.0);
  EXPECT_DOUBLE_EQ(s.safety_buffer, 0.5);
  EXPECT_FALSE(s.cell_margin);
  EXPECT_DOUBLE_EQ(std::get<maneuvers::LaneChange>(s.maneuver).target_lane, 3.5);
  EXPECT_DOUBLE_EQ(std::get<maneuvers::LaneChange>(s.maneuver).lane_tolerance, 0.6);
  expect_limits(s.ego, 2.5, -5, 2.5, 0.4, 1, 14);
  expect_limits(s.contender, 3.0, -7, 4, 0.6, 2, 16);
  ASSERT_EQ(s.axes.size(), 7u);
  expect_axis(s.axes[0], "x_R", "m", -20, 30, 11, false);
  expect_axis(s.axes[1], "y_E", "m", -1, 5, 12, false);
  expect_axis(s.axes[2], "y_C", "m", -4, 8, 13, false);
  expect_axis(s.axes[3], "psi_E", "rad", -0.5, 0.7, 6, false);
  expect_axis(s.axes[4], "psi_C", "rad", -pi, pi, 10, true);
  expect_axis(s.axes[5], "v_E", "m/s", 1, 14, 7, false);  // the ego's speed limits
  expect_axis(s.axes[6], "v_C", "m/s", 2, 16, 8, false);  // the contender's
  EXPECT_EQ(s.solver.scheme, SpatialScheme::Upwind1);     // overrides the preset's WENO5
  EXPECT_EQ(s.solver.rk_order, 1);
  EXPECT_DOUBLE_EQ(s.solver.cfl, 0.5);
  EXPECT_EQ(s.solver.dissipation, Dissipation::LocalLF);
  EXPECT_EQ(s.solver.threads, 3);
  EXPECT_EQ(s.sweep_collision_times, 4);
  EXPECT_EQ(s.ego_snapshots, 50);
  EXPECT_EQ(s.ego_refinement, 3);
}

TEST(ScenarioParse, EveryTurnKeyIsRead) {
  const std::string text = R"([scenario]
maneuver = "turn"
horizon = 5
completion = "at_horizon"
[collision]
radius = 2.0
safety_buffer = 1
[turn]
rail_radius = 25
target_heading = -1.0
[ego]
speed_max = 12
[contender]
speed_min = 0.5
speed_max = 8
[grid.x_R]
points = 9
lower = -10
upper = 10
[grid.y_R]
points = 10
lower = -12
upper = 14
[grid.psi_E]
points = 5
lower = -1.5
upper = 0.5
[grid.psi_C]
points = 6
[grid.v_E]
points = 3
[grid.v_C]
points = 4
[solver]
accuracy = "very_high"
)";
  const Scenario s = hjzones::parse_scenario(text, "turn.toml");
  ASSERT_TRUE(std::holds_alternative<maneuvers::Turn>(s.maneuver));
  EXPECT_DOUBLE_EQ(s.horizon, 5.0);
  EXPECT_EQ(s.completion, Completion::AtHorizon);
  EXPECT_DOUBLE_EQ(s.collision_radius, 2.0);
  EXPECT_DOUBLE_EQ(s.safety_buffer, 1.0);
  EXPECT_DOUBLE_EQ(std::get<maneuvers::Turn>(s.maneuver).rail_radius, 25.0);
  EXPECT_DOUBLE_EQ(std::get<maneuvers::Turn>(s.maneuver).target_heading, -1.0);
  expect_limits(s.ego, 2.8, -6, 3, 0.5, 0, 12);
  expect_limits(s.contender, 2.8, -6, 3, 0.5, 0.5, 8);
  ASSERT_EQ(s.axes.size(), 6u);
  expect_axis(s.axes[0], "x_R", "m", -10, 10, 9, false);
  expect_axis(s.axes[1], "y_R", "m", -12, 14, 10, false);
  expect_axis(s.axes[2], "psi_E", "rad", -1.5, 0.5, 5, false);
  expect_axis(s.axes[3], "psi_C", "rad", -pi, pi, 6, true);
  expect_axis(s.axes[4], "v_E", "m/s", 0, 12, 3, false);
  expect_axis(s.axes[5], "v_C", "m/s", 0.5, 8, 4, false);
  // The very_high preset: WENO5, RK3, CFL 0.5.
  EXPECT_EQ(s.solver.scheme, SpatialScheme::WENO5);
  EXPECT_EQ(s.solver.rk_order, 3);
  EXPECT_DOUBLE_EQ(s.solver.cfl, 0.5);
}

TEST(ScenarioParse, PartialAxisOverridesKeepTheOtherDefaults) {
  const Scenario s = hjzones::parse_scenario(
      "[scenario]\nmaneuver = \"turn\"\n[grid.x_R]\nupper = 80\n", "p.toml");
  expect_axis(s.axes[0], "x_R", "m", -48, 80, 31, false);
  // Dotted keys are the same TOML.
  const Scenario d =
      hjzones::parse_scenario("scenario.maneuver = \"turn\"\ngrid.psi_C.points = 16\n", "d.toml");
  expect_axis(d.axes[3], "psi_C", "rad", -pi, pi, 16, true);
}

TEST(ScenarioParse, IntegerPointsErrorIsExact) {
  const std::string text =
      "[scenario]\n"           // 1
      "maneuver = \"turn\"\n"  // 2
      "[grid.x_R]\n"           // 3
      "points = 1\n";          // 4
  EXPECT_EQ(parse_error(text, "turn90.toml"),
            "turn90.toml:4: key 'grid.x_R.points' must be an integer >= 3, got 1");
}

TEST(ScenarioParse, ErrorsNameFileLineAndKey) {
  const std::string turn = "[scenario]\nmaneuver = \"turn\"\n";         // lines 1-2
  const std::string lane = "[scenario]\nmaneuver = \"lane_change\"\n";  // lines 1-2
  struct Case {
    const char* what;
    std::string text;
    int line;
    std::vector<std::string> parts;
  };
  const std::vector<Case> cases = {
      {"unknown key", turn + "horizn = 4\n", 3, {"'scenario.horizn'", "unknown key"}},
      {"unknown table", turn + "\n[colision]\nradius = 2\n", 4, {"'colision'", "unknown key"}},
      {"unknown axis key",
       turn + "[grid.x_R]\npoints = 5\nstep = 1.0\n",
       5,
       {"'grid.x_R.step'", "unknown key"}},
      {"unknown axis",
       lane + "[grid.x_R]\npoints = 5\n[grid.y_R]\npoints = 5\n",
       5,
       {"'grid.y_R'", "unknown axis", "y_E"}},
      {"turn table in a lane change",
       lane + "[turn]\nrail_radius = 30\n",
       3,
       {"[turn]", "maneuver = \"turn\""}},
      {"lane_change table in a turn",
       turn + "\n\n[lane_change]\ntolerance = 1\n",
       5,
       {"[lane_change]"}},
      {"string for a number",
       turn + "horizon = \"4\"\n",
       3,
       {"'scenario.horizon'", "must be a number", "got string \"4\""}},
      {"float for an integer",
       turn + "[grid.y_R]\npoints = 41.0\n",
       4,
       {"'grid.y_R.points'", "must be an integer", "got float"}},
      {"number for a string",
       turn + "completion = 1\n",
       3,
       {"'scenario.completion'", "must be a string", "by_horizon"}},
      {"bad choice",
       turn + "[solver]\nscheme = \"weno3\"\n",
       4,
       {"'solver.scheme'", "upwind1|eno2|weno5", "weno3"}},
      {"bad maneuver",
       "\n[scenario]\nmaneuver = \"merge\"\n",
       3,
       {"'scenario.maneuver'", "\"merge\""}},
      {"value where a table belongs",
       turn + "[grid]\nx_R = 41\n",
       4,
       {"'grid.x_R'", "must be a table"}},
      {"points 1",
       turn + "[grid.psi_C]\npoints = 1\n",
       4,
       {"'grid.psi_C.points'", "must be an integer >= 3", "got 1"}},
      {"negative radius",
       lane + "[collision]\nradius = -2.5\n",
       4,
       {"'collision.radius'", "> 0", "got -2.5"}},
      {"negative buffer",
       lane + "[collision]\nsafety_buffer = -1\n",
       4,
       {"'collision.safety_buffer'", ">= 0"}},
      {"accel_min > 0",
       turn + "[ego]\nwheelbase = 3\naccel_min = 0.5\n",
       5,
       {"'ego.accel_min'", "<= 0", "got 0.5"}},
      {"steer_max too big",
       turn + "[contender]\nsteer_max = 2\n",
       4,
       {"'contender.steer_max'", "(0, pi/2)"}},
      {"speed_min >= speed_max",
       lane + "[contender]\nspeed_min = 20\n",
       4,
       {"'contender.speed_min'", "< contender.speed_max"}},
      {"cfl", turn + "[solver]\ncfl = 1.5\n", 4, {"'solver.cfl'", "(0, 1]"}},
      {"rk_order", turn + "[solver]\nrk_order = 4\n", 4, {"'solver.rk_order'", "[1, 3]"}},
      {"ego_snapshots",
       turn + "[solver]\nego_snapshots = 1\n",
       4,
       {"'solver.ego_snapshots'", "[2, 100000]"}},
      {"ego_refinement",
       turn + "[solver]\nego_refinement = 0\n",
       4,
       {"'solver.ego_refinement'", "[1, 64]"}},
      {"value_margin",
       turn + "[collision]\nvalue_margin = -1\n",
       4,
       {"'collision.value_margin'", "in [0, 10000]"}},
      {"baseline_value_margin",
       turn + "[collision]\nbaseline_value_margin = -0.5\n",
       4,
       {"'collision.baseline_value_margin'", "in [0, 10000]"}},
      {"value_margin beyond a box",
       turn + "[collision]\nvalue_margin = 3.4e38\n",
       4,
       {"'collision.value_margin'", "in [0, 10000]"}},
      {"cell_margin not a boolean",
       turn + "[collision]\ncell_margin = 1\n",
       4,
       {"'collision.cell_margin'", "true or false"}},
      {"dissipation",
       turn + "[solver]\ndissipation = \"upwind\"\n",
       4,
       {"'solver.dissipation'", "global|local|godunov"}},
      {"threads", turn + "[solver]\nthreads = 100000\n", 4, {"'solver.threads'", "[0, 1024]"}},
      {"step_limit", turn + "[solver]\nstep_limit = 0\n", 4, {"'solver.step_limit'", ">= 1"}},
      {"sweep K",
       turn + "[solver]\nsweep_collision_times = 0\n",
       4,
       {"'solver.sweep_collision_times'", "[1, 10000]"}},
      {"zero target heading",
       turn + "[turn]\ntarget_heading = 0\n",
       4,
       {"'turn.target_heading'", "!= 0"}},
      {"rail too tight",
       turn + "[turn]\nrail_radius = 3\n",
       4,
       {"'turn.rail_radius'", "steer_max"}},
      {"upper <= lower",
       turn + "[grid.x_R]\nlower = 10\nupper = 5\n",
       5,
       {"'grid.x_R.upper'", "> grid.x_R.lower"}},
      {"only lower, above the default upper",
       turn + "[grid.x_R]\nlower = 100\n",
       4,
       {"'grid.x_R.lower'", "< grid.x_R.upper"}},
      {"speed axis with lower",
       turn + "[grid.v_E]\npoints = 5\nlower = 1\n",
       5,
       {"'grid.v_E.lower'", "ego.speed_min", "[0, 10]"}},
      {"speed axis with upper",
       lane + "[grid.v_C]\nupper = 20\n",
       4,
       {"'grid.v_C.upper'", "contender.speed_max", "[0, 15]"}},
      {"periodic axis with bounds",
       turn + "[grid.psi_C]\nlower = 0\n",
       4,
       {"'grid.psi_C.lower'", "periodic on [-pi, pi)"}},
      {"missing maneuver",
       "# no maneuver\n\n[scenario]\nhorizon = 3\n",
       3,
       {"'scenario.maneuver'", "[scenario]", "missing"}},
      {"syntax error", turn + "horizon = = 3\n", 3, {"TOML syntax error"}},
      {"unterminated string", "[scenario]\nmaneuver = \"turn\n", 2, {"TOML syntax error"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string msg = parse_error(c.text);
    std::vector<std::string> parts = c.parts;
    parts.push_back(fmt::format("bad.toml:{}: ", c.line));
    expect_contains(msg, parts);
  }
}

TEST(ScenarioParse, MissingScenarioTableNamesTheKey) {
  expect_contains(parse_error("[collision]\nradius = 2\n"),
                  {"bad.toml", "[scenario]", "'scenario.maneuver'"});
  expect_contains(parse_error(""), {"bad.toml", "'scenario.maneuver'"});
}

// toml++ 3.3.0 asserted a precondition that these table headers break (found by fuzz_scenario:
// fuzz/corpus/fuzz_scenario/table_header_bad_key*.toml); they are syntax errors.
TEST(ScenarioParse, MalformedTableHeadersAreSyntaxErrors) {
  for (const char* text : {"[|scenario]\nmaneuver = \"turn\"\n", "[[[1]]]\n", "[[=\n", "[ =]\n"}) {
    SCOPED_TRACE(text);
    expect_contains(parse_error(text), {"bad.toml:1: ", "TOML syntax error"});
  }
}

// toml++ 3.3.0 reached __builtin_unreachable() classifying some non-ASCII characters outside
// strings and comments (found by fuzz_scenario: fuzz/corpus/fuzz_scenario/non_ascii_*.toml).
TEST(ScenarioParse, NonAsciiOutsideCommentsIsAnErrorAndInCommentsIsFine) {
  const std::string lane = "[scenario]\nmaneuver = \"lane_change\"\n";
  for (const std::string& text : std::vector<std::string>{
           lane + "horizon = 3.0 \xc3\xbc\n", lane + "horiz\xc9\x9a = 3.0\n", "\xd0\x96 = 1\n",
           lane + "\xe3\x80\x81\n", lane + "\xef\xbb\xbe = 2\n",
           "[scenario]\nmaneuver = \"\"\"\\\n\xc2\xa7\"\"\"\n"}) {
    SCOPED_TRACE(text);
    expect_contains(parse_error(text), {"bad.toml:"});
  }
  expect_contains(
      parse_error("[scenario]\nmaneuver = \"t\xc3\xbcrn\"\n"),
      {"bad.toml:2: ", "'scenario.maneuver'", "\"lane_change\", \"turn\" or \"emergency_stop\""});
  const std::string text =
      lane + "# Spurwechsel nach links, \xc3\xbc \xce\xb8 \xe3\x80\x81\nhorizon = 2.5\n";
  const Scenario s = hjzones::parse_scenario(text, "ok.toml");
  EXPECT_EQ(s.text, text);
  EXPECT_DOUBLE_EQ(s.horizon, 2.5);
}

TEST(ScenarioValidate, NamesTheField) {
  const Scenario ok = hjzones::parse_scenario("[scenario]\nmaneuver = \"turn\"\n", "v.toml");
  EXPECT_NO_THROW(ok.validate());
  struct Case {
    const char* field;
    void (*edit)(Scenario&);
  };
  const Case cases[] = {
      {"horizon", [](Scenario& s) { s.horizon = 0; }},
      {"collision_radius", [](Scenario& s) { s.collision_radius = -1; }},
      {"safety_buffer", [](Scenario& s) { s.safety_buffer = -0.1; }},
      {"target_heading",
       [](Scenario& s) { std::get<maneuvers::Turn>(s.maneuver).target_heading = 4; }},
      {"rail_radius", [](Scenario& s) { std::get<maneuvers::Turn>(s.maneuver).rail_radius = 0; }},
      {"accel_min", [](Scenario& s) { s.ego.accel_min = 1; }},
      {"contender", [](Scenario& s) { s.contender.steer_max = 0; }},
      {"axes", [](Scenario& s) { s.axes.pop_back(); }},
      {"axes[0]", [](Scenario& s) { s.axes[0].points = 2; }},
      {"axes[1]", [](Scenario& s) { s.axes[1].name = "y_E"; }},
      {"axes[3]", [](Scenario& s) { s.axes[3].periodic = false; }},
      {"axes[3]", [](Scenario& s) { s.axes[3].lower = 0; }},
      {"axes[4]", [](Scenario& s) { s.axes[4].upper = 12; }},  // v_E != ego speed range
      {"axes[5]", [](Scenario& s) { s.contender.speed_max = 12; }},
      {"solver", [](Scenario& s) { s.solver.rk_order = 5; }},
      {"sweep_collision_times", [](Scenario& s) { s.sweep_collision_times = 0; }},
      {"ego_snapshots", [](Scenario& s) { s.ego_snapshots = 1; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    Scenario s = ok;
    c.edit(s);
    try {
      s.validate();
      ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
      expect_contains(e.what(), {"v.toml", c.field});
    }
  }
  Scenario lane = hjzones::parse_scenario("[scenario]\nmaneuver = \"lane_change\"\n", "w.toml");
  std::get<maneuvers::LaneChange>(lane.maneuver).lane_tolerance = 0;
  try {
    lane.validate();
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    expect_contains(e.what(), {"w.toml", "lane_tolerance"});
  }
}

TEST(ScenarioLoad, ReadsTheFileAndNamesAMissingOne) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("hjzones_scenario_{}", ::getpid());
  fs::create_directories(dir);
  const fs::path file = dir / "small.toml";
  const std::string text = "[scenario]\nmaneuver = \"turn\"\n[grid.x_R]\npoints = 2\n";
  std::ofstream(file) << text;
  try {
    hjzones::load_scenario(file.string());
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    expect_contains(e.what(), {file.string() + ":4:", "'grid.x_R.points'"});
  }
  std::ofstream(file) << "[scenario]\nmaneuver = \"turn\"\n";
  const Scenario s = hjzones::load_scenario(file.string());
  EXPECT_EQ(s.source, file.string());
  EXPECT_EQ(s.text, "[scenario]\nmaneuver = \"turn\"\n");
  const std::string missing = (dir / "missing.toml").string();
  try {
    hjzones::load_scenario(missing);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    expect_contains(e.what(), {missing});
  }
  // A directory is named as such (it used to read as an empty file: "missing [scenario]").
  try {
    hjzones::load_scenario(dir.string());
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    expect_contains(e.what(), {dir.string(), "is a directory"});
  }
  fs::remove_all(dir);
}

TEST(ScenarioFiles, ShippedScenariosLoadAndValidate) {
  struct Expected {
    const char* file;
    std::string_view maneuver;
    double horizon;
    std::vector<int> points;
    std::int64_t total;
    SpatialScheme scheme = SpatialScheme::ENO2;  // accuracy medium: ENO2 + RK2
    int rk_order = 2;
  };
  const Expected files[] = {
      {"lane_change.toml", "lane_change", 3.0, {52, 15, 23, 11, 16, 7, 7}, 154714560},
      {"turn90.toml", "turn", 4.0, {52, 51, 17, 20, 9, 7}, 56805840, SpatialScheme::WENO5, 3},
      {"turn90_fine.toml", "turn", 4.0, {61, 63, 15, 24, 9, 9}, 112061880},
      {"lane_change_demo.toml", "lane_change", 3.0, {30, 7, 9, 5, 8, 5, 5}, 1890000},
      {"lane_change_highway.toml", "lane_change", 3.0, {51, 7, 9, 5, 8, 6, 6}, 4626720},
      {"turn90_demo.toml", "turn", 4.0, {31, 32, 9, 12, 4, 4}, 1714176, SpatialScheme::WENO5, 3},
      {"emergency_stop.toml", "emergency_stop", 3.0, {43, 7, 19, 7, 16, 7, 7}, 31385872},
      {"emergency_stop_demo.toml", "emergency_stop", 3.0, {26, 5, 7, 5, 8, 5, 5}, 910000},
  };
  for (const Expected& e : files) {
    SCOPED_TRACE(e.file);
    const std::string path = std::string(HJZONES_SCENARIO_DIR) + "/" + e.file;
    const Scenario s = hjzones::load_scenario(path);
    EXPECT_NO_THROW(s.validate());
    EXPECT_EQ(hjzones::maneuver_name(s.maneuver), e.maneuver);
    EXPECT_DOUBLE_EQ(s.horizon, e.horizon);
    ASSERT_EQ(s.axes.size(), e.points.size());
    EXPECT_EQ(s.axes.size(), hjzones::joint_axis_names(s.maneuver).size());
    for (std::size_t k = 0; k < s.axes.size(); ++k) EXPECT_EQ(s.axes[k].points, e.points[k]) << k;
    EXPECT_EQ(hjzones::point_count(s.axes), e.total);
    EXPECT_EQ(s.solver.scheme, e.scheme);
    EXPECT_EQ(s.solver.rk_order, e.rk_order);
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(s.text, text.str());
  }
  // The demos spell out the defaults: a file with only the maneuver gives the same grid.
  for (const auto& [demo, maneuver] :
       {std::pair{"lane_change_demo.toml", "lane_change"}, std::pair{"turn90_demo.toml", "turn"},
        std::pair{"emergency_stop_demo.toml", "emergency_stop"}}) {
    SCOPED_TRACE(demo);
    const Scenario s = hjzones::load_scenario(std::string(HJZONES_SCENARIO_DIR) + "/" + demo);
    const Scenario d = hjzones::parse_scenario(
        fmt::format("[scenario]\nmaneuver = \"{}\"\n", maneuver), "defaults.toml");
    ASSERT_EQ(s.axes.size(), d.axes.size());
    for (std::size_t k = 0; k < s.axes.size(); ++k) {
      EXPECT_EQ(s.axes[k].lower, d.axes[k].lower) << k;
      EXPECT_EQ(s.axes[k].upper, d.axes[k].upper) << k;
      EXPECT_EQ(s.axes[k].points, d.axes[k].points) << k;
    }
  }
}

// The two margins written into a scenario text: on their lines (comments and the rest kept), under
// the [collision] header when absent, in a new table at the end, and by toml++ for an inline
// table; each result parses to the margins asked for and to the same grid.
TEST(ScenarioParse, WithValueMarginsEditsTheTextInPlace) {
  const std::string head = "# a turn\n[scenario]\nmaneuver = \"turn\"\n";
  const std::string with_keys = head +
                                "[collision]\nradius = 2.5\nvalue_margin = 3.25  # calibrated\n"
                                "baseline_value_margin = 1\n[grid.x_R]\npoints = 9\n";
  const std::string edited =
      hjzones::with_value_margins(with_keys, "t.toml", {1.7000000000000002}, {0.05});
  EXPECT_EQ(edited, head +
                        "[collision]\nradius = 2.5\nvalue_margin = 1.7000000000000002  # "
                        "calibrated\nbaseline_value_margin = 0.05\n[grid.x_R]\npoints = 9\n");
  const std::string header_only = head + "[collision]  # the collision\nradius = 3.0\n";
  EXPECT_EQ(hjzones::with_value_margins(header_only, "t.toml", {2}, {0}),
            head +
                "[collision]  # the collision\nvalue_margin = 2.0\nbaseline_value_margin = "
                "0.0\nradius = 3.0\n");
  EXPECT_EQ(hjzones::with_value_margins(head, "t.toml", {0.5}, {0.25}),
            head + "\n[collision]\nvalue_margin = 0.5\nbaseline_value_margin = 0.25\n");
  const std::string inline_table = "collision = { radius = 3.0, value_margin = 1.0 }\n" + head;
  const std::string rewritten = hjzones::with_value_margins(inline_table, "t.toml", {0.75}, {0.5});
  EXPECT_EQ(rewritten.rfind("# written out again by hjzones", 0), 0u) << rewritten;
  EXPECT_TRUE(hjzones::same_nodes(hjzones::parse_scenario(edited, "t.toml").axes,
                                  hjzones::parse_scenario(with_keys, "t.toml").axes));
  const Scenario r = hjzones::parse_scenario(rewritten, "t.toml");
  EXPECT_DOUBLE_EQ(r.value_margin, 0.75);
  EXPECT_DOUBLE_EQ(r.baseline_margin().uniform, 0.5);
  EXPECT_DOUBLE_EQ(r.collision_radius, 3.0);
}

// A local margin's growth per metre of clearance: read with its range, the baseline's margin the
// zone's unless one of its keys is set, and written into a text only where it is not 0.
TEST(ScenarioParse, LocalMarginKeys) {
  const std::string head = "[scenario]\nmaneuver = \"turn\"\n[collision]\nvalue_margin = 2\n";
  const Scenario s = hjzones::parse_scenario(head + "value_margin_per_clearance = 0.05\n", "t");
  EXPECT_EQ(s.zone_margin(), (hjzones::ValueMargin{2, 0.05}));
  EXPECT_EQ(s.baseline_margin(), (hjzones::ValueMargin{2, 0.05}));
  // The baseline's own uniform part alone: its growth is 0, not the zone's.
  const Scenario own = hjzones::parse_scenario(
      head + "value_margin_per_clearance = 0.05\nbaseline_value_margin = 0.5\n", "t");
  EXPECT_EQ(own.baseline_margin(), (hjzones::ValueMargin{0.5, 0}));
  const Scenario grows =
      hjzones::parse_scenario(head + "baseline_value_margin_per_clearance = 0.1\n", "t");
  EXPECT_EQ(grows.baseline_margin(), (hjzones::ValueMargin{2, 0.1}));
  expect_contains(parse_error(head + "value_margin_per_clearance = 1.5\n"),
                  {"'collision.value_margin_per_clearance'", "in [0, 1] (m per m)"});
  expect_contains(parse_error(head + "baseline_value_margin_per_clearance = -0.1\n"),
                  {"'collision.baseline_value_margin_per_clearance'"});

  const std::string uniform = hjzones::with_value_margins(head, "t", {3}, {1});
  EXPECT_EQ(uniform.find("per_clearance"), std::string::npos) << uniform;
  const std::string local = hjzones::with_value_margins(head, "t", {1.5, 0.05}, {0.5, 0});
  EXPECT_EQ(hjzones::parse_scenario(local, "t").zone_margin(), (hjzones::ValueMargin{1.5, 0.05}));
  EXPECT_EQ(hjzones::parse_scenario(local, "t").baseline_margin(), (hjzones::ValueMargin{0.5, 0}));
  expect_contains(local, {"\nvalue_margin_per_clearance = 0.05\n"});
  EXPECT_EQ(local.find("baseline_value_margin_per_clearance"), std::string::npos) << local;
  // Back to uniform: the written key is set to 0 rather than left behind.
  const Scenario back =
      hjzones::parse_scenario(hjzones::with_value_margins(local, "t", {2}, {0.5}), "t");
  EXPECT_EQ(back.zone_margin(), (hjzones::ValueMargin{2, 0}));
  EXPECT_EQ(back.baseline_margin(), (hjzones::ValueMargin{0.5, 0}));
}
