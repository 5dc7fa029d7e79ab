#include "hjzones/adversary.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

namespace hjzones {

void ContenderMpcOptions::validate() const {
  auto fail = [](const char* field, const std::string& why) {
    throw std::invalid_argument(fmt::format("ContenderMpcOptions.{} {}", field, why));
  };
  if (!(period > 0 && std::isfinite(period)))
    fail("period", fmt::format("must be > 0, got {}", period));
  if (!(preview >= period && std::isfinite(preview)))
    fail("preview", fmt::format("must be >= period ({}), got {}", period, preview));
  if (pieces < 1 || pieces > 16) fail("pieces", fmt::format("must be in 1..16, got {}", pieces));
  if (!(prediction_step > 0 && prediction_step <= period))
    fail("prediction_step",
         fmt::format("must be in (0, period = {}], got {}", period, prediction_step));
  if (first_evaluations < 10)
    fail("first_evaluations", fmt::format("must be >= 10, got {}", first_evaluations));
  if (evaluations < 10) fail("evaluations", fmt::format("must be >= 10, got {}", evaluations));
  if (!(close_enough >= 0 && std::isfinite(close_enough)))
    fail("close_enough", fmt::format("must be >= 0, got {}", close_enough));
}

// A plan's variables are in [-1, 1]: accel_from_unit of the first of each piece, the steering
// u steer_max of the second.
struct ContenderMpc::Impl {
  systems::VehicleLimits limits;
  ContenderMpcOptions options;
  std::vector<double> last;  // the last plan, 2 pieces values; empty: none yet
  // The prediction's problem.
  Pose ego{}, contender{};
  int samples = 0;
  double step = 0;

  // Smallest centre distance over the preview of the plan x.
  double cost(const double* x) const {
    const int P = options.pieces;
    Pose c = contender;
    double best = std::hypot(c.x - ego.x, c.y - ego.y);
    const double ce = std::cos(ego.heading), se = std::sin(ego.heading);
    const double piece = double(samples) / P;
    double rates[16];
    for (int p = 0; p < P; ++p)
      rates[p] = std::tan(x[2 * p + 1] * limits.steer_max) / limits.wheelbase;
    for (int k = 0; k < samples; ++k) {
      const int p = std::min(P - 1, int(k / piece));
      const systems::VehicleInputs<double> u =
          admissible_inputs(limits, c.speed, {accel_from_unit(limits, x[2 * p]), 0.0}, step);
      const double rate = rates[p];
      // Midpoint rule.
      const double vm = c.speed + 0.5 * step * u.accel;
      const double hm = c.heading + 0.5 * step * c.speed * rate;
      c.x += step * vm * std::cos(hm);
      c.y += step * vm * std::sin(hm);
      c.heading += step * vm * rate;
      c.speed += step * u.accel;
      const double t = (k + 1) * step;
      best = std::min(
          best, std::hypot(c.x - (ego.x + t * ego.speed * ce), c.y - (ego.y + t * ego.speed * se)));
    }
    return best;
  }
};

ContenderMpc::ContenderMpc(const systems::VehicleLimits& contender,
                           const ContenderMpcOptions& options)
    : impl_(std::make_unique<Impl>()) {
  contender.validate("ContenderMpc contender");
  options.validate();
  impl_->limits = contender;
  impl_->options = options;
}
ContenderMpc::~ContenderMpc() = default;
ContenderMpc::ContenderMpc(ContenderMpc&&) noexcept = default;
ContenderMpc& ContenderMpc::operator=(ContenderMpc&&) noexcept = default;

systems::VehicleInputs<double> ContenderMpc::plan(const Pose& ego, const Pose& contender,
                                                  double time_left) {
  Impl& m = *impl_;
  if (!(time_left > 0)) throw std::invalid_argument("ContenderMpc::plan: time_left must be > 0");
  const int n = 2 * m.options.pieces;
  m.ego = ego;
  m.contender = contender;
  const double preview = std::min(m.options.preview, time_left);
  m.samples = std::max(1, int(std::ceil(preview / m.options.prediction_step - 1e-9)));
  m.step = preview / m.samples;

  // The start: the best of the last plan and the constant plans.
  std::vector<double> x(n), best_x;
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](const std::vector<double>& c) {
    const double f = m.cost(c.data());
    if (f < best) best = f, best_x = c;
  };
  if (!m.last.empty()) consider(m.last);
  for (double a : {1.0, 0.0, -1.0})
    for (double d : {0.0, 1.0, -1.0}) {
      for (int p = 0; p < m.options.pieces; ++p) x[2 * p] = a, x[2 * p + 1] = d;
      consider(x);
    }

  nlopt::opt opt(nlopt::LN_BOBYQA, unsigned(n));
  opt.set_lower_bounds(std::vector<double>(n, -1.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_min_objective([](unsigned, const double* v, double*,
                           void* data) { return static_cast<const Impl*>(data)->cost(v); },
                        &m);
  opt.set_maxeval(m.last.empty() ? m.options.first_evaluations : m.options.evaluations);
  opt.set_stopval(m.options.close_enough);
  opt.set_xtol_abs(1e-3);
  opt.set_initial_step(0.25);
  x = best_x;
  double f = best;
  if (best > m.options.close_enough) try {
      opt.optimize(x, f);
    } catch (const nlopt::roundoff_limited&) {
      // the best point so far is kept in x
    }
  if (!(f <= best)) x = best_x, f = best;
  m.last = x;
  return {accel_from_unit(m.limits, x[0]), x[1] * m.limits.steer_max};
}

}  // namespace hjzones
