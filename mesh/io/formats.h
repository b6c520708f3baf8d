// SPDX-License-Identifier: Apache-2.0
// One checker and one writer per format (mesh/io/ply.cpp, off.cpp, obj.cpp,
// stl.cpp). A checker is the structural pass over the whole file's bytes
// (see mesh/io/mesh_io.cpp): it throws InputError for what cannot be read
// correctly and hands back what it decoded.
#pragma once

#include <string>
#include <vector>

#include "mesh/io/mesh_io.h"
#include "mesh/io/ply_decoder.h"
#include "mesh/io/scan.h"
#include "mesh/io/writer.h"

namespace meshsimp::io {

// PLY reads the file itself (mesh/io/ply_decoder.h), front to back.
// with_attributes: the vertex element's other scalar properties into
// Precheck::attributes, what is not carried named in its `dropped`.
Precheck check_ply(const std::string& path, bool with_attributes = false);
// The attributes check_ply(path, true) would carry and drop, without their
// values: from the header alone.
MeshAttributes ply_attribute_names(const std::string& path);
// The face element holds per-corner texture coordinates the reader carries
// (a `texcoord` list, the vertices without their own).
bool ply_has_corner_texcoords(const std::string& path);
// The vertex scalars of `header` check_ply carries (their property index in
// `carried`) and what it drops, named in a->dropped; with `corner_texcoord`,
// whether the face element's `texcoord` list is carried too (without it,
// the list is dropped).
void describe_attributes(const ply::Header& header, MeshAttributes* a, std::vector<int>* carried,
                         bool* corner_texcoord = nullptr);
Precheck check_off(const std::string& path, const std::string& bytes, bool with_attributes = false);
Precheck check_obj(const std::string& path, const std::string& bytes);
Precheck check_stl(const std::string& path, const std::string& bytes);

void write_ply(Sink& out, const TriMesh& mesh, const LiveMesh& live, const WriteOptions& opt);
void write_obj(Sink& out, const TriMesh& mesh, const LiveMesh& live, const MeshAttributes* attributes);
void write_off(Sink& out, const TriMesh& mesh, const LiveMesh& live, const MeshAttributes* attributes);
void write_stl(Sink& out, const TriMesh& mesh, const LiveMesh& live, bool binary);

}  // namespace meshsimp::io
