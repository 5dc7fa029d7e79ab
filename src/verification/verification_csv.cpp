// CSV files of the verification results (verification.hpp, tightness.hpp).
#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "hjzones/tightness.hpp"
#include "hjzones/verification.hpp"
#include "io/text_file.hpp"

namespace hjzones {
namespace {

std::string state_header(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += n + ",";
  return s;
}
std::string state_row(const std::vector<double>& z) {
  std::string s;
  for (double v : z) s += fmt::format("{},", v);
  return s;
}

}  // namespace

// The free ego's runs (VerifyResult::steerings) add a column `steering` after the profile's
// value, its choice's index; other files are as they were.
constexpr std::string_view steering_column = "steering";

void write_trials_csv(const std::string& path, const VerifyResult& r) {
  const bool steered = !r.steerings.empty();
  detail::write_text_atomically(path, [&](std::FILE* f) {
    fmt::print(f,
               "trial,{}zone_value,predicted,observed,class,profile,{},{}run_value,"
               "closest_distance,closest_time,completing_runs,at_box_face,leaving_axis\n",
               state_header(r.axis_names), r.profile_name,
               steered ? fmt::format("{},", steering_column) : "");
    for (const Trial& t : r.trials) {
      const double profile = t.profile >= 0 ? r.profiles[std::size_t(t.profile)] : 0.0;
      fmt::print(f, "{},{}{},{},{},{},{},{},{}{},{},{},{},{},{}\n", t.index, state_row(t.state),
                 t.zone_value, int(t.predicted()), int(t.observed), to_string(t.classify()),
                 t.profile, profile, steered ? fmt::format("{},", t.steering) : "", t.value,
                 t.closest_distance, t.closest_time, t.completing_runs, int(t.at_box_face),
                 t.leaves_box() ? r.axis_names[std::size_t(t.leaving_axis)] : "");
    }
  });
}

std::vector<Trial> read_trials_csv(const std::string& path,
                                   const std::vector<std::string>& axis_names) {
  detail::TextLines in(path);
  const std::size_t n = axis_names.size();
  std::string line;
  in.next(line);
  std::vector<std::string> head = detail::split_csv_line(line);
  const std::size_t steered = head.size() == n + 14 && head[n + 7] == steering_column;
  const std::size_t columns = n + 13 + steered;
  if (head.size() != columns || head[0] != "trial" ||
      !std::equal(axis_names.begin(), axis_names.end(), head.begin() + 1))
    throw std::runtime_error(
        fmt::format("{}:1: not a trials file of this zone (its columns differ)", path));
  std::vector<Trial> out;
  while (in.next(line)) {
    const int row = in.row();
    const std::vector<std::string> f = detail::split_csv_line(line);
    auto number = [&](std::size_t k) { return detail::csv_number(path, row, head[k], f[k]); };
    if (f.size() != columns)
      throw std::runtime_error(fmt::format("{}:{}: {} columns, expected {} (a truncated file?)",
                                           path, row, f.size(), columns));
    Trial t;
    t.index = std::int64_t(number(0));
    for (std::size_t k = 0; k < n; ++k) t.state.push_back(number(1 + k));
    t.zone_value = number(n + 1);
    t.observed = number(n + 3) != 0;
    t.profile = int(number(n + 5));
    if (steered) t.steering = int(number(n + 7));
    const std::size_t m = n + steered;  // the columns after it
    t.value = number(m + 7);
    t.closest_distance = number(m + 8);
    t.closest_time = number(m + 9);
    t.completing_runs = int(number(m + 10));
    t.at_box_face = number(m + 11) != 0;
    if (const std::string& axis = f[m + 12]; !axis.empty()) {
      const auto k = std::find(axis_names.begin(), axis_names.end(), axis);
      if (k == axis_names.end())
        throw std::runtime_error(
            fmt::format("{}:{}: column 'leaving_axis': not an axis: '{}'", path, row, axis));
      t.leaving_axis = int(k - axis_names.begin());
    }
    out.push_back(std::move(t));
  }
  return out;
}

void write_searched_csv(const std::string& path, const FalsifyResult& r) {
  detail::write_text_atomically(path, [&](std::FILE* f) {
    fmt::print(f,
               "state,{}zone_value,near_boundary,at_box_face,best_value,counterexample,"
               "evaluations\n",
               state_header(r.axis_names));
    for (const SearchedState& s : r.searched) {
      fmt::print(f, "{},{}{:.6g},{},{},{:.6g},{},{}\n", s.index, state_row(s.state), s.zone_value,
                 int(s.near_boundary), int(s.at_box_face), s.best_value, int(s.counterexample),
                 s.evaluations);
    }
  });
}

void write_tightness_csv(const std::string& path, const TightnessResult& r) {
  detail::write_text_atomically(path, [&](std::FILE* f) {
    fmt::print(f, "state,{}zone_value,raw_value,witnessed,best_value,leaving_axis,evaluations\n",
               state_header(r.axis_names));
    for (const TightnessState& s : r.states)
      fmt::print(f, "{},{}{:.6g},{:.6g},{},{:.6g},{},{}\n", s.index, state_row(s.state),
                 s.zone_value, s.raw_value, int(s.witnessed), s.best_value,
                 s.leaving_axis >= 0 ? r.axis_names[std::size_t(s.leaving_axis)] : "",
                 s.evaluations);
  });
}

void write_counterexamples_csv(const std::string& path, const FalsifyResult& r) {
  const std::size_t pieces = r.counterexamples.empty() ? 0 : r.counterexamples[0].inputs.size();
  detail::write_text_atomically(path, [&](std::FILE* f) {
    std::string inputs;
    for (std::size_t p = 0; p < pieces; ++p)
      inputs += fmt::format(",a_E_{0},delta_E_{0},a_C_{0},delta_C_{0}", p + 1);
    fmt::print(f,
               "state,{}zone_value,value,baseline_value,hit_time,contact_time,closest_distance,"
               "closest_time,leaves_box,leaving_axis,piece_seconds{}\n",
               state_header(r.axis_names), inputs);
    for (const Counterexample& c : r.counterexamples) {
      fmt::print(f, "{},{}{:.6g},{:.6g},{:.6g},{:.4g},{:.4g},{:.6g},{:.4g},{},{},{:.6g}", c.index,
                 state_row(c.state), c.zone_value, c.value.value, c.value.baseline,
                 c.value.hit_time, c.value.contact_time, c.value.closest_distance,
                 c.value.closest_time, int(c.leaves_box()),
                 c.leaves_box() ? r.axis_names[std::size_t(c.leaving_axis)] : "", c.piece_seconds);
      for (const auto& in : c.inputs)
        fmt::print(f, ",{:.6g},{:.6g},{:.6g},{:.6g}", in[0], in[1], in[2], in[3]);
      fmt::print(f, "\n");
    }
  });
}

void write_counterexample_paths_csv(const std::string& path, const FalsifyResult& r) {
  detail::write_text_atomically(path, [&](std::FILE* f) {
    fmt::print(f,
               "state,t,ego_x,ego_y,ego_heading,ego_speed,contender_x,contender_y,"
               "contender_heading,contender_speed\n");
    for (const Counterexample& c : r.counterexamples)
      for (std::size_t k = 0; k < c.run.ego.size(); ++k) {
        const Pose &e = c.run.ego[k], &o = c.run.contender[k];
        fmt::print(f, "{},{:.4f},{:.4f},{:.4f},{:.5f},{:.4f},{:.4f},{:.4f},{:.5f},{:.4f}\n",
                   c.index, double(k) * c.run.step, e.x, e.y, e.heading, e.speed, o.x, o.y,
                   o.heading, o.speed);
      }
  });
}

}  // namespace hjzones
