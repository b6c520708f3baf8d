// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/preset.h"

#include "local_simplify/simplify.h"
#include "mesh/errors.h"

namespace meshsimp {

SimplifyPreset simplify_preset(const std::string& name) {
  // Chosen by benchmark (docs/RESULTS-engine.md): qem down to three times the
  // target, the accurate metric after, then up to eight fitting solves in
  // three rounds of flips. Horse, bunny, fandisk, kitten at 2% and 1%,
  // two-sided RMS against CGAL Lindstrom-Turk's, median: 0.82x at qem_until 2
  // fit 4, 0.81x at 3 and 4; each fitting solve costs about as much as
  // measuring. The fit's quartic term: SimplifyOptions::fit_quartic.
  if (name == "accurate") return {3, 8, 3, SimplifyOptions{}.fit_quartic};
  // The accurate metric for the last collapses only, one round of flips and
  // fitting. engine_bench at e5afd35 (18 summary cells): two-sided RMS
  // against CGAL Lindstrom-Turk's median 0.81x, worst 0.90x, in 1.7x its time
  // (median; worst 3.2x). No quartic term: three solves do not converge with it
  // (19 cells: RMS / CGAL LT median 0.80 -> 0.86).
  if (name == "fast") return {1.3, 3, 1, 0};
  throw OptionError("unknown preset '" + name + "' (accurate or fast)");
}

}  // namespace meshsimp
