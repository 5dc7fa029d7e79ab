// CSV files of the verification results (verification.hpp).
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include "hjzones/verification.hpp"

namespace hjzones {
namespace {

// Writes `fill(file)` to path.tmp, then renames it onto path.
template <class Fill>
void write_atomically(const std::string& path, Fill fill) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw std::runtime_error(fmt::format("{}: cannot open for writing", tmp));
  try {
    fill(f);
  } catch (...) {
    std::fclose(f);
    std::remove(tmp.c_str());
    throw;
  }
  const bool ok = std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error(fmt::format("{}: write failed", tmp));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(fmt::format("{}: cannot rename from {}: {}", path, tmp, ec.message()));
  }
}

std::string state_header(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += n + ",";
  return s;
}
std::string state_row(const std::vector<double>& z) {
  std::string s;
  for (double v : z) s += fmt::format("{:.6g},", v);
  return s;
}

}  // namespace

void write_trials_csv(const std::string& path, const VerifyResult& r) {
  write_atomically(path, [&](std::FILE* f) {
    fmt::print(f,
               "trial,{}zone_value,predicted,observed,class,profile,{},run_value,"
               "closest_distance,closest_time,completing_runs\n",
               state_header(r.axis_names), r.profile_name);
    for (const Trial& t : r.trials) {
      const double profile = t.profile >= 0 ? r.profiles[std::size_t(t.profile)] : 0.0;
      fmt::print(f, "{},{}{:.6g},{},{},{},{},{:.6g},{:.6g},{:.6g},{:.4g},{}\n", t.index,
                 state_row(t.state), t.zone_value, int(t.predicted()), int(t.observed),
                 to_string(t.classify()), t.profile, profile, t.value, t.closest_distance,
                 t.closest_time, t.completing_runs);
    }
  });
}

void write_searched_csv(const std::string& path, const FalsifyResult& r) {
  write_atomically(path, [&](std::FILE* f) {
    fmt::print(f, "state,{}zone_value,near_boundary,best_value,counterexample,evaluations\n",
               state_header(r.axis_names));
    for (const SearchedState& s : r.searched) {
      fmt::print(f, "{},{}{:.6g},{},{:.6g},{},{}\n", s.index, state_row(s.state), s.zone_value,
                 int(s.near_boundary), s.best_value, int(s.counterexample), s.evaluations);
    }
  });
}

void write_counterexamples_csv(const std::string& path, const FalsifyResult& r) {
  const std::size_t pieces = r.counterexamples.empty() ? 0 : r.counterexamples[0].inputs.size();
  write_atomically(path, [&](std::FILE* f) {
    std::string inputs;
    for (std::size_t p = 0; p < pieces; ++p)
      inputs += fmt::format(",a_E_{0},delta_E_{0},a_C_{0},delta_C_{0}", p + 1);
    fmt::print(f,
               "state,{}zone_value,value,baseline_value,hit_time,contact_time,closest_distance,"
               "closest_time,piece_seconds{}\n",
               state_header(r.axis_names), inputs);
    for (const Counterexample& c : r.counterexamples) {
      fmt::print(f, "{},{}{:.6g},{:.6g},{:.6g},{:.4g},{:.4g},{:.6g},{:.4g},{:.6g}", c.index,
                 state_row(c.state), c.zone_value, c.value.value, c.value.baseline,
                 c.value.hit_time, c.value.contact_time, c.value.closest_distance,
                 c.value.closest_time, c.piece_seconds);
      for (const auto& in : c.inputs)
        fmt::print(f, ",{:.6g},{:.6g},{:.6g},{:.6g}", in[0], in[1], in[2], in[3]);
      fmt::print(f, "\n");
    }
  });
}

void write_counterexample_paths_csv(const std::string& path, const FalsifyResult& r) {
  write_atomically(path, [&](std::FILE* f) {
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
