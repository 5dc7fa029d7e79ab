// Scenario files (docs/scenarios.md): TOML parsing with toml++, defaults, validation.
#include "hjzones/scenario.hpp"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>
// toml++ 3.3.0 (Debian 12) assert()s a parser precondition that malformed table headers break
// ("[|a]", "[[[1]]]": marzer/tomlplusplus#294, #301): a build without NDEBUG (Debug, the sanitizer
// and fuzz builds) aborted on them. Without the check, as in a GCC Release build, the parser
// reports them as syntax errors; its assertions are off in every build.
#define TOML_ASSERT(expr) static_assert(true)
#include <toml++/toml.h>

#include "hjzones/systems/turn.hpp"

namespace hjzones {

namespace {

constexpr double pi = std::numbers::pi;

// Default axis: bounds are ignored for the speed axes (they come from the vehicle limits) and
// fixed to [-pi, pi) for the periodic psi_C.
struct AxisDefault {
  const char* name;
  const char* unit;
  double lower;
  double upper;
  int points;
};

// Defaults of a left lane change (target_lane > 0) and of a left turn (target_heading > 0);
// docs/scenarios.md explains the bounds. A right maneuver mirrors the lateral axes.
constexpr AxisDefault lane_change_defaults[] = {
    {"x_R", "m", -50.0, 95.0, 30},  {"y_E", "m", -1.2, 6.0, 7},   {"y_C", "m", -5.4, 9.0, 9},
    {"psi_E", "rad", -0.6, 0.6, 5}, {"psi_C", "rad", -pi, pi, 8}, {"v_E", "m/s", 0.0, 15.0, 5},
    {"v_C", "m/s", 0.0, 15.0, 5},
};
constexpr AxisDefault turn_defaults[] = {
    {"x_R", "m", -48.0, 72.0, 31}, {"y_R", "m", -48.0, 76.0, 32}, {"psi_E", "rad", -0.4, 2.4, 8},
    {"psi_C", "rad", -pi, pi, 12}, {"v_E", "m/s", 0.0, 10.0, 4},  {"v_C", "m/s", 0.0, 10.0, 4},
};

bool is_speed_axis(std::string_view name) {
  return name == "v_E" || name == "v_C";
}
bool is_periodic_axis(std::string_view name) {
  return name == "psi_C";
}

// toml++ 3.3.0 (Debian 12) reaches __builtin_unreachable() (undefined behaviour) when it asks
// whether one of these code points is whitespace, which it does for characters outside strings and
// comments and after a line-ending backslash in a multi-line string (marzer/tomlplusplus#190,
// #295). The parser reads a copy of the text in which each of them is '?': none of them is valid
// TOML outside strings and comments and neither is '?', so the copy is valid exactly when the text
// is; a string holding one reads differently, but no string that hjzones reads may hold one.
std::string mask_toml_unsafe_code_points(const std::string& text) {
  constexpr char32_t unsafe[][2] = {
      {0x00A1, 0x0499}, {0x2C5E, 0x2FFF}, {0x3001, 0x3057}, {0xFB26, 0xFEFE}};
  auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  auto continuation = [&](std::size_t i) { return i < text.size() && (byte(i) & 0xC0) == 0x80; };
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    char32_t c = 0;
    std::size_t n = 1;  // well-formed two- and three-byte sequences only: toml++ rejects the rest
    if (byte(i) >= 0xC2 && byte(i) <= 0xDF && continuation(i + 1)) {
      c = (char32_t(byte(i) & 0x1F) << 6) | (byte(i + 1) & 0x3F);
      n = 2;
    } else if (byte(i) >= 0xE0 && byte(i) <= 0xEF && continuation(i + 1) && continuation(i + 2)) {
      c = (char32_t(byte(i) & 0x0F) << 12) | (char32_t(byte(i + 1) & 0x3F) << 6) |
          (byte(i + 2) & 0x3F);
      n = 3;
    }
    bool masked = false;
    for (const auto& r : unsafe) masked = masked || (n > 1 && c >= r[0] && c <= r[1]);
    if (masked)
      out += '?';
    else
      out.append(text, i, n);
    i += n;
  }
  return out;
}

std::string_view to_string(Maneuver m) {
  return m == Maneuver::Turn ? "turn" : "lane_change";
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::string dotted(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

// "string \"3\"", "boolean true", "a table", ...: what a key was given instead.
std::string describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return fmt::format("string \"{}\"", n.as_string()->get());
    case toml::node_type::integer:
      return fmt::format("integer {}", n.as_integer()->get());
    case toml::node_type::floating_point:
      return fmt::format("float {}", n.as_floating_point()->get());
    case toml::node_type::boolean:
      return fmt::format("boolean {}", n.as_boolean()->get());
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

// Reads one document; every error names the file, the line and the dotted key.
class Reader {
 public:
  explicit Reader(const std::string& source) : source_(source) {}

  [[noreturn]] void fail(const toml::source_region& where, const std::string& msg) const {
    throw std::invalid_argument(fmt::format("{}:{}: {}", source_, where.begin.line, msg));
  }
  [[noreturn]] void fail(const toml::node& where, const std::string& msg) const {
    fail(where.source(), msg);
  }

  // Every key of `t` must be one of `allowed`.
  void check_keys(const toml::table& t, const std::string& path,
                  std::initializer_list<std::string_view> allowed) const {
    for (auto&& [key, node] : t) {
      bool known = false;
      for (std::string_view a : allowed) known = known || key.str() == a;
      if (known) continue;
      std::string list;
      for (std::string_view a : allowed) list += fmt::format("{}{}", list.empty() ? "" : ", ", a);
      fail(key.source(),
           fmt::format("unknown key '{}' (allowed {}: {})", dotted(path, key.str()),
                       path.empty() ? "at the top level" : "in [" + path + "]", list));
    }
  }

  // The sub-table `key` of `t`, or nullptr if absent; an error if it is not a table.
  const toml::table* table(const toml::table& t, const std::string& path,
                           std::string_view key) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    if (!n->is_table())
      fail(*n, fmt::format("key '{}' must be a table, got {}", dotted(path, key), describe(*n)));
    return n->as_table();
  }

  // A number (integer or float) that satisfies ok(); `constraint` says which, e.g. "> 0 (m)".
  // Returns the node, or nullptr if the key is absent (out unchanged).
  template <class Ok>
  const toml::node* number(const toml::table& t, const std::string& path, std::string_view key,
                           std::string_view constraint, Ok ok, double& out) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    double v = 0.0;
    if (const auto* i = n->as_integer())
      v = static_cast<double>(i->get());
    else if (const auto* f = n->as_floating_point())
      v = f->get();
    else
      fail(*n, fmt::format("key '{}' must be a number {}, got {}", dotted(path, key), constraint,
                           describe(*n)));
    if (!ok(v))
      fail(*n,
           fmt::format("key '{}' must be a number {}, got {}", dotted(path, key), constraint, v));
    out = v;
    return n;
  }

  // An integer in [lo, hi]. Returns the node, or nullptr if absent.
  const toml::node* integer(const toml::table& t, const std::string& path, std::string_view key,
                            std::int64_t lo, std::int64_t hi, int& out) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    const auto* i = n->as_integer();
    // "in [lo, hi]" only where hi is a real limit or is exceeded (hi = INT_MAX: ">= lo").
    const bool open = hi == std::numeric_limits<int>::max() && (!i || i->get() <= hi);
    const std::string constraint =
        open ? fmt::format(">= {}", lo) : fmt::format("in [{}, {}]", lo, hi);
    if (!i)
      fail(*n, fmt::format("key '{}' must be an integer {}, got {}", dotted(path, key), constraint,
                           describe(*n)));
    if (i->get() < lo || i->get() > hi)
      fail(*n, fmt::format("key '{}' must be an integer {}, got {}", dotted(path, key), constraint,
                           i->get()));
    out = static_cast<int>(i->get());
    return n;
  }

  // A string. Returns the node, or nullptr if absent.
  const toml::node* string(const toml::table& t, const std::string& path, std::string_view key,
                           std::string_view allowed, std::string& out) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    const auto* s = n->as_string();
    if (!s)
      fail(*n, fmt::format("key '{}' must be a string ({}), got {}", dotted(path, key), allowed,
                           describe(*n)));
    out = s->get();
    return n;
  }

  // A string naming an enumerator: convert() throws std::invalid_argument for a bad spelling.
  template <class E, class Convert>
  void choice(const toml::table& t, const std::string& path, std::string_view key,
              std::string_view allowed, Convert convert, E& out) const {
    std::string s;
    const toml::node* n = string(t, path, key, allowed, s);
    if (!n) return;
    try {
      out = convert(s);
    } catch (const std::invalid_argument&) {
      fail(*n,
           fmt::format("key '{}' must be one of {}, got \"{}\"", dotted(path, key), allowed, s));
    }
  }

 private:
  const std::string& source_;
};

bool finite(double v) {
  return std::isfinite(v);
}
bool positive(double v) {
  return std::isfinite(v) && v > 0;
}
bool non_negative(double v) {
  return std::isfinite(v) && v >= 0;
}

void read_vehicle(const Reader& r, const toml::table* t, const std::string& path,
                  systems::VehicleLimits& l) {
  if (!t) return;
  r.check_keys(*t, path,
               {"wheelbase", "accel_min", "accel_max", "steer_max", "speed_min", "speed_max"});
  r.number(*t, path, "wheelbase", "> 0 (m)", positive, l.wheelbase);
  const toml::node* amin = r.number(
      *t, path, "accel_min", "<= 0 (m/s^2)", [](double v) { return finite(v) && v <= 0; },
      l.accel_min);
  const toml::node* amax =
      r.number(*t, path, "accel_max", ">= 0 (m/s^2)", non_negative, l.accel_max);
  r.number(
      *t, path, "steer_max", "in (0, pi/2) (rad)", [](double v) { return v > 0 && v < pi / 2; },
      l.steer_max);
  const toml::node* vmin = r.number(*t, path, "speed_min", ">= 0 (m/s)", non_negative, l.speed_min);
  const toml::node* vmax = r.number(*t, path, "speed_max", "> 0 (m/s)", positive, l.speed_max);
  if (!(l.accel_min < l.accel_max)) {
    const toml::node* at = amin ? amin : amax;
    r.fail(*at, fmt::format("key '{}.accel_min' must be < {}.accel_max, got {} >= {}", path, path,
                            l.accel_min, l.accel_max));
  }
  if (!(l.speed_min < l.speed_max)) {
    const toml::node* at = vmin ? vmin : vmax;
    r.fail(*at, fmt::format("key '{}.speed_min' must be < {}.speed_max, got {} >= {}", path, path,
                            l.speed_min, l.speed_max));
  }
}

void read_axis(const Reader& r, const toml::table& t, const std::string& path, Axis& axis,
               const systems::VehicleLimits& limits, std::string_view vehicle) {
  if (is_speed_axis(axis.name) || is_periodic_axis(axis.name)) {
    for (std::string_view key : {"lower", "upper"}) {
      const toml::node* n = t.get(key);
      if (!n) continue;
      if (is_speed_axis(axis.name))
        r.fail(*n, fmt::format("key '{}' cannot be set: the speed axis {} spans the {}'s "
                               "[speed_min, speed_max] = [{}, {}] m/s; set {}.speed_min and "
                               "{}.speed_max instead (only 'points' may be given here)",
                               dotted(path, key), axis.name, vehicle, limits.speed_min,
                               limits.speed_max, vehicle, vehicle));
      r.fail(*n, fmt::format("key '{}' cannot be set: {} is periodic on [-pi, pi) (only "
                             "'points' may be given here)",
                             dotted(path, key), axis.name));
    }
    r.check_keys(t, path, {"points"});
  } else {
    r.check_keys(t, path, {"points", "lower", "upper"});
  }
  r.integer(t, path, "points", 3, std::numeric_limits<int>::max(), axis.points);
  const std::string unit = fmt::format("({})", axis.unit);
  const toml::node* lo = r.number(t, path, "lower", unit, finite, axis.lower);
  const toml::node* hi = r.number(t, path, "upper", unit, finite, axis.upper);
  if (!(axis.upper > axis.lower)) {
    if (hi)
      r.fail(*hi, fmt::format("key '{}.upper' must be > {}.lower = {}, got {}", path, path,
                              axis.lower, axis.upper));
    r.fail(*lo, fmt::format("key '{}.lower' must be < {}.upper = {}, got {}", path, path,
                            axis.upper, axis.lower));
  }
}

}  // namespace

const std::vector<std::string>& joint_axis_names(Maneuver m) {
  static const std::vector<std::string> lane_change{"x_R",   "y_E", "y_C", "psi_E",
                                                    "psi_C", "v_E", "v_C"};
  static const std::vector<std::string> turn{"x_R", "y_R", "psi_E", "psi_C", "v_E", "v_C"};
  switch (m) {
    case Maneuver::LaneChange:
      return lane_change;
    case Maneuver::Turn:
      return turn;
  }
  throw std::invalid_argument(
      fmt::format("joint_axis_names: unknown maneuver {}", static_cast<int>(m)));
}

Scenario parse_scenario(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(mask_toml_unsafe_code_points(text), source);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(fmt::format("{}:{}: TOML syntax error: {}", source,
                                            e.source().begin.line, e.description()));
  }
  const Reader r(source);
  Scenario s;
  s.source = source;
  s.text = text;

  r.check_keys(
      root, "",
      {"scenario", "collision", "lane_change", "turn", "ego", "contender", "grid", "solver"});

  // [scenario] first: the maneuver decides the defaults and which tables are allowed.
  const toml::table* sc = r.table(root, "", "scenario");
  if (!sc)
    throw std::invalid_argument(fmt::format(
        "{}: missing required table [scenario] with key 'scenario.maneuver' (\"lane_change\" or "
        "\"turn\")",
        source));
  r.check_keys(*sc, "scenario", {"maneuver", "horizon", "completion"});
  std::string maneuver;
  const toml::node* mn =
      r.string(*sc, "scenario", "maneuver", "\"lane_change\" or \"turn\"", maneuver);
  if (!mn)
    r.fail(*sc,
           "table [scenario] is missing required key 'scenario.maneuver' (\"lane_change\" "
           "or \"turn\")");
  if (maneuver == "lane_change") {
    s.maneuver = Maneuver::LaneChange;
  } else if (maneuver == "turn") {
    s.maneuver = Maneuver::Turn;
    s.horizon = 4.0;
    s.ego = s.contender = systems::turn_limits();
  } else {
    r.fail(*mn, fmt::format("key 'scenario.maneuver' must be \"lane_change\" or \"turn\", got "
                            "\"{}\"",
                            maneuver));
  }
  const bool turn = s.maneuver == Maneuver::Turn;
  r.number(*sc, "scenario", "horizon", "> 0 (s)", positive, s.horizon);
  r.choice(
      *sc, "scenario", "completion", "by_horizon|at_horizon",
      [](const std::string& v) {
        if (v == "by_horizon") return Completion::ByHorizon;
        if (v == "at_horizon") return Completion::AtHorizon;
        throw std::invalid_argument(v);
      },
      s.completion);

  if (const toml::table* t = r.table(root, "", "collision")) {
    r.check_keys(*t, "collision", {"radius", "safety_buffer"});
    r.number(*t, "collision", "radius", "> 0 (m)", positive, s.collision_radius);
    r.number(*t, "collision", "safety_buffer", ">= 0 (m)", non_negative, s.safety_buffer);
  }

  const toml::table* lc = r.table(root, "", "lane_change");
  const toml::table* tu = r.table(root, "", "turn");
  if (lc && turn)
    r.fail(*lc,
           "table [lane_change] is only allowed when scenario.maneuver = \"lane_change\" "
           "(this scenario is a \"turn\")");
  if (tu && !turn)
    r.fail(*tu,
           "table [turn] is only allowed when scenario.maneuver = \"turn\" (this scenario "
           "is a \"lane_change\")");
  if (lc) {
    r.check_keys(*lc, "lane_change", {"target_lane", "tolerance"});
    r.number(*lc, "lane_change", "target_lane", "(m), finite", finite, s.target_lane);
    r.number(*lc, "lane_change", "tolerance", "> 0 (m)", positive, s.lane_tolerance);
  }
  const toml::node* rail = nullptr;
  if (tu) {
    r.check_keys(*tu, "turn", {"rail_radius", "target_heading"});
    rail = r.number(*tu, "turn", "rail_radius", "> 0 (m)", positive, s.rail_radius);
    r.number(
        *tu, "turn", "target_heading", "!= 0 with |target_heading| <= pi (rad)",
        [](double v) { return v != 0 && std::abs(v) <= pi; }, s.target_heading);
  }

  const toml::table* ego = r.table(root, "", "ego");
  read_vehicle(r, ego, "ego", s.ego);
  read_vehicle(r, r.table(root, "", "contender"), "contender", s.contender);
  if (turn && std::atan(s.ego.wheelbase / s.rail_radius) > s.ego.steer_max) {
    const std::string msg = fmt::format(
        "the rail of radius turn.rail_radius = {} m needs a steering angle atan(wheelbase / "
        "radius) = {:.4f} rad above ego.steer_max = {} rad",
        s.rail_radius, std::atan(s.ego.wheelbase / s.rail_radius), s.ego.steer_max);
    if (rail) r.fail(*rail, "key 'turn.rail_radius': " + msg);
    if (ego) r.fail(*ego, "table [ego]: " + msg);
  }

  // Axes: maneuver defaults (mirrored for a right maneuver), then [grid.<axis>] overrides.
  const std::vector<std::string>& names = joint_axis_names(s.maneuver);
  const bool mirror = turn ? s.target_heading < 0 : s.target_lane < 0;
  s.axes.clear();
  for (const AxisDefault& d : turn ? std::span<const AxisDefault>(turn_defaults)
                                   : std::span<const AxisDefault>(lane_change_defaults)) {
    Axis a{.name = d.name, .unit = d.unit, .lower = d.lower, .upper = d.upper, .points = d.points};
    const std::string_view n = d.name;
    a.periodic = is_periodic_axis(n);
    const bool lateral = turn ? (n == "y_R" || n == "psi_E") : (n == "y_E" || n == "y_C");
    if (mirror && lateral) a.lower = -d.upper, a.upper = -d.lower;
    s.axes.push_back(a);
  }
  if (const toml::table* g = r.table(root, "", "grid")) {
    for (auto&& [key, node] : *g) {
      bool known = false;
      for (const auto& n : names) known = known || key.str() == n;
      if (!known)
        r.fail(key.source(), fmt::format("unknown axis 'grid.{}' for maneuver \"{}\" (axes: {})",
                                         key.str(), to_string(s.maneuver), join(names)));
    }
    for (Axis& a : s.axes) {
      const std::string path = "grid." + a.name;
      const toml::table* t = r.table(*g, "grid", a.name);
      if (!t) continue;
      const bool contender = a.name == "v_C";
      read_axis(r, *t, path, a, contender ? s.contender : s.ego, contender ? "contender" : "ego");
    }
  }
  for (Axis& a : s.axes) {
    if (a.name == "v_E") a.lower = s.ego.speed_min, a.upper = s.ego.speed_max;
    if (a.name == "v_C") a.lower = s.contender.speed_min, a.upper = s.contender.speed_max;
  }

  if (const toml::table* t = r.table(root, "", "solver")) {
    r.check_keys(*t, "solver",
                 {"accuracy", "scheme", "rk_order", "cfl", "dissipation", "threads", "step_limit",
                  "sweep_collision_times", "ego_snapshots"});
    Accuracy accuracy = Accuracy::Medium;
    r.choice(*t, "solver", "accuracy", "low|medium|high|very_high", parse_accuracy, accuracy);
    s.solver.apply(accuracy);
    r.choice(*t, "solver", "scheme", scheme_names(), parse_scheme, s.solver.scheme);
    r.integer(*t, "solver", "rk_order", 1, 3, s.solver.rk_order);
    r.number(
        *t, "solver", "cfl", "in (0, 1]", [](double v) { return v > 0 && v <= 1; }, s.solver.cfl);
    r.choice(*t, "solver", "dissipation", "global|local", parse_dissipation, s.solver.dissipation);
    r.integer(*t, "solver", "threads", 0, max_threads, s.solver.threads);
    r.number(
        *t, "solver", "step_limit", ">= 1 (steps per solve)", [](double v) { return v >= 1; },
        s.solver.step_limit);
    r.integer(*t, "solver", "sweep_collision_times", 1, max_sweep_collision_times,
              s.sweep_collision_times);
    r.integer(*t, "solver", "ego_snapshots", 2, max_ego_snapshots, s.ego_snapshots);
  } else {
    s.solver.apply(Accuracy::Medium);
  }

  s.validate();
  return s;
}

Scenario load_scenario(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status))
    throw std::invalid_argument(
        fmt::format("scenario file '{}' is a directory, not a TOML file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::invalid_argument(
        fmt::format("cannot open scenario file '{}': {}", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::invalid_argument(fmt::format("cannot read scenario file '{}'", path));
  return parse_scenario(text.str(), path);
}

void Scenario::validate() const {
  const std::string ctx = fmt::format("scenario '{}'", source.empty() ? "<unnamed>" : source);
  auto fail = [&](std::string_view field, const std::string& why) {
    throw std::invalid_argument(fmt::format("{}: field '{}' {}", ctx, field, why));
  };
  if (maneuver != Maneuver::LaneChange && maneuver != Maneuver::Turn)
    fail("maneuver", fmt::format("is not a known maneuver ({})", static_cast<int>(maneuver)));
  if (!positive(horizon)) fail("horizon", fmt::format("must be finite and > 0 s, got {}", horizon));
  if (completion != Completion::ByHorizon && completion != Completion::AtHorizon)
    fail("completion", fmt::format("is not a known value ({})", static_cast<int>(completion)));
  if (!positive(collision_radius))
    fail("collision_radius", fmt::format("must be finite and > 0 m, got {}", collision_radius));
  if (!non_negative(safety_buffer))
    fail("safety_buffer", fmt::format("must be finite and >= 0 m, got {}", safety_buffer));

  for (const auto* v : {&ego, &contender}) {
    const std::string name = v == &ego ? "ego" : "contender";
    v->validate(ctx + " field '" + name + "'");
    for (double x :
         {v->wheelbase, v->accel_min, v->accel_max, v->steer_max, v->speed_min, v->speed_max})
      if (!std::isfinite(x)) fail(name, "has a field that is not finite");
    if (!(v->speed_min >= 0))
      fail(name + ".speed_min",
           fmt::format("must be >= 0 m/s (no reversing), got {}", v->speed_min));
  }

  if (maneuver == Maneuver::LaneChange) {
    if (!finite(target_lane))
      fail("target_lane", fmt::format("must be finite, got {}", target_lane));
    if (!positive(lane_tolerance))
      fail("lane_tolerance", fmt::format("must be finite and > 0 m, got {}", lane_tolerance));
  } else {
    if (!(target_heading != 0 && std::abs(target_heading) <= pi))
      fail("target_heading",
           fmt::format("must be != 0 with |target_heading| <= pi rad, got {}", target_heading));
    try {
      systems::rail_curvature(ego, rail_radius, target_heading < 0 ? -1 : 1, "rail");
    } catch (const std::invalid_argument& e) {
      fail("rail_radius", e.what());
    }
  }

  const std::vector<std::string>& names = joint_axis_names(maneuver);
  if (axes.size() != names.size())
    fail("axes", fmt::format("must have {} axes ({}) for maneuver \"{}\", got {}", names.size(),
                             join(names), to_string(maneuver), axes.size()));
  std::int64_t total = 1;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const Axis& a = axes[k];
    const std::string field = fmt::format("axes[{}]", k);
    if (a.name != names[k])
      fail(field, fmt::format("must be named '{}', got '{}'", names[k], a.name));
    a.validate(ctx + " field '" + field + "'");
    if (is_periodic_axis(a.name)) {
      if (!a.periodic || a.lower != -pi || a.upper != pi)
        fail(field, fmt::format("({}) must be periodic on [-pi, pi), got {} on [{}, {}]", a.name,
                                a.periodic ? "periodic" : "non-periodic", a.lower, a.upper));
    } else if (a.periodic) {
      fail(field, fmt::format("({}) must not be periodic", a.name));
    }
    if (is_speed_axis(a.name)) {
      const systems::VehicleLimits& l = a.name == "v_E" ? ego : contender;
      if (a.lower != l.speed_min || a.upper != l.speed_max)
        fail(field, fmt::format("({}) must span the {}'s [speed_min, speed_max] = [{}, {}], got "
                                "[{}, {}]",
                                a.name, a.name == "v_E" ? "ego" : "contender", l.speed_min,
                                l.speed_max, a.lower, a.upper));
    }
    if (total > std::numeric_limits<std::int64_t>::max() / a.points)
      fail("axes", "point count overflows 64 bits");
    total *= a.points;
  }

  try {
    solver.validate();
  } catch (const std::invalid_argument& e) {
    fail("solver", e.what());
  }
  if (sweep_collision_times < 1 || sweep_collision_times > max_sweep_collision_times)
    fail("sweep_collision_times", fmt::format("must be in [1, {}], got {}",
                                              max_sweep_collision_times, sweep_collision_times));
  if (ego_snapshots < 2 || ego_snapshots > max_ego_snapshots)
    fail("ego_snapshots",
         fmt::format("must be in [2, {}], got {}", max_ego_snapshots, ego_snapshots));
}

}  // namespace hjzones
