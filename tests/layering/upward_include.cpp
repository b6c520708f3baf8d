// SPDX-License-Identifier: Apache-2.0
// Compiled by the Layering.UpwardIncludeDoesNotCompile test with the header
// view of the mesh/ stage: it must not find a header of a stage above it.
#include "distance/surface_index.h"
