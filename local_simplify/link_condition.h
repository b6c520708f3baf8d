// SPDX-License-Identifier: Apache-2.0
// The link condition of an edge collapse (Dey et al.) and the degeneracies it
// misses, checked without touching the mesh so it can run on many threads
// (OpenMesh's own is_collapse_ok tags vertices and is not thread-safe; the
// engine asks it too, once, before committing).
#pragma once

#include "local_simplify/simplify.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

// Whether h (from -> to) may collapse as far as the topology goes.
bool link_condition_ok(const TriMesh& mesh, TriMesh::HalfedgeHandle h);

// Why link_condition_ok refuses h: Refusal::hole_of_three when h borders a
// hole of three edges (the collapse would close it, which the engine never
// does: a mesh with H such holes keeps at least 3H vertices), else
// Refusal::link_condition.
Refusal link_refusal(const TriMesh& mesh, TriMesh::HalfedgeHandle h);

}  // namespace meshsimp
