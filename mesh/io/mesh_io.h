// SPDX-License-Identifier: Apache-2.0
// Reading and writing meshes. Formats by extension: .ply (ASCII or binary,
// also .ply.gz), .obj, .off, .stl (ASCII or binary), gzip for any of them.
//
// Reading is strict: every problem either is repaired in a documented way and
// counted in ReadReport, or throws InputError naming the file and the problem.
// Writing goes to a temporary file beside the target and is renamed into place,
// so an existing file is never left half-written.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mesh/attributes.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

// What the reader repaired. All zero for a clean file.
struct ReadReport {
  std::size_t polygons_triangulated = 0;     // faces with more than 3 corners, fan-split
  std::size_t degenerate_faces_dropped = 0;  // repeated corner index (zero-area by index)
  std::size_t duplicate_faces_dropped = 0;   // same corner set as an earlier face
  std::size_t faces_reoriented = 0;          // flipped to agree with their neighbours (see read_mesh)
  std::size_t nonmanifold_faces_split = 0;   // faces OpenMesh could only add with copied vertices
  std::size_t unreferenced_vertices_removed = 0;
  std::size_t vertices_welded = 0;  // merged into an earlier vertex at the same position (ReadOptions)
  // PLY, OFF: bytes after the records the header declares (from the first
  // that is not white space), ignored: more records than the counts say, or
  // garbage. Not a repair: the CLI warns (the counts may be wrong).
  std::uint64_t trailing_bytes_ignored = 0;
};

// Welding: vertices used by faces that lie within weld_tolerance of an
// earlier one (file order) become that vertex, before duplicate faces are
// dropped and faces linked. 0 = the same position exactly (the default:
// unwelded scans and STL-like soups are joined); negative = no welding.
// weld_percent: the tolerance is a percentage of the bounding-box diagonal.
struct ReadOptions {
  double weld_tolerance = 0;
  bool weld_percent = false;
};

// Faces whose winding disagrees with a neighbour across a two-face edge are
// flipped, per connected patch, toward the patch's majority winding (scans
// often mix windings; adding them as they are would cut the surface apart).
// Throws InputError. Never returns an empty mesh (no faces is an error).
// `attributes`, when given, receives the file's per-vertex properties (PLY
// vertex scalars; OBJ colours, vt, vn, usemtl/mtllib, cut at texture wedges;
// OFF's C/N/ST extras) per mesh vertex, and names what is not carried
// (mesh/attributes.h). Without it the mesh is exactly the geometry-only one.
TriMesh read_mesh(const std::string& path, ReadReport* report = nullptr, MeshAttributes* attributes = nullptr,
                  const ReadOptions& options = {});

// The file's triangles as written: the same checks and repairs as read_mesh
// up to, not including, reorientation and linking (so the windings and
// the non-manifold edges are the file's; polygons are fan-split, degenerate
// and duplicate faces dropped and counted). For auditing outputs
// (`meshsimp check`). Throws InputError.
struct TriangleSoup {
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;
};
TriangleSoup read_triangle_soup(const std::string& path, ReadReport* report = nullptr);

struct WriteOptions {
  bool binary = true;  // PLY and STL; OBJ and OFF are always ASCII
  // Optional per-vertex data, PLY only (MeshLab reads both): RGB colours and a
  // float "quality" value, each of size n_vertices() when given.
  const std::vector<std::array<unsigned char, 3>>* vertex_colors = nullptr;
  const std::vector<float>* vertex_quality = nullptr;
  // The mesh's attributes, indexed by vertex handle (read_mesh's, carried by
  // transfer_attributes); what the format cannot hold is left out
  // (unwritable_attributes names it).
  const MeshAttributes* attributes = nullptr;
  bool float_positions = false;  // PLY: x, y, z as float instead of double
};

// Everything besides positions and faces the file holds, named as the
// report's "dropped" names it (PLY: from the header alone, so a huge file is
// not read; other formats: read). For the geometry-only out-of-core path.
std::vector<std::string> attributes_in_file(const std::string& path);

// The attributes read_mesh(path, nullptr, &attributes) gives, for their
// names, types and what is dropped (`meshsimp info`): a PLY's from its
// header alone (no values), other formats' by reading the file.
MeshAttributes attribute_names(const std::string& path);
// A PLY whose faces carry texture coordinates per corner (a `texcoord` list):
// read_mesh cuts it into wedges, so the partition cannot stream it.
bool ply_has_corner_texcoords(const std::string& path);

// What of `attributes` a file of this name cannot hold (PLY: materials; OBJ:
// scalars and alpha; OFF: all but colours; STL: everything).
std::vector<std::string> unwritable_attributes(const MeshAttributes& attributes, const std::string& path);

// Throws OutputError. Deterministic: the same mesh gives the same bytes.
void write_mesh(const TriMesh& mesh, const std::string& path, const WriteOptions& options = {});

}  // namespace meshsimp
