// Scenario files (docs/scenarios.md): TOML parsing with toml++, defaults, validation.
#include "hjzones/scenario.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <numbers>
#include <optional>
#include <regex>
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

#include "hjzones/systems/rail.hpp"

namespace hjzones {

namespace {

constexpr double pi = std::numbers::pi;

// The ranges of a value margin's two parts (value_margin.hpp), for the parser and validate().
bool in_margin_range(double v) {
  return v >= 0 && v <= max_value_margin;
}
bool in_growth_range(double v) {
  return v >= 0 && v <= max_margin_per_clearance;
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
  const std::string& source() const { return source_; }

  [[noreturn]] void fail(const toml::source_region& where, const std::string& msg) const {
    throw std::invalid_argument(fmt::format("{}:{}: {}", source_, where.begin.line, msg));
  }
  [[noreturn]] void fail(const toml::node& where, const std::string& msg) const {
    fail(where.source(), msg);
  }

  // Every key of `t` must be one of `allowed`.
  void check_keys(const toml::table& t, const std::string& path,
                  std::initializer_list<std::string_view> allowed) const {
    check_keys(t, path, std::vector<std::string_view>(allowed));
  }
  void check_keys(const toml::table& t, const std::string& path,
                  const std::vector<std::string_view>& allowed) const {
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

  // A boolean. Returns the node, or nullptr if absent.
  const toml::node* boolean(const toml::table& t, const std::string& path, std::string_view key,
                            bool& out) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    const auto* b = n->as_boolean();
    if (!b)
      fail(*n,
           fmt::format("key '{}' must be true or false, got {}", dotted(path, key), describe(*n)));
    out = b->get();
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

using constraints::finite;
using constraints::non_negative;
using constraints::positive;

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
               AxisRole role, const systems::VehicleLimits& limits, std::string_view vehicle) {
  if (role != AxisRole::Free) {
    for (std::string_view key : {"lower", "upper"}) {
      const toml::node* n = t.get(key);
      if (!n) continue;
      if (role != AxisRole::Periodic)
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

// The role of each joint axis of a maneuver, in grid order.
std::vector<AxisRole> axis_roles(const ManeuverSpec& m) {
  return std::visit(
      [](const auto& x) {
        std::vector<AxisRole> roles;
        for (const AxisDefault& a : std::decay_t<decltype(x)>::axes) roles.push_back(a.role);
        return roles;
      },
      m);
}

// Every maneuver's TOML table name; the scenario's own is allowed, the others are errors.
std::vector<std::string_view> maneuver_tables() {
  std::vector<std::string_view> names;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (names.push_back(std::variant_alternative_t<I, ManeuverSpec>::name), ...);
  }
  (std::make_index_sequence<std::variant_size_v<ManeuverSpec>>());
  return names;
}

// The maneuver's own table: its parameters, each with its constraint, and the cross-checks
// against the ego's limits (reported at the parameter, or at [ego] when the file leaves it out).
template <class M>
void read_maneuver(const Reader& r, const toml::table* t, const toml::table* ego_table,
                   const systems::VehicleLimits& ego, M& m) {
  const std::string path(M::name);
  if (t) {
    std::vector<std::string_view> keys;
    for (const Parameter<M>& p : M::parameters) keys.push_back(p.key);
    r.check_keys(*t, path, keys);
    for (const Parameter<M>& p : M::parameters)
      r.number(*t, path, p.key, p.constraint, p.ok, m.*p.member);
  }
  if (const std::optional<ParameterProblem> problem = m.check(ego)) {
    if (const toml::node* n = t ? t->get(problem->key) : nullptr)
      r.fail(*n, fmt::format("key '{}.{}': {}", path, problem->key, problem->message));
    if (ego_table) r.fail(*ego_table, "table [ego]: " + problem->message);
    throw std::invalid_argument(fmt::format("{}: {}", r.source(), problem->message));
  }
}

}  // namespace

namespace {

// The maneuver's default grid, mirrored for a right-hand maneuver, the speed axes spanning the
// vehicles' speed limits.
std::vector<Axis> default_axes(const ManeuverSpec& maneuver, const systems::VehicleLimits& ego,
                               const systems::VehicleLimits& contender) {
  return std::visit(
      [&](const auto& m) {
        std::vector<Axis> axes;
        for (const AxisDefault& d : std::decay_t<decltype(m)>::axes) {
          Axis a{.name = std::string(d.name),
                 .unit = std::string(d.unit),
                 .lower = d.lower,
                 .upper = d.upper,
                 .points = d.points,
                 .periodic = d.role == AxisRole::Periodic};
          if (m.mirrored() && d.lateral) a.lower = -d.upper, a.upper = -d.lower;
          if (d.role == AxisRole::EgoSpeed) a.lower = ego.speed_min, a.upper = ego.speed_max;
          if (d.role == AxisRole::ContenderSpeed)
            a.lower = contender.speed_min, a.upper = contender.speed_max;
          axes.push_back(a);
        }
        return axes;
      },
      maneuver);
}

}  // namespace

Scenario default_scenario(const ManeuverSpec& maneuver) {
  Scenario s;
  s.maneuver = maneuver;
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        s.horizon = M::default_horizon;
        s.ego = s.contender = M::default_limits();
        s.solver.dissipation = M::default_dissipation;
      },
      maneuver);
  s.axes = default_axes(maneuver, s.ego, s.contender);
  s.solver.apply(Accuracy::Medium);
  return s;
}

double Scenario::zone_collision_radius() const {
  const double margin =
      std::visit([&](const auto& m) { return m.collision_cell_margin(axes); }, maneuver);
  return collision_radius + safety_buffer + (cell_margin ? margin : 0.0);
}

std::vector<std::string> speed_axis_names(const Scenario& s) {
  const std::vector<AxisRole> roles = axis_roles(s.maneuver);
  std::vector<std::string> out;
  for (std::size_t k = 0; k < s.axes.size() && k < roles.size(); ++k)
    if (roles[k] == AxisRole::EgoSpeed || roles[k] == AxisRole::ContenderSpeed)
      out.push_back(s.axes[k].name);
  return out;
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
  const std::vector<std::string_view> tables = maneuver_tables();
  std::vector<std::string_view> top = {"scenario",  "collision", "ego",
                                       "contender", "grid",      "solver"};
  top.insert(top.begin() + 2, tables.begin(), tables.end());
  r.check_keys(root, "", top);

  // [scenario] first: the maneuver decides the defaults and which tables are allowed.
  const std::string choices = maneuver_choices();
  const toml::table* sc = r.table(root, "", "scenario");
  if (!sc)
    throw std::invalid_argument(
        fmt::format("{}: missing required table [scenario] with key 'scenario.maneuver' ({})",
                    source, choices));
  r.check_keys(*sc, "scenario", {"maneuver", "horizon", "completion"});
  std::string name;
  const toml::node* mn = r.string(*sc, "scenario", "maneuver", choices, name);
  if (!mn)
    r.fail(*sc, fmt::format("table [scenario] is missing required key 'scenario.maneuver' ({})",
                            choices));
  const std::optional<ManeuverSpec> maneuver = make_maneuver(name);
  if (!maneuver)
    r.fail(*mn, fmt::format("key 'scenario.maneuver' must be {}, got \"{}\"", choices, name));
  Scenario s = default_scenario(*maneuver);
  s.source = source;
  s.text = text;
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
    r.check_keys(
        *t, "collision",
        {"radius", "safety_buffer", "cell_margin", "value_margin", "value_margin_per_clearance",
         "baseline_value_margin", "baseline_value_margin_per_clearance"});
    r.number(*t, "collision", "radius", "> 0 (m)", positive, s.collision_radius);
    r.number(*t, "collision", "safety_buffer", ">= 0 (m)", non_negative, s.safety_buffer);
    r.boolean(*t, "collision", "cell_margin", s.cell_margin);
    const auto margin = in_margin_range, slope = in_growth_range;
    r.number(*t, "collision", "value_margin", "in [0, 10000] (m)", margin, s.value_margin);
    r.number(*t, "collision", "value_margin_per_clearance", "in [0, 1] (m per m)", slope,
             s.value_margin_per_clearance);
    double m = 0;
    if (r.number(*t, "collision", "baseline_value_margin", "in [0, 10000] (m)", margin, m))
      s.baseline_value_margin = m;
    if (r.number(*t, "collision", "baseline_value_margin_per_clearance", "in [0, 1] (m per m)",
                 slope, m))
      s.baseline_value_margin_per_clearance = m;
  }

  for (std::string_view table : tables)
    if (const toml::table* t = r.table(root, "", table); t && table != name)
      r.fail(*t, fmt::format("table [{}] is only allowed when scenario.maneuver = \"{}\" (this "
                             "scenario's maneuver is \"{}\")",
                             table, table, name));
  const toml::table* ego = r.table(root, "", "ego");
  read_vehicle(r, ego, "ego", s.ego);
  read_vehicle(r, r.table(root, "", "contender"), "contender", s.contender);
  std::visit([&](auto& m) { read_maneuver(r, r.table(root, "", name), ego, s.ego, m); },
             s.maneuver);
  // The maneuver's parameters decide the mirroring of the default grid, the vehicles' limits
  // the speed axes (which [grid.<axis>] cannot bound).
  s.axes = default_axes(s.maneuver, s.ego, s.contender);

  // [grid.<axis>] overrides the maneuver's defaults.
  const std::vector<std::string> names = joint_axis_names(s.maneuver);
  const std::vector<AxisRole> roles = axis_roles(s.maneuver);
  if (const toml::table* g = r.table(root, "", "grid")) {
    for (auto&& [key, node] : *g) {
      bool known = false;
      for (const auto& n : names) known = known || key.str() == n;
      if (!known)
        r.fail(key.source(), fmt::format("unknown axis 'grid.{}' for maneuver \"{}\" (axes: {})",
                                         key.str(), name, join(names)));
    }
    for (std::size_t k = 0; k < s.axes.size(); ++k) {
      Axis& a = s.axes[k];
      const toml::table* t = r.table(*g, "grid", a.name);
      if (!t) continue;
      const bool contender = roles[k] == AxisRole::ContenderSpeed;
      read_axis(r, *t, "grid." + a.name, a, roles[k], contender ? s.contender : s.ego,
                contender ? "contender" : "ego");
    }
  }

  if (const toml::table* t = r.table(root, "", "solver")) {
    r.check_keys(
        *t, "solver",
        {"accuracy", "scheme", "rk_order", "cfl", "dissipation", "boundary", "bounded", "threads",
         "step_limit", "sweep_collision_times", "ego_snapshots", "ego_refinement"});
    Accuracy accuracy = Accuracy::Medium;
    r.choice(*t, "solver", "accuracy", "low|medium|high|very_high", parse_accuracy, accuracy);
    s.solver.apply(accuracy);
    r.choice(*t, "solver", "scheme", scheme_names(), parse_scheme, s.solver.scheme);
    r.integer(*t, "solver", "rk_order", 1, 3, s.solver.rk_order);
    r.number(
        *t, "solver", "cfl", "in (0, 1]", [](double v) { return v > 0 && v <= 1; }, s.solver.cfl);
    r.choice(*t, "solver", "dissipation", dissipation_names, parse_dissipation,
             s.solver.dissipation);
    r.choice(*t, "solver", "boundary", boundary_names, parse_boundary, s.solver.boundary);
    r.boolean(*t, "solver", "bounded", s.solver.bounded);
    r.integer(*t, "solver", "threads", 0, max_threads, s.solver.threads);
    r.number(
        *t, "solver", "step_limit", ">= 1 (steps per solve)", [](double v) { return v >= 1; },
        s.solver.step_limit);
    r.integer(*t, "solver", "sweep_collision_times", 1, max_sweep_collision_times,
              s.sweep_collision_times);
    r.integer(*t, "solver", "ego_snapshots", 2, max_ego_snapshots, s.ego_snapshots);
    r.integer(*t, "solver", "ego_refinement", 1, max_ego_refinement, s.ego_refinement);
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
  if (!positive(horizon)) fail("horizon", fmt::format("must be finite and > 0 s, got {}", horizon));
  if (completion != Completion::ByHorizon && completion != Completion::AtHorizon)
    fail("completion", fmt::format("is not a known value ({})", static_cast<int>(completion)));
  if (!positive(collision_radius))
    fail("collision_radius", fmt::format("must be finite and > 0 m, got {}", collision_radius));
  if (!non_negative(safety_buffer))
    fail("safety_buffer", fmt::format("must be finite and >= 0 m, got {}", safety_buffer));
  const auto margin = in_margin_range, slope = in_growth_range;
  if (!margin(value_margin))
    fail("value_margin",
         fmt::format("must be in [0, {}] m, got {}", max_value_margin, value_margin));
  if (!slope(value_margin_per_clearance))
    fail("value_margin_per_clearance",
         fmt::format("must be in [0, {}] m per m, got {}", max_margin_per_clearance,
                     value_margin_per_clearance));
  if (baseline_value_margin && !margin(*baseline_value_margin))
    fail("baseline_value_margin",
         fmt::format("must be in [0, {}] m, got {}", max_value_margin, *baseline_value_margin));
  if (baseline_value_margin_per_clearance && !slope(*baseline_value_margin_per_clearance))
    fail("baseline_value_margin_per_clearance",
         fmt::format("must be in [0, {}] m per m, got {}", max_margin_per_clearance,
                     *baseline_value_margin_per_clearance));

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

  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        for (const Parameter<M>& p : M::parameters)
          if (!p.ok(m.*p.member))
            fail(p.field, fmt::format("must be a number {}, got {}", p.constraint, m.*p.member));
        if (const std::optional<ParameterProblem> problem = m.check(ego))
          fail(problem->key, problem->message);
      },
      maneuver);

  const std::vector<std::string> names = joint_axis_names(maneuver);
  const std::vector<AxisRole> roles = axis_roles(maneuver);
  if (axes.size() != names.size())
    fail("axes", fmt::format("must have {} axes ({}) for maneuver \"{}\", got {}", names.size(),
                             join(names), maneuver_name(maneuver), axes.size()));
  std::int64_t total = 1;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    const Axis& a = axes[k];
    const std::string field = fmt::format("axes[{}]", k);
    if (a.name != names[k])
      fail(field, fmt::format("must be named '{}', got '{}'", names[k], a.name));
    a.validate(ctx + " field '" + field + "'");
    if (roles[k] == AxisRole::Periodic) {
      if (!a.periodic || a.lower != -pi || a.upper != pi)
        fail(field, fmt::format("({}) must be periodic on [-pi, pi), got {} on [{}, {}]", a.name,
                                a.periodic ? "periodic" : "non-periodic", a.lower, a.upper));
    } else if (a.periodic) {
      fail(field, fmt::format("({}) must not be periodic", a.name));
    }
    if (roles[k] == AxisRole::EgoSpeed || roles[k] == AxisRole::ContenderSpeed) {
      const bool mine = roles[k] == AxisRole::EgoSpeed;
      const systems::VehicleLimits& l = mine ? ego : contender;
      if (a.lower != l.speed_min || a.upper != l.speed_max)
        fail(field, fmt::format("({}) must span the {}'s [speed_min, speed_max] = [{}, {}], got "
                                "[{}, {}]",
                                a.name, mine ? "ego" : "contender", l.speed_min, l.speed_max,
                                a.lower, a.upper));
    }
    if (total > std::numeric_limits<std::int64_t>::max() / a.points)
      fail("axes", "point count overflows 64 bits");
    total *= a.points;
  }
  std::visit(
      [&](const auto& m) {
        if constexpr (requires { m.check_grid(axes); })
          if (const std::optional<ParameterProblem> problem = m.check_grid(axes))
            fail(problem->key, problem->message);
      },
      maneuver);

  try {
    solver.validate();
  } catch (const std::invalid_argument& e) {
    fail("solver", e.what());
  }
  if (sweep_collision_times < 1 || sweep_collision_times > max_sweep_collision_times)
    fail("sweep_collision_times", fmt::format("must be in [1, {}], got {}",
                                              max_sweep_collision_times, sweep_collision_times));
  if (ego_refinement < 1 || ego_refinement > max_ego_refinement)
    fail("ego_refinement",
         fmt::format("must be in [1, {}], got {}", max_ego_refinement, ego_refinement));
  if (ego_snapshots < 2 || ego_snapshots > max_ego_snapshots)
    fail("ego_snapshots",
         fmt::format("must be in [2, {}], got {}", max_ego_snapshots, ego_snapshots));
}

namespace {

// A margin as a TOML float that reads back to the same double (shortest round trip, ".0" added
// to what would read as an integer).
std::string toml_float(double v) {
  std::string t = fmt::format("{}", v);
  if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
  return t;
}

// The edit line by line; nullopt where the [collision] table is not written with its own header
// and one `key = value` line per key.
using MarginKeys = std::vector<std::pair<const char*, double>>;

std::optional<std::string> margins_edited_by_line(const std::string& text, const toml::table& root,
                                                  const MarginKeys& keys) {
  std::vector<std::string> lines;
  for (std::size_t at = 0;;) {
    const std::size_t end = text.find('\n', at);
    lines.push_back(text.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  const toml::table* collision = root["collision"].as_table();
  if (!collision) {
    std::string out = text;
    if (!out.empty() && out.back() != '\n') out += '\n';
    out += "\n[collision]\n";
    for (const auto& [key, value] : keys) out += fmt::format("{} = {}\n", key, toml_float(value));
    return out;
  }
  const std::size_t header = collision->source().begin.line;  // 1-based; 0 if implicit
  static const std::regex header_line(R"(^\s*\[\s*collision\s*\]\s*(#.*)?$)");
  if (collision->is_inline() || header == 0 || header > lines.size() ||
      !std::regex_match(lines[header - 1], header_line))
    return std::nullopt;
  std::vector<std::string> added;
  for (const auto& [key, value] : keys) {
    const toml::node* node = collision->get(key);
    if (!node) {
      added.push_back(fmt::format("{} = {}", key, toml_float(value)));
      continue;
    }
    const std::size_t line = node->source().begin.line;
    const std::regex key_line(fmt::format(R"(^(\s*{}\s*=\s*)([^\s#]+)(.*)$)", key));
    std::smatch m;
    if (line == 0 || line > lines.size() || !std::regex_match(lines[line - 1], m, key_line))
      return std::nullopt;
    lines[line - 1] = m[1].str() + toml_float(value) + m[3].str();
  }
  lines.insert(lines.begin() + std::ptrdiff_t(header), added.begin(), added.end());
  std::string out;
  for (std::size_t k = 0; k < lines.size(); ++k) out += (k ? "\n" : "") + lines[k];
  return out;
}

}  // namespace

std::string with_value_margins(const std::string& text, const std::string& source,
                               const ValueMargin& zone, const ValueMargin& baseline) {
  const Scenario before = parse_scenario(text, source);
  const toml::table root = toml::parse(mask_toml_unsafe_code_points(text), source);
  MarginKeys keys = {{"value_margin", zone.uniform}, {"baseline_value_margin", baseline.uniform}};
  // A uniform margin's scenario keeps the keys it had: a growth key only where it is written
  // already or not 0 (with baseline_value_margin written, its absence means 0 for both).
  const toml::table* collision = root["collision"].as_table();
  for (const auto& [key, value] :
       {std::pair{"value_margin_per_clearance", zone.per_clearance},
        std::pair{"baseline_value_margin_per_clearance", baseline.per_clearance}})
    if (value != 0 || (collision && collision->contains(key))) keys.emplace_back(key, value);
  auto as_wanted = [&](const std::string& edited) {
    const Scenario after = parse_scenario(edited, source);
    return after.zone_margin() == zone && after.baseline_margin() == baseline &&
           after.maneuver.index() == before.maneuver.index() && after.horizon == before.horizon &&
           same_nodes(after.axes, before.axes);
  };
  if (const auto edited = margins_edited_by_line(text, root, keys); edited && as_wanted(*edited))
    return *edited;
  toml::table copy = root;
  if (!copy["collision"].as_table()) copy.insert_or_assign("collision", toml::table{});
  for (const auto& [key, value] : keys) copy["collision"].as_table()->insert_or_assign(key, value);
  std::ostringstream out;
  out << "# written out again by hjzones with its value margins set (comments not kept)\n"
      << toml::toml_formatter(copy) << "\n";
  if (!as_wanted(out.str()))
    throw std::logic_error(
        fmt::format("{}: the value margins could not be written into the text", source));
  return out.str();
}

}  // namespace hjzones
