// SPDX-License-Identifier: Apache-2.0
// glTF 2.0 output (mesh/io/gltf.cpp).
#pragma once

#include <string>

#include "mesh/attributes.h"
#include "mesh/io/writer.h"

namespace meshsimp::io {

// .glb when `binary`, else .gltf with its buffer in a .bin of the same stem.
// Each file is written through a temporary one. Throws OutputError.
void write_gltf(const std::string& path, const TriMesh& mesh, const LiveMesh& live, const MeshAttributes* attributes,
                bool binary);

}  // namespace meshsimp::io
