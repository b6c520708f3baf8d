// SPDX-License-Identifier: Apache-2.0
// Typed exceptions at the library edge. Each message names the file (when
// there is one) and says what is wrong, so the CLI can print it as is.
#pragma once

#include <stdexcept>
#include <string>

namespace meshsimp {

// The input cannot be used: unreadable, malformed, empty, non-finite, ...
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An output could not be written (permission, disk full, bad extension).
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A request that makes no sense for the given mesh (target above the input
// size, frozen mask of the wrong length, ...).
struct OptionError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

}  // namespace meshsimp
