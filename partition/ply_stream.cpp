// SPDX-License-Identifier: Apache-2.0
#include "partition/ply_stream.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>
#include <vector>

#include "mesh/errors.h"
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

struct PlyStream::Impl {
  // Closed here, not in ~PlyStream: when the constructor throws (a bad
  // header) only the members are destroyed.
  ~Impl() {
    if (file) gzclose(file);
  }
  std::string path;
  gzFile file = nullptr;
  ply::Encoding format = ply::Encoding::kAscii;
  bool swap = false;
  std::vector<ply::Element> elements;
  int vertex_element = -1, face_element = -1;
  int x = -1, y = -1, z = -1, corners = -1;  // property indices
  // Buffered input over gzread.
  std::vector<char> buf = std::vector<char>(1 << 20);
  std::size_t pos = 0, end = 0;
  bool eof = false;

  [[noreturn]] void fail(const std::string& what) const { throw InputError(path + ": " + what); }

  bool fill() {
    if (eof) return false;
    if (pos < end) std::memmove(buf.data(), buf.data() + pos, end - pos);
    end -= pos;
    pos = 0;
    const int n = gzread(file, buf.data() + end, static_cast<unsigned>(buf.size() - end));
    if (n < 0) {
      int err = 0;
      fail(std::string("read error: ") + gzerror(file, &err));
    }
    if (n == 0) eof = true;
    end += static_cast<std::size_t>(n);
    return n > 0;
  }
  // Makes at least n bytes available at buf[pos].
  void need(std::size_t n, const char* what) {
    while (end - pos < n)
      if (!fill()) fail(std::string("file is truncated (in ") + what + ")");
  }
  bool getline(std::string* line) {
    line->clear();
    for (;;) {
      const char* start = buf.data() + pos;
      const void* nl = std::memchr(start, '\n', end - pos);
      if (nl) {
        const std::size_t len = static_cast<const char*>(nl) - start;
        line->assign(start, len);
        pos += len + 1;
        if (!line->empty() && line->back() == '\r') line->pop_back();
        return true;
      }
      if (end - pos > (1u << 19)) fail("header line too long");
      if (!fill()) {
        line->assign(buf.data() + pos, end - pos);
        pos = end;
        return !line->empty();
      }
    }
  }
  // ASCII: next whitespace-separated token.
  std::string token(const char* what) {
    for (;;) {
      while (pos < end && std::isspace(static_cast<unsigned char>(buf[pos]))) ++pos;
      if (pos < end) break;
      if (!fill()) fail(std::string("file is truncated (in ") + what + ")");
    }
    std::size_t e = pos;
    for (;;) {
      while (e < end && !std::isspace(static_cast<unsigned char>(buf[e]))) ++e;
      if (e < end || eof) break;
      const std::size_t offset = e - pos;
      if (!fill()) break;
      e = pos + offset;
    }
    std::string t(buf.data() + pos, e - pos);
    pos = e;
    return t;
  }
  double ascii_number(const char* what) {
    const std::string t = token(what);
    char* stop = nullptr;
    errno = 0;
    const double v = std::strtod(t.c_str(), &stop);
    if (stop == t.c_str() || *stop != '\0') fail(std::string("not a number in ") + what + ": '" + t + "'");
    return v;
  }
  double binary_number(int size, bool fl, bool sg, const char* what) {
    need(static_cast<std::size_t>(size), what);
    const double v = ply::decode_scalar(buf.data() + pos, size, fl, sg, swap);
    pos += size;
    return v;
  }
  double number(int size, bool fl, bool sg, const char* what) {
    return format == ply::Encoding::kAscii ? ascii_number(what) : binary_number(size, fl, sg, what);
  }

  void parse_header() {
    std::string line;
    if (!getline(&line) || line != "ply") fail("not a PLY file (no 'ply' magic line)");
    bool have_format = false;
    for (;;) {
      if (!getline(&line)) fail("PLY header has no end_header");
      std::istringstream words(line);
      std::string key;
      words >> key;
      if (key.empty() || key == "comment" || key == "obj_info") continue;
      if (key == "end_header") break;
      if (key == "format") {
        std::string f;
        words >> f;
        if (!ply::parse_encoding(f, &format)) fail("unknown PLY format '" + f + "'");
        have_format = true;
      } else if (key == "element") {
        ply::Element e;
        words >> e.name >> e.count;
        if (!words) fail("bad element line: '" + line + "'");
        elements.push_back(e);
      } else if (key == "property") {
        if (elements.empty()) fail("property before any element");
        ply::Property p;
        std::string type;
        words >> type;
        if (type == "list") {
          std::string count_type, item_type;
          words >> count_type >> item_type >> p.name;
          bool fl = false;
          if (!ply::scalar_type(count_type, &p.count_size, &fl, &p.count_signed) || fl ||
              !ply::scalar_type(item_type, &p.size, &p.is_float, &p.is_signed))
            fail("bad list property: '" + line + "'");
          p.is_list = true;
        } else {
          words >> p.name;
          if (!ply::scalar_type(type, &p.size, &p.is_float, &p.is_signed)) fail("unknown property type '" + type + "'");
        }
        elements.back().properties.push_back(p);
      } else {
        fail("unknown header line: '" + line + "'");
      }
    }
    if (!have_format) fail("PLY header has no format line");
    swap = ply::needs_swap(format);
    for (std::size_t i = 0; i < elements.size(); ++i) {
      if (elements[i].name == "vertex") vertex_element = static_cast<int>(i);
      if (elements[i].name == "face") face_element = static_cast<int>(i);
    }
    if (vertex_element < 0) fail("PLY file has no vertex element");
    if (face_element < 0 || elements[face_element].count == 0) fail("not a mesh file (no faces)");
    if (face_element < vertex_element)
      fail("PLY face element before the vertex element is not supported by the streaming reader");
    ply::find_xyz(elements[vertex_element], &x, &y, &z);
    if (x < 0 || y < 0 || z < 0) fail("PLY vertex element lacks x, y or z");
    const auto& fp = elements[face_element].properties;
    for (std::size_t i = 0; i < fp.size(); ++i)
      if (fp[i].is_list && !fp[i].is_float && (fp[i].name == "vertex_indices" || fp[i].name == "vertex_index"))
        corners = static_cast<int>(i);
    if (corners < 0) fail("PLY face element lacks a vertex_indices list");
  }
};

PlyStream::PlyStream(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->file = gzopen(path.c_str(), "rb");
  if (!impl_->file) throw InputError(path + ": cannot open: " + std::strerror(errno ? errno : ENOENT));
  gzbuffer(impl_->file, 1 << 20);
  impl_->parse_header();
}

PlyStream::~PlyStream() = default;

std::uint64_t PlyStream::vertex_count() const { return impl_->elements[impl_->vertex_element].count; }
std::uint64_t PlyStream::face_count() const { return impl_->elements[impl_->face_element].count; }

void PlyStream::read(const std::function<void(std::uint64_t, const Vec3&)>& on_vertex,
                     const std::function<void(std::uint64_t, const std::uint32_t*, std::size_t)>& on_face) {
  Impl& s = *impl_;
  const std::uint64_t nv = vertex_count();
  std::vector<std::uint32_t> corners;
  for (std::size_t ei = 0; ei < s.elements.size(); ++ei) {
    const ply::Element& e = s.elements[ei];
    const bool is_vertex = static_cast<int>(ei) == s.vertex_element, is_face = static_cast<int>(ei) == s.face_element;
    const char* what = is_vertex ? "vertices" : is_face ? "faces" : "another element";
    for (std::uint64_t i = 0; i < e.count; ++i) {
      double xyz[3] = {0, 0, 0};
      for (std::size_t pi = 0; pi < e.properties.size(); ++pi) {
        const ply::Property& p = e.properties[pi];
        if (!p.is_list) {
          const double v = s.number(p.size, p.is_float, p.is_signed, what);
          if (is_vertex) {
            if (static_cast<int>(pi) == s.x) xyz[0] = v;
            if (static_cast<int>(pi) == s.y) xyz[1] = v;
            if (static_cast<int>(pi) == s.z) xyz[2] = v;
          }
          continue;
        }
        const double count = s.number(p.count_size, false, p.count_signed, what);
        if (!(count >= 0) || count > 1e6) s.fail(std::string("bad list length in ") + what);
        const std::size_t n = static_cast<std::size_t>(count);
        const bool keep = is_face && static_cast<int>(pi) == s.corners;
        if (keep) corners.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
          const double v = s.number(p.size, p.is_float, p.is_signed, what);
          if (keep) {
            if (v < 0)
              s.fail("face " + std::to_string(i) + " (counting from 0) has a negative vertex index " +
                     std::to_string(static_cast<long long>(v)));
            if (v >= static_cast<double>(nv))
              s.fail("face " + std::to_string(i) + " (counting from 0) refers to vertex " +
                     std::to_string(static_cast<unsigned long long>(v)) + " but the file has only " +
                     std::to_string(nv) + " vertices");
            corners[k] = static_cast<std::uint32_t>(v);
          }
        }
      }
      if (is_vertex) {
        const Vec3 p(xyz[0], xyz[1], xyz[2]);
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
          s.fail("vertex " + std::to_string(i) + " (counting from 0) has a non-finite coordinate");
        on_vertex(i, p);
      } else if (is_face) {
        on_face(i, corners.data(), corners.size());
      }
    }
    if (is_face) return;  // anything after the faces is irrelevant
  }
}

}  // namespace meshsimp
