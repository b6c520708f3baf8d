// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/stop_condition.h"

#include <algorithm>
#include <cmath>

namespace meshsimp {

// Euler's formula for a closed triangle mesh: F = 2V - 4 + 4g, about 2V.
constexpr std::size_t kFacesPerVertex = 2;

StopCondition::StopCondition(const SimplifyOptions& options, std::size_t vertices)
    : target_vertices(options.target_vertices), target_faces(options.target_faces), max_error(options.max_error) {
  if (options.target_ratio > 0)
    target_vertices = std::max(
        target_vertices, static_cast<std::size_t>(std::llround(options.target_ratio * static_cast<double>(vertices))));
}

StopReason StopCondition::reached(std::size_t vertices, std::size_t faces) const {
  if (target_vertices > 0 && vertices <= target_vertices) return StopReason::target_vertices;
  if (target_faces > 0 && faces <= target_faces) return StopReason::target_faces;
  return StopReason::not_run;
}

std::size_t StopCondition::vertex_equivalent() const {
  return std::max(target_vertices, target_faces / kFacesPerVertex);
}

}  // namespace meshsimp
