// SPDX-License-Identifier: Apache-2.0
#include "local_simplify/vertex_kind.h"

namespace meshsimp {

namespace {
// Rows: from; columns: to (the table in vertex_kind.h).
constexpr bool kCanCollapse[kVertexKinds][kVertexKinds] = {
    {true, true, true, true, true},         // manifold
    {true, true, false, true, true},        // border
    {false, false, true, false, true},      // seam
    {true, true, false, true, false},       // twin
    {false, false, false, false, false},    // locked
};
}  // namespace

bool can_collapse(VertexKind from, VertexKind to) {
  return kCanCollapse[static_cast<int>(from)][static_cast<int>(to)];
}

const char* vertex_kind_name(VertexKind kind) {
  switch (kind) {
    case VertexKind::manifold:
      return "manifold";
    case VertexKind::border:
      return "border";
    case VertexKind::seam:
      return "seam";
    case VertexKind::twin:
      return "twin";
    case VertexKind::locked:
      return "locked";
  }
  return "?";
}

}  // namespace meshsimp
