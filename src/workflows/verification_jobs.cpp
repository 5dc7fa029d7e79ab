#include "hjzones/verification_jobs.hpp"

#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "hjzones/output_file.hpp"
#include "hjzones/progress.hpp"

namespace hjzones {
namespace {

void emit(const std::function<void(const std::string&)>& to, const std::string& line) {
  if (to) to(line);
}

// A report of several lines as the message lines it is made of.
void emit_lines(const std::function<void(const std::string&)>& to, const std::string& report) {
  std::string s = report;
  while (!s.empty() && s.back() == '\n') s.pop_back();
  emit(to, s);
}

// The instruments' progress and stop in one: false once the caller asks to stop.
VerificationProgress progress_of(const VerificationJobEvents& e) {
  return [&e](std::int64_t done, std::int64_t total) {
    if (e.progress) e.progress(done, total);
    return !(e.stop_requested && e.stop_requested->load());
  };
}

// The (name, path) outputs of one job: each writable and not the zone file, no two the same,
// and none in the pictures folder, whose files the pictures are (their names are theirs). On the
// ranks of a distributed job rank 0 alone, which writes them: every rank probing the same
// PATH.tmp at once would find another's probe there.
void check_outputs(const SlabComm* comm,
                   const std::vector<std::pair<std::string, std::string>>& files,
                   const std::string& zone, const std::string& pictures,
                   const std::string& pictures_name) {
  if (!reporting_rank(comm)) return;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path folder =
      pictures.empty() ? fs::path() : fs::weakly_canonical(fs::absolute(pictures, ec), ec);
  for (const auto& [name, path] : files) {
    if (path.empty()) continue;
    check_output_file(path, name, {zone});
    if (!pictures.empty() &&
        fs::weakly_canonical(fs::absolute(path, ec), ec).parent_path() == folder)
      throw std::invalid_argument(
          fmt::format("{} '{}' lies in the {} folder '{}', which the pictures fill; write it "
                      "elsewhere",
                      name, path, pictures_name, pictures));
  }
  check_distinct_outputs(files);
  // Created once the checks passed, so that a failure to create it comes before the first trial.
  if (!pictures.empty()) fs::create_directories(pictures);
}

// On the ranks of a distributed job rank 0 alone reports and writes the files; the others keep
// only the stop request (every rank stops on it).
VerificationJobEvents for_this_rank(const VerificationJobEvents& e, const SlabComm* comm) {
  if (reporting_rank(comm)) return e;
  VerificationJobEvents quiet;
  quiet.stop_requested = e.stop_requested;
  return quiet;
}
// `write` on rank 0, its failure (a full disk) thrown on every rank, so that none goes on alone.
void on_rank_zero(SlabComm* comm, const std::function<void()>& write) {
  check_on_all_ranks(comm, [&] {
    if (reporting_rank(comm)) write();
  });
}

void require_zone(const std::string& zone, const char* job) {
  if (zone.empty())
    throw std::invalid_argument(fmt::format("{}.zone is empty: name a zone file (HDF5)", job));
}

}  // namespace

void VerifyJob::validate() const {
  require_zone(zone, "VerifyJob");
  options.validate();
  if (resume && csv.empty())
    throw std::invalid_argument(
        fmt::format("{} needs {} FILE (the finished trials are read "
                    "from it)",
                    names("resume"), names("csv")));
}

VerifyJobResult run_verify_job(const VerifyJob& job, const VerificationJobEvents& given) {
  job.validate();
  const VerificationJobEvents events = for_this_rank(given, job.comm);
  std::optional<Zone> zone;
  std::vector<Trial> finished;
  check_on_all_ranks(job.comm, [&] {  // what fails on one rank ends them all before the trials
    zone.emplace(job.zone);
    if (job.resume) {
      std::vector<std::string> names;
      for (const Axis& a : zone->axes()) names.push_back(a.name);
      finished = read_trials_csv(job.csv, names);
      emit(events.message,
           fmt::format("resuming: {} trials finished in {}", finished.size(), job.csv));
    }
    check_outputs(job.comm, {{job.names("csv"), job.csv}}, job.zone, job.pictures,
                  job.names("plot"));
  });
  VerifyJobResult out{std::move(*zone), {}};
  out.result = verify_zone(out.zone, job.options, progress_of(events), finished, job.comm);
  emit_lines(events.message, out.result.summary.report());
  if (!job.csv.empty()) {
    on_rank_zero(job.comm, [&] { write_trials_csv(job.csv, out.result); });
    emit(events.message, fmt::format("wrote {} ({} trials)", job.csv, out.result.trials.size()));
  }
  return out;
}

void FalsifyJob::validate() const {
  require_zone(zone, "FalsifyJob");
  options.validate();
}

FalsifyJobResult run_falsify_job(const FalsifyJob& job, const VerificationJobEvents& given) {
  job.validate();
  const VerificationJobEvents events = for_this_rank(given, job.comm);
  std::optional<Zone> zone;
  check_on_all_ranks(job.comm, [&] {
    zone.emplace(job.zone);
    check_outputs(job.comm,
                  {{job.names("csv"), job.csv},
                   {job.names("counterexamples"), job.counterexamples},
                   {job.names("paths"), job.paths}},
                  job.zone, job.pictures, job.names("plot"));
  });
  FalsifyJobResult out{std::move(*zone), {}};
  out.result = falsify_zone(out.zone, job.options, progress_of(events), job.comm);
  emit_lines(events.message, out.result.summary.report());
  on_rank_zero(job.comm, [&] {
    if (!job.csv.empty()) write_searched_csv(job.csv, out.result);
    if (!job.counterexamples.empty()) write_counterexamples_csv(job.counterexamples, out.result);
    if (!job.paths.empty()) write_counterexample_paths_csv(job.paths, out.result);
  });
  for (const std::string* file : {&job.csv, &job.counterexamples, &job.paths})
    if (!file->empty()) emit(events.message, fmt::format("wrote {}", *file));
  return out;
}

void TightnessJob::validate() const {
  require_zone(zone, "TightnessJob");
  options.validate();
}

TightnessResult run_tightness_job(const TightnessJob& job, const VerificationJobEvents& given) {
  job.validate();
  const VerificationJobEvents events = for_this_rank(given, job.comm);
  std::optional<Zone> zone;
  check_on_all_ranks(job.comm, [&] {
    zone.emplace(job.zone);
    check_outputs(job.comm, {{job.names("csv"), job.csv}}, job.zone, "", "");
  });
  TightnessResult out = measure_tightness(*zone, job.options, progress_of(events), job.comm);
  emit_lines(events.message, out.summary.report());
  if (!job.csv.empty()) {
    on_rank_zero(job.comm, [&] { write_tightness_csv(job.csv, out); });
    emit(events.message, fmt::format("wrote {} ({} states)", job.csv, out.states.size()));
  }
  return out;
}

void CalibrationJob::validate() const {
  require_zone(zone, "CalibrationJob");
  if (out.empty())
    throw std::invalid_argument("CalibrationJob.out is empty: name the file to write");
  options.validate();
}

CalibrationJobResult run_calibration_job(const CalibrationJob& job,
                                         const VerificationJobEvents& given) {
  job.validate();
  const VerificationJobEvents events = for_this_rank(given, job.comm);
  ZoneFile zone;
  CalibrationJobResult out;
  // The finished rounds go next to the output, so that an interrupted run continues there.
  out.rounds_path = job.out + ".rounds.csv";
  const std::string identity = calibration_identity(job.zone, job.options);
  CalibrationHooks hooks;
  check_on_all_ranks(job.comm, [&] {  // what fails on one rank ends them all before round 1
    zone = read_zone_file(job.zone);
    if (reporting_rank(job.comm))  // which writes both files (check_outputs says why)
      for (const std::string& p : {job.out, out.rounds_path})
        if (remove_stale_temporary(p))
          emit(events.warning, fmt::format("removed {}.tmp, left by an interrupted write", p));
    check_outputs(job.comm, {{job.names("out"), job.out}, {"calibration rounds", out.rounds_path}},
                  job.zone, "", "");
    if (job.resume && !std::filesystem::exists(out.rounds_path)) {
      // Interrupted in its first round: nothing was kept, and resuming is starting again.
      emit(
          events.message,
          fmt::format("resuming: no round finished before ({} does not exist); starting at round 1",
                      out.rounds_path));
    } else if (job.resume) {
      hooks.finished = read_calibration_rounds(out.rounds_path, identity);
      emit(events.message, fmt::format("resuming: {} rounds finished in {}", hooks.finished.size(),
                                       out.rounds_path));
    }
  });
  hooks.keep_going = [&events] {
    return !(events.stop_requested && events.stop_requested->load());
  };
  std::vector<CalibrationRound> rounds = hooks.finished;
  hooks.round_finished = [&](const CalibrationRound& r) {
    rounds.push_back(r);
    on_rank_zero(job.comm, [&] { write_calibration_rounds(out.rounds_path, identity, rounds); });
    emit(events.message,
         fmt::format("  round {}: margin {}, {:.0f} s: {} false negatives, {} "
                     "counterexamples",
                     rounds.size(), ValueMargin{r.margin, job.options.per_clearance}.describe(),
                     r.seconds, r.fit.false_negatives, r.fit.counterexamples));
  };
  const ZoneDataset d = job.options.dataset;
  emit(events.message,
       fmt::format("{}: calibrating the {}'s value margin (steps of {:.2f} m, at most {} rounds)",
                   job.zone, to_string(d), job.options.step, job.options.max_rounds));
  out.summary = calibrate_zone(zone, job.options, hooks, job.comm);
  emit(events.message, indented(out.summary.report()));
  if (out.summary.interrupted || !out.summary.found) return out;
  const ValueMargin added{out.summary.margin, job.options.per_clearance};
  on_rank_zero(job.comm, [&] {
    write_calibrated_zone_file(job.out, zone, d, added, out.summary.report());
    std::filesystem::remove(out.rounds_path);
  });
  out.written = true;
  out.margin = zone.margin(d) + added;
  const std::string key = d == ZoneDataset::Zone ? "value_margin" : "baseline_value_margin";
  std::string keys = fmt::format("{} = {:.6g}", key, out.margin.uniform);
  if (out.margin.per_clearance != 0)
    keys += fmt::format(" and {}_per_clearance = {:.6g}", key, out.margin.per_clearance);
  emit(events.message,
       fmt::format("  wrote {} ({} value margin {}, in its stored scenario too; the scenario "
                   "key(s) [collision] {} make compute apply it)",
                   job.out, to_string(d), out.margin.describe(), keys));
  return out;
}

}  // namespace hjzones
