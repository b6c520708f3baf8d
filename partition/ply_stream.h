// SPDX-License-Identifier: Apache-2.0
// A streaming PLY reader: parses the header, then hands out vertices and faces
// one at a time in file order, holding only an I/O buffer. The decoding and
// every check are the in-core reader's (mesh/io/ply_decoder.h): ASCII,
// binary little- and big-endian, any scalar property types, `face` polygons
// and `tristrips` strips, extra elements and properties skipped, .ply.gz
// inflated on the fly.
//
// The vertex element must come before the face element (every PLY writer we
// know does this); a file the other way round is rejected, since streaming it
// would need the faces to wait for their vertices.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mesh/attributes.h"
#include "mesh/triangle_mesh.h"

namespace meshsimp {

class PlyStream {
 public:
  // Opens `path` and parses its header. Throws InputError naming the file.
  explicit PlyStream(const std::string& path);
  ~PlyStream();

  std::uint64_t vertex_count() const;
  std::uint64_t face_count() const;

  // Reads the body once, in file order: on_vertex(index, position) for every
  // vertex, then on_face(index, corners, corner_count) for every face (any
  // polygon size; a strip's triangles one by one; the corners pointer is
  // valid during the call). Throws InputError for a truncated or malformed
  // body, a non-finite or out-of-range coordinate or a corner index out of
  // range. Returns the bytes after the declared records that are not white
  // space (ply::BodyEnd::trailing_bytes: records the counts leave out).
  // on_values, when given, receives every vertex's scalar property values
  // before on_vertex (ply::ValuesFn: one per vertex property).
  std::uint64_t read(const std::function<void(std::uint64_t, const Vec3&)>& on_vertex,
                     const std::function<void(std::uint64_t, const std::uint32_t*, std::size_t)>& on_face,
                     const std::function<void(std::uint64_t, const std::vector<double>&)>& on_values = nullptr);
  // The vertex properties read_mesh carries (their index among the vertex
  // element's properties in `carried`) and what it drops, as read_mesh names them.
  MeshAttributes attributes(std::vector<int>* carried) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// True when the path names a PLY file (.ply or .ply.gz, any case).
bool is_ply_path(const std::string& path);

}  // namespace meshsimp
