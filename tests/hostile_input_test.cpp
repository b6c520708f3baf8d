// SPDX-License-Identifier: Apache-2.0
// Hostile input: every file in tests/data/hostile/ (made by make_corpus.py)
// either reads to the right mesh or fails with an InputError naming the file,
// in process and through the CLI (`meshsimp info`, `meshsimp simplify`:
// exit 3 and the message), within a time limit and a memory bound that does
// not depend on what the header claims. Also: every prefix of small files in
// every format, seeded byte flips, many islands, and the engine on degenerate
// and extreme-scale meshes (no crash, no hang, no NaN).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "local_simplify/simplify.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "mesh/mesh_stats.h"
#include "partition/partition.h"
#include "partition/ply_stream.h"
#include "pipeline/pipeline.h"
#include "tests/support/cli_runner.h"
#include "tests/support/test_meshes.h"

namespace meshsimp {
namespace {

const std::string kHostile = std::string(MESHSIMP_TEST_DATA) + "/hostile/";

using meshsimp::test::slurp;

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

std::string scratch(const std::string& name) { return meshsimp::test::scratch_path("hostile_" + name); }

// The binary run in its own process group with a wall-clock limit (against
// hangs) and optionally an address-space limit (RLIMIT_AS, bytes: a larger
// allocation fails even if never touched); reports the exit code (-1 when
// killed by a signal, -2 on timeout), output and peak resident memory.
struct BinaryRun {
  int code = -1;
  int signal = 0;
  std::string out, err;
  double seconds = 0;
  long max_rss_kb = 0;
};

BinaryRun run_binary(const std::vector<std::string>& args, double timeout_seconds = 60,
                     rlim_t address_space_limit = RLIM_INFINITY) {
  const std::string out_path = scratch("out"), err_path = scratch("err");
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    // Its own group escapes a kill of ours (ctest's timeout): die with us.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    const struct rlimit limit {address_space_limit, address_space_limit};
    if (address_space_limit != RLIM_INFINITY) ::setrlimit(RLIMIT_AS, &limit);
    const int o = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int n = ::open("/dev/null", O_RDONLY);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::dup2(n, 0);
    std::vector<char*> argv;
    std::string binary = meshsimp::test::meshsimp_binary();
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  BinaryRun r;
  int status = 0;
  struct rusage usage {};
  for (;;) {
    const pid_t done = ::wait4(pid, &status, WNOHANG, &usage);
    if (done == pid) break;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > timeout_seconds) {
      ::kill(-pid, SIGKILL);
      ::wait4(pid, &status, 0, &usage);
      r.code = -2;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (r.code != -2) {
    if (WIFEXITED(status))
      r.code = WEXITSTATUS(status);
    else if (WIFSIGNALED(status))
      r.signal = WTERMSIG(status);
  }
  r.max_rss_kb = usage.ru_maxrss;
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  std::remove(out_path.c_str());
  std::remove(err_path.c_str());
  return r;
}

// Expected outcome of one corpus file: an error message part, or counts
// (and a part of the warning `meshsimp info` prints, if it warns).
struct Case {
  const char* file;
  const char* error;  // nullptr: reads; else a part of the InputError message
  long vertices = -1, faces = -1;
  const char* warning = nullptr;
};

// The reader's warning for records beyond the header's counts (cli::warn_trailing_bytes).
constexpr const char* kTrailing = "bytes after the records the header declares are ignored";

// What each file gives. Keep in step with make_corpus.py and docs/robustness.md.
const std::vector<Case>& corpus() {
  static const std::vector<Case> cases = {
      // truncated, every format
      {"trunc_ascii.ply", "file is truncated: it ends inside face 3 of 4"},
      {"trunc_binary.ply", "header declares 4 vertices but the file has only 30 bytes"},
      {"trunc_header.ply", "no 'end_header' line"},
      {"trunc.off", "file is truncated: header declares 4 faces, found 3"},
      {"trunc_vertex.obj", "line 3: vertex 2 (counting from 0) has no three numeric coordinates"},
      {"trunc_face.obj", nullptr, 3, 1},  // the cut face has 2 corners: dropped and counted
      {"trunc_binary.stl", "binary STL header declares 4 triangles (284 bytes) but the file has 264 bytes"},
      {"trunc_ascii.stl", "file is truncated: it ends inside the facet at line 9"},
      {"trunc.ply.gz", "gzip data is truncated"},
      {"trunc_binary_off.off", "header declares 4 vertices and 4 faces but the file has only 10 bytes"},
      // lying headers
      {"lying_vertices_2e40.ply", "header declares 1099511627776 vertices but the file has only 100 bytes"},
      {"lying_faces_2e40.ply", "header declares 1099511627776 faces but the file has only 100 bytes"},
      {"lying_faces_2e40_ascii.ply", "header declares 1099511627776 faces but the file has only 56 bytes"},
      {"lying_faces_u64max.ply", "'element face 18446744073709551615' has no valid element count"},
      {"lying_faces_20digits.ply", "has no valid element count"},
      {"lying_negative_count.ply", "'element face -1' has no valid element count"},
      {"lying_faces_2e40.off", "header declares 4 vertices and 1099511627776 faces but the file has only 56 bytes"},
      {"lying_negative_count.off", "OFF header has no valid vertex and face counts"},
      {"lying_count.stl", "binary STL header declares 4294967295 triangles"},
      {"lying_binary_off.off", "header declares 4294967295 vertices and 4294967295 faces"},
      {"huge_list_ascii.ply", "file is truncated: it ends inside face 0 of 1"},
      {"huge_list_binary.ply", "file is truncated: it ends inside face 0 of 1"},
      {"negative_list_binary.ply", "face 0: negative list length"},
      {"negative_char_list_binary.ply", "face 0: negative list length"},
      {"huge_corner_count.off", "face 0 declares 4000000000 corners but lists 3"},
      {"fuzz_binary_off_corner_count.off", "binary OFF is not supported"},
      {"fuzz_coff_misaligned.off", "face 1 (counting from 0) refers to vertex 255 but the file has only 8 vertices"},
      // NaN / Inf
      {"nan_ascii.ply", "vertex 1 (counting from 0) has a non-finite coordinate (1, nan, 0)"},
      {"inf_binary.ply", "vertex 1 (counting from 0) has a non-finite coordinate (1, inf, 0)"},
      {"nan_binary_be.ply", "vertex 1 (counting from 0) has a non-finite coordinate (1, 0, nan)"},
      {"float_overflow.ply", "vertex 1 (counting from 0) has a non-finite coordinate (inf, 0, 0)"},
      {"inf.obj", "vertex 1 (counting from 0) has a non-finite coordinate (-inf, 0, 0)"},
      {"nan.off", "vertex 2 (counting from 0) has a non-finite coordinate (nan, 1, 0)"},
      {"nan_binary.stl", "vertex 1 (counting from 0) has a non-finite coordinate (1, 0, nan)"},
      {"nan_ascii.stl", "line 5: vertex has a non-finite coordinate (1, 0, nan)"},
      // indices
      {"index_out_of_range.ply", "face 0 (counting from 0) refers to vertex 4 but the file has only 4 vertices"},
      {"index_out_of_range_binary.ply", "face 1 (counting from 0) refers to vertex 2147483647 but the file has only 4"},
      {"index_uint_max_binary.ply", "face 0 (counting from 0) refers to vertex 4294967295 but the file has only 4"},
      {"index_negative_binary.ply", "face 0 (counting from 0) has a negative vertex index -7"},
      {"index_overflow_ascii.ply", "face 0 (counting from 0) refers to vertex 99999999999 but the file has only 4"},
      {"index_out_of_range.off", "face 0 (counting from 0) refers to vertex 4 but the file has only 4 vertices"},
      {"index_negative.off", "face 0 has a negative vertex index -1"},
      {"index_zero.obj", "line 5: face corner '0': vertex index 0 (OBJ indices count from 1)"},
      {"index_out_of_range.obj",
       "line 5: face refers to vertex 4 (counting from 0; 5 in the file) but the file has only 4"},
      {"index_relative_out_of_range.obj", "line 5: face corner '-9' refers back 9 vertices but only 4 precede it"},
      {"index_relative.obj", nullptr, 4, 4},
      {"index_overflow.obj", "line 5: face corner '99999999999999999999' is not a vertex index"},
      {"index_texcoord_missing.obj", nullptr, 4, 2},
      // repeated indices, polygons, zero faces
      {"repeated_indices.ply", nullptr, 4, 4},
      {"all_repeated.off", "no usable faces (all 3 faces are degenerate)"},
      {"polygons.off", nullptr, 6, 5},
      {"polygon_repeated_corner.obj", nullptr, 3, 1},
      {"ngon100.ply", nullptr, 100, 98},
      {"two_corner_faces.off", "no usable faces (all 2 faces are degenerate)"},
      {"zero_faces.off", "no faces read; 4 vertices"},
      {"zero_faces.obj", "no faces read; 4 vertices"},
      {"zero_faces_binary.stl", "no faces read; 0 vertices"},
      {"zero_vertices.ply", "no faces read; 0 vertices"},
      {"empty.obj", "empty file"},
      {"comments_only.obj", "no faces read; 0 vertices"},
      // unreferenced / duplicate vertices, non-manifold, islands
      {"unreferenced_vertices.ply", nullptr, 4, 4},
      {"duplicate_vertices.off", nullptr, 4, 2},  // welded: the two triangles share their edge
      {"nonmanifold_edge.obj", nullptr, 7, 3},    // third face on the edge gets copies (twins)
      {"nonmanifold_vertex.off", nullptr, 6, 2},  // a copy per fan (twins)
      {"two_tets_one_vertex.ply", nullptr, 10, 8},
      {"islands.stl", nullptr, 120, 40},
      {"moebius.off", nullptr, 26, 24},
      {"double_sided.obj", nullptr, 4, 4},  // the reversed copies are duplicates
      // scale and degeneracy
      {"huge_1e30.off", "vertex 1 (counting from 0) has a coordinate beyond 1e18 (1e+30, 0, 0)"},
      {"huge_1e300.off", "vertex 1 (counting from 0) has a coordinate beyond 1e18 (1e+300, 0, 0)"},
      {"huge_1e300_binary.ply", "has a coordinate beyond 1e18"},
      {"mixed_scale.off", "vertex 3 (counting from 0) has a coordinate beyond 1e18"},
      {"max_double.ply", "has a coordinate beyond 1e18"},
      {"tiny_1e-300.off", "the mesh is too small: largest bounding-box extent"},
      {"subnormal.ply", "the mesh is too small: largest bounding-box extent"},
      {"collinear_faces.obj", nullptr, 6, 4},
      {"coincident_vertices.off", nullptr, 4, 4},
      {"flat_grid_collapsed.ply", nullptr, 3, 1},  // welded onto a line: 17 faces repeat a corner
      // garbage with a valid extension
      {"garbage.ply", "not a PLY file"},
      {"garbage.obj", "not a mesh file (no faces read; 0 vertices)"},
      {"garbage.off", "not an OFF file"},
      {"garbage.stl", "binary STL header declares"},
      {"garbage.ply.gz", "not a gzip file"},
      {"garbage_gzip.ply.gz", "not a PLY file"},
      {"garbage_after_magic.ply", "PLY header has unknown line"},
      {"garbage_after_magic.off", "OFF header has no valid vertex and face counts"},
      {"nul_bytes.obj", "line 2: vertex 1 (counting from 0) has no three numeric coordinates"},
      {"face_keyword_cr_garbage.obj", "line 4: face corner '/\\x00\\xdf' is not a vertex index"},
      {"face_keyword_cr.obj", nullptr, 4, 2},
      {"binary_stl_named_ascii.stl", nullptr, 4, 4},
      {"gzip_bomb_ratio.ply.gz", "no 'end_header' line"},
      // PLY layouts OpenMesh 9 mis-parses (now read by our own pass)
      {"face_before_vertex.ply", nullptr, 3, 1},
      {"crlf.ply", nullptr, 4, 4},
      {"list_coordinates.ply", "PLY vertex element lacks x, y or z"},
      {"float_list_count.ply", "has an unknown or unusable type"},
      {"unknown_format.ply", "PLY header names unknown format 'utf16'"},
      {"extra_vertex_props.ply", nullptr, 3, 1},
      // one PLY decoder for both readers (issue 13 items 4, 5, 11, 12)
      {"no_final_newline.ply", nullptr, 4, 4},
      {"float_index_ascii.ply", "face 0 (counting from 0): vertex index '1.5' is not an integer"},
      {"huge_1e25_ascii.ply", "vertex 1 (counting from 0) has a coordinate beyond 1e18 (1e+25, 0, 0)"},
      {"duplicate_face_element.ply", "PLY header declares the element 'face' twice"},
      {"duplicate_vertex_element.ply", "PLY header declares the element 'vertex' twice"},
      {"duplicate_property_x.ply", "PLY header declares the property 'x' twice in the element 'vertex'"},
      {"gzip_bomb_zeros.ply.gz", "gzip data inflates to more than 200 times its compressed size"},
      // tristrips (issue 12)
      {"tristrips.ply", nullptr, 4, 4},
      {"tristrips_degenerate.ply", nullptr, 4, 4},
      {"tristrips_out_of_range.ply", "strip 0 (counting from 0) refers to vertex 9 but the file has only 4 vertices"},
      {"tristrips_negative.ply", "strip 0 (counting from 0) has a negative vertex index -2"},
      // valid text files that were refused or misread (issue 13's friction list)
      {"obj_continuation.obj", nullptr, 4, 4},
      {"obj_trailing_comment.obj", nullptr, 4, 4},
      {"obj_cr_only.obj", nullptr, 4, 4},
      {"off_split_tokens.off", nullptr, 4, 4},
      {"off_one_line.off", nullptr, 4, 4},
      {"off_cr_only.off", nullptr, 4, 4},
      {"stl_uppercase.stl", nullptr, 4, 4},
      {"ply_cr_only.ply", nullptr, 4, 4},
      {"empty_element_huge_count.ply.gz", nullptr, 4, 4},
      // read as declared, the rest named (issue 13's friction list)
      {"extra_records_ascii.ply", nullptr, 4, 3, kTrailing},
      {"extra_records_binary.ply", nullptr, 4, 3, kTrailing},
      {"extra_records.off", nullptr, 4, 3, kTrailing},
      {"vt_nan.obj", nullptr, 4, 4},  // the geometry; its vt are dropped (see NonFiniteTextureCoordinates...)
      {"vn_inf.obj", nullptr, 4, 4},
  };
  return cases;
}

TEST(HostileInput, CorpusIsComplete) {
  // Every generated file has an expectation and vice versa.
  std::vector<std::string> listed;
  for (const Case& c : corpus()) listed.push_back(c.file);
  std::sort(listed.begin(), listed.end());
  EXPECT_TRUE(std::adjacent_find(listed.begin(), listed.end()) == listed.end()) << "a file is listed twice";
  std::vector<std::string> present;
  const std::string listing = scratch("ls");
  ASSERT_EQ(std::system(("ls '" + kHostile + "' > '" + listing + "'").c_str()), 0);
  std::istringstream names(slurp(listing));
  std::remove(listing.c_str());
  for (std::string name; std::getline(names, name);)
    if (name != "make_corpus.py" && name != "README.md") present.push_back(name);
  std::sort(present.begin(), present.end());
  EXPECT_EQ(listed, present);
}

void expect_finite(const TriMesh& mesh, const std::string& what) {
  for (const auto v : mesh.vertices()) {
    const Vec3& p = mesh.point(v);
    ASSERT_TRUE(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) << what << ": vertex " << v.idx();
  }
}

TEST(HostileInput, ReaderGivesTheMeshOrANamedInputError) {
  for (const Case& c : corpus()) {
    const std::string path = kHostile + c.file;
    SCOPED_TRACE(c.file);
    try {
      ReadReport report;
      const TriMesh mesh = read_mesh(path, &report);
      EXPECT_EQ(c.error, nullptr) << "read without error";
      EXPECT_EQ(report.trailing_bytes_ignored > 0, c.warning == kTrailing) << report.trailing_bytes_ignored;
      if (c.vertices >= 0) EXPECT_EQ(static_cast<long>(mesh.n_vertices()), c.vertices);
      if (c.faces >= 0) EXPECT_EQ(static_cast<long>(mesh.n_faces()), c.faces);
      expect_finite(mesh, c.file);
    } catch (const InputError& e) {
      const std::string what = e.what();
      ASSERT_NE(c.error, nullptr) << "unexpected InputError: " << what;
      EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
      EXPECT_NE(what.find(c.error), std::string::npos) << what;
    }
  }
}

TEST(HostileInput, RepairsAreCountedOnTheCorpus) {
  auto read = [](const char* name) {
    ReadReport r;
    read_mesh(kHostile + name, &r);
    return r;
  };
  EXPECT_EQ(read("trunc_face.obj").degenerate_faces_dropped, 1u);
  EXPECT_EQ(read("repeated_indices.ply").degenerate_faces_dropped, 2u);
  EXPECT_EQ(read("polygons.off").polygons_triangulated, 1u);
  EXPECT_EQ(read("ngon100.ply").polygons_triangulated, 1u);
  EXPECT_EQ(read("unreferenced_vertices.ply").unreferenced_vertices_removed, 2u);
  EXPECT_EQ(read("nonmanifold_edge.obj").nonmanifold_faces_split, 1u);
  EXPECT_EQ(read("double_sided.obj").duplicate_faces_dropped, 4u);
  EXPECT_EQ(read("moebius.off").nonmanifold_faces_split, 1u);  // a Möbius strip cannot be oriented
  // The PLY layouts OpenMesh mis-read give the right triangle now.
  for (const char* name : {"extra_vertex_props.ply", "face_before_vertex.ply"}) {
    const TriMesh m = read_mesh(kHostile + name);
    ASSERT_EQ(m.n_faces(), 1u) << name;
    EXPECT_EQ(m.point(OpenMesh::VertexHandle(1)), Vec3(1, 0, 0)) << name;
    EXPECT_EQ(m.point(OpenMesh::VertexHandle(2)), Vec3(0, 1, 0)) << name;
  }
}

// Peak resident memory of one CLI run on a file of a few hundred bytes. The
// base process (TBB, Embree, OpenMesh; more under ASan) stays well below.
constexpr long kMaxRssKb = 400 * 1024;

// Address space for `meshsimp info` on a lying header: the program with its
// libraries needs 50-100 MB of it. A sanitizer's shadow memory needs
// terabytes, so there is no limit in those builds.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MESHSIMP_TEST_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define MESHSIMP_TEST_SANITIZED 1
#endif
#endif
#ifdef MESHSIMP_TEST_SANITIZED
constexpr rlim_t kLyingLimit = RLIM_INFINITY;
#else
constexpr rlim_t kLyingLimit = rlim_t{512} << 20;
#endif

TEST(HostileInput, CliInfoExitsThreeWithTheMessage) {
  for (const Case& c : corpus()) {
    const std::string path = kHostile + c.file;
    SCOPED_TRACE(c.file);
    const BinaryRun r = run_binary({"info", path}, 60);
    ASSERT_NE(r.code, -2) << "timed out";
    ASSERT_EQ(r.signal, 0) << "killed by signal " << r.signal << "\n" << r.err;
    EXPECT_LT(r.max_rss_kb, kMaxRssKb);
    if (c.error) {
      EXPECT_EQ(r.code, 3) << r.err;
      EXPECT_NE(r.err.find("meshsimp: error: " + path + ": "), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(c.error), std::string::npos) << r.err;
      EXPECT_TRUE(r.out.empty()) << r.out;
    } else {
      EXPECT_EQ(r.code, 0) << r.err;
      if (c.faces >= 0)
        EXPECT_NE(r.out.find("faces:                  " + std::to_string(c.faces) + "\n"), std::string::npos) << r.out;
      if (c.warning)
        EXPECT_NE(r.err.find("meshsimp: warning: " + path + ": "), std::string::npos) << r.err;
      EXPECT_EQ(r.err.find("warning") != std::string::npos, c.warning != nullptr) << r.err;
      if (c.warning) EXPECT_NE(r.err.find(c.warning), std::string::npos) << r.err;
    }
  }
}

TEST(HostileInput, CliSimplifyExitsThreeOrWritesAFiniteMesh) {
  const std::string out = scratch("simplified.ply");
  for (const Case& c : corpus()) {
    const std::string path = kHostile + c.file;
    SCOPED_TRACE(c.file);
    std::remove(out.c_str());
    const BinaryRun r = run_binary({"simplify", path, out, "--ratio", "0.5", "--quiet"}, 120);
    ASSERT_NE(r.code, -2) << "timed out";
    ASSERT_EQ(r.signal, 0) << "killed by signal " << r.signal << "\n" << r.err;
    EXPECT_LT(r.max_rss_kb, kMaxRssKb);
    if (c.error) {
      EXPECT_EQ(r.code, 3) << r.err;
      EXPECT_NE(r.err.find("meshsimp: error: " + path + ": "), std::string::npos) << r.err;
      EXPECT_FALSE(std::ifstream(out).good()) << "an output was written";
    } else {
      ASSERT_EQ(r.code, 0) << r.err;
      const TriMesh back = read_mesh(out);
      expect_finite(back, c.file);
      EXPECT_GT(back.n_faces(), 0u);
    }
  }
  std::remove(out.c_str());
}

// A 4x4 grid squashed onto four points of a line: streamed, the weld joins
// every corner at one position and each face repeats a corner ("no usable
// faces"); in core, the weld keeps vertices that only touch at a point
// apart (docs/pipeline.md), which leaves one zero-area triangle.
constexpr const char* kWeldedFlat = "flat_grid_collapsed.ply";

// A refusal by the streaming reader or the job stages against the file's
// in-core verdict: the same words, but for the checks that run on the whole
// mesh after decoding, which have the partitioner's own.
void expect_in_core_verdict(const Case& c, const std::string& path, const std::string& what) {
  EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
  const std::string name = c.file;
  if (name == "face_before_vertex.ply") {  // documented: the streaming reader needs the vertices first
    EXPECT_NE(what.find("not supported by the streaming reader"), std::string::npos) << what;
    return;
  }
  if (name == kWeldedFlat) {
    EXPECT_NE(what.find("no usable faces"), std::string::npos) << what;
    return;
  }
  ASSERT_NE(c.error, nullptr) << "refused what in core reads: " << what;
  const std::string expected = c.error;
  if (is_ply_path(name) && expected.find("no faces read") != std::string::npos)  // in core counts what it read
    EXPECT_NE(what.find("not a mesh file (no faces)"), std::string::npos) << what;
  else if (expected.find("no usable faces") != std::string::npos)
    EXPECT_NE(what.find("no usable faces"), std::string::npos) << what;
  else
    EXPECT_NE(what.find(expected), std::string::npos) << what;
}

// The same corpus through the streaming reader (`job partition`, and any
// PLY above --in-core-limit): every PLY file is read or refused as in core,
// through the one decoder, with the same message; only the checks that run
// on the whole mesh after decoding have the partitioner's own words, and
// faces before vertices cannot be streamed (documented).
TEST(HostileInput, StreamedPlyCorpusAgreesWithInCore) {
  const std::string dir = scratch("streamed_job");
  std::size_t streamed = 0;
  for (const Case& c : corpus()) {
    const std::string name = c.file;
    if (!is_ply_path(name)) continue;
    ++streamed;
    SCOPED_TRACE(name);
    const std::string path = kHostile + name;
    std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "/regions' '" + dir + "/results'").c_str());
    PartitionOptions options;
    options.region_faces = 2;
    try {
      const PartitionSummary s = partition_mesh(path, dir, options);
      EXPECT_EQ(c.error, nullptr) << "the streamed reader accepted it";
      EXPECT_TRUE(s.streamed);  // (counts differ: in core, non-manifold vertices are copied)
      EXPECT_EQ(s.trailing_bytes_ignored > 0, c.warning == kTrailing) << s.trailing_bytes_ignored;
    } catch (const InputError& e) {
      expect_in_core_verdict(c, path, e.what());
    }
  }
  EXPECT_GT(streamed, 40u);
  std::system(("rm -rf '" + dir + "'").c_str());
}

// The whole corpus, every format, through the job stages (partition,
// regions, stitch, finish: what `simplify --job` runs): the in-core verdict
// for each file, as the streamed test above words it (PLY is streamed, the
// other formats go through read_mesh), and a finite mesh when it reads.
TEST(HostileInput, JobStagesGiveTheInCoreVerdicts) {
  const std::string dir = scratch("stages_job"), out = scratch("stages_out.ply");
  JobOptions options;
  options.ratio = 0.5;
  std::size_t read = 0, refused = 0;
  for (const Case& c : corpus()) {
    const std::string name = c.file, path = kHostile + name;
    SCOPED_TRACE(name);
    std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
    try {
      const PipelineRun run = run_pipeline(path, dir, out, options);
      EXPECT_EQ(c.error, nullptr) << "the job stages accepted it";
      EXPECT_EQ(run.partition.summary.trailing_bytes_ignored > 0, c.warning == kTrailing);
      const TriMesh back = read_mesh(out);
      expect_finite(back, name);
      EXPECT_GT(back.n_faces(), 0u);
      ++read;
    } catch (const InputError& e) {
      EXPECT_FALSE(std::ifstream(out).good()) << "an output was written";
      ++refused;
      expect_in_core_verdict(c, path, e.what());
    }
  }
  EXPECT_EQ(read + refused, corpus().size());
  std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
}

// Records beyond the header's counts are not read (the counts are the
// file's word) and not dropped silently: the reader counts the bytes from
// the first that is not white space, in core and streamed, and every command
// that reads the file warns (issue 13's friction list: they were dropped
// without a word). White space after the records is no warning.
TEST(HostileInput, RecordsBeyondTheCountsAreReadAsDeclaredWithAWarning) {
  const std::string gz = scratch("extra_records.ply.gz"), spaces = scratch("trailing_spaces.ply");
  ASSERT_EQ(std::system(("gzip -c '" + kHostile + "extra_records_ascii.ply' > '" + gz + "'").c_str()), 0);
  const std::string ascii = slurp(kHostile + "extra_records_ascii.ply");
  spit(spaces, ascii.substr(0, ascii.rfind("3 1 2 3")) + "\n \t\n\n");
  struct Expect {
    std::string path;
    std::uint64_t bytes;
  };
  // "3 1 2 3\n" in ASCII; in binary a uchar count and three ints.
  for (const Expect& e : {Expect{kHostile + "extra_records_ascii.ply", 8}, Expect{kHostile + "extra_records_binary.ply", 13},
                          Expect{kHostile + "extra_records.off", 8}, Expect{gz, 8}, Expect{spaces, 0}}) {
    SCOPED_TRACE(e.path);
    ReadReport report;
    const TriMesh mesh = read_mesh(e.path, &report);
    EXPECT_EQ(mesh.n_faces(), 3u);
    EXPECT_EQ(report.trailing_bytes_ignored, e.bytes);
    if (is_ply_path(e.path)) {
      PlyStream stream(e.path);
      std::uint64_t faces = 0;
      EXPECT_EQ(stream.read([](std::uint64_t, const Vec3&) {}, [&](std::uint64_t, const std::uint32_t*, std::size_t) { ++faces; }), e.bytes);
      EXPECT_EQ(faces, 3u);
    }
    const std::string warning = "meshsimp: warning: " + e.path + ": " + std::to_string(e.bytes) + " " + kTrailing;
    const std::string out = scratch("extra_out.ply"), job = scratch("extra_job");
    std::system(("rm -rf '" + out + "' '" + job + "'").c_str());
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"info", e.path}, {"info", e.path, "--json"}, {"simplify", e.path, out, "--ratio", "0.9", "--overwrite"},
          {"simplify", e.path, out, "--ratio", "0.9", "--overwrite", "--job", job}, {"job", "partition", e.path, job + "2", "--ratio", "0.9"}}) {
      SCOPED_TRACE(args[0] + " " + args.back());
      const BinaryRun r = run_binary(args, 60);
      EXPECT_EQ(r.code, 0) << r.err;
      if (e.bytes > 0)
        EXPECT_NE(r.err.find(warning), std::string::npos) << r.err;
      else
        EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
      if (args.back() == "--json") EXPECT_NE(r.out.find("\"trailing_bytes_ignored\": " + std::to_string(e.bytes)), std::string::npos) << r.out;
    }
    const BinaryRun quiet = run_binary({"simplify", e.path, out, "--ratio", "0.9", "--overwrite", "-q"}, 60);
    EXPECT_EQ(quiet.code, 0);
    EXPECT_EQ(quiet.err, "");
    std::system(("rm -rf '" + out + "' '" + job + "' '" + job + "2'").c_str());
  }
  std::remove(gz.c_str());
  std::remove(spaces.c_str());
}

// A texture coordinate or normal that is not a finite number spoils the
// file's texture coordinates (normals), not its geometry: the mesh is read,
// those are dropped and named (`vt nan` made the whole file unreadable,
// exit 3, even for `meshsimp info`).
TEST(HostileInput, NonFiniteTextureCoordinatesOrNormalsDropOnlyThem) {
  struct Expect {
    const char* file;
    const char* dropped;
    AttributeRole kept, lost;
  };
  for (const Expect& e : {Expect{"vt_nan.obj", "texture coordinates (line 6: vt value 'nan' is not a finite number)",
                                 AttributeRole::normal_x, AttributeRole::tex_u},
                          Expect{"vn_inf.obj", "normals (line 10: vn value 'inf' is not a finite number)",
                                 AttributeRole::tex_u, AttributeRole::normal_x}}) {
    SCOPED_TRACE(e.file);
    const std::string path = kHostile + e.file;
    MeshAttributes attributes;
    const TriMesh mesh = read_mesh(path, nullptr, &attributes);
    EXPECT_EQ(mesh.n_faces(), 4u);
    EXPECT_GE(attributes.find(e.kept), 0);
    EXPECT_LT(attributes.find(e.lost), 0);
    EXPECT_NE(std::find(attributes.dropped.begin(), attributes.dropped.end(), e.dropped), attributes.dropped.end());
    const std::string out = scratch("nonfinite_uv.obj");
    const BinaryRun r = run_binary({"simplify", path, out, "--ratio", "0.9", "--overwrite"}, 60);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("meshsimp: warning: " + path + ": not carried to the output: " + e.dropped), std::string::npos) << r.err;
    const std::string written = slurp(out);
    EXPECT_EQ(written.find("nan"), std::string::npos);
    EXPECT_EQ(written.find("inf"), std::string::npos);
    std::remove(out.c_str());
  }
}

// Files that never end or never start: refused at once, in core and streamed
// (a FIFO without a writer hung for ever; /dev/zero read until out of memory).
TEST(HostileInput, NonRegularFilesAreRefused) {
  const std::string fifo = scratch("fifo.ply"), zero = scratch("zero.ply"), zero_obj = scratch("zero.obj");
  std::remove(fifo.c_str());
  std::remove(zero.c_str());
  std::remove(zero_obj.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ASSERT_EQ(::symlink("/dev/zero", zero.c_str()), 0);
  ASSERT_EQ(::symlink("/dev/zero", zero_obj.c_str()), 0);
  for (const auto& [path, kind] : {std::pair<std::string, std::string>{fifo, "a FIFO"},
                                   {zero, "a character device"}, {zero_obj, "a character device"}}) {
    SCOPED_TRACE(path);
    const BinaryRun info = run_binary({"info", path}, 30);
    EXPECT_EQ(info.code, 3) << info.err;
    EXPECT_NE(info.err.find(path + ": not a regular file (" + kind + ")"), std::string::npos) << info.err;
    if (is_ply_path(path)) {
      const BinaryRun job = run_binary({"job", "partition", path, scratch("nonregular_job"), "--ratio", "0.5"}, 30);
      EXPECT_EQ(job.code, 3) << job.err;
      EXPECT_NE(job.err.find("not a regular file"), std::string::npos) << job.err;
      std::system(("rm -rf '" + scratch("nonregular_job") + "'").c_str());
    }
  }
  std::remove(fifo.c_str());
  std::remove(zero.c_str());
  std::remove(zero_obj.c_str());
}

TEST(HostileInput, LyingHeadersFailWithoutAllocatingTheClaim) {
  // A 2^40-face claim would need terabytes; the reader must refuse it from
  // the file size, before allocating for it. Under an address-space limit an
  // allocation for the claim (even one never touched, which peak RSS does not
  // see) is a bad_alloc, exit 1, not the InputError's exit 3; the peak RSS
  // must stay within a small margin of reading a valid 908-face file.
  const BinaryRun valid = run_binary({"info", std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply"}, 30, kLyingLimit);
  ASSERT_EQ(valid.code, 0) << valid.err;
  for (const char* name : {"lying_vertices_2e40.ply", "lying_faces_2e40.ply", "lying_faces_2e40_ascii.ply",
                           "lying_faces_2e40.off", "lying_count.stl", "lying_binary_off.off", "huge_list_binary.ply",
                           "huge_list_ascii.ply", "huge_corner_count.off"}) {
    SCOPED_TRACE(name);
    EXPECT_THROW(read_mesh(kHostile + name), InputError);
    const BinaryRun r = run_binary({"info", kHostile + name}, 30, kLyingLimit);
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_NE(r.err.find("meshsimp: error: " + kHostile + name + ": "), std::string::npos) << r.err;
    EXPECT_LT(r.max_rss_kb, valid.max_rss_kb + 16 * 1024);
  }
}

TEST(HostileInput, ObjMaterialLibraryIsNeverOpened) {
  // OpenMesh's OBJ reader would read the named file to its end: /dev/zero
  // hung it. Run as a child so a regression fails here instead of hanging.
  const std::string path = scratch("mtllib.obj");
  std::ofstream(path) << "mtllib /dev/zero\n  MtlLib\t/dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                         "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  const BinaryRun r = run_binary({"info", path}, 30);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("faces:                  4"), std::string::npos) << r.out;
  std::remove(path.c_str());
}

// Small valid files in every format, written by our writer or by hand.
std::vector<std::pair<std::string, std::string>> small_files() {
  const TriMesh tet = test::corner_tetrahedron();
  std::vector<std::pair<std::string, std::string>> files;
  for (const std::string name : {"t.ply", "t_ascii.ply", "t.obj", "t.off", "t.stl", "t_ascii.stl"}) {
    const std::string path = scratch(name);
    WriteOptions options;
    options.binary = name.find("ascii") == std::string::npos;
    write_mesh(tet, path, options);
    files.emplace_back(name, slurp(path));
    std::remove(path.c_str());
  }
  return files;
}

TEST(HostileInput, EveryPrefixOfEveryFormat) {
  for (const auto& [name, bytes] : small_files()) {
    const std::string path = scratch("prefix_" + name);
    std::size_t read_ok = 0;
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      // A text file without its final newline is complete, not truncated.
      if (n + 1 == bytes.size() && bytes.back() == '\n') continue;
      spit(path, bytes.substr(0, n));
      try {
        const TriMesh m = read_mesh(path);
        ++read_ok;
        expect_finite(m, name);
        EXPECT_LE(m.n_faces(), 4u);
      } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
      }
    }
    // Text formats without a count (OBJ) may read a prefix that ends between
    // faces; binary and counted formats never do.
    if (name != "t.obj" && name != "t_ascii.stl") EXPECT_EQ(read_ok, 0u) << name;
    std::remove(path.c_str());
  }
}

TEST(HostileInput, SeededByteFlipsNeverEscapeInputError) {
  std::mt19937 rng(20240505);
  for (const auto& [name, bytes] : small_files()) {
    const std::string path = scratch("flip_" + name);
    for (int trial = 0; trial < 300; ++trial) {
      std::string b = bytes;
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips; ++k) b[rng() % b.size()] = static_cast<char>(rng() & 0xff);
      spit(path, b);
      try {
        const TriMesh m = read_mesh(path);
        expect_finite(m, name);
      } catch (const InputError&) {}
    }
    std::remove(path.c_str());
  }
}

TEST(HostileInput, ManyTinyIslands) {
  // 5000 separate triangles (binary STL, 250 KB): read, counted, simplified.
  std::string stl(80, ' ');
  const std::uint32_t n = 5000;
  stl.append(reinterpret_cast<const char*>(&n), 4);
  for (std::uint32_t i = 0; i < n; ++i) {
    const float x = static_cast<float>(i % 100) * 3, y = static_cast<float>(i / 100) * 3;
    const float tri[12] = {0, 0, 1, x, y, 0, x + 1, y, 0, x, y + 1, 0};
    stl.append(reinterpret_cast<const char*>(tri), sizeof tri);
    stl.append(2, '\0');
  }
  const std::string path = scratch("islands.stl");
  spit(path, stl);
  TriMesh mesh = read_mesh(path);
  EXPECT_EQ(mesh.n_faces(), 5000u);
  EXPECT_EQ(compute_stats(mesh).components, 5000u);
  SimplifyOptions options;
  options.metric = Metric::qem;
  options.target_ratio = 0.5;
  const SimplifyResult result = simplify(mesh, options);
  EXPECT_EQ(result.faces, 5000u);  // an island's last face is never removed
  const BinaryRun r =
      run_binary({"simplify", path, scratch("islands_out.ply"), "--ratio", "0.5", "--quiet", "--overwrite"});
  EXPECT_EQ(r.code, 0) << r.err;
  std::remove(path.c_str());
  std::remove(scratch("islands_out.ply").c_str());
}

// The engine on degenerate and extreme-scale input: it must finish, write
// finite positions and keep the mesh manifold.
void expect_engine_survives(const TriMesh& input, const std::string& what) {
  for (const Metric metric : {Metric::qem, Metric::amqe, Metric::smqe}) {
    SCOPED_TRACE(what + " / " + metric_name(metric));
    TriMesh mesh = input;
    SimplifyOptions options;
    options.metric = metric;
    options.target_ratio = 0.5;
    SimplifyResult result;
    ASSERT_NO_THROW(result = simplify(mesh, options));
    EXPECT_TRUE(std::isfinite(result.estimated_rms)) << result.estimated_rms;
    expect_finite(mesh, what);
    EXPECT_GT(mesh.n_faces(), 0u);
    EXPECT_LE(compute_stats(mesh).nonmanifold_vertices,
              compute_stats(input).nonmanifold_vertices);  // never more (a collapse may remove one)
  }
}

TEST(HostileInput, EngineOnDegenerateMeshes) {
  for (const char* name :
       {"collinear_faces.obj", "coincident_vertices.off", "flat_grid_collapsed.ply", "nonmanifold_vertex.off",
        "two_tets_one_vertex.ply", "moebius.off", "ngon100.ply", "polygons.off", "duplicate_vertices.off"})
    expect_engine_survives(read_mesh(kHostile + name), name);
}

TEST(HostileInput, EngineAcrossTheSupportedScale) {
  // The bunny (res4) scaled to the ends of the supported range: the same
  // number of collapses as at scale 1 (power-of-two factors scale exactly).
  const TriMesh unit = read_mesh(std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply");
  SimplifyOptions options;
  options.metric = Metric::qem;
  options.target_ratio = 0.5;
  TriMesh reference = unit;
  const SimplifyResult expected = simplify(reference, options);
  for (const double scale : {std::ldexp(1.0, 56), std::ldexp(1.0, -56)}) {  // ~7e16, ~1.4e-17
    TriMesh mesh = unit;
    for (const auto v : mesh.vertices()) mesh.set_point(v, mesh.point(v) * scale);
    const std::string what = "scale " + std::to_string(scale);
    expect_engine_survives(mesh, what);
    TriMesh qem = mesh;
    const SimplifyResult result = simplify(qem, options);
    EXPECT_EQ(result.faces, expected.faces) << what;
    // Written and read back through the CLI as well.
    const std::string in = scratch("scaled.ply"), out = scratch("scaled_out.ply");
    write_mesh(mesh, in);
    const BinaryRun r = run_binary({"simplify", in, out, "--ratio", "0.5", "--quiet", "--overwrite", "--measure"}, 120);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("inf"), std::string::npos) << r.out;
    expect_finite(read_mesh(out), what);
    std::remove(in.c_str());
    std::remove(out.c_str());
  }
}

}  // namespace
}  // namespace meshsimp
