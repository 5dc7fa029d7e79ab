// The adversarial contender of the paper's completeness protocol: a model-predictive controller
// that predicts the ego at constant velocity and, every period, chooses its own acceleration
// and steering over a preview horizon to come as close to the ego as it can; it applies the
// first input and plans again (warm-started from its last plan).
//
// The plan: `pieces` piecewise-constant inputs (a, delta) over the preview, each within the
// contender's limits, the speed saturated at its bounds. Its cost is the smallest centre
// distance between the predicted contender (a kinematic bicycle, midpoint rule at
// prediction_step) and the predicted ego over the preview: minimised, a cost below the
// collision radius is a predicted collision. The inner problem is solved by NLopt's BOBYQA
// (bound-constrained, derivative-free: the cost is a minimum over samples, not smooth), started
// from the best of the previous plan and the nine constant plans (a, delta) in {min, 0, max}^2.
#pragma once

#include <memory>

#include "hjzones/systems/vehicle.hpp"
#include "hjzones/world.hpp"

namespace hjzones {

struct ContenderMpcOptions {
  double period = 0.1;           // s between plans (> 0)
  double preview = 2.0;          // s of prediction (>= period)
  int pieces = 4;                // constant-input pieces of the preview (1..16)
  double prediction_step = 0.1;  // s of the prediction's integration (> 0, <= period)
  int first_evaluations = 200;   // cost evaluations of the first plan (>= 10)
  int evaluations = 50;          // of each later, warm-started plan (>= 10)
  double close_enough = 0.25;    // m: a plan predicted to pass this close is not refined
                                 // further (>= 0)

  // Throws std::invalid_argument naming the field and the violated constraint.
  void validate() const;
};

class ContenderMpc {
 public:
  ContenderMpc(const systems::VehicleLimits& contender, const ContenderMpcOptions& options);
  ~ContenderMpc();
  ContenderMpc(ContenderMpc&&) noexcept;
  ContenderMpc& operator=(ContenderMpc&&) noexcept;

  // The contender's inputs for the next period, from both vehicles' world poses; the preview is
  // cut at `time_left` seconds (the rest of the horizon, > 0). Within the input bounds; the
  // caller's simulation saturates the speed (admissible_inputs).
  systems::VehicleInputs<double> plan(const Pose& ego, const Pose& contender, double time_left);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hjzones
