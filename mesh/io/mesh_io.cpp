// SPDX-License-Identifier: Apache-2.0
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

#include <zlib.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <istream>
#include <map>
#include <mutex>
#include <new>
#include <streambuf>
#include <string>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "mesh/io/attribute_soup.h"
#include "mesh/io/file_bytes.h"
#include "mesh/io/formats.h"
#include "mesh/io/gltf.h"
#include "mesh/io/openmesh_import.h"
#include "mesh/io/ply_decoder.h"
#include "mesh/io/soup_repair.h"
#include "mesh/openmesh_log.h"

namespace meshsimp {

using namespace io;

namespace {

void write_format(Sink& out, const std::string& ext, const TriMesh& mesh, const LiveMesh& live,
                  const WriteOptions& options) {
  if (ext == ".ply")
    write_ply(out, mesh, live, options);
  else if (ext == ".obj")
    write_obj(out, mesh, live, options.attributes);
  else if (ext == ".off")
    write_off(out, mesh, live, options.attributes);
  else
    write_stl(out, mesh, live, options.binary);
}

// `from` gzip-compressed into `to` (zlib; no file name or time in the
// header, so the bytes depend only on the content).
void gzip_file(const std::string& path, const std::string& from, const std::string& to) {
  std::FILE* in = std::fopen(from.c_str(), "rb");
  if (!in) throw OutputError(path + ": cannot read back the uncompressed output: " + std::strerror(errno));
  gzFile out = gzopen(to.c_str(), "wb6");
  if (!out) {
    std::fclose(in);
    throw OutputError(path + ": cannot create: " + std::strerror(errno));
  }
  std::vector<char> buffer(1 << 20);
  bool ok = true;
  for (;;) {
    const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), in);
    if (n == 0) break;
    if (gzwrite(out, buffer.data(), static_cast<unsigned>(n)) != static_cast<int>(n)) {
      ok = false;
      break;
    }
  }
  ok = ok && !std::ferror(in);
  std::fclose(in);
  if (gzclose(out) != Z_OK || !ok) throw OutputError(path + ": cannot write: " + std::strerror(errno));
}

const char* const kSupported = "(supported: .ply .obj .off .stl, optionally .gz)";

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

// Loads, checks and parses `path` into a soup and hands it to `finish`:
// the shared part of read_mesh and read_triangle_soup. Returns what `finish`
// returns, as it returns it (a TriMesh has no move constructor: a copy
// would cost a second mesh).
template <class Finish>
auto read_soup(const std::string& path, ReadReport* report_out, Finish finish, MeshAttributes* attributes = nullptr) {
  Format format;
  std::string shown;
  if (!parse_format(path, true, &format, &shown))
    throw InputError(path + ": unsupported extension '" + shown + "' " + kSupported);
  Precheck check;
  std::string bytes;
  if (format.ext == ".ply") {
    check = check_ply(path, attributes != nullptr);  // streams the file (inflating it) through the shared decoder
  } else {
    bytes = load_file(path);
    if (format.gz) bytes = gunzip(path, bytes);
    if (bytes.empty()) throw InputError(path + ": empty file");
    normalize_text(format.ext, &bytes);
    if (format.ext == ".off")
      check = check_off(path, bytes, attributes != nullptr);
    else if (format.ext == ".obj")
      check = check_obj(path, bytes);
    else
      check = check_stl(path, bytes);
    check_coordinate_range(path, check.positions);  // before OpenMesh: it reads OFF/OBJ as float
  }

  SoupImporter soup;
  ReadReport local;
  ReadReport& report = report_out ? *report_out : local;
  report = {};
  report.trailing_bytes_ignored = check.trailing_bytes;
  if (attributes && check.obj.any) {
    // An OBJ with colours, vt, vn or usemtl: the soup from our pass, cut at
    // its texture wedges (mesh/io/attribute_soup.h).
    build_obj_wedges(check, &soup, &check.attributes);
    check.positions.clear();
    check.corners.clear();
  } else if (check.have_faces) {
    // PLY: our pass already decoded every record (OpenMesh 9's PLY reader
    // mis-parses list properties in the vertex element and face properties
    // before vertex_indices, reading the wrong bytes as indices).
    soup.points.assign(check.positions.begin(), check.positions.end());
    soup.corners = std::move(check.corners);
    soup.starts = std::move(check.starts);
    check.positions.clear();
  } else {
    // OpenMesh's reader prints to omerr(); keep that off the console (our
    // own messages say what matters) and name its first line on failure.
    route_openmesh_log();
    std::lock_guard<std::mutex> lock(openmesh_log_mutex());
    CaptureOpenMeshLog capture;
    // OpenMesh's OBJ reader opens the file an `mtllib` line names (absolute,
    // or relative to the working directory when reading from memory) and
    // reads it to the end: `mtllib /dev/zero` never returned. We use no
    // materials: the keyword becomes a comment before OpenMesh sees it, as
    // do the vt (vn) lines when one is not finite (dropped; OpenMesh would
    // refuse the file).
    for (const std::size_t at : check.hidden_lines) bytes[at] = '#';
    MemoryBuf buffer(bytes);
    std::istream stream(&buffer);
    OpenMesh::IO::Options options;
    if (check.binary) options += OpenMesh::IO::Options::Binary;
    bool ok = false;
    try {
      ok = OpenMesh::IO::IOManager().read(stream, format.ext, soup, options);
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(path + ": OpenMesh's reader failed: " + e.what());
    }
    if (!ok) {
      const std::string why = first_line(capture.text());
      throw InputError(path + ": OpenMesh could not read the file" + (why.empty() ? "" : ": " + why));
    }
  }
  bytes.clear();
  bytes.shrink_to_fit();
  if ((format.ext == ".obj" || (format.ext == ".stl" && !check.binary)) && check.text_faces > soup.starts.size())
    report.degenerate_faces_dropped +=
        check.text_faces - soup.starts.size();  // OpenMesh drops faces with < 3 distinct corners
  refine_positions(&soup, check);
  if (attributes) {
    *attributes = std::move(check.attributes);
    attributes->source_directory = std::filesystem::path(path).parent_path().string();
  }
  return finish(soup, &report);
}

// Soup vertices with different attribute values (colours, normals, texture
// wedges, materials) are never welded: one class per distinct set of values.
std::vector<std::uint32_t> attribute_classes(const MeshAttributes& a, std::size_t n) {
  std::vector<std::uint32_t> classes(n, 0);
  if (a.vertex.empty() && a.material.empty()) return classes;
  std::map<std::vector<double>, std::uint32_t> id;
  std::vector<double> key;
  for (std::size_t v = 0; v < n; ++v) {
    key.clear();
    for (const VertexProperty& p : a.vertex) key.push_back(v < p.values.size() ? p.values[v] : 0.0);
    if (v < a.material.size()) key.push_back(a.material[v]);
    classes[v] = id.try_emplace(key, static_cast<std::uint32_t>(id.size())).first->second;
  }
  return classes;
}

}  // namespace

TriMesh read_mesh(const std::string& path, ReadReport* report, MeshAttributes* attributes, const ReadOptions& options) {
  return read_soup(
      path, report,
      [&](const SoupImporter& soup, ReadReport* r) -> TriMesh {
        if (!attributes) return build_mesh(path, soup, r, nullptr, options);
        std::vector<std::uint32_t> source;
        const std::vector<std::uint32_t> classes = attribute_classes(*attributes, soup.points.size());
        std::vector<int> welded_to;
        TriMesh mesh = build_mesh(path, soup, r, &source, options, &classes, &welded_to);
        join_welded_positions(welded_to, attributes);
        attributes_per_mesh_vertex(source, attributes);
        return mesh;
      },
      attributes);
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
  if (!parse_format(path, true, &format, &shown) && !(parse_format(path, false, &format, &shown) && !format.gz))
    throw OutputError(path + ": unsupported extension '" + shown + "' (supported: .ply .obj .off .stl, optionally .gz; .glb .gltf)");
  if (options.attributes && !options.attributes->empty()) {
    const MeshAttributes& a = *options.attributes;
    bool sized = a.position.empty() || a.position.size() == mesh.n_vertices();
    sized = sized && (a.material.empty() || a.material.size() == mesh.n_vertices());
    for (const VertexProperty& p : a.vertex) sized = sized && p.values.size() == mesh.n_vertices();
    if (!sized) throw OutputError(path + ": attributes are not sized to the mesh's " + std::to_string(mesh.n_vertices()) + " vertices");
  }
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
  if (format.ext == ".glb" || format.ext == ".gltf") {
    write_gltf(path, mesh, live, options.attributes, format.ext == ".glb");
    return;
  }
  write_file_atomically(path, [&](const std::string& tmp) {
    if (format.gz) {  // written plain beside, then compressed into the temporary file
      const std::string plain = tmp + ".plain";
      try {
        {
          Sink out(path, plain);
          write_format(out, format.ext, mesh, live, options);
          out.close();
        }
        gzip_file(path, plain, tmp);
      } catch (...) {
        std::remove(plain.c_str());
        throw;
      }
      std::remove(plain.c_str());
      return;
    }
    Sink out(path, tmp);
    if (format.ext == ".ply")
      write_ply(out, mesh, live, options);
    else if (format.ext == ".obj")
      write_obj(out, mesh, live, options.attributes);
    else if (format.ext == ".off")
      write_off(out, mesh, live, options.attributes);
    else
      write_stl(out, mesh, live, options.binary);
    out.close();
  });
}

std::vector<std::string> attributes_in_file(const std::string& path) {
  Format format;
  std::string shown;
  std::vector<std::string> out;
  if (!parse_format(path, true, &format, &shown)) return out;
  MeshAttributes a;
  if (format.ext == ".ply") {
    ply::Input input(path);
    const ply::Header h = ply::read_header(path, input);
    for (int e = 0; e < static_cast<int>(h.elements.size()); ++e) {
      const ply::Element& element = h.elements[e];
      for (int k = 0; k < static_cast<int>(element.properties.size()); ++k) {
        if (e == h.vertex && (k == h.x || k == h.y || k == h.z)) continue;
        if (e == h.face && k == h.face_list) continue;
        if (e == h.strips && k == h.strip_list) continue;
        out.push_back(element.name + " property '" + element.properties[k].name + "'");
      }
      if (e != h.vertex && e != h.face && e != h.strips && element.count > 0)
        out.push_back("element '" + element.name + "' (" + std::to_string(element.count) + ")");
    }
    return out;
  }
  read_mesh(path, nullptr, &a);
  for (const VertexProperty& p : a.vertex) out.push_back("vertex property '" + p.name + "'");
  if (!a.material.empty() || !a.material_libraries.empty()) out.push_back("materials (usemtl/mtllib)");
  out.insert(out.end(), a.dropped.begin(), a.dropped.end());
  return out;
}

MeshAttributes attribute_names(const std::string& path) {
  Format format;
  std::string shown;
  if (parse_format(path, true, &format, &shown) && format.ext == ".ply") return ply_attribute_names(path);
  MeshAttributes a;
  read_mesh(path, nullptr, &a);
  return a;
}

bool ply_has_corner_texcoords(const std::string& path) { return io::ply_has_corner_texcoords(path); }

std::vector<std::string> unwritable_attributes(const MeshAttributes& a, const std::string& path) {
  Format format;
  std::string shown;
  std::vector<std::string> out;
  if (!parse_format(path, false, &format, &shown)) return out;
  const std::string& ext = format.ext;
  const bool materials = !a.material.empty() || !a.material_libraries.empty();
  if (materials && ext != ".obj" && ext != ".glb" && ext != ".gltf") out.push_back("materials (usemtl/mtllib)");
  for (const VertexProperty& p : a.vertex) {
    const AttributeRole r = p.role;
    const bool color = r == AttributeRole::red || r == AttributeRole::green || r == AttributeRole::blue;
    const bool normal = r == AttributeRole::normal_x || r == AttributeRole::normal_y || r == AttributeRole::normal_z;
    const bool uv = r == AttributeRole::tex_u || r == AttributeRole::tex_v;
    bool kept = ext == ".ply";
    if (ext == ".obj" || ext == ".glb" || ext == ".gltf") kept = color || normal || uv;
    if (ext == ".off") kept = color || r == AttributeRole::alpha;
    if (!kept) out.push_back("vertex property '" + p.name + "'");
  }
  return out;
}

}  // namespace meshsimp
