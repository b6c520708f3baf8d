// SPDX-License-Identifier: Apache-2.0
// Reading and writing what meshes carry besides positions (mesh/attributes.h):
// PLY vertex properties, OBJ colours / vt / vn / materials (cut at texture
// wedges), OFF colours; what is not carried is named.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include <nlohmann/json.hpp>
#include <string>

#include "mesh/attributes.h"
#include "mesh/io/mesh_io.h"
#include "tests/support/cli_runner.h"
#include "tests/support/scratch_dir.h"

namespace meshsimp {
namespace {

void spit(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

const VertexProperty& property(const MeshAttributes& a, const std::string& name) {
  for (const auto& p : a.vertex)
    if (p.name == name) return p;
  throw std::runtime_error("no property " + name);
}

// A square of four triangles around a centre vertex, with colour, normal,
// quality and a face property nobody carries.
const char* kColoredPly =
    "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float nx\nproperty float ny\n"
    "property float nz\nproperty float quality\nelement face 4\nproperty list uchar int vertex_indices\n"
    "property uchar flags\nend_header\n"
    "0 0 0 0 0 0 0 0 1 0\n2 0 0 200 0 0 0 0 1 1\n2 2 0 200 200 0 0 0 1 2\n0 2 0 0 200 0 0 0 1 3\n"
    "1 1 0 100 100 0 0 0 1 4.5\n3 0 1 4 0\n3 1 2 4 0\n3 2 3 4 0\n3 3 0 4 0\n";

TEST(Attributes, PlyVertexPropertiesAreReadWithTheirTypesAndWrittenBack) {
  test::ScratchDir dir;
  spit(dir.file("in.ply"), kColoredPly);
  MeshAttributes a;
  const TriMesh mesh = read_mesh(dir.file("in.ply"), nullptr, &a);
  ASSERT_EQ(a.vertex.size(), 7u);
  EXPECT_EQ(property(a, "red").type, "uchar");
  EXPECT_EQ(property(a, "red").role, AttributeRole::red);
  EXPECT_EQ(property(a, "nz").role, AttributeRole::normal_z);
  EXPECT_EQ(property(a, "quality").role, AttributeRole::scalar);
  EXPECT_EQ(property(a, "quality").values[4], 4.5);
  EXPECT_EQ(property(a, "green").values[2], 200);
  ASSERT_EQ(a.dropped.size(), 1u);
  EXPECT_EQ(a.dropped[0], "face property 'flags'");
  for (const bool binary : {false, true}) {
    WriteOptions options;
    options.binary = binary;
    options.attributes = &a;
    write_mesh(mesh, dir.file("out.ply"), options);
    MeshAttributes back;
    read_mesh(dir.file("out.ply"), nullptr, &back);
    ASSERT_EQ(back.vertex.size(), 7u);
    for (std::size_t k = 0; k < 7; ++k) {
      EXPECT_EQ(back.vertex[k].name, a.vertex[k].name);
      EXPECT_EQ(back.vertex[k].type, a.vertex[k].type);
      EXPECT_EQ(back.vertex[k].values, a.vertex[k].values);
    }
    EXPECT_TRUE(back.dropped.empty());
  }
}

TEST(Attributes, AFileWithoutAttributesReadsAsTheGeometryOnlyMesh) {
  test::ScratchDir dir;
  spit(dir.file("plain.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
  MeshAttributes a;
  const TriMesh with = read_mesh(dir.file("plain.obj"), nullptr, &a);
  const TriMesh without = read_mesh(dir.file("plain.obj"));
  EXPECT_TRUE(a.empty());
  ASSERT_EQ(with.n_vertices(), without.n_vertices());
  for (const auto v : with.vertices()) EXPECT_EQ(with.point(v), without.point(v));
}

// Two triangles of two materials sharing the diagonal, which is a texture
// seam (each side has its own vt there).
const char* kSeamObj =
    "mtllib square.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "vt 0 0\nvt 0.4 0\nvt 0.4 0.4\nvt 0.6 0.6\nvt 1 1\nvt 0.6 1\nvn 0 0 1\n"
    "usemtl left\nf 1/1/1 2/2/1 3/3/1\nusemtl right\nf 1/6/1 3/4/1 4/5/1\n";

TEST(Attributes, ObjWedgesAreCutOnReadingAndJoinedOnWriting) {
  test::ScratchDir dir;
  spit(dir.file("square.obj"), kSeamObj);
  MeshAttributes a;
  const TriMesh mesh = read_mesh(dir.file("square.obj"), nullptr, &a);
  // Positions 1 and 3 have two texture coordinates each: 6 vertices.
  EXPECT_EQ(mesh.n_vertices(), 6u);
  ASSERT_TRUE(a.cut());
  EXPECT_EQ(a.position, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(a.material, (std::vector<std::int32_t>{0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(a.materials, (std::vector<std::string>{"left", "right"}));
  EXPECT_EQ(a.material_libraries, (std::vector<std::string>{"square.mtl"}));
  EXPECT_EQ(property(a, "texture_u").values[3], 0.6f);
  EXPECT_EQ(property(a, "nz").values[5], 1);
  WriteOptions options;
  options.attributes = &a;
  write_mesh(mesh, dir.file("out.obj"), options);
  const std::string text = test::slurp(dir.file("out.obj"));
  EXPECT_EQ(text.rfind("mtllib square.mtl\n", 0), 0u) << text;
  EXPECT_NE(text.find("usemtl left\nf 1/1/1 2/2/2 3/3/3\nusemtl right\nf 1/4/4 3/5/5 4/6/6\n"), std::string::npos)
      << text;
  MeshAttributes back;
  const TriMesh again = read_mesh(dir.file("out.obj"), nullptr, &back);
  EXPECT_EQ(again.n_vertices(), 6u);
  EXPECT_EQ(back.position, a.position);
  EXPECT_EQ(property(back, "texture_v").values, property(a, "texture_v").values);
  // PLY holds no materials: named, and the texture coordinates go per corner.
  EXPECT_EQ(unwritable_attributes(a, dir.file("out.ply")), (std::vector<std::string>{"materials (usemtl/mtllib)"}));
  write_mesh(mesh, dir.file("out.ply"), options);
  const std::string ply = test::slurp(dir.file("out.ply"));
  EXPECT_NE(ply.find("element vertex 4\n"), std::string::npos);
  EXPECT_NE(ply.find("property list uchar float texcoord\n"), std::string::npos);
}

// MeshLab's per-corner texture coordinates (the face list `texcoord`, which
// the writer uses for a cut mesh) are read back as the OBJ's wedges: the
// same cut, the same values, a PLY's vertex properties copied to each wedge.
TEST(Attributes, PlyCornerTexcoordsAreCutIntoWedgesAndWrittenBack) {
  test::ScratchDir dir;
  spit(dir.file("square.obj"), kSeamObj);
  MeshAttributes a;
  const TriMesh mesh = read_mesh(dir.file("square.obj"), nullptr, &a);
  for (const bool binary : {false, true}) {
    WriteOptions options;
    options.attributes = &a;
    options.binary = binary;
    write_mesh(mesh, dir.file("square.ply"), options);
    MeshAttributes back;
    const TriMesh again = read_mesh(dir.file("square.ply"), nullptr, &back);
    EXPECT_EQ(again.n_vertices(), 6u);
    ASSERT_TRUE(back.cut());
    EXPECT_EQ(back.position, a.position);
    EXPECT_EQ(property(back, "texture_u").values, property(a, "texture_u").values);
    EXPECT_EQ(property(back, "texture_v").values, property(a, "texture_v").values);
    EXPECT_EQ(property(back, "nz").values, property(a, "nz").values);  // per position, copied to each wedge
    EXPECT_TRUE(back.dropped.empty()) << back.dropped[0];
    const MeshAttributes names = attribute_names(dir.file("square.ply"));
    EXPECT_GE(names.find(AttributeRole::tex_u), 0);
    EXPECT_TRUE(names.dropped.empty());
    EXPECT_TRUE(ply_has_corner_texcoords(dir.file("square.ply")));
  }
  // A face whose list does not hold two values per corner has none; a
  // file whose vertices have their own keeps those and names the list.
  spit(dir.file("short.ply"),
       "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 2\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n"
       "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 6 0 0 0.5 0 0.5 0.5\n3 0 2 3 2 0 0\n");
  MeshAttributes partial;
  EXPECT_EQ(read_mesh(dir.file("short.ply"), nullptr, &partial).n_faces(), 2u);
  EXPECT_EQ(property(partial, "texture_u").values.size(), 6u);  // 3 wedges with, 3 without
  spit(dir.file("both.ply"),
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "property float s\nproperty float t\nelement face 1\nproperty list uchar int vertex_indices\n"
       "property list uchar float texcoord\nend_header\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2 6 0 0 0 0 0 0\n");
  MeshAttributes both;
  read_mesh(dir.file("both.ply"), nullptr, &both);
  EXPECT_FALSE(both.cut());
  EXPECT_EQ(property(both, "s").values, (std::vector<double>{0, 1, 0}));
  ASSERT_EQ(both.dropped.size(), 1u);
  EXPECT_NE(both.dropped[0].find("texcoord"), std::string::npos);
  EXPECT_FALSE(ply_has_corner_texcoords(dir.file("both.ply")));
}

TEST(Attributes, ObjVertexColoursBecomeCoffColours) {
  test::ScratchDir dir;
  spit(dir.file("c.obj"), "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 0.5\nf 1 2 3\n");
  MeshAttributes a;
  const TriMesh mesh = read_mesh(dir.file("c.obj"), nullptr, &a);
  ASSERT_TRUE(a.has_color());
  EXPECT_EQ(property(a, "red").type, "float");
  EXPECT_EQ(property(a, "blue").values[2], 0.5);
  WriteOptions options;
  options.attributes = &a;
  write_mesh(mesh, dir.file("c.off"), options);
  EXPECT_EQ(test::slurp(dir.file("c.off")), "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 128 255\n3 0 1 2\n");
  MeshAttributes back;
  read_mesh(dir.file("c.off"), nullptr, &back);
  ASSERT_EQ(back.vertex.size(), 4u);  // red green blue alpha
  EXPECT_EQ(property(back, "green").type, "uchar");
  EXPECT_EQ(property(back, "green").values[1], 255);
  // STL holds none of them: each one named.
  EXPECT_EQ(unwritable_attributes(a, dir.file("c.stl")).size(), 3u);
}

TEST(Attributes, InfoListsEveryPropertyWithItsType) {
  test::ScratchDir dir;
  spit(dir.file("in.ply"), kColoredPly);
  const auto r = test::run_meshsimp("info '" + dir.file("in.ply") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("red uchar (colour)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("quality float (scalar)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not carried:            face property 'flags'"), std::string::npos) << r.out;
}

TEST(Attributes, SimplifyNamesWhatItDropsInTheWarningAndTheReport) {
  test::ScratchDir dir;
  spit(dir.file("in.ply"), kColoredPly);
  const auto r = test::run_meshsimp("simplify '" + dir.file("in.ply") + "' '" + dir.file("out.stl") +
                                    "' --vertices 4 --report '" + dir.file("r.json") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("not carried to the output: face property 'flags', vertex property 'red'"), std::string::npos)
      << r.err;
  const std::string report = test::slurp(dir.file("r.json"));
  EXPECT_NE(report.find("\"face property 'flags'\""), std::string::npos) << report;
  EXPECT_NE(report.find("cannot hold it"), std::string::npos) << report;
  const auto quiet = test::run_meshsimp("simplify '" + dir.file("in.ply") + "' '" + dir.file("q.stl") +
                                        "' --vertices 4 --quiet");
  EXPECT_EQ(quiet.err, "");
}

// Out of core the scalars are carried as in core (job format 6); what the
// output cannot hold is named, as in core.
TEST(Attributes, OutOfCoreCarriesTheScalarsAndNamesWhatItCannot) {
  test::ScratchDir dir;
  const std::string input = std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply";
  auto r = test::run_meshsimp("simplify '" + input + "' '" + dir.file("out.ply") + "' --ratio 0.3 --job '" +
                              dir.file("job") + "' --region-faces 300 --report '" + dir.file("r.json") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("not carried"), std::string::npos) << r.err;
  EXPECT_NE(test::slurp(dir.file("r.json")).find("\"dropped\": []"), std::string::npos)
      << test::slurp(dir.file("r.json"));
  MeshAttributes a;
  const TriMesh out = read_mesh(dir.file("out.ply"), nullptr, &a);
  ASSERT_EQ(a.vertex.size(), 2u);
  EXPECT_EQ(a.vertex[0].name, "confidence");
  EXPECT_EQ(a.vertex[1].name, "intensity");
  // Every value lies within the input's range (interpolated, not invented).
  MeshAttributes in;
  read_mesh(input, nullptr, &in);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto [lo, hi] = std::minmax_element(in.vertex[k].values.begin(), in.vertex[k].values.end());
    for (const double x : a.vertex[k].values) {
      EXPECT_GE(x, *lo);
      EXPECT_LE(x, *hi);
    }
  }
  // `job finish` into a format that cannot hold them names them too.
  r = test::run_meshsimp("job finish '" + dir.file("job") + "' '" + dir.file("finished.off") + "' --report '" +
                         dir.file("f.json") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("not carried to the output: vertex property 'confidence' (" + dir.file("finished.off") +
                       " cannot hold it)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(test::slurp(dir.file("f.json")).find("vertex property 'intensity'"), std::string::npos);
  // What the job cannot do is refused, not ignored.
  for (const std::string option : {"--recompute-normals", "--float", "--ply-format ascii"}) {
    r = test::run_meshsimp("simplify '" + input + "' '" + dir.file("x.ply") + "' --ratio 0.3 --job '" +
                           dir.file("job3") + "' " + option);
    EXPECT_EQ(r.code, 2) << option;
    EXPECT_NE(r.err.find(option + " is not available with --job"), std::string::npos) << r.err;
    EXPECT_FALSE(test::file_exists(dir.file("x.ply")));
  }
  r = test::run_meshsimp("simplify '" + input + "' '" + dir.file("out.off") + "' --ratio 0.3 --job '" +
                         dir.file("job2") + "' --region-faces 300");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("not carried to the output: vertex property 'confidence' (" + dir.file("out.off") +
                       " cannot hold it)"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace meshsimp

namespace meshsimp {
namespace {

TEST(Attributes, GltfHoldsPositionsNormalsColoursTexcoordsAndOnePrimitivePerMaterial) {
  test::ScratchDir dir;
  spit(dir.file("square.obj"), kSeamObj);
  spit(dir.file("square.mtl"), "newmtl left\nKd 1 0 0\nmap_Kd tex/left.png\nnewmtl right\nKd 0 0 1\n");
  MeshAttributes a;
  const TriMesh mesh = read_mesh(dir.file("square.obj"), nullptr, &a);
  WriteOptions options;
  options.attributes = &a;
  write_mesh(mesh, dir.file("out.gltf"), options);
  const auto json = nlohmann::json::parse(test::slurp(dir.file("out.gltf")));
  const auto& primitives = json["meshes"][0]["primitives"];
  ASSERT_EQ(primitives.size(), 2u);  // left, right
  for (const char* name : {"POSITION", "NORMAL", "TEXCOORD_0"}) EXPECT_TRUE(primitives[0]["attributes"].contains(name)) << name;
  EXPECT_FALSE(primitives[0]["attributes"].contains("COLOR_0"));
  EXPECT_EQ(json["accessors"][0]["count"], 6);  // the cut mesh's vertices: glTF attributes are per vertex
  EXPECT_EQ(json["materials"][0]["name"], "left");
  EXPECT_EQ(json["images"][0]["uri"], "tex/left.png");  // the same image, relative to the output
  EXPECT_EQ(json["materials"][1]["pbrMetallicRoughness"]["baseColorFactor"][2], 1.0);
  EXPECT_EQ(json["buffers"][0]["uri"], "out.bin");
  EXPECT_EQ(json["buffers"][0]["byteLength"], test::slurp(dir.file("out.bin")).size());
  write_mesh(mesh, dir.file("out.glb"), options);
  const std::string glb = test::slurp(dir.file("out.glb"));
  ASSERT_GE(glb.size(), 12u);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  EXPECT_EQ(static_cast<unsigned char>(glb[4]), 2);  // version 2
}

TEST(Attributes, CompressedOutputReadsBackAsThePlainOne) {
  test::ScratchDir dir;
  spit(dir.file("in.ply"), kColoredPly);
  MeshAttributes a;
  const TriMesh mesh = read_mesh(dir.file("in.ply"), nullptr, &a);
  WriteOptions options;
  options.attributes = &a;
  write_mesh(mesh, dir.file("out.ply"), options);
  write_mesh(mesh, dir.file("out.ply.gz"), options);
  EXPECT_NE(test::slurp(dir.file("out.ply")), test::slurp(dir.file("out.ply.gz")));
  MeshAttributes plain, packed;
  const TriMesh m1 = read_mesh(dir.file("out.ply"), nullptr, &plain);
  const TriMesh m2 = read_mesh(dir.file("out.ply.gz"), nullptr, &packed);
  ASSERT_EQ(m1.n_vertices(), m2.n_vertices());
  for (const auto v : m1.vertices()) EXPECT_EQ(m1.point(v), m2.point(v));
  EXPECT_EQ(plain.vertex[0].values, packed.vertex[0].values);
  // --float: float coordinates.
  options.float_positions = true;
  options.binary = false;
  write_mesh(mesh, dir.file("f.ply"), options);
  EXPECT_NE(test::slurp(dir.file("f.ply")).find("property float x\n"), std::string::npos);
}

}  // namespace
}  // namespace meshsimp
