// SPDX-License-Identifier: Apache-2.0
// The one PLY decoder: header, validation and records, for the in-core
// reader (mesh/io/ply.cpp) and the streaming partitioner
// (partition/ply_stream.cpp), so both accept and refuse the same files with
// the same messages. It reads front to back through an Input window of a
// bounded size (a file, gzip-compressed or not), never holding the body.
//
// Checked for both: the header's vocabulary (an element or a property
// declared twice is refused: which one would count?), counts the file's size
// cannot hold (uncompressed files), every record complete, list lengths,
// integer face indices in range, finite coordinates within the supported
// range, and compressed data that inflates beyond what any mesh does (a
// decompression bomb). Faces come from the element `face` (polygons) and
// `tristrips` (triangle strips with -1 restarts).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mesh/triangle_mesh.h"

namespace meshsimp::ply {

enum class Encoding { kAscii, kBinaryLE, kBinaryBE };

struct Property {
  std::string name;
  std::string type_name;  // as written (item type for lists)
  int size = 0;           // scalar type size in bytes (item type for lists)
  bool is_float = false, is_signed = false;
  bool is_list = false;
  int count_size = 0;  // list count type size
  bool count_signed = false;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

// "char", "uchar", ..., "float64": false for an unknown type name.
bool scalar_type(const std::string& name, int* size, bool* is_float, bool* is_signed);
// "ascii", "binary_little_endian", "binary_big_endian": false otherwise.
bool parse_encoding(const std::string& name, Encoding* encoding);
// Whether binary scalars of this encoding need their bytes reversed on this host.
bool needs_swap(Encoding encoding);
// The scalar at p (size bytes), as a double.
double decode_scalar(const char* p, int size, bool is_float, bool is_signed, bool swap);

// A PLY file opened for reading front to back through a window of 1 MiB
// (inflated on the fly when the name ends in .gz). Throws InputError naming
// the file: it does not exist, is not a regular file (a FIFO would block for
// ever, /dev/zero never ends), is empty, or is not gzip data though its name
// ends in .gz.
class Input {
 public:
  explicit Input(const std::string& path);
  ~Input();
  Input(const Input&) = delete;
  Input& operator=(const Input&) = delete;
  struct State;  // ply_decoder.cpp
  State& state() { return *state_; }

 private:
  std::unique_ptr<State> state_;
};

struct Header {
  Encoding format = Encoding::kAscii;
  std::vector<Element> elements;
  int vertex = -1, face = -1, strips = -1;  // element indices (-1: none)
  int x = -1, y = -1, z = -1;               // vertex property indices
  int face_list = -1, strip_list = -1;      // the vertex_indices list of `face` / `tristrips`
  bool positions_are_float = false;         // x, y, z all declared as 4-byte floats
};

// Reads and checks the header (the body must follow in `in`).
Header read_header(const std::string& path, Input& in);

// The body, record by record in file order: on_vertex(i, p) for every vertex,
// on_face(f, corners, n) for every face polygon (n may be below 3: the caller
// decides) and for every triangle of a strip (f is then the strip's index;
// degenerate strip triangles, which strips use to turn, are left out).
// Corner indices are checked against the vertex count. Elements after the
// last one with faces are not read. Returns the number of strip triangles
// and, when the last element read is the header's last, the bytes after its
// records from the first one that is not white space (records beyond the
// declared counts, which no reader can tell from a wrong count: the callers
// warn).
using VertexFn = std::function<void(std::uint64_t, const Vec3&)>;
using FaceFn = std::function<void(std::uint64_t, const std::uint32_t*, std::size_t)>;
// on_values, when given, receives every vertex's scalar property values
// (one per property of the vertex element, list properties as 0), before
// on_vertex.
using ValuesFn = std::function<void(std::uint64_t, const std::vector<double>&)>;
// on_face_texcoord, when given, receives every face's `texcoord` list (u, v
// per corner, as the file holds it: MeshLab's per-corner texture
// coordinates), before on_face.
using FaceValuesFn = std::function<void(std::uint64_t, const std::vector<double>&)>;
// The index of the face element's `texcoord` list property, -1 when none.
int face_texcoord_list(const Header& header);
struct BodyEnd {
  std::uint64_t strip_triangles = 0;
  std::uint64_t trailing_bytes = 0;
};
BodyEnd read_body(const std::string& path, const Header& header, Input& in, const VertexFn& on_vertex,
                  const FaceFn& on_face, const ValuesFn& on_values = nullptr,
                  const FaceValuesFn& on_face_texcoord = nullptr);

}  // namespace meshsimp::ply
