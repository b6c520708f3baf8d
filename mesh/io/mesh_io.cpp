// Mesh input/output.
//
// Reading: the whole file is loaded into memory (gunzipped when it ends in
// .gz), checked by a cheap structural pass of our own, and only then parsed by
// OpenMesh's reader for the format (through OpenMesh::IO::IOManager with our
// own importer, which collects a polygon soup). The soup is validated and
// repaired (see ReadReport) and turned into a TriMesh.
//
// Why the structural pass (OpenMesh 9 lacks these checks):
//  * PLY/OFF headers whose element counts cannot fit in the file would make
//    OpenMesh loop for 2^40 records or reserve huge arrays;
//  * binary STL whose triangle count disagrees with the file size is read as
//    garbage (or, for a 0-byte file, as one vertex of garbage);
//  * text coordinates that do not parse ("nan") make OpenMesh's OBJ reader
//    silently skip the vertex and shift every later index.
// The same pass recovers positions in double precision: OpenMesh 9's PLY, OBJ
// and OFF readers hand every point to the importer as Vec3f, which would put a
// float-rounding floor under all measured errors. For PLY with double x/y/z
// and for OBJ/OFF text we therefore take the coordinates from our pass, after
// checking that they agree with OpenMesh's float values (so both parsers saw
// the same numbers); if they ever disagree we keep OpenMesh's values.
//
// Writing: our own small writers for all formats (deterministic bytes, double
// coordinates in PLY/OBJ/OFF, optional PLY colour/quality), through
// write_file_atomically.
#include "mesh/io/mesh_io.h"

#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cstdarg>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <new>
#include <sstream>
#include <streambuf>
#include <unordered_set>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"

namespace meshsimp {

namespace {

const char* const kSupported = "(supported: .ply .obj .off .stl, optionally .gz)";

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

struct Format {
  std::string ext;  // ".ply", ".obj", ".off" or ".stl"
  bool gz = false;
};

// The extension of the last path component, lowercase, "" when none.
std::string extension_of(const std::string& name) {
  const std::size_t slash = name.find_last_of('/');
  const std::size_t dot = name.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return lowercase(name.substr(dot));
}

// Returns false when the extension is not supported; `shown` is the extension
// to name in the error message.
bool parse_format(const std::string& path, bool allow_gz, Format* format, std::string* shown) {
  std::string ext = extension_of(path);
  std::string stem = path;
  if (ext == ".gz" && allow_gz) {
    format->gz = true;
    stem = path.substr(0, path.size() - 3);
    ext = extension_of(stem);
    *shown = ext.empty() ? ".gz" : ext + ".gz";
  } else {
    *shown = ext;
  }
  format->ext = ext;
  return ext == ".ply" || ext == ".obj" || ext == ".off" || ext == ".stl";
}

// ---------------------------------------------------------------- loading

std::string load_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": cannot open: is a directory");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::string bytes;
  char buffer[1 << 16];
  std::size_t got;
  while ((got = std::fread(buffer, 1, sizeof buffer, f)) > 0) bytes.append(buffer, got);
  const bool failed = std::ferror(f) != 0;
  const int read_errno = errno;
  std::fclose(f);
  if (failed) throw InputError(path + ": cannot read: " + std::strerror(read_errno));
  return bytes;
}

std::string gunzip(const std::string& path, const std::string& in) {
  if (in.size() < 2 || static_cast<unsigned char>(in[0]) != 0x1f || static_cast<unsigned char>(in[1]) != 0x8b)
    throw InputError(path + ": not a gzip file (the name ends in .gz)");
  if (in.size() > std::numeric_limits<uInt>::max()) throw InputError(path + ": compressed file too large (over 4 GiB)");
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) throw InputError(path + ": cannot initialise zlib");
  std::string out;
  std::vector<char> buffer(1 << 16);
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(in.size());
  int rc = Z_OK;
  for (;;) {
    zs.next_out = reinterpret_cast<Bytef*>(buffer.data());
    zs.avail_out = static_cast<uInt>(buffer.size());
    rc = inflate(&zs, Z_NO_FLUSH);
    out.append(buffer.data(), buffer.size() - zs.avail_out);
    if (rc == Z_STREAM_END) {
      if (zs.avail_in == 0) break;
      inflateReset(&zs);  // concatenated gzip members (gzip -c a >> b)
      continue;
    }
    if (rc != Z_OK) break;
    if (zs.avail_in == 0 && zs.avail_out != 0) {  // input exhausted before the end of the stream
      rc = Z_BUF_ERROR;
      break;
    }
  }
  const std::string message = zs.msg ? zs.msg : "";
  inflateEnd(&zs);
  if (rc != Z_STREAM_END) {
    if (rc == Z_BUF_ERROR) throw InputError(path + ": gzip data is truncated");
    if (rc == Z_MEM_ERROR) throw std::bad_alloc();
    throw InputError(path + ": corrupt gzip data" + (message.empty() ? "" : ": " + message));
  }
  return out;
}

// ----------------------------------------------------- structural checks

// A read-only streambuf over a string, so OpenMesh reads the bytes in place.
struct MemoryBuf : std::streambuf {
  explicit MemoryBuf(const std::string& s) {
    char* p = const_cast<char*>(s.data());
    setg(p, p, p + s.size());
  }
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
    char* target = dir == std::ios_base::beg ? eback() + off : dir == std::ios_base::cur ? gptr() + off : egptr() + off;
    if (target < eback() || target > egptr()) return pos_type(off_type(-1));
    setg(eback(), target, egptr());
    return pos_type(target - eback());
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode mode) override {
    return seekoff(off_type(pos), std::ios_base::beg, mode);
  }
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

// Parses a whole token as a double (accepts nan/inf so they can be reported).
bool token_to_double(const std::string& token, double* value) {
  if (token.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size();
}

bool token_to_u64(const std::string& token, std::uint64_t* value) {
  if (token.empty() || token.size() > 19) return false;
  std::uint64_t v = 0;
  for (char c : token) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  *value = v;
  return true;
}

std::string describe_point(const Vec3 p) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", p[0], p[1], p[2]);
  return buf;
}

[[noreturn]] void throw_non_finite(const std::string& path, std::size_t index, const Vec3& p) {
  throw InputError(path + ": vertex " + std::to_string(index) + " (counting from 0) has a non-finite coordinate " +
                   describe_point(p));
}

// The coordinate range the rest of meshsimp computes in: the closest-point
// index (Embree) holds float copies of the points and squares distances in
// float, which overflows beyond ~1e19 and underflows below ~1e-19 (at 1e30
// queries found no triangle; at 1e-300 no collapse was ever valid). Meshes
// outside are refused with a message instead of being simplified wrongly.
constexpr double kMaxCoordinate = 1e18;
constexpr double kMinExtent = 1e-18;

void check_coordinate_range(const std::string& path, const std::vector<Vec3>& points) {
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (std::abs(points[i][c]) > kMaxCoordinate)
        throw InputError(path + ": vertex " + std::to_string(i) + " (counting from 0) has a coordinate beyond 1e18 " +
                         describe_point(points[i]) + "; meshsimp supports |x|, |y|, |z| <= 1e18 (scale the mesh)");
}

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}
std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a ? std::numeric_limits<std::uint64_t>::max() : a + b;
}

// Result of our pass: positions in double when we could take them.
struct Precheck {
  std::vector<Vec3> positions;        // empty: keep OpenMesh's
  bool positions_are_float = false;   // declared float: compare exactly
  std::size_t text_faces = 0;         // OBJ: number of 'f' lines, ASCII STL: facets; to count faces OpenMesh dropped
  // PLY: the faces too (every corner checked against the vertex count); the
  // PLY soup is built from this pass, not by OpenMesh (see read_mesh).
  bool have_faces = false;
  std::vector<int> corners;
  std::vector<std::size_t> starts;
  bool binary = false;                // STL: binary
  std::vector<std::size_t> material_libraries;  // OBJ: offsets of `mtllib` keywords (see read_soup)
};

// ---- PLY

enum class PlyFormat { kAscii, kBinaryLE, kBinaryBE };

struct PlyProperty {
  std::string name;
  int size = 0;        // scalar type size in bytes (item type for lists)
  bool is_float = false;
  bool is_list = false;
  int count_size = 0;  // list count type size
  bool count_signed = false;
  std::string type_name;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

bool ply_type(const std::string& t, int* size, bool* is_float, bool* is_signed) {
  static const struct { const char* name; int size; bool fl; bool sg; } types[] = {
      {"char", 1, false, true},    {"int8", 1, false, true},     {"uchar", 1, false, false},
      {"uint8", 1, false, false},  {"short", 2, false, true},    {"int16", 2, false, true},
      {"ushort", 2, false, false}, {"uint16", 2, false, false},  {"int", 4, false, true},
      {"int32", 4, false, true},   {"uint", 4, false, false},    {"uint32", 4, false, false},
      {"float", 4, true, true},    {"float32", 4, true, true},   {"double", 8, true, true},
      {"float64", 8, true, true}};
  for (const auto& ty : types)
    if (t == ty.name) {
      *size = ty.size;
      *is_float = ty.fl;
      *is_signed = ty.sg;
      return true;
    }
  return false;
}

// A token from the file as a message shows it: bytes outside printable
// ASCII as \xNN, at most 40 of them.
std::string shown_token(const std::string& token) {
  std::string out;
  for (std::size_t i = 0; i < token.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  if (token.size() > 40) out += "...";
  return out;
}

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

template <class T>
T read_raw(const char* p, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

double read_binary_scalar(const char* p, const PlyProperty& prop, int size, bool is_float, bool is_signed, bool swap) {
  (void)prop;
  if (is_float) return size == 4 ? static_cast<double>(read_raw<float>(p, swap)) : read_raw<double>(p, swap);
  switch (size) {
    case 1: return is_signed ? static_cast<double>(static_cast<signed char>(*p)) : static_cast<double>(static_cast<unsigned char>(*p));
    case 2: return is_signed ? static_cast<double>(read_raw<std::int16_t>(p, swap)) : static_cast<double>(read_raw<std::uint16_t>(p, swap));
    default: return is_signed ? static_cast<double>(read_raw<std::int32_t>(p, swap)) : static_cast<double>(read_raw<std::uint32_t>(p, swap));
  }
}

Precheck check_ply(const std::string& path, const std::string& bytes) {
  // Header: lines up to "end_header".
  if (bytes.compare(0, 3, "ply") != 0 || bytes.size() < 4 || (bytes[3] != '\n' && bytes[3] != '\r'))
    throw InputError(path + ": not a PLY file (it does not start with 'ply')");
  std::size_t pos = 0;
  PlyFormat format = PlyFormat::kAscii;
  bool have_format = false, have_end = false;
  std::vector<PlyElement> elements;
  while (pos < bytes.size()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) eol = bytes.size();
    const std::string line = bytes.substr(pos, eol - pos);
    pos = std::min(bytes.size(), eol + 1);
    const std::vector<std::string> w = split_words(line);
    if (w.empty() || w[0] == "ply" || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      have_end = true;
      break;
    }
    if (w[0] == "format") {
      if (w.size() < 2) throw InputError(path + ": PLY header has an empty 'format' line");
      if (w[1] == "ascii") format = PlyFormat::kAscii;
      else if (w[1] == "binary_little_endian") format = PlyFormat::kBinaryLE;
      else if (w[1] == "binary_big_endian") format = PlyFormat::kBinaryBE;
      else throw InputError(path + ": PLY header names unknown format '" + w[1] + "'");
      have_format = true;
    } else if (w[0] == "element") {
      PlyElement e;
      if (w.size() < 3 || !token_to_u64(w[2], &e.count))
        throw InputError(path + ": PLY header line '" + line + "' has no valid element count");
      e.name = w[1];
      elements.push_back(e);
    } else if (w[0] == "property") {
      if (elements.empty()) throw InputError(path + ": PLY header has a property before any element");
      PlyProperty p;
      bool is_signed = false;
      if (w.size() >= 5 && w[1] == "list") {
        bool count_float = false;
        p.is_list = true;
        if (!ply_type(w[2], &p.count_size, &count_float, &p.count_signed) || count_float ||
            !ply_type(w[3], &p.size, &p.is_float, &is_signed))
          throw InputError(path + ": PLY header line '" + line + "' has an unknown or unusable type");
        p.name = w[4];
        p.type_name = w[3];
      } else if (w.size() >= 3 && w[1] != "list") {
        if (!ply_type(w[1], &p.size, &p.is_float, &is_signed))
          throw InputError(path + ": PLY header line '" + line + "' has unknown type '" + w[1] + "'");
        p.name = w[2];
        p.type_name = w[1];
      } else {
        throw InputError(path + ": PLY header line '" + line + "' is malformed");
      }
      elements.back().properties.push_back(p);
    } else {
      throw InputError(path + ": PLY header has unknown line '" + line + "'");
    }
  }
  if (!have_end) throw InputError(path + ": PLY header has no 'end_header' line (truncated or not a PLY file)");
  if (!have_format) throw InputError(path + ": PLY header has no 'format' line");

  const PlyElement* vertex = nullptr;
  for (const PlyElement& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) throw InputError(path + ": PLY header declares no 'vertex' element");
  int ix = -1, iy = -1, iz = -1;
  for (std::size_t i = 0; i < vertex->properties.size(); ++i) {
    const PlyProperty& p = vertex->properties[i];
    if (p.is_list) continue;
    if (p.name == "x") ix = static_cast<int>(i);
    if (p.name == "y") iy = static_cast<int>(i);
    if (p.name == "z") iz = static_cast<int>(i);
  }
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(path + ": PLY vertex element lacks x, y or z");
  // The faces: the list property vertex_indices (or vertex_index) of the
  // element "face"; other elements (edges, materials, ...) are skipped.
  const PlyElement* face = nullptr;
  int face_list = -1;
  for (const PlyElement& e : elements)
    if (e.name == "face") face = &e;
  if (face) {
    for (std::size_t i = 0; i < face->properties.size(); ++i) {
      const PlyProperty& p = face->properties[i];
      if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) face_list = static_cast<int>(i);
    }
    if (face_list < 0 && face->count > 0)
      throw InputError(path + ": PLY face element has no 'vertex_indices' list property");
    if (face_list >= 0 && face->properties[face_list].is_float)
      throw InputError(path + ": PLY face vertex indices are declared as '" + face->properties[face_list].type_name +
                       "' (not an integer type)");
  }

  // Lower bound of the body size from the counts: binary records hold at
  // least their scalars and list counts; ASCII records at least one character
  // and one separator per value.
  const std::uint64_t body = bytes.size() - pos;
  std::uint64_t needed = 0;
  for (const PlyElement& e : elements) {
    std::uint64_t record = 0;
    for (const PlyProperty& p : e.properties)
      record += format == PlyFormat::kAscii ? 2 : static_cast<std::uint64_t>(p.is_list ? p.count_size : p.size);
    if (record == 0) record = 1;  // an element without properties: do not let OpenMesh loop over it
    const std::uint64_t element_min = saturating_mul(record, e.count);
    // The last ASCII value needs no separator after it.
    needed = saturating_add(needed, element_min);
    if (needed > body + 1) {
      const std::string what = e.name == "vertex" ? "vertices" : e.name == "face" ? "faces" : "'" + e.name + "' elements";
      throw InputError(path + ": header declares " + std::to_string(e.count) + " " + what +
                       " but the file has only " + std::to_string(body) + " bytes after the header");
    }
  }

  // Walk the body: every record must be complete, list counts must fit, and
  // the vertex coordinates are collected (and checked for being finite).
  Precheck out;
  out.positions.resize(vertex->count);
  out.have_faces = true;
  const std::uint64_t nv = vertex->count;
  // One corner index of face `f`, checked against the vertex count.
  auto add_corner = [&](std::uint64_t f, double index, const std::string& token) {
    if (index < 0)
      throw InputError(path + ": face " + std::to_string(f) + " (counting from 0) has a negative vertex index " + token);
    if (index != std::floor(index))
      throw InputError(path + ": face " + std::to_string(f) + " (counting from 0): vertex index '" + token +
                       "' is not an integer");
    if (index >= static_cast<double>(nv))
      throw InputError(path + ": face " + std::to_string(f) + " (counting from 0) refers to vertex " + token +
                       " but the file has only " + std::to_string(nv) + " vertices");
    out.corners.push_back(static_cast<int>(index));
  };
  auto index_text = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return std::string(buf);
  };
  bool declared_double = false;
  for (int i : {ix, iy, iz}) declared_double = declared_double || vertex->properties[i].size == 8;
  out.positions_are_float = !declared_double;
  const bool swap = (format == PlyFormat::kBinaryLE) != host_is_little_endian();
  const char* data = bytes.data();
  const std::size_t end = bytes.size();
  std::size_t cursor = pos;
  auto truncated = [&](const PlyElement& e, std::uint64_t index) -> InputError {
    return InputError(path + ": file is truncated: it ends inside " + e.name + " " + std::to_string(index) + " of " +
                      std::to_string(e.count) + " declared in the header");
  };
  for (const PlyElement& e : elements) {
    const bool is_vertex = &e == vertex;
    for (std::uint64_t r = 0; r < e.count; ++r) {
      Vec3 p(0, 0, 0);
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& prop = e.properties[k];
        if (format == PlyFormat::kAscii) {
          auto next_token = [&](std::string* token) {
            while (cursor < end && is_space(data[cursor])) ++cursor;
            const std::size_t start = cursor;
            while (cursor < end && !is_space(data[cursor])) ++cursor;
            token->assign(data + start, cursor - start);
            return !token->empty();
          };
          std::string token;
          if (!next_token(&token)) throw truncated(e, r);
          double value = 0;
          if (!token_to_double(token, &value))
            throw InputError(path + ": " + e.name + " " + std::to_string(r) + ": '" + token + "' is not a number");
          if (prop.is_list) {
            if (value < 0 || value != std::floor(value))
              throw InputError(path + ": " + e.name + " " + std::to_string(r) + ": bad list length '" + token + "'");
            if (value > static_cast<double>(end - cursor)) throw truncated(e, r);  // each item needs a byte
            const bool corners = &e == face && static_cast<int>(k) == face_list;
            if (corners) out.starts.push_back(out.corners.size());
            for (std::uint64_t j = 0; j < static_cast<std::uint64_t>(value); ++j) {
              if (!next_token(&token)) throw truncated(e, r);
              if (!corners) continue;
              double index = 0;
              if (!token_to_double(token, &index))
                throw InputError(path + ": face " + std::to_string(r) + ": vertex index '" + token + "' is not a number");
              add_corner(r, index, token);
            }
          } else if (is_vertex) {
            if (static_cast<int>(k) == ix) p[0] = value;
            if (static_cast<int>(k) == iy) p[1] = value;
            if (static_cast<int>(k) == iz) p[2] = value;
          }
        } else {
          bool fl = false, sg = false;
          int sz = 0;
          if (prop.is_list) {
            if (end - cursor < static_cast<std::size_t>(prop.count_size)) throw truncated(e, r);
            const double n = read_binary_scalar(data + cursor, prop, prop.count_size, false, prop.count_signed, swap);
            cursor += prop.count_size;
            if (n < 0) throw InputError(path + ": " + e.name + " " + std::to_string(r) + ": negative list length");
            const double bytes_needed = n * prop.size;
            if (bytes_needed > static_cast<double>(end - cursor)) throw truncated(e, r);
            if (&e == face && static_cast<int>(k) == face_list) {
              ply_type(prop.type_name, &sz, &fl, &sg);
              out.starts.push_back(out.corners.size());
              for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
                const double index = read_binary_scalar(data + cursor + j * sz, prop, sz, false, sg, swap);
                add_corner(r, index, index_text(index));
              }
            }
            cursor += static_cast<std::size_t>(bytes_needed);
          } else {
            ply_type(prop.type_name, &sz, &fl, &sg);
            if (end - cursor < static_cast<std::size_t>(sz)) throw truncated(e, r);
            if (is_vertex && (static_cast<int>(k) == ix || static_cast<int>(k) == iy || static_cast<int>(k) == iz)) {
              const double value = read_binary_scalar(data + cursor, prop, sz, fl, sg, swap);
              p[static_cast<int>(k) == ix ? 0 : static_cast<int>(k) == iy ? 1 : 2] = value;
            }
            cursor += sz;
          }
        }
      }
      if (is_vertex) {
        // Declared float: round what the text says the way every PLY reader does.
        for (int c = 0; c < 3; ++c) {
          const int k = c == 0 ? ix : c == 1 ? iy : iz;
          if (vertex->properties[k].size == 4 && vertex->properties[k].is_float)
            p[c] = static_cast<double>(static_cast<float>(p[c]));
        }
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) throw_non_finite(path, r, p);
        out.positions[r] = p;
      }
    }
  }
  return out;
}

// ---- OFF

Precheck check_off(const std::string& path, const std::string& bytes) {
  // Content lines with comments stripped.
  std::size_t pos = 0;
  auto next_line = [&](std::vector<std::string>* words) {
    while (pos < bytes.size()) {
      std::size_t eol = bytes.find('\n', pos);
      if (eol == std::string::npos) eol = bytes.size();
      std::string line = bytes.substr(pos, eol - pos);
      pos = std::min(bytes.size(), eol + 1);
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      *words = split_words(line);
      if (!words->empty()) return true;
    }
    return false;
  };
  std::vector<std::string> w;
  if (!next_line(&w)) throw InputError(path + ": not an OFF file (no header)");
  const std::string keyword = w[0];
  const std::size_t at = keyword.find("OFF");
  if (at == std::string::npos || at + 3 != keyword.size())
    throw InputError(path + ": not an OFF file (it does not start with 'OFF')");
  const std::string prefix = keyword.substr(0, at);
  if (prefix.find_first_not_of("STCN4n") != std::string::npos)
    throw InputError(path + ": not an OFF file (unknown header keyword '" + keyword + "')");
  if (prefix.find_first_of("4n") != std::string::npos)
    throw InputError(path + ": OFF variant '" + keyword + "' (not 3-dimensional) is not supported");
  std::vector<std::string> counts(w.begin() + 1, w.end());
  const bool binary = !counts.empty() && counts[0] == "BINARY";
  if (binary) {
    // Binary OFF: counts follow as three 32-bit integers; check the size only.
    const std::size_t header_end = pos;
    if (bytes.size() - header_end < 12) throw InputError(path + ": binary OFF file is truncated in its header");
    const bool swap = host_is_little_endian();  // binary OFF is big-endian
    const std::uint64_t nv = read_raw<std::uint32_t>(bytes.data() + header_end, swap);
    const std::uint64_t nf = read_raw<std::uint32_t>(bytes.data() + header_end + 4, swap);
    const std::uint64_t body = bytes.size() - header_end - 12;
    if (saturating_add(saturating_mul(nv, 12), saturating_mul(nf, 4)) > body)
      throw InputError(path + ": header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                       " faces but the file has only " + std::to_string(body) + " bytes after the header");
    // Refused rather than handed to OpenMesh: its binary reader trusts each
    // face's corner count (a fuzzed file made it allocate 256 MB), and
    // writers disagree on the per-face colour fields, so the layout cannot
    // be checked either. Rare in practice.
    throw InputError(path + ": binary OFF is not supported (convert it to PLY or ASCII OFF)");
  }
  if (counts.empty() && !next_line(&counts)) throw InputError(path + ": OFF header has no vertex/face counts");
  std::uint64_t nv = 0, nf = 0;
  if (counts.size() < 2 || !token_to_u64(counts[0], &nv) || !token_to_u64(counts[1], &nf))
    throw InputError(path + ": OFF header has no valid vertex and face counts");
  const std::uint64_t body = bytes.size() - pos;
  // Each vertex line holds at least three numbers ("0 0 0\n"), each face line
  // at least its corner count.
  if (saturating_add(saturating_mul(nv, 6), saturating_mul(nf, 2)) > body + 1)
    throw InputError(path + ": header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                     " faces but the file has only " + std::to_string(body) + " bytes after the header");
  Precheck out;
  out.positions.resize(nv);
  for (std::uint64_t i = 0; i < nv; ++i) {
    if (!next_line(&w))
      throw InputError(path + ": file is truncated: header declares " + std::to_string(nv) + " vertices, found " +
                       std::to_string(i));
    Vec3 p;
    for (int c = 0; c < 3; ++c)
      if (c >= static_cast<int>(w.size()) || !token_to_double(w[c], &p[c]))
        throw InputError(path + ": vertex " + std::to_string(i) + " (counting from 0) has no three numeric coordinates");
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) throw_non_finite(path, i, p);
    out.positions[i] = p;
  }
  for (std::uint64_t i = 0; i < nf; ++i) {
    if (!next_line(&w))
      throw InputError(path + ": file is truncated: header declares " + std::to_string(nf) + " faces, found " +
                       std::to_string(i));
    std::uint64_t n = 0;
    if (!token_to_u64(w[0], &n))
      throw InputError(path + ": face " + std::to_string(i) + ": '" + w[0] + "' is not a corner count");
    if (n + 1 > w.size())
      throw InputError(path + ": face " + std::to_string(i) + " declares " + std::to_string(n) + " corners but lists " +
                       std::to_string(w.size() - 1));
    out.starts.push_back(out.corners.size());
    for (std::uint64_t j = 1; j <= n; ++j) {
      if (w[j][0] == '-')
        throw InputError(path + ": face " + std::to_string(i) + " has a negative vertex index " + w[j]);
      std::uint64_t index = 0;
      if (!token_to_u64(w[j], &index))
        throw InputError(path + ": face " + std::to_string(i) + ": vertex index '" + w[j] + "' is not an integer");
      if (index >= nv)
        throw InputError(path + ": face " + std::to_string(i) + " (counting from 0) refers to vertex " + w[j] +
                         " but the file has only " + std::to_string(nv) + " vertices");
      out.corners.push_back(static_cast<int>(index));
    }
  }
  // ASCII OFF: the soup is built from this pass, not by OpenMesh, whose
  // reader reads tokens across lines and can take a colour or a stray number
  // for a corner count (a fuzzed COFF made it allocate 256 MB).
  out.have_faces = true;
  return out;
}

// ---- OBJ

Precheck check_obj(const std::string& path, const std::string& bytes) {
  Precheck out;
  std::size_t pos = 0, line_no = 0;
  // Largest positive vertex index of any face and its line: checked once the
  // vertex count is known (OpenMesh accepts faces before their vertices).
  std::uint64_t max_index = 0;
  std::size_t max_index_line = 0;
  while (pos < bytes.size()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) eol = bytes.size();
    std::size_t b = pos;
    pos = eol + 1;
    ++line_no;
    // The keyword ends at any white space, as OpenMesh's `stream >> keyword`
    // sees it: "f\r1 2 3" is a face to OpenMesh, and one it asserts on when
    // its corners do not parse, so every such line must be checked here.
    const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
    while (b < eol && space(bytes[b])) ++b;
    std::size_t k = b;
    while (k < eol && !space(bytes[k])) ++k;
    if (k - b == 6 && lowercase(bytes.substr(b, 6)) == "mtllib") out.material_libraries.push_back(b);
    if (k - b != 1) continue;
    if (bytes[b] == 'f') {
      ++out.text_faces;
      // Each corner is v, v/vt, v//vn or v/vt/vn; v counts from 1, or back
      // from the last vertex read when negative. OpenMesh turns indices that
      // do not parse or overflow into other vertices; refuse them here.
      for (const std::string& corner : split_words(bytes.substr(b + 1, eol - b - 1))) {
        const std::string v = corner.substr(0, corner.find('/'));
        const bool negative = !v.empty() && v[0] == '-';
        std::uint64_t index = 0;
        const std::string at = path + ": line " + std::to_string(line_no) + ": face corner '" + shown_token(corner) + "'";
        if (!token_to_u64(negative ? v.substr(1) : v, &index)) throw InputError(at + " is not a vertex index");
        if (index == 0) throw InputError(at + ": vertex index 0 (OBJ indices count from 1)");
        if (negative && index > out.positions.size())
          throw InputError(at + " refers back " + std::to_string(index) + " vertices but only " +
                           std::to_string(out.positions.size()) + " precede it");
        if (!negative && index > max_index) {
          max_index = index;
          max_index_line = line_no;
        }
      }
    } else if (bytes[b] == 'v') {
      const std::vector<std::string> w = split_words(bytes.substr(b + 1, eol - b - 1));
      Vec3 p;
      for (int c = 0; c < 3; ++c)
        if (c >= static_cast<int>(w.size()) || !token_to_double(w[c], &p[c]))
          throw InputError(path + ": line " + std::to_string(line_no) + ": vertex " +
                           std::to_string(out.positions.size()) + " (counting from 0) has no three numeric coordinates");
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        throw_non_finite(path, out.positions.size(), p);
      out.positions.push_back(p);
    }
  }
  if (max_index > out.positions.size())
    throw InputError(path + ": line " + std::to_string(max_index_line) + ": face refers to vertex " +
                     std::to_string(max_index - 1) + " (counting from 0; " + std::to_string(max_index) +
                     " in the file) but the file has only " +
                     std::to_string(out.positions.size()) + " vertices");
  return out;
}

// ---- STL

Precheck check_stl(const std::string& path, const std::string& bytes) {
  Precheck out;
  const std::size_t size = bytes.size();
  if (size >= 84) {
    const std::uint64_t n = read_raw<std::uint32_t>(bytes.data() + 80, !host_is_little_endian());
    if (84 + 50 * n == size) {
      out.binary = true;
      return out;
    }
  }
  std::size_t b = 0;
  while (b < size && is_space(bytes[b])) ++b;
  if (bytes.compare(b, 5, "solid") == 0 && bytes.find("facet", b) != std::string::npos) {
    // ASCII. OpenMesh's reader reads a non-number ("nan", "1,5") as 0, takes
    // the first three vertices of a longer facet and keeps a facet cut off by
    // the end of the file; check every vertex line and facet here.
    std::size_t pos = 0, line_no = 0, facet_line = 0, corners = 0;
    bool in_facet = false;
    while (pos < size) {
      std::size_t eol = bytes.find('\n', pos);
      if (eol == std::string::npos) eol = size;
      const std::vector<std::string> w = split_words(bytes.substr(pos, eol - pos));
      pos = eol + 1;
      ++line_no;
      if (w.empty()) continue;
      const std::string at = path + ": line " + std::to_string(line_no) + ": ";
      if (w[0] == "facet") {
        if (in_facet) throw InputError(at + "'facet' before the 'endfacet' of the facet at line " + std::to_string(facet_line));
        in_facet = true;
        facet_line = line_no;
        corners = 0;
      } else if (w[0] == "vertex") {
        Vec3 p;
        for (int c = 0; c < 3; ++c)
          if (c + 1 >= static_cast<int>(w.size()) || !token_to_double(w[c + 1], &p[c]))
            throw InputError(at + "vertex has no three numeric coordinates");
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
          throw InputError(at + "vertex has a non-finite coordinate " + describe_point(p));
        ++corners;
      } else if (w[0] == "endfacet") {
        if (!in_facet) throw InputError(at + "'endfacet' without 'facet'");
        if (corners > 3)
          throw InputError(at + "the facet at line " + std::to_string(facet_line) + " has " + std::to_string(corners) +
                           " vertices (STL facets are triangles)");
        in_facet = false;
        ++out.text_faces;  // OpenMesh drops facets with fewer than 3 vertices; read_mesh counts them
      }
    }
    if (in_facet)
      throw InputError(path + ": file is truncated: it ends inside the facet at line " + std::to_string(facet_line));
    return out;
  }
  if (size >= 84) {
    const std::uint64_t n = read_raw<std::uint32_t>(bytes.data() + 80, !host_is_little_endian());
    throw InputError(path + ": binary STL header declares " + std::to_string(n) + " triangles (" +
                     std::to_string(84 + 50 * n) + " bytes) but the file has " + std::to_string(size) + " bytes");
  }
  throw InputError(path + ": not an STL file (neither ASCII 'solid ... facet' nor a binary STL)");
}

// ------------------------------------------------------------- importer

// Collects what OpenMesh's readers parse as a polygon soup; ignores
// everything but positions and faces.
class SoupImporter : public OpenMesh::IO::BaseImporter {
 public:
  using VertexHandle = OpenMesh::VertexHandle;
  using FaceHandle = OpenMesh::FaceHandle;
  using HalfedgeHandle = OpenMesh::HalfedgeHandle;
  using EdgeHandle = OpenMesh::EdgeHandle;
  using Vec3f = OpenMesh::Vec3f;
  using Vec3d = OpenMesh::Vec3d;
  using Vec2f = OpenMesh::Vec2f;
  using Vec3uc = OpenMesh::Vec3uc;
  using Vec4uc = OpenMesh::Vec4uc;
  using Vec4f = OpenMesh::Vec4f;
  using Status = OpenMesh::Attributes::StatusInfo;

  std::vector<Vec3d> points;
  std::vector<int> corners;         // all polygons' corners, concatenated
  std::vector<std::size_t> starts;  // start of each polygon in `corners`

  VertexHandle add_vertex(const Vec3f& p) override { return add_vertex(Vec3d(p[0], p[1], p[2])); }
  VertexHandle add_vertex(const Vec3d& p) override {
    points.push_back(p);
    return VertexHandle(static_cast<int>(points.size() - 1));
  }
  VertexHandle add_vertex() override { return add_vertex(Vec3d(0, 0, 0)); }
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
  FaceHandle add_face(const VHandles& v) override {
    starts.push_back(corners.size());
    for (const VertexHandle& h : v) corners.push_back(h.idx());
    return FaceHandle(static_cast<int>(starts.size() - 1));
  }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<Vec2f>&) override {}
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<Vec3f>&) override {}
  void set_face_texindex(FaceHandle, int) override {}
  void set_point(VertexHandle vh, const Vec3f& p) override {
    if (vh.idx() >= 0 && static_cast<std::size_t>(vh.idx()) < points.size()) points[vh.idx()] = Vec3d(p[0], p[1], p[2]);
  }
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_normal(VertexHandle, const Vec3f&) override {}
  void set_normal(VertexHandle, const Vec3d&) override {}
  void set_color(VertexHandle, const Vec3uc&) override {}
  void set_color(VertexHandle, const Vec4uc&) override {}
  void set_color(VertexHandle, const Vec3f&) override {}
  void set_color(VertexHandle, const Vec4f&) override {}
  void set_texcoord(VertexHandle, const Vec2f&) override {}
  void set_status(VertexHandle, const Status&) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const Vec2f&) override {}
  void set_texcoord(VertexHandle, const Vec3f&) override {}
  void set_texcoord(HalfedgeHandle, const Vec3f&) override {}
  void set_status(HalfedgeHandle, const Status&) override {}
  void set_color(EdgeHandle, const Vec3uc&) override {}
  void set_color(EdgeHandle, const Vec4uc&) override {}
  void set_color(EdgeHandle, const Vec3f&) override {}
  void set_color(EdgeHandle, const Vec4f&) override {}
  void set_status(EdgeHandle, const Status&) override {}
  void set_normal(FaceHandle, const Vec3f&) override {}
  void set_normal(FaceHandle, const Vec3d&) override {}
  void set_color(FaceHandle, const Vec3uc&) override {}
  void set_color(FaceHandle, const Vec4uc&) override {}
  void set_color(FaceHandle, const Vec3f&) override {}
  void set_color(FaceHandle, const Vec4f&) override {}
  void set_status(FaceHandle, const Status&) override {}
  void add_texture_information(int, std::string) override {}
  std::size_t n_vertices() const override { return points.size(); }
  std::size_t n_faces() const override { return starts.size(); }
  std::size_t n_edges() const override { return 0; }
};

// OpenMesh reports problems on its global omerr()/omlog() streams (to
// std::cerr by default). While reading we redirect them into a buffer; the
// mutex makes concurrent read_mesh calls safe with respect to that.
std::mutex& openmesh_log_mutex() {
  static std::mutex m;
  return m;
}

// OpenMesh's log streams (omerr, omlog, omout) are rerouted once per process
// to this buffer, which passes text on to where it went before (stderr,
// stdout) except while a CaptureOpenMeshLog is alive, when it keeps it.
// Connecting and disconnecting per read would leak: OpenMesh 9's
// multiplex_streambuf::disconnect drops its target without deleting it.
class OpenMeshLogRouter : public std::streambuf {
 public:
  explicit OpenMeshLogRouter(std::ostream* pass_to) : pass_to_(pass_to) {}
  std::string* capture = nullptr;  // set under openmesh_log_mutex()

 protected:
  int overflow(int c) override {
    if (c == traits_type::eof()) return 0;
    const char ch = static_cast<char>(c);
    xsputn(&ch, 1);
    return c;
  }
  std::streamsize xsputn(const char* text, std::streamsize n) override {
    if (capture) capture->append(text, static_cast<std::size_t>(n));
    else if (pass_to_) pass_to_->write(text, n);
    return n;
  }

 private:
  std::ostream* pass_to_;
};

std::vector<OpenMeshLogRouter*>& openmesh_log_routers() {
  static std::vector<OpenMeshLogRouter*> routers = [] {
    std::vector<OpenMeshLogRouter*> out;
    for (OpenMesh::mostream* s : {&::omerr(), &::omlog(), &::omout()}) {
      std::ostream* pass_to = nullptr;
      if (s->disconnect(std::cerr)) pass_to = &std::cerr;
      if (s->disconnect(std::cout)) pass_to = &std::cout;
      // Built in static storage and never destroyed: OpenMesh may still log
      // while statics are torn down at exit.
      struct Routed {
        OpenMeshLogRouter router;
        std::ostream stream;
        explicit Routed(std::ostream* p) : router(p), stream(&router) {}
      };
      alignas(Routed) static unsigned char storage[3][sizeof(Routed)];
      Routed* routed = new (storage[out.size()]) Routed(pass_to);
      s->connect(routed->stream);
      out.push_back(&routed->router);
    }
    return out;
  }();
  return routers;
}

// Keeps OpenMesh's log text while alive. Hold openmesh_log_mutex().
class CaptureOpenMeshLog {
 public:
  CaptureOpenMeshLog() {
    for (OpenMeshLogRouter* r : openmesh_log_routers()) r->capture = &captured_;
  }
  ~CaptureOpenMeshLog() {
    for (OpenMesh::mostream* s : {&::omerr(), &::omlog(), &::omout()}) s->flush();
    for (OpenMeshLogRouter* r : openmesh_log_routers()) r->capture = nullptr;
  }
  std::string text() {
    for (OpenMesh::mostream* s : {&::omerr(), &::omlog(), &::omout()}) s->flush();
    return captured_;
  }

 private:
  std::string captured_;
};

std::string first_line(const std::string& text) {
  std::size_t b = text.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  std::size_t e = text.find('\n', b);
  std::string line = text.substr(b, e == std::string::npos ? std::string::npos : e - b);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  return line;
}

// Flips faces so that every edge shared by exactly two faces is used in
// opposite directions, walking each patch (faces joined by such edges)
// breadth-first from its first face; a patch where more than half the faces
// would flip is flipped the other way instead, keeping the file's majority
// winding. Edges with three or more faces are not walked. Returns the number
// of faces flipped. Deterministic: depends only on the face order.
std::size_t orient_consistently(std::vector<std::array<int, 3>>& triangles) {
  struct Use {
    int lo, hi;
    std::uint32_t face;
    bool forward;  // the face walks the edge lo -> hi
    bool operator<(const Use& o) const { return std::tie(lo, hi, face) < std::tie(o.lo, o.hi, o.face); }
  };
  std::vector<Use> uses;
  uses.reserve(3 * triangles.size());
  for (std::uint32_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = triangles[f][k], b = triangles[f][(k + 1) % 3];
      uses.push_back({std::min(a, b), std::max(a, b), f, a < b});
    }
  std::sort(uses.begin(), uses.end());
  // Neighbour across each two-face edge, and whether the two agree.
  std::vector<std::array<std::pair<std::uint32_t, bool>, 3>> neighbour(
      triangles.size(), {std::pair{UINT32_MAX, false}, std::pair{UINT32_MAX, false}, std::pair{UINT32_MAX, false}});
  std::vector<std::uint8_t> slots(triangles.size(), 0);
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    while (j < uses.size() && uses[j].lo == uses[i].lo && uses[j].hi == uses[i].hi) ++j;
    if (j - i == 2) {
      const Use &u = uses[i], &w = uses[i + 1];
      const bool consistent = u.forward != w.forward;
      if (slots[u.face] < 3) neighbour[u.face][slots[u.face]++] = {w.face, consistent};
      if (slots[w.face] < 3) neighbour[w.face][slots[w.face]++] = {u.face, consistent};
    }
    i = j;
  }
  std::vector<std::int8_t> flip(triangles.size(), -1);  // -1 unvisited, 0 keep, 1 flip
  std::size_t flipped = 0;
  std::vector<std::uint32_t> patch;
  for (std::uint32_t seed = 0; seed < triangles.size(); ++seed) {
    if (flip[seed] >= 0) continue;
    patch.clear();
    patch.push_back(seed);
    flip[seed] = 0;
    std::size_t flips = 0;
    for (std::size_t head = 0; head < patch.size(); ++head) {
      const std::uint32_t f = patch[head];
      for (int k = 0; k < slots[f]; ++k) {
        const auto [g, consistent] = neighbour[f][k];
        if (flip[g] >= 0) continue;
        flip[g] = static_cast<std::int8_t>(consistent ? flip[f] : 1 - flip[f]);
        flips += flip[g];
        patch.push_back(g);
      }
    }
    const bool invert = 2 * flips > patch.size();
    for (std::uint32_t f : patch) {
      if (invert) flip[f] = static_cast<std::int8_t>(1 - flip[f]);
      if (flip[f]) {
        std::swap(triangles[f][1], triangles[f][2]);
        ++flipped;
      }
    }
  }
  return flipped;
}

// ---------------------------------------------------------- soup -> mesh

struct TriangleKey {
  int a, b, c;  // sorted
  bool operator==(const TriangleKey& o) const { return a == o.a && b == o.b && c == o.c; }
};
struct TriangleKeyHash {
  std::size_t operator()(const TriangleKey& k) const {
    std::uint64_t h = static_cast<std::uint32_t>(k.a);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.b);
    h = h * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint32_t>(k.c);
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

// The soup's polygons as triangles: indices and coordinates checked,
// polygons fan-split, degenerate and duplicate triangles dropped (counted).
std::vector<std::array<int, 3>> soup_triangles(const std::string& path, const SoupImporter& soup, ReadReport* report) {
  const std::size_t nv = soup.points.size();
  for (std::size_t i = 0; i < nv; ++i) {
    const Vec3& p = soup.points[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) throw_non_finite(path, i, p);
  }
  check_coordinate_range(path, soup.points);
  // Fan-triangulate, drop triangles with a repeated corner and exact
  // duplicates (same corner set, either orientation).
  std::vector<std::array<int, 3>> triangles;
  triangles.reserve(soup.starts.size());
  std::unordered_set<TriangleKey, TriangleKeyHash> seen;
  seen.reserve(soup.starts.size() * 2);
  for (std::size_t f = 0; f < soup.starts.size(); ++f) {
    const std::size_t b = soup.starts[f];
    const std::size_t e = f + 1 < soup.starts.size() ? soup.starts[f + 1] : soup.corners.size();
    for (std::size_t k = b; k < e; ++k) {
      const int v = soup.corners[k];
      if (v < 0)
        throw InputError(path + ": face " + std::to_string(f) + " (counting from 0) has a negative vertex index " +
                         std::to_string(v));
      if (static_cast<std::size_t>(v) >= nv)
        throw InputError(path + ": face " + std::to_string(f) + " (counting from 0) refers to vertex " +
                         std::to_string(v) + " but the file has only " + std::to_string(nv) + " vertices");
    }
    const std::size_t n = e - b;
    if (n < 3) {
      ++report->degenerate_faces_dropped;
      continue;
    }
    if (n > 3) ++report->polygons_triangulated;
    for (std::size_t k = 1; k + 1 < n; ++k) {
      std::array<int, 3> t{soup.corners[b], soup.corners[b + k], soup.corners[b + k + 1]};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
        ++report->degenerate_faces_dropped;
        continue;
      }
      std::array<int, 3> s = t;
      std::sort(s.begin(), s.end());
      if (!seen.insert(TriangleKey{s[0], s[1], s[2]}).second) {
        ++report->duplicate_faces_dropped;
        continue;
      }
      triangles.push_back(t);
    }
  }
  if (triangles.empty()) {
    if (soup.starts.empty())
      throw InputError(path + ": not a mesh file (no faces read; " + std::to_string(nv) + " vertices)");
    throw InputError(path + ": no usable faces (all " + std::to_string(soup.starts.size()) + " faces are degenerate)");
  }
  return triangles;
}

TriMesh build_mesh(const std::string& path, const SoupImporter& soup, ReadReport* report) {
  const std::size_t nv = soup.points.size();
  std::vector<std::array<int, 3>> triangles = soup_triangles(path, soup, report);
  report->faces_reoriented = orient_consistently(triangles);
  // Keep referenced vertices only, in file order.
  std::vector<int> remap(nv, -1);
  for (const auto& t : triangles)
    for (int v : t) remap[v] = 0;
  TriMesh mesh;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < nv; ++i)
    if (remap[i] == 0) ++kept;
  mesh.reserve(kept, kept * 3, triangles.size());
  for (std::size_t i = 0; i < nv; ++i)
    if (remap[i] == 0) remap[i] = mesh.add_vertex(soup.points[i]).idx();
  report->unreferenced_vertices_removed = nv - kept;
  {
    Vec3 lo(0, 0, 0), hi(0, 0, 0);
    bool first = true;
    for (std::size_t i = 0; i < nv; ++i) {
      if (remap[i] < 0) continue;
      if (first) lo = hi = soup.points[i];
      lo.minimize(soup.points[i]);
      hi.maximize(soup.points[i]);
      first = false;
    }
    // The largest extent, not the norm: squaring 1e-300 underflows to 0.
    const double extent = (hi - lo).max();
    if (extent > 0 && extent < kMinExtent) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", extent);
      throw InputError(path + ": the mesh is too small: largest bounding-box extent " + buf +
                       "; meshsimp supports extents from 1e-18 (scale the mesh)");
    }
  }
  // A face OpenMesh cannot link (an edge that already has two faces, or the
  // same directed edge twice, or a vertex whose fan has no free gap) gets
  // copies of as few of its corners as make it fit: one corner, then two,
  // then all three (which always works: an isolated triangle). The copies
  // keep the original positions, so the surface is unchanged; only the
  // connectivity is cut there. Copies made for a failed attempt are reused
  // by the next attempt of the same face, and unused ones are dropped below.
  std::size_t spare_copies = 0;
  for (const auto& t : triangles) {
    const OpenMesh::VertexHandle v[3] = {OpenMesh::VertexHandle(remap[t[0]]), OpenMesh::VertexHandle(remap[t[1]]),
                                         OpenMesh::VertexHandle(remap[t[2]])};
    if (mesh.add_face(v[0], v[1], v[2]).is_valid()) continue;
    ++report->nonmanifold_faces_split;
    OpenMesh::VertexHandle copy[3];
    static const int subsets[] = {1, 2, 4, 3, 6, 5, 7};  // bit k: use a copy of corner k
    int used = 0;
    for (int subset : subsets) {
      OpenMesh::VertexHandle w[3];
      for (int k = 0; k < 3; ++k) {
        if (subset & (1 << k)) {
          if (!copy[k].is_valid()) {
            const Vec3 p = mesh.point(v[k]);  // by value: add_vertex may reallocate
            copy[k] = mesh.add_vertex(p);
          }
          w[k] = copy[k];
        } else {
          w[k] = v[k];
        }
      }
      if (mesh.add_face(w[0], w[1], w[2]).is_valid()) {
        used = subset;
        break;
      }
    }
    for (int k = 0; k < 3; ++k)
      if (copy[k].is_valid() && !(used & (1 << k))) ++spare_copies;
  }
  if (spare_copies == 0) return mesh;
  // Rebuild without the unused copies; the same faces in the same order link
  // the same way.
  TriMesh compact;
  compact.reserve(mesh.n_vertices() - spare_copies, mesh.n_edges(), mesh.n_faces());
  std::vector<int> index(mesh.n_vertices(), -1);
  for (const auto vh : mesh.vertices())
    if (!mesh.is_isolated(vh)) index[vh.idx()] = compact.add_vertex(mesh.point(vh)).idx();
  for (const auto fh : mesh.faces()) {
    std::vector<OpenMesh::VertexHandle> corners;
    for (const auto fv : mesh.fv_range(fh)) corners.push_back(OpenMesh::VertexHandle(index[fv.idx()]));
    compact.add_face(corners);
  }
  return compact;
}

// Replaces OpenMesh's float positions by ours when they are the same numbers.
void refine_positions(SoupImporter* soup, const Precheck& check) {
  if (check.positions.empty() || check.positions.size() != soup->points.size()) return;
  for (std::size_t i = 0; i < check.positions.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double ours = check.positions[i][c];
      const double theirs = soup->points[i][c];
      // OpenMesh parsed to float: ours, rounded to float, must be within one
      // float ulp of theirs (decimal->double->float may round differently
      // from decimal->float in the last bit).
      const float rounded = static_cast<float>(ours);
      if (rounded != static_cast<float>(theirs) && std::nextafter(rounded, static_cast<float>(theirs)) != static_cast<float>(theirs))
        return;
    }
  for (std::size_t i = 0; i < check.positions.size(); ++i) soup->points[i] = check.positions[i];
}

// ---------------------------------------------------------------- writing

class Sink {
 public:
  Sink(const std::string& path, const std::string& tmp) : path_(path) {
    file_ = std::fopen(tmp.c_str(), "wb");
    if (!file_) throw OutputError(path + ": cannot create: " + std::strerror(errno));
  }
  ~Sink() {
    if (file_) std::fclose(file_);
  }
  void put(const void* data, std::size_t n) {
    if (std::fwrite(data, 1, n, file_) != n) fail();
  }
  void text(const std::string& s) { put(s.data(), s.size()); }
  void printf_line(const char* fmt, ...) __attribute__((format(printf, 2, 3))) {
    va_list args;
    va_start(args, fmt);
    const int n = std::vfprintf(file_, fmt, args);
    va_end(args);
    if (n < 0) fail();
  }
  template <class T>
  void le(T value) {  // little-endian bytes whatever the host
    unsigned char b[sizeof(T)];
    std::memcpy(b, &value, sizeof(T));
    if (!host_is_little_endian()) std::reverse(b, b + sizeof(T));
    put(b, sizeof(T));
  }
  void close() {
    const bool bad = std::ferror(file_) != 0;
    const int rc = std::fclose(file_);
    file_ = nullptr;
    if (bad || rc != 0) fail();
  }

 private:
  [[noreturn]] void fail() { throw OutputError(path_ + ": cannot write: " + std::strerror(errno)); }
  std::string path_;
  std::FILE* file_ = nullptr;
};

// Live vertices and faces, with vertex indices renumbered over live vertices.
struct LiveMesh {
  std::vector<int> vertices;                // handle idx of each written vertex
  std::vector<std::array<int, 3>> faces;   // written indices
};

LiveMesh live_elements(const TriMesh& mesh) {
  LiveMesh live;
  std::vector<int> index(mesh.n_vertices(), -1);
  for (std::size_t i = 0; i < mesh.n_vertices(); ++i) {
    const OpenMesh::VertexHandle vh(static_cast<int>(i));
    if (mesh.has_vertex_status() && mesh.status(vh).deleted()) continue;
    index[i] = static_cast<int>(live.vertices.size());
    live.vertices.push_back(static_cast<int>(i));
  }
  for (std::size_t f = 0; f < mesh.n_faces(); ++f) {
    const OpenMesh::FaceHandle fh(static_cast<int>(f));
    if (mesh.has_face_status() && mesh.status(fh).deleted()) continue;
    std::array<int, 3> t{};
    int k = 0;
    for (auto fv : mesh.fv_range(fh)) {
      if (k < 3) t[k] = index[fv.idx()];
      ++k;
    }
    if (k != 3 || t[0] < 0 || t[1] < 0 || t[2] < 0) continue;  // face on a deleted vertex: skip
    live.faces.push_back(t);
  }
  return live;
}

void write_ply(Sink& out, const TriMesh& mesh, const LiveMesh& live, const WriteOptions& opt) {
  const bool colors = opt.vertex_colors != nullptr, quality = opt.vertex_quality != nullptr;
  out.text("ply\n");
  out.text(opt.binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n");
  out.text("comment written by meshsimp\n");
  out.text("element vertex " + std::to_string(live.vertices.size()) + "\n");
  out.text("property double x\nproperty double y\nproperty double z\n");
  if (colors) out.text("property uchar red\nproperty uchar green\nproperty uchar blue\n");
  if (quality) out.text("property float quality\n");
  out.text("element face " + std::to_string(live.faces.size()) + "\n");
  out.text("property list uchar int vertex_indices\nend_header\n");
  for (int v : live.vertices) {
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(v));
    if (opt.binary) {
      for (int c = 0; c < 3; ++c) out.le(p[c]);
      if (colors) out.put((*opt.vertex_colors)[v].data(), 3);
      if (quality) out.le((*opt.vertex_quality)[v]);
    } else {
      out.printf_line("%.17g %.17g %.17g", p[0], p[1], p[2]);
      if (colors) {
        const auto& c = (*opt.vertex_colors)[v];
        out.printf_line(" %d %d %d", c[0], c[1], c[2]);
      }
      if (quality) out.printf_line(" %.9g", static_cast<double>((*opt.vertex_quality)[v]));
      out.text("\n");
    }
  }
  for (const auto& t : live.faces) {
    if (opt.binary) {
      const unsigned char three = 3;
      out.put(&three, 1);
      for (int c = 0; c < 3; ++c) out.le(static_cast<std::int32_t>(t[c]));
    } else {
      out.printf_line("3 %d %d %d\n", t[0], t[1], t[2]);
    }
  }
}

void write_obj(Sink& out, const TriMesh& mesh, const LiveMesh& live) {
  for (int v : live.vertices) {
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(v));
    out.printf_line("v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
  }
  for (const auto& t : live.faces) out.printf_line("f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
}

void write_off(Sink& out, const TriMesh& mesh, const LiveMesh& live) {
  out.printf_line("OFF\n%zu %zu 0\n", live.vertices.size(), live.faces.size());
  for (int v : live.vertices) {
    const Vec3& p = mesh.point(OpenMesh::VertexHandle(v));
    out.printf_line("%.17g %.17g %.17g\n", p[0], p[1], p[2]);
  }
  for (const auto& t : live.faces) out.printf_line("3 %d %d %d\n", t[0], t[1], t[2]);
}

void write_stl(Sink& out, const TriMesh& mesh, const LiveMesh& live, bool binary) {
  auto corner = [&](int written_index) { return mesh.point(OpenMesh::VertexHandle(live.vertices[written_index])); };
  if (binary) {
    char header[80] = {};
    std::snprintf(header, sizeof header, "binary STL written by meshsimp");
    out.put(header, 80);
    if (live.faces.size() > std::numeric_limits<std::uint32_t>::max())
      throw OutputError("too many triangles for binary STL");
    out.le(static_cast<std::uint32_t>(live.faces.size()));
  } else {
    out.text("solid meshsimp\n");
  }
  for (const auto& t : live.faces) {
    const Vec3 a = corner(t[0]), b = corner(t[1]), c = corner(t[2]);
    Vec3 n = OpenMesh::cross(b - a, c - a);
    const double len = n.norm();
    n = len > 0 ? n / len : Vec3(0, 0, 0);
    if (binary) {
      for (int k = 0; k < 3; ++k) out.le(static_cast<float>(n[k]));
      for (const Vec3& p : {a, b, c})
        for (int k = 0; k < 3; ++k) out.le(static_cast<float>(p[k]));
      out.le(static_cast<std::uint16_t>(0));
    } else {
      out.printf_line("  facet normal %.9g %.9g %.9g\n    outer loop\n", n[0], n[1], n[2]);
      for (const Vec3& p : {a, b, c})
        out.printf_line("      vertex %.9g %.9g %.9g\n", static_cast<double>(static_cast<float>(p[0])),
                        static_cast<double>(static_cast<float>(p[1])), static_cast<double>(static_cast<float>(p[2])));
      out.text("    endloop\n  endfacet\n");
    }
  }
  if (!binary) out.text("endsolid meshsimp\n");
}

// Loads, checks and parses `path` into a soup and hands it to `finish`
// (under the OpenMesh log capture): the shared part of read_mesh and
// read_triangle_soup.
template <class Finish>
void read_soup(const std::string& path, ReadReport* report_out, Finish finish) {
  Format format;
  std::string shown;
  if (!parse_format(path, true, &format, &shown))
    throw InputError(path + ": unsupported extension '" + shown + "' " + kSupported);
  std::string bytes = load_file(path);
  if (format.gz) bytes = gunzip(path, bytes);
  if (bytes.empty()) throw InputError(path + ": empty file");

  Precheck check;
  if (format.ext == ".ply") check = check_ply(path, bytes);
  else if (format.ext == ".off") check = check_off(path, bytes);
  else if (format.ext == ".obj") check = check_obj(path, bytes);
  else check = check_stl(path, bytes);
  check_coordinate_range(path, check.positions);  // before OpenMesh: it reads OFF/OBJ as float

  SoupImporter soup;
  ReadReport report;
  {
    // OpenMesh's reader and TriMesh::add_face print to omerr(); keep that off
    // the console (our own messages say what matters).
    std::lock_guard<std::mutex> lock(openmesh_log_mutex());
    CaptureOpenMeshLog capture;
    bool ok = false;
    if (check.have_faces) {
      // PLY: our pass already decoded every record (OpenMesh 9's PLY reader
      // mis-parses list properties in the vertex element and face properties
      // before vertex_indices, reading the wrong bytes as indices).
      soup.points.assign(check.positions.begin(), check.positions.end());
      soup.corners = std::move(check.corners);
      soup.starts = std::move(check.starts);
      check.positions.clear();
      ok = true;
    } else {
      // OpenMesh's OBJ reader opens the file an `mtllib` line names (absolute,
      // or relative to the working directory when reading from memory) and
      // reads it to the end: `mtllib /dev/zero` never returned. We use no
      // materials: the keyword becomes a comment before OpenMesh sees it.
      for (const std::size_t at : check.material_libraries) bytes[at] = '#';
      MemoryBuf buffer(bytes);
      std::istream stream(&buffer);
      OpenMesh::IO::Options options;
      if (check.binary) options += OpenMesh::IO::Options::Binary;
      try {
        ok = OpenMesh::IO::IOManager().read(stream, format.ext, soup, options);
      } catch (const std::bad_alloc&) {
        throw;
      } catch (const std::exception& e) {
        throw InputError(path + ": OpenMesh's reader failed: " + e.what());
      }
    }
    if (!ok) {
      const std::string why = first_line(capture.text());
      throw InputError(path + ": OpenMesh could not read the file" + (why.empty() ? "" : ": " + why));
    }
    bytes.clear();
    bytes.shrink_to_fit();
    if ((format.ext == ".obj" || (format.ext == ".stl" && !check.binary)) && check.text_faces > soup.starts.size())
      report.degenerate_faces_dropped += check.text_faces - soup.starts.size();  // OpenMesh drops faces with < 3 distinct corners
    refine_positions(&soup, check);
    finish(soup, &report);
  }
  if (report_out) *report_out = report;
}

}  // namespace

TriMesh read_mesh(const std::string& path, ReadReport* report) {
  TriMesh mesh;
  read_soup(path, report, [&](const SoupImporter& soup, ReadReport* r) { mesh = build_mesh(path, soup, r); });
  return mesh;
}

TriangleSoup read_triangle_soup(const std::string& path, ReadReport* report) {
  TriangleSoup out;
  read_soup(path, report, [&](const SoupImporter& soup, ReadReport* r) {
    out.triangles = soup_triangles(path, soup, r);
    out.points = soup.points;
  });
  return out;
}

void write_mesh(const TriMesh& mesh, const std::string& path, const WriteOptions& options) {
  Format format;
  std::string shown;
  if (!parse_format(path, false, &format, &shown))
    throw OutputError(path + ": unsupported extension '" + shown + "' (supported: .ply .obj .off .stl)");
  const bool extras = options.vertex_colors || options.vertex_quality;
  if (extras && format.ext != ".ply")
    throw OutputError(path + ": per-vertex colours or quality can only be written to .ply");
  if (options.vertex_colors && options.vertex_colors->size() != mesh.n_vertices())
    throw OutputError(path + ": " + std::to_string(options.vertex_colors->size()) + " vertex colours for " +
                      std::to_string(mesh.n_vertices()) + " vertices");
  if (options.vertex_quality && options.vertex_quality->size() != mesh.n_vertices())
    throw OutputError(path + ": " + std::to_string(options.vertex_quality->size()) + " vertex quality values for " +
                      std::to_string(mesh.n_vertices()) + " vertices");
  const LiveMesh live = live_elements(mesh);
  write_file_atomically(path, [&](const std::string& tmp) {
    Sink out(path, tmp);
    if (format.ext == ".ply") write_ply(out, mesh, live, options);
    else if (format.ext == ".obj") write_obj(out, mesh, live);
    else if (format.ext == ".off") write_off(out, mesh, live);
    else write_stl(out, mesh, live, options.binary);
    out.close();
  });
}

}  // namespace meshsimp
