// The CommonRoad 2020a reader, on pugixml's DOM: every field is looked up by name and every
// number parsed strictly, so that a bad file is refused with the element it concerns.
#include "hjzones/commonroad.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>
#include <pugixml.hpp>

#include "hjzones/arguments.hpp"

namespace hjzones {
namespace {

// Errors name the file and where in it: "obstacle 433, trajectory state 5".
struct Reader {
  const std::string& path;

  [[noreturn]] void fail(std::string_view where, std::string_view what) const {
    throw std::runtime_error(fmt::format("{}: {}: {}", path, where, what));
  }

  pugi::xml_node child(pugi::xml_node node, const char* name, std::string_view where) const {
    pugi::xml_node c = node.child(name);
    if (!c) fail(where, fmt::format("<{}> is missing", name));
    return c;
  }

  double number(pugi::xml_node node, const char* name, std::string_view where) const {
    const std::string text = child(node, name, where).text().as_string();
    try {
      return parse_finite_number(text, "");
    } catch (const std::exception&) {
      fail(where, fmt::format("<{}> is '{}', not a finite number", name, text));
    }
  }

  // An exact value <name><exact>v</exact></name>; an interval is refused, the queries need one
  // state.
  double exact(pugi::xml_node state, const char* name, std::string_view where) const {
    pugi::xml_node field = child(state, name, where);
    if (!field.child("exact"))
      fail(where,
           fmt::format("<{}> must hold an <exact> value (intervals are not supported)", name));
    return number(field, "exact", fmt::format("{}, <{}>", where, name));
  }

  std::array<double, 2> point(pugi::xml_node node, std::string_view where) const {
    return {number(node, "x", where), number(node, "y", where)};
  }

  // A state's pose and time step. `need_speed` false: a static obstacle, speed 0.
  std::pair<int, Pose> state(pugi::xml_node state, std::string_view where, bool need_speed) const {
    pugi::xml_node position = child(state, "position", where);
    if (!position.child("point"))
      fail(where, "<position> must hold a <point> (a shape or lanelet is not a single position)");
    const std::array<double, 2> p =
        point(position.child("point"), fmt::format("{}, <position>", where));
    const double heading = exact(state, "orientation", where);
    const double time = exact(state, "time", where);
    if (time != std::floor(time) || time < 0 || time > 1e9)
      fail(where, fmt::format("<time> is {}, not a time step (an integer >= 0)", time));
    const double speed = need_speed ? exact(state, "velocity", where) : 0.0;
    return {int(time), Pose{p[0], p[1], heading, speed}};
  }

  Polyline polyline(pugi::xml_node bound, std::string_view where) const {
    Polyline out;
    for (pugi::xml_node p : bound.children("point")) out.push_back(point(p, where));
    if (out.size() < 2) fail(where, fmt::format("{} points; a bound needs at least 2", out.size()));
    return out;
  }

  long id(pugi::xml_node node, std::string_view what) const {
    const std::string text = node.attribute("id").as_string();
    try {
      return long(parse_integer(text, "", 1, 1L << 62));
    } catch (const std::exception&) {
      fail(what, fmt::format("id '{}' is not a positive integer", text));
    }
  }

  long ref(pugi::xml_node node, std::string_view where) const {
    const std::string text = node.attribute("ref").as_string();
    try {
      return long(parse_integer(text, "", 1, 1L << 62));
    } catch (const std::exception&) {
      fail(where, fmt::format("<{}> ref '{}' is not a lanelet id", node.name(), text));
    }
  }

  Lanelet lanelet(pugi::xml_node node) const {
    Lanelet l;
    l.id = id(node, "a lanelet");
    const std::string where = fmt::format("lanelet {}", l.id);
    l.left = polyline(child(node, "leftBound", where), where + ", <leftBound>");
    l.right = polyline(child(node, "rightBound", where), where + ", <rightBound>");
    if (l.left.size() != l.right.size())
      fail(where, fmt::format("<leftBound> has {} points and <rightBound> {}; CommonRoad pairs "
                              "them, so the counts must be equal",
                              l.left.size(), l.right.size()));
    for (pugi::xml_node s : node.children("successor")) l.successors.push_back(ref(s, where));
    for (pugi::xml_node s : node.children("predecessor")) l.predecessors.push_back(ref(s, where));
    if (pugi::xml_node a = node.child("adjacentLeft")) {
      l.adjacent_left = ref(a, where);
      l.adjacent_left_same_direction =
          std::string_view(a.attribute("drivingDir").as_string()) == "same";
    }
    if (pugi::xml_node a = node.child("adjacentRight")) {
      l.adjacent_right = ref(a, where);
      l.adjacent_right_same_direction =
          std::string_view(a.attribute("drivingDir").as_string()) == "same";
    }
    return l;
  }

  // The shape's extent; a rectangle's centre offset moves the obstacle's reference point there.
  void shape(pugi::xml_node node, SceneObstacle& o, std::string_view where,
             std::array<double, 2>& centre_offset) const {
    pugi::xml_node shape = child(node, "shape", where);
    if (pugi::xml_node r = shape.child("rectangle")) {
      o.length = number(r, "length", fmt::format("{}, <rectangle>", where));
      o.width = number(r, "width", fmt::format("{}, <rectangle>", where));
      if (pugi::xml_node c = r.child("center"))
        centre_offset = point(c, fmt::format("{}, <rectangle><center>", where));
    } else if (pugi::xml_node c = shape.child("circle")) {
      o.length = o.width = 2 * number(c, "radius", fmt::format("{}, <circle>", where));
    } else {
      fail(where, "<shape> must be a <rectangle> or a <circle>");
    }
    if (!(o.length > 0 && o.width > 0)) fail(where, "the shape's extent must be > 0");
  }

  SceneObstacle obstacle(pugi::xml_node node, bool is_static) const {
    SceneObstacle o;
    o.is_static = is_static;
    o.id = id(node, is_static ? "a static obstacle" : "a dynamic obstacle");
    const std::string where = fmt::format("obstacle {}", o.id);
    o.type = child(node, "type", where).text().as_string();
    std::array<double, 2> offset{0, 0};
    shape(node, o, where, offset);
    const auto [step, pose] =
        state(child(node, "initialState", where), where + ", <initialState>", !is_static);
    o.first_step = step;
    o.poses.push_back(pose);
    if (!is_static)
      if (pugi::xml_node trajectory = node.child("trajectory")) {
        int k = 0;
        for (pugi::xml_node s : trajectory.children("state")) {
          const std::string w = fmt::format("{}, trajectory state {}", where, k++);
          const auto [t, p] = state(s, w, true);
          if (t != o.first_step + int(o.poses.size()))
            fail(w, fmt::format("time step {} where {} follows", t, o.first_step + o.poses.size()));
          o.poses.push_back(p);
        }
      }
    if (offset[0] != 0 || offset[1] != 0)
      for (Pose& p : o.poses) {
        const std::array<double, 2> c = from_frame({p.x, p.y, p.heading}, offset[0], offset[1]);
        p.x = c[0], p.y = c[1];
      }
    return o;
  }
};

}  // namespace

std::optional<Pose> SceneObstacle::at(int step) const {
  if (is_static) return poses.front();
  const int k = step - first_step;
  if (k < 0 || k >= int(poses.size())) return std::nullopt;
  return poses[std::size_t(k)];
}

int Scene::last_step() const {
  int last = 0;
  for (const SceneObstacle& o : obstacles)
    if (!o.is_static) last = std::max(last, o.first_step + int(o.poses.size()) - 1);
  return last;
}

const SceneObstacle* Scene::obstacle(long id) const {
  for (const SceneObstacle& o : obstacles)
    if (o.id == id) return &o;
  return nullptr;
}

Scene read_commonroad(const std::string& path) {
  if (std::filesystem::is_directory(path))  // pugixml would report an allocation failure
    throw std::runtime_error(fmt::format("{}: is a directory, not a CommonRoad XML file", path));
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(path.c_str());
  if (!parsed)
    throw std::runtime_error(fmt::format("{}: cannot read as XML: {} (at byte {})", path,
                                         parsed.description(), parsed.offset));
  const Reader read{path};
  pugi::xml_node root = doc.child("commonRoad");
  if (!root) read.fail("the document", "its root element is not <commonRoad>");
  const std::string_view version = root.attribute("commonRoadVersion").as_string();
  if (version != "2020a")
    read.fail("<commonRoad>",
              fmt::format("commonRoadVersion is '{}'; this reader knows 2020a", version));

  Scene scene;
  scene.path = path;
  scene.benchmark_id = root.attribute("benchmarkID").as_string();
  const std::string step_text = root.attribute("timeStepSize").as_string();
  try {
    scene.time_step = parse_finite_number(step_text, "");
  } catch (const std::exception&) {
    read.fail("<commonRoad>", fmt::format("timeStepSize '{}' is not a number", step_text));
  }
  if (!(scene.time_step > 0)) read.fail("<commonRoad>", "timeStepSize must be > 0");

  for (pugi::xml_node l : root.children("lanelet")) scene.lanelets.push_back(read.lanelet(l));
  for (pugi::xml_node o : root.children("staticObstacle"))
    scene.obstacles.push_back(read.obstacle(o, true));
  for (pugi::xml_node o : root.children("dynamicObstacle"))
    scene.obstacles.push_back(read.obstacle(o, false));
  std::set<long> ids;  // an id names one obstacle (--ego, the tables)
  for (const SceneObstacle& o : scene.obstacles)
    if (!ids.insert(o.id).second)
      read.fail(fmt::format("obstacle {}", o.id), "two obstacles have this id");
  for (pugi::xml_node p : root.children("planningProblem")) {
    PlanningProblem pp;
    pp.id = read.id(p, "a planning problem");
    const std::string where = fmt::format("planning problem {}", pp.id);
    std::tie(pp.step, pp.initial) =
        read.state(read.child(p, "initialState", where), where + ", <initialState>", true);
    scene.planning_problems.push_back(pp);
  }
  return scene;
}

}  // namespace hjzones
