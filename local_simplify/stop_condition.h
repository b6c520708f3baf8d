// SPDX-License-Identifier: Apache-2.0
// The stop conditions of SimplifyOptions (simplify.h), the first reached
// stopping the collapse loop: the vertex and face targets, checked before
// each collapse, and max_error, checked against the collapse at the top of
// the queue. A run that ends otherwise had no valid collapse left.
#pragma once

#include <cstddef>
#include <limits>

#include "local_simplify/simplify.h"

namespace meshsimp {

struct StopCondition {
  std::size_t target_vertices = 0;  // as written (twin groups once); 0 = unset
  std::size_t target_faces = 0;     // 0 = unset
  double max_error = std::numeric_limits<double>::infinity();

  // From the options, for an input of `vertices` (as written): the vertex
  // target is the larger of target_vertices and target_ratio's.
  StopCondition(const SimplifyOptions& options, std::size_t vertices);

  // The target reached with `vertices` (as written) and `faces` left, or
  // StopReason::not_run while none is.
  StopReason reached(std::size_t vertices, std::size_t faces) const;
  bool has_max_error() const { return max_error < std::numeric_limits<double>::infinity(); }
  // The schedule's vertex count for a target (simplify.h, qem_until): the
  // vertex target, or half the face target (a closed mesh has about twice
  // as many faces as vertices), whichever is larger.
  std::size_t vertex_equivalent() const;
};

// Why a run ended whose loop stopped for `reason` with `refused_by_bound`
// live edges refused by the deviation bound: an empty queue with such edges
// is the bound's stop (no collapse left under it).
inline StopReason final_reason(StopReason reason, std::size_t refused_by_bound) {
  return reason == StopReason::no_valid_collapse && refused_by_bound > 0 ? StopReason::max_deviation : reason;
}

}  // namespace meshsimp
