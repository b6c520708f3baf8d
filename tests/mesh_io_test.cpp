// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/mesh_io.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <dirent.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mesh/errors.h"
#include "tests/support/cli_runner.h"
#include "tests/support/scratch_dir.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

const std::string kData = MESHSIMP_TEST_DATA;

using TempDir = test::ScratchDir;

using meshsimp::test::slurp;

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

// A tetrahedron whose coordinates are not representable in float.
TriMesh tetrahedron() {
  return test::corner_tetrahedron({Vec3(0.1, 1.0 / 3.0, -2.0 / 7.0), Vec3(1.0 + 1e-12, M_PI, 0.0),
                                   Vec3(-1e-300, 1.0 / 9.0, 12345.678901234567), Vec3(0.3, 0.7, 1e5 + 0.1)});
}

std::vector<std::array<int, 3>> face_list(const TriMesh& m) {
  std::vector<std::array<int, 3>> faces;
  for (const auto f : m.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (const auto v : m.fv_range(f)) t[k++] = v.idx();
    faces.push_back(t);
  }
  return faces;
}

// Same vertices in the same order and the same faces (up to rotation of each
// face's corners, which OpenMesh may start at another halfedge).
void expect_same_mesh(const TriMesh& expected, const TriMesh& actual, bool exact_positions) {
  ASSERT_EQ(expected.n_vertices(), actual.n_vertices());
  ASSERT_EQ(expected.n_faces(), actual.n_faces());
  for (std::size_t i = 0; i < expected.n_vertices(); ++i) {
    const Vec3 p = expected.point(OpenMesh::VertexHandle(static_cast<int>(i)));
    const Vec3 q = actual.point(OpenMesh::VertexHandle(static_cast<int>(i)));
    for (int c = 0; c < 3; ++c) {
      if (exact_positions)
        EXPECT_EQ(p[c], q[c]) << "vertex " << i;
      else
        EXPECT_EQ(static_cast<double>(static_cast<float>(p[c])), q[c]) << "vertex " << i;
    }
  }
  auto canonical = [](std::array<int, 3> t) {
    while (t[0] != std::min({t[0], t[1], t[2]})) std::rotate(t.begin(), t.begin() + 1, t.end());
    return t;
  };
  const auto fe = face_list(expected), fa = face_list(actual);
  for (std::size_t i = 0; i < fe.size(); ++i) EXPECT_EQ(canonical(fe[i]), canonical(fa[i])) << "face " << i;
}

TEST(MeshIo, RoundTripDoubleFormatsExactly) {
  TempDir dir;
  const TriMesh m = tetrahedron();
  for (const std::string name : {"t.ply", "t_ascii.ply", "t.obj", "t.off"}) {
    WriteOptions opt;
    opt.binary = name != "t_ascii.ply";
    write_mesh(m, dir.file(name), opt);
    ReadReport report;
    const TriMesh back = read_mesh(dir.file(name), &report);
    SCOPED_TRACE(name);
    expect_same_mesh(m, back, true);
    EXPECT_EQ(report.duplicate_faces_dropped + report.degenerate_faces_dropped + report.nonmanifold_faces_split +
                  report.polygons_triangulated + report.unreferenced_vertices_removed,
              0u);
  }
  EXPECT_NE(slurp(dir.file("t_ascii.ply")).find("format ascii 1.0"), std::string::npos);
  EXPECT_NE(slurp(dir.file("t.ply")).find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(slurp(dir.file("t.ply")).find("property double x"), std::string::npos);
}

double as_float(double x) {
  const float f = static_cast<float>(x);
  return f == 0 ? 0.0 : static_cast<double>(f);  // STL cannot tell -0 from 0 after our reader
}

TEST(MeshIo, RoundTripStlAsFloat) {
  TempDir dir;
  const TriMesh m = tetrahedron();
  for (bool binary : {true, false}) {
    WriteOptions opt;
    opt.binary = binary;
    const std::string path = dir.file(binary ? "t.stl" : "t_ascii.stl");
    write_mesh(m, path, opt);
    const TriMesh back = read_mesh(path);
    ASSERT_EQ(back.n_vertices(), 4u);  // STL is welded by position
    ASSERT_EQ(back.n_faces(), 4u);
    // STL has no shared vertex list: compare each face's float corners.
    std::vector<std::vector<double>> expected, actual;
    for (const TriMesh* mesh : {&m, &back}) {
      auto& out = mesh == &m ? expected : actual;
      for (const auto f : mesh->faces()) {
        std::vector<std::array<double, 3>> corners;
        for (const auto v : mesh->fv_range(f)) {
          const Vec3 p = mesh->point(v);
          corners.push_back({as_float(p[0]), as_float(p[1]), as_float(p[2])});
        }
        std::rotate(corners.begin(), std::min_element(corners.begin(), corners.end()), corners.end());
        std::vector<double> flat;
        for (const auto& c : corners) flat.insert(flat.end(), c.begin(), c.end());
        out.push_back(flat);
      }
    }
    EXPECT_EQ(expected, actual) << (binary ? "binary" : "ascii");
  }
  EXPECT_EQ(slurp(dir.file("t.stl")).size(), 84u + 4u * 50u);
  EXPECT_EQ(slurp(dir.file("t_ascii.stl")).compare(0, 5, "solid"), 0);
}

TEST(MeshIo, WritesAreDeterministic) {
  TempDir dir;
  const TriMesh m = tetrahedron();
  for (const std::string ext : {".ply", ".obj", ".off", ".stl"}) {
    write_mesh(m, dir.file("a" + ext));
    write_mesh(m, dir.file("b" + ext));
    EXPECT_EQ(slurp(dir.file("a" + ext)), slurp(dir.file("b" + ext))) << ext;
  }
}

TEST(MeshIo, PlyColoursAndQuality) {
  TempDir dir;
  const TriMesh m = tetrahedron();
  const std::vector<std::array<unsigned char, 3>> colours = {{{255, 0, 0}}, {{0, 255, 0}}, {{0, 0, 255}}, {{1, 2, 3}}};
  const std::vector<float> quality = {0.5f, 1.5f, -2.0f, 3.25f};
  WriteOptions opt;
  opt.vertex_colors = &colours;
  opt.vertex_quality = &quality;
  write_mesh(m, dir.file("c.ply"), opt);
  const std::string bytes = slurp(dir.file("c.ply"));
  EXPECT_NE(bytes.find("property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float quality\n"),
            std::string::npos);
  // 4 vertices of 3 doubles + 3 bytes + 1 float, 4 faces of 1 + 3 ints.
  const std::size_t header = bytes.find("end_header\n") + 11;
  EXPECT_EQ(bytes.size() - header, 4u * (24 + 3 + 4) + 4u * 13);
  expect_same_mesh(m, read_mesh(dir.file("c.ply")), true);

  opt.binary = false;
  write_mesh(m, dir.file("c_ascii.ply"), opt);
  EXPECT_NE(slurp(dir.file("c_ascii.ply")).find(" 0 0 255 -2\n"), std::string::npos);
  expect_same_mesh(m, read_mesh(dir.file("c_ascii.ply")), true);

  EXPECT_THROW(write_mesh(m, dir.file("c.obj"), opt), OutputError);
  const std::vector<float> short_quality = {1.0f};
  WriteOptions bad;
  bad.vertex_quality = &short_quality;
  EXPECT_THROW(write_mesh(m, dir.file("d.ply"), bad), OutputError);
}

void gzip_file(const std::string& from, const std::string& to) {
  const std::string bytes = slurp(from);
  gzFile gz = gzopen(to.c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, bytes.data(), static_cast<unsigned>(bytes.size())), static_cast<int>(bytes.size()));
  ASSERT_EQ(gzclose(gz), Z_OK);
}

TEST(MeshIo, ReadsGzip) {
  TempDir dir;
  const TriMesh m = tetrahedron();
  for (const std::string ext : {".ply", ".obj", ".off"}) {
    write_mesh(m, dir.file("t" + ext));
    gzip_file(dir.file("t" + ext), dir.file("t" + ext + ".gz"));
    expect_same_mesh(m, read_mesh(dir.file("t" + ext + ".gz")), true);
  }
  write_mesh(m, dir.file("t.stl"));
  gzip_file(dir.file("t.stl"), dir.file("T.STL.GZ"));
  EXPECT_EQ(read_mesh(dir.file("T.STL.GZ")).n_faces(), 4u);

  // A real file: the bunny through gzip equals the plain read.
  gzip_file(kData + "/bun_zipper_res4.ply", dir.file("bunny.ply.gz"));
  expect_same_mesh(read_mesh(kData + "/bun_zipper_res4.ply"), read_mesh(dir.file("bunny.ply.gz")), true);

  // Not gzip, and truncated gzip.
  spit(dir.file("fake.ply.gz"), "ply\nformat ascii 1.0\n");
  EXPECT_THROW(read_mesh(dir.file("fake.ply.gz")), InputError);
  const std::string gz = slurp(dir.file("t.ply.gz"));
  spit(dir.file("cut.ply.gz"), gz.substr(0, gz.size() / 2));
  try {
    read_mesh(dir.file("cut.ply.gz"));
    FAIL() << "truncated gzip accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.ply.gz"), std::string::npos) << e.what();
  }
}

TEST(MeshIo, ExtensionsAreCaseInsensitive) {
  TempDir dir;
  write_mesh(tetrahedron(), dir.file("UPPER.PLY"));
  expect_same_mesh(tetrahedron(), read_mesh(dir.file("UPPER.PLY")), true);
  write_mesh(tetrahedron(), dir.file("Mixed.Obj"));
  expect_same_mesh(tetrahedron(), read_mesh(dir.file("Mixed.Obj")), true);
}

TEST(MeshIo, BigEndianBinaryPly) {
  TempDir dir;
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  auto be = [&](const void* p, int n) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (int i = n - 1; i >= 0; --i) bytes.push_back(static_cast<char>(b[i]));  // host is little-endian
  };
  const double coords[9] = {0.1, 0.2, 0.3, 1.0 / 3.0, 0, 0, 0, 2.0 / 3.0, 0};
  for (double c : coords) be(&c, 8);
  bytes.push_back(3);
  for (int i : {0, 1, 2}) be(&i, 4);
  spit(dir.file("be.ply"), bytes);
  const TriMesh m = read_mesh(dir.file("be.ply"));
  ASSERT_EQ(m.n_faces(), 1u);
  EXPECT_EQ(m.point(OpenMesh::VertexHandle(1))[0], 1.0 / 3.0);
  EXPECT_EQ(m.point(OpenMesh::VertexHandle(2))[1], 2.0 / 3.0);
}

TEST(MeshIo, RepairsAreCounted) {
  TempDir dir;
  // A quad (triangulated), a face with a repeated corner, a duplicate of the
  // first triangle in the other orientation, an unused vertex, and a third
  // face on edge 0-1 (non-manifold edge).
  spit(dir.file("r.off"),
       "OFF\n7 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n5 5 5\n0.5 -1 0\n0.5 0 1\n"
       "4 0 1 2 3\n3 0 0 1\n3 2 1 0\n3 1 0 5\n3 1 0 6\n3 1 2 2\n");
  ReadReport r;
  const TriMesh m = read_mesh(dir.file("r.off"), &r);
  EXPECT_EQ(r.polygons_triangulated, 1u);
  EXPECT_EQ(r.degenerate_faces_dropped, 2u);
  EXPECT_EQ(r.duplicate_faces_dropped, 1u);
  EXPECT_EQ(r.unreferenced_vertices_removed, 1u);
  EXPECT_EQ(r.nonmanifold_faces_split, 1u);
  EXPECT_EQ(m.n_faces(), 4u);          // 2 from the quad, 1-0-5, 1-0-6
  EXPECT_EQ(m.n_vertices(), 6u + 2u);  // 6 used + copies of both ends of the non-manifold edge (twins)

  // OBJ: OpenMesh's reader itself drops faces with repeated corners; we count them.
  spit(dir.file("d.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 1 3\n");
  ReadReport r2;
  EXPECT_EQ(read_mesh(dir.file("d.obj"), &r2).n_faces(), 1u);
  EXPECT_EQ(r2.degenerate_faces_dropped, 1u);
}

TEST(MeshIo, ReadsBundledMeshes) {
  struct Case {
    const char* name;
    std::size_t vertices, faces;
  };
  for (const Case& c :
       {Case{"beethoven.ply", 2521, 5030 - 2}, Case{"bones.off", 2154, 4204}, Case{"fandisk.off", 6475, 12946}}) {
    ReadReport r;
    const TriMesh m = read_mesh(kData + "/" + c.name, &r);
    EXPECT_EQ(m.n_vertices(), c.vertices) << c.name;
    EXPECT_EQ(m.n_faces(), c.faces) << c.name;
  }
  ReadReport rb;
  read_mesh(kData + "/beethoven.ply", &rb);
  EXPECT_EQ(rb.duplicate_faces_dropped, 2u);  // two faces repeated in the file
  ReadReport r;
  const TriMesh bunny = read_mesh(kData + "/bun_zipper_res4.ply", &r);
  EXPECT_EQ(r.duplicate_faces_dropped, 40u);  // the file repeats 40 faces
  EXPECT_EQ(bunny.n_faces(), 948u - 40u);
}

void expect_input_error(const std::string& path, const std::string& needle) {
  try {
    read_mesh(path);
    ADD_FAILURE() << path << ": read without error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;  // starts with the path
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

TEST(MeshIo, MalformedFilesAreInputErrors) {
  const std::string d = kData + "/defects/";
  expect_input_error(d + "nan_coordinate.obj", "vertex 2");
  expect_input_error(d + "nan_coordinate_binary.ply", "vertex 2");
  expect_input_error(d + "index_out_of_range.obj", "refers to vertex 3");
  expect_input_error(d + "index_out_of_range.off", "refers to vertex 7");
  expect_input_error(d + "negative_index.ply", "negative vertex index");
  expect_input_error(d + "negative_index.off", "negative vertex index");
  expect_input_error(d + "lying_face_count.ply", "header declares 1099511627776 faces but the file has only");
  expect_input_error(d + "truncated_binary.ply", "truncated");
  expect_input_error(d + "empty.ply", "empty file");
  expect_input_error(d + "unsupported.xyz",
                     "unsupported extension '.xyz' (supported: .ply .obj .off .stl, optionally .gz)");
  expect_input_error(d + "zero_faces.ply", "no faces");
  expect_input_error(d + "does_not_exist.ply", "cannot open: No such file or directory");
  expect_input_error(kData, "unsupported extension");
}

TEST(MeshIo, MoreMalformedFiles) {
  TempDir dir;
  auto check = [&](const std::string& name, const std::string& bytes, const std::string& needle) {
    spit(dir.file(name), bytes);
    expect_input_error(dir.file(name), needle);
  };
  check("lying.off", "OFF\n1000000000 1 0\n0 0 0\n", "header declares 1000000000 vertices");
  check("huge_corner_count.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n1000000000 0 1 2\n", "declares 1000000000 corners");
  check("nan.off", "OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n", "vertex 1");
  check("nan_ascii.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n",
        "vertex 1");
  check("no_end_header.ply", "ply\nformat ascii 1.0\nelement vertex 3\n", "end_header");
  check("not_ply.ply", "solid x\n", "not a PLY file");
  check("short.stl", "abc", "not an STL file");
  check("bad_count.stl", std::string(80, ' ') + std::string("\x05\0\0\0", 4) + std::string(50, '\0'),
        "binary STL header declares 5 triangles");
  check("solid_no_facets.stl", "solid nothing\nendsolid nothing\n", "not an STL file");
  check("points.obj", "v 0 0 0\nv 1 0 0\n", "no faces");
  check("big_list.ply",
        "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n\xff\xff\xff\x7f",
        "truncated");
}

TEST(MeshIo, TruncatedRealFilesNeverCrash) {
  TempDir dir;
  for (const std::string name : {"bun_zipper_res4.ply", "fandisk.off"}) {
    const std::string bytes = slurp(kData + "/" + name);
    for (int percent : {1, 10, 50, 90, 99}) {
      const std::string path = dir.file(std::to_string(percent) + "_" + name);
      spit(path, bytes.substr(0, bytes.size() * percent / 100));
      EXPECT_THROW(read_mesh(path), InputError) << path;
    }
  }
  // Binary: write the bunny as binary PLY and STL and cut them.
  const TriMesh bunny = read_mesh(kData + "/bun_zipper_res4.ply");
  for (const std::string name : {"b.ply", "b.stl"}) {
    write_mesh(bunny, dir.file(name));
    const std::string bytes = slurp(dir.file(name));
    for (int percent : {1, 10, 50, 90, 99}) {
      const std::string path = dir.file(std::to_string(percent) + "_" + name);
      spit(path, bytes.substr(0, bytes.size() * percent / 100));
      EXPECT_THROW(read_mesh(path), InputError) << path;
    }
  }
}

TEST(MeshIo, WriteIntoMissingDirectoryThrowsAndLeavesNothing) {
  TempDir dir;
  const std::string path = dir.file("missing/out.ply");
  try {
    write_mesh(tetrahedron(), path);
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(exists(path));
  EXPECT_TRUE(dir.entries().empty());
  EXPECT_THROW(write_mesh(tetrahedron(), dir.file("x.xyz")), OutputError);
  EXPECT_THROW(write_mesh(tetrahedron(), dir.file("x.glb.gz")), OutputError);
  EXPECT_THROW(write_mesh(tetrahedron(), dir.file("missing/x.ply.gz")), OutputError);
  EXPECT_TRUE(dir.entries().empty());
}

TEST(MeshIo, WriteReplacesExistingFileAtomically) {
  TempDir dir;
  const std::string path = dir.file("out.off");
  spit(path, "old content\n");
  const TriMesh m = tetrahedron();
  write_mesh(m, path);
  expect_same_mesh(m, read_mesh(path), true);
  // No temporary left beside it.
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.off"});
}

TEST(MeshIo, DeletedElementsAreNotWritten) {
  TempDir dir;
  const TriMesh tet = tetrahedron();
  TriMesh m;
  const auto extra = m.add_vertex(Vec3(9, 9, 9));  // index 0, deleted below
  for (const auto v : tet.vertices()) m.add_vertex(tet.point(v));
  for (const auto& t : face_list(tet))
    m.add_face(OpenMesh::VertexHandle(t[0] + 1), OpenMesh::VertexHandle(t[1] + 1), OpenMesh::VertexHandle(t[2] + 1));
  const auto lid = m.add_vertex(Vec3(5, 5, 5));
  const auto lid2 = m.add_vertex(Vec3(6, 5, 5));
  const auto lid3 = m.add_vertex(Vec3(6, 6, 5));
  const auto cap = m.add_face(lid, lid2, lid3);
  ASSERT_TRUE(cap.is_valid());
  m.delete_vertex(extra);
  m.delete_face(cap, true);  // also deletes its (now isolated) vertices
  for (const std::string name : {"d.obj", "d.ply", "d.off"}) {
    write_mesh(m, dir.file(name));
    expect_same_mesh(tet, read_mesh(dir.file(name)), true);
  }
}

// Scans mix windings: a face wound against its neighbour is flipped (toward
// the patch's majority), not cut off with copied vertices.
TEST(MeshIo, ReorientsFacesAgainstTheirNeighbours) {
  TempDir dir;
  // Three faces of a strip; the middle one is wound the other way.
  spit(dir.file("mixed.obj"), "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 4 3\nf 2 5 3\n");
  ReadReport r;
  const TriMesh m = read_mesh(dir.file("mixed.obj"), &r);
  EXPECT_EQ(r.faces_reoriented, 1u);
  EXPECT_EQ(r.nonmanifold_faces_split, 0u);
  EXPECT_EQ(m.n_vertices(), 5u);
  for (auto f : m.faces()) EXPECT_GT(m.calc_face_normal(f)[2], 0) << "face " << f.idx() << " still flipped";
  // The majority wins: two of three wound downwards -> the upward one flips.
  spit(dir.file("majority.obj"), "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nf 1 3 2\nf 1 4 3\nf 2 5 3\n");
  ReadReport r2;
  const TriMesh m2 = read_mesh(dir.file("majority.obj"), &r2);
  EXPECT_EQ(r2.faces_reoriented, 1u);
  for (auto f : m2.faces()) EXPECT_LT(m2.calc_face_normal(f)[2], 0) << "face " << f.idx();
}

}  // namespace
}  // namespace meshsimp
