// SPDX-License-Identifier: Apache-2.0
#include "partition/ply_stream.h"

#include <algorithm>
#include <cctype>

#include "mesh/errors.h"
#include "mesh/io/formats.h"
#include "mesh/io/ply_decoder.h"

namespace meshsimp {

bool is_ply_path(const std::string& path) {
  std::string p = path;
  std::transform(p.begin(), p.end(), p.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  auto ends = [&](const std::string& s) {
    return p.size() >= s.size() && p.compare(p.size() - s.size(), s.size(), s) == 0;
  };
  return ends(".ply") || ends(".ply.gz");
}

// The shared decoder (mesh/io/ply_decoder.h) does the reading and every
// check; streaming adds one rule of its own: faces after vertices.
struct PlyStream::Impl {
  explicit Impl(const std::string& p) : path(p), input(p), header(ply::read_header(p, input)) {}
  std::string path;
  ply::Input input;
  ply::Header header;
};

PlyStream::PlyStream(const std::string& path) : impl_(std::make_unique<Impl>(path)) {
  const ply::Header& h = impl_->header;
  if (face_count() == 0) throw InputError(path + ": not a mesh file (no faces)");
  if ((h.face >= 0 && h.face < h.vertex) || (h.strips >= 0 && h.strips < h.vertex))
    throw InputError(path + ": PLY face element before the vertex element is not supported by the streaming reader");
}

PlyStream::~PlyStream() = default;

std::uint64_t PlyStream::vertex_count() const { return impl_->header.elements[impl_->header.vertex].count; }
std::uint64_t PlyStream::face_count() const {
  const ply::Header& h = impl_->header;
  return (h.face >= 0 ? h.elements[h.face].count : 0) + (h.strips >= 0 ? h.elements[h.strips].count : 0);
}

std::uint64_t PlyStream::read(const std::function<void(std::uint64_t, const Vec3&)>& on_vertex,
                              const std::function<void(std::uint64_t, const std::uint32_t*, std::size_t)>& on_face,
                              const std::function<void(std::uint64_t, const std::vector<double>&)>& on_values) {
  return ply::read_body(impl_->path, impl_->header, impl_->input, on_vertex, on_face, on_values).trailing_bytes;
}

MeshAttributes PlyStream::attributes(std::vector<int>* carried) const {
  MeshAttributes a;
  io::describe_attributes(impl_->header, &a, carried);
  return a;
}

}  // namespace meshsimp
