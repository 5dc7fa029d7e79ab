// The frames file as JSON Lines, on nlohmann::json: one object per line, each field looked up by
// name and type-checked, so that an error names the line and the field.
#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "hjzones/perception.hpp"
#include "hjzones/resources.hpp"
#include "io/text_file.hpp"

namespace hjzones {
namespace {

using json = nlohmann::ordered_json;  // fields in the order written

constexpr const char* format_name = "hjzones-frames";
constexpr int format_version = 1;

json pose_json(const Pose& p) {
  return {{"x", p.x}, {"y", p.y}, {"heading", p.heading}, {"speed", p.speed}};
}

struct LineReader {
  const std::string& path;
  int line;

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw std::runtime_error(fmt::format("{}:{}: {}: {}", path, line, field, what));
  }
  const json& member(const json& object, const char* key, const std::string& where) const {
    const std::string field = where.empty() ? key : where + "." + key;
    if (!object.is_object()) fail(where, "must be a JSON object");
    const auto it = object.find(key);
    if (it == object.end()) fail(field, "is missing");
    return *it;
  }
  double number(const json& object, const char* key, const std::string& where) const {
    const json& v = member(object, key, where);
    if (!v.is_number()) fail(where.empty() ? key : where + "." + key, "must be a number");
    return v.get<double>();  // JSON has no infinity or NaN
  }
  Pose pose(const json& object, const std::string& where) const {
    return {number(object, "x", where), number(object, "y", where),
            number(object, "heading", where), number(object, "speed", where)};
  }
  std::vector<PerceivedObject> objects(const json& frame, const char* key, bool with_id) const {
    const json& list = member(frame, key, "");
    if (!list.is_array()) fail(key, "must be an array");
    std::vector<PerceivedObject> out;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string where = fmt::format("{}[{}]", key, i);
      PerceivedObject o;
      o.id = with_id ? long(number(list[i], "id", where)) : long(i);
      o.pose = pose(list[i], where);
      out.push_back(o);
    }
    return out;
  }
};

}  // namespace

void write_frames(const std::string& path, const FramesFile& file) {
  detail::write_text_atomically(path, [&](std::FILE* f) {
    const json header = {{"format", format_name},
                         {"version", format_version},
                         {"source", file.source},
                         {"detector", file.detector}};
    fmt::print(f, "{}\n", header.dump());
    for (const PerceptionFrame& fr : file.frames) {
      json j = {{"step", fr.step}, {"time", fr.time}, {"ego", pose_json(fr.ego)}};
      if (fr.lane)
        j["lane"] = {{"x", fr.lane->x}, {"y", fr.lane->y}, {"heading", fr.lane->heading}};
      json objects = json::array(), detections = json::array();
      for (const PerceivedObject& o : fr.objects) {
        json p = pose_json(o.pose);
        p["id"] = o.id;
        objects.push_back(p);
      }
      for (const PerceivedObject& d : fr.detections) detections.push_back(pose_json(d.pose));
      j["objects"] = objects;
      j["detections"] = detections;
      fmt::print(f, "{}\n", j.dump());
    }
  });
}

FramesFile read_frames(const std::string& path) {
  detail::TextLines in(path);
  FramesFile file;
  std::string text;
  LineReader r{path, 0};
  double bytes = 0;  // read so far: the frames take about as much memory as their text
  while (in.next(text)) {
    r.line = in.row();
    bytes += double(text.size());
    if (r.line % 4096 == 0)
      check_fits_in_memory(2 * bytes, fmt::format("{}: {} frames", path, r.line));
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    json j;
    try {
      j = json::parse(text);
    } catch (const json::exception& e) {  // a syntax error, or a number beyond a double
      throw std::runtime_error(fmt::format("{}:{}: not JSON: {}", path, r.line, e.what()));
    }
    if (r.line == 1) {
      const json& format = r.member(j, "format", "");
      if (format != format_name)
        r.fail("format", fmt::format("is {}, not \"{}\"", format.dump(), format_name));
      if (r.member(j, "version", "") != format_version)
        r.fail("version", fmt::format("this reader knows version {}", format_version));
      const json& source = r.member(j, "source", "");
      const json& detector = r.member(j, "detector", "");
      if (!source.is_string()) r.fail("source", "must be a string");
      if (!detector.is_string()) r.fail("detector", "must be a string");
      file.source = source.get<std::string>();
      file.detector = detector.get<std::string>();
      continue;
    }
    PerceptionFrame fr;
    const double step = r.number(j, "step", "");
    if (step != std::floor(step) || step < 0 || step > 1e9)
      r.fail("step", "must be an integer >= 0");
    fr.step = int(step);
    fr.time = r.number(j, "time", "");
    fr.ego = r.pose(r.member(j, "ego", ""), "ego");
    if (j.contains("lane")) {
      const json& lane = j["lane"];
      fr.lane = Frame{r.number(lane, "x", "lane"), r.number(lane, "y", "lane"),
                      r.number(lane, "heading", "lane")};
    }
    fr.objects = r.objects(j, "objects", true);
    fr.detections = r.objects(j, "detections", false);
    file.frames.push_back(std::move(fr));
  }
  if (r.line == 0)
    throw std::runtime_error(
        fmt::format("{}: empty; a frames file starts with its header line", path));
  return file;
}

}  // namespace hjzones
