// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/collapse_cost.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "local_simplify/attribute_cost.h"
#include "local_simplify/qem_cost.h"
#include "local_simplify/surface_cost.h"

namespace meshsimp {

// Without the reverse term nothing sees a face bridging a gap whose corners
// and edge midpoints all lie on the surface (fandisk at 10%: amqe's Hausdorff
// 1.38% of the diagonal at level 1, 0.036% at level 2, qem's 0.045%): amqe
// samples face interiors from the start.
constexpr int kOneSidedMinLevel = 2;

namespace {

std::unique_ptr<CollapseCost> make_geometric_cost(Metric metric, const CostInputs& inputs) {
  const int min_level = inputs.options.min_subdivision;
  switch (metric) {
    case Metric::qem:
      return std::make_unique<QemCost>(inputs);
    case Metric::amqe:
      return std::make_unique<AmqeCost>(inputs, std::max(min_level, kOneSidedMinLevel));
    case Metric::smqe:
      return std::make_unique<SmqeCost>(inputs, min_level);
  }
  return nullptr;
}

}  // namespace

std::unique_ptr<CollapseCost> make_collapse_cost(Metric metric, const CostInputs& inputs) {
  std::unique_ptr<CollapseCost> cost = make_geometric_cost(metric, inputs);
  if (inputs.options.attribute_weights.empty()) return cost;
  if (!inputs.attribute_quadrics)
    inputs.attribute_quadrics = std::make_shared<AttributeQuadrics>(inputs.mesh, inputs.options);
  return with_attribute_cost(std::move(cost), inputs.mesh, *inputs.attribute_quadrics);
}

double rms_of(double sum, double area) {
  sum = std::max(0.0, sum);
  // An all-degenerate mesh has no area: its error is 0 if nothing moved off it.
  if (!(area > 0)) return sum > 0 ? std::numeric_limits<double>::infinity() : 0.0;
  return std::sqrt(sum / area);
}

}  // namespace meshsimp
