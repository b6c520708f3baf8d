// SPDX-License-Identifier: Apache-2.0
// The option sets of `meshsimp simplify --preset`, in one place for the
// command, the C++ API (Options::preset) and the Python module.
#pragma once

#include <string>

namespace meshsimp {

// The schedule and fitting pass a preset chooses (SimplifyOptions'
// qem_until, fit_iterations, flip_rounds, fit_quartic); options given
// explicitly override them.
struct SimplifyPreset {
  double qem_until;
  int fit_iterations;
  int flip_rounds;
  double fit_quartic;
};

// "accurate" (the defaults) or "fast"; OptionError naming the presets
// otherwise.
SimplifyPreset simplify_preset(const std::string& name);

}  // namespace meshsimp
