// SPDX-License-Identifier: Apache-2.0
// The out-of-core pipeline end to end through the meshsimp binary: stage
// commands equal the one-shot --job run, 1 and 2 threads give the same bytes,
// a SIGKILLed run resumes to the same bytes, a damaged region result is
// recomputed, foreign job directories are refused, a full disk is a clear
// error and resumable (tmpfs, root only).
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mesh/io/mesh_io.h"
#include "tests/support/cli_runner.h"

namespace {

const std::string kData = MESHSIMP_TEST_DATA;
const std::string kBinary = meshsimp::test::meshsimp_binary();
// fandisk with 1500-face regions: 9 regions.
const std::string kInput = kData + "/fandisk.off";
const std::string kOptions = "--ratio 0.1 --region-faces 1500";

std::string scratch(const std::string& name) { return meshsimp::test::scratch_path("pipeline_" + name); }

using meshsimp::test::file_exists;
using meshsimp::test::RunResult;
using meshsimp::test::slurp;

RunResult run(const std::string& args) { return meshsimp::test::run_meshsimp(args); }

void clean(const std::string& path) { std::system(("rm -rf '" + path + "'").c_str()); }

// The reference output: one uninterrupted run, computed once.
const std::string& reference() {
  static const std::string bytes = [] {
    const std::string dir = scratch("ref_job"), out = scratch("ref.ply");
    clean(dir);
    clean(out);  // a process with the same pid may have left one (seen in a full ctest run)
    const RunResult r =
        run("simplify '" + kInput + "' '" + out + "' " + kOptions + " --job '" + dir + "' --threads 1 -q");
    EXPECT_EQ(r.code, 0) << r.err;
    return slurp(out);
  }();
  return bytes;
}

TEST(Pipeline, StageCommandsEqualTheOneShotRun) {
  ASSERT_FALSE(reference().empty());
  const std::string dir = scratch("stages"), out = scratch("stages.ply"), report = scratch("stages.json");
  clean(dir);
  std::remove(report.c_str());
  RunResult r = run("job partition '" + kInput + "' '" + dir + "' " + kOptions + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run("job status '" + dir + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"stage\": \"simplifying\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"regions\": 9"), std::string::npos) << r.out;
  r = run("job simplify '" + dir + "' --region 0 --region 3 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run("job status '" + dir + "'");
  EXPECT_NE(r.out.find("regions 2/9 done"), std::string::npos) << r.out;
  r = run("job stitch '" + dir + "'");
  EXPECT_EQ(r.code, 3) << "stitching with regions missing";
  EXPECT_NE(r.err.find("7 of 9 regions are not simplified"), std::string::npos) << r.err;
  r = run("job simplify '" + dir + "' --all --threads 2 --report '" + report + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(report).find("\"already_done\": 2"), std::string::npos) << slurp(report);
  ASSERT_EQ(run("job stitch '" + dir + "' -q").code, 0);
  r = run("job finish '" + dir + "' '" + out + "' -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(slurp(out) == reference()) << "stage commands differ from the one-shot run";
  r = run("job status '" + dir + "'");
  EXPECT_NE(r.out.find("regions 9/9 done"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stitched yes"), std::string::npos) << r.out;
}

TEST(Pipeline, OneAndTwoThreadsGiveTheSameBytes) {
  const std::string dir = scratch("threads2"), out = scratch("threads2.ply");
  clean(dir);
  const RunResult r =
      run("simplify '" + kInput + "' '" + out + "' " + kOptions + " --job '" + dir + "' --threads 2 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(slurp(out) == reference());
}

TEST(Pipeline, KilledRunResumesToTheSameBytes) {
  const std::string dir = scratch("killed"), out = scratch("killed.ply");
  for (int attempt = 0; attempt < 3; ++attempt) {
    clean(dir);
    std::remove(out.c_str());
    // Kill once a few regions are done, mid-way through the region stage.
    if (!meshsimp::test::killed_when_file_appears({"simplify", kInput, out, "--ratio", "0.1", "--region-faces", "1500",
                                                  "--job", dir, "--threads", "1"},
                                                 dir + "/results/result_00002.h5", std::chrono::seconds(60)))
      continue;  // finished before the kill: try again
    EXPECT_FALSE(file_exists(out));
    const RunResult s = run("job status '" + dir + "'");
    EXPECT_EQ(s.code, 0) << s.err;
    EXPECT_EQ(s.out.find("regions 9/9"), std::string::npos) << s.out;
    const RunResult r = run("simplify '" + kInput + "' '" + out + "' " + kOptions + " --job '" + dir + "' --threads 2");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("partition already done, resuming"), std::string::npos) << r.err;
    EXPECT_TRUE(slurp(out) == reference()) << "resumed output differs";
    return;
  }
  GTEST_SKIP() << "the run always finished before it could be killed";
}

// Issue 16: the seam rounds keep their cells, curves and pieces in the job
// store; a run SIGKILLed in the middle of a round resumes from them to the
// same bytes. A wavy grid in small regions: the region stage is quick, the
// seam stage runs rounds of many cells.
TEST(Pipeline, KilledSeamRoundResumesToTheSameBytes) {
  const std::string input = scratch("wave.obj");
  {
    std::ofstream out(input);
    const int n = 160;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        out << "v " << i / double(n - 1) << ' ' << j / double(n - 1) << ' '
            << 0.05 * std::sin(7.0 * i / (n - 1)) * std::cos(5.0 * j / (n - 1)) << '\n';
    for (int j = 0; j + 1 < n; ++j)
      for (int i = 0; i + 1 < n; ++i) {
        const int a = j * n + i + 1;
        out << "f " << a << ' ' << a + 1 << ' ' << a + 1 + n << "\nf " << a << ' ' << a + 1 + n << ' ' << a + n << '\n';
      }
  }
  const std::string options = "--ratio 0.05 --region-faces 600 --metric amqe";
  const std::string ref_dir = scratch("seamkill_ref"), ref = scratch("seamkill_ref.ply");
  clean(ref_dir);
  clean(ref);
  ASSERT_EQ(run("simplify '" + input + "' '" + ref + "' " + options + " --job '" + ref_dir + "' --threads 1 -q").code, 0);
  const std::string dir = scratch("seamkill"), out = scratch("seamkill.ply");
  for (int attempt = 0; attempt < 3; ++attempt) {
    clean(dir);
    std::remove(out.c_str());
    // Kill once the first round's cells are cut and a curve is done.
    if (!meshsimp::test::killed_when_file_appears({"simplify", input, out, "--ratio", "0.05", "--region-faces", "600",
                                                  "--metric", "amqe", "--job", dir, "--threads", "1"},
                                                 dir + "/seam/round_0_curve_00001.h5", std::chrono::seconds(120)))
      continue;  // finished before the kill: try again
    EXPECT_FALSE(file_exists(out));
    EXPECT_TRUE(file_exists(dir + "/seam/round_0.h5"));
    const RunResult r = run("simplify '" + input + "' '" + out + "' " + options + " --job '" + dir + "' --threads 2");
    ASSERT_EQ(r.code, 0) << r.err;
    std::istringstream lines(r.err);
    for (std::string line; std::getline(lines, line);)
      EXPECT_FALSE(line.rfind("seam round 1:", 0) == 0 && line.find("cutting") != std::string::npos)
          << "the first round's cells were cut again: " << line;
    EXPECT_TRUE(slurp(out) == slurp(ref)) << "resumed output differs";
    clean(ref_dir);
    clean(dir);
    return;
  }
  GTEST_SKIP() << "the run always finished before it could be killed";
}

TEST(Pipeline, DamagedResultIsRecomputed) {
  const std::string dir = scratch("damaged"), out = scratch("damaged.ply");
  clean(dir);
  ASSERT_EQ(run("job partition '" + kInput + "' '" + dir + "' " + kOptions + " -q").code, 0);
  ASSERT_EQ(run("job simplify '" + dir + "' --all -q").code, 0);
  // Flip bytes in the middle of one result and truncate another.
  const std::string a = dir + "/results/result_00004.h5", b = dir + "/results/result_00007.h5";
  std::string bytes = slurp(a);
  for (std::size_t i = bytes.size() / 3; i < bytes.size() * 2 / 3; i += 97) bytes[i] = static_cast<char>(~bytes[i]);
  std::ofstream(a, std::ios::binary) << bytes;
  const std::string tb = slurp(b);
  std::ofstream(b, std::ios::binary) << tb.substr(0, tb.size() / 2);
  RunResult r = run("job status '" + dir + "'");
  EXPECT_NE(r.out.find("regions 7/9 done, 2 damaged"), std::string::npos) << r.out;
  r = run("job simplify '" + dir + "' --all");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("result_00004.h5: damaged"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 simplified, 7 already done"), std::string::npos) << r.err;
  ASSERT_EQ(run("job stitch '" + dir + "' -q").code, 0);
  ASSERT_EQ(run("job finish '" + dir + "' '" + out + "' -q").code, 0);
  EXPECT_TRUE(slurp(out) == reference());
}

TEST(Pipeline, ForeignOrIncompatibleJobDirectoryIsRefused) {
  const std::string dir = scratch("foreign"), out = scratch("foreign.ply");
  clean(dir);
  ASSERT_EQ(run("job partition '" + kInput + "' '" + dir + "' " + kOptions + " -q").code, 0);
  RunResult r = run("simplify '" + kData + "/beethoven.ply' '" + out + "' " + kOptions + " --job '" + dir + "' -q");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("belongs to another input"), std::string::npos) << r.err;
  r = run("job partition '" + kInput + "' '" + dir + "' --ratio 0.2 --region-faces 1500 -q");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("other options"), std::string::npos) << r.err;
  r = run("job status '" + scratch("nothing-here") + "'");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("not a meshsimp job directory"), std::string::npos) << r.err;
  r = run("job simplify '" + dir + "' --region 99 -q");
  EXPECT_EQ(r.code, 2) << r.err;
}

TEST(Pipeline, LargePlyInputsRunOutOfCoreWithoutJob) {
  // bun_zipper_res4 has 948 faces: above a limit of 500 the plain simplify
  // command runs the pipeline in OUT.job, equal to the explicit --job run,
  // and removes the directory afterwards.
  const std::string input = kData + "/bun_zipper_res4.ply", options = " --ratio 0.3 --region-faces 300 -q";
  const std::string dir = scratch("auto_explicit"), explicit_out = scratch("auto_explicit.ply");
  const std::string out = scratch("auto.ply"), report = scratch("auto.json");
  clean(dir);
  clean(out + ".job");
  std::remove(report.c_str());
  ASSERT_EQ(run("simplify '" + input + "' '" + explicit_out + "'" + options + " --job '" + dir + "'").code, 0);
  RunResult r =
      run("simplify '" + input + "' '" + out + "'" + options + " --in-core-limit 500 --report '" + report + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(slurp(out) == slurp(explicit_out));
  EXPECT_FALSE(file_exists(out + ".job")) << "the automatic job directory is removed after success";
  EXPECT_NE(slurp(report).find("\"job_kept\": false"), std::string::npos) << slurp(report);
  EXPECT_NE(slurp(report).find("\"regions\": "), std::string::npos) << slurp(report);
  // At or below the limit, and with --in-core-limit 0, the engine runs in core.
  const std::string in_core = scratch("in_core.ply"), unlimited = scratch("unlimited.ply");
  ASSERT_EQ(run("simplify '" + input + "' '" + in_core + "' --ratio 0.3 -q --in-core-limit 948").code, 0);
  ASSERT_EQ(run("simplify '" + input + "' '" + unlimited + "' --ratio 0.3 -q --in-core-limit 0").code, 0);
  EXPECT_TRUE(slurp(in_core) == slurp(unlimited));
  EXPECT_FALSE(slurp(in_core) == slurp(out));
  // --measure needs the input in memory: refused above the limit.
  r = run("simplify '" + input + "' '" + scratch("m.ply") + "'" + options + " --in-core-limit 500 --measure");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("above --in-core-limit 500"), std::string::npos) << r.err;
  // A directory of the user's at OUT.job is not a job: refused, left as it was.
  const std::string other = scratch("other.ply");
  clean(other + ".job");
  ASSERT_EQ(std::system(("mkdir -p '" + other + ".job' && echo keep > '" + other + ".job/notes.txt'").c_str()), 0);
  r = run("simplify '" + input + "' '" + other + "'" + options + " --in-core-limit 500");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("not a meshsimp job directory (no manifest.h5, and it holds 'notes.txt')"), std::string::npos)
      << r.err;
  EXPECT_EQ(slurp(other + ".job/notes.txt"), "keep\n");
  EXPECT_FALSE(file_exists(other));
  clean(other + ".job");
  // Bad input found by the pipeline: exit 3, no output, and the job
  // directory this run made is gone (there is nothing to resume).
  const std::string cut = scratch("cut.ply"), cut_out = scratch("cut_out.ply");
  const std::string bytes = slurp(input);
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  clean(cut_out + ".job");
  r = run("simplify '" + cut + "' '" + cut_out + "'" + options + " --in-core-limit 500");
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(cut), std::string::npos) << r.err;
  EXPECT_FALSE(file_exists(cut_out));
  EXPECT_FALSE(file_exists(cut_out + ".job"));
  std::remove(cut.c_str());
}

// A 12 x 12 grid with a fin of 1 x 2 cells standing on one interior edge
// (three faces on it), as OFF (read in memory by read_mesh, which cuts the
// edge into twins) and as PLY (streamed). The job keeps the twins one vertex
// as the in-core run does: the written mesh has no two vertices at one
// position (a slit), and the fin's edge keeps its three faces. Before, the
// OFF job wrote 3 pieces with 4 doubled vertices, the PLY one a slit.
TEST(Pipeline, NonManifoldEdgeStaysOneEdgeOutOfCore) {
  const int n = 12, h = n / 2;
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<int, 3>> faces;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) points.push_back({double(i), double(j), 0});
  auto grid = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      faces.push_back({grid(i, j), grid(i + 1, j), grid(i + 1, j + 1)});
      faces.push_back({grid(i, j), grid(i + 1, j + 1), grid(i, j + 1)});
    }
  int fin[2][3];
  for (int z = 0; z <= 2; ++z)
    for (int x = 0; x <= 1; ++x) {
      fin[x][z] = z == 0 ? grid(h + x, h) : static_cast<int>(points.size());
      if (z > 0) points.push_back({double(h + x), double(h), 0.8 * z});
    }
  for (int z = 0; z < 2; ++z) {
    faces.push_back({fin[0][z], fin[1][z], fin[1][z + 1]});
    faces.push_back({fin[0][z], fin[1][z + 1], fin[0][z + 1]});
  }
  const std::string off = scratch("fin.off"), ply = scratch("fin.ply");
  {
    std::ofstream o(off), p(ply);
    o << "OFF\n" << points.size() << " " << faces.size() << " 0\n";
    p << "ply\nformat ascii 1.0\nelement vertex " << points.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << faces.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const auto& q : points) o << q[0] << " " << q[1] << " " << q[2] << "\n", p << q[0] << " " << q[1] << " " << q[2] << "\n";
    for (const auto& t : faces) o << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n", p << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  }
  for (const std::string& input : {off, ply}) {
    const std::string dir = scratch("fin_job"), out = scratch("fin_out.off");
    clean(dir);
    clean(out);
    const RunResult r = run("simplify '" + input + "' '" + out + "' --ratio 0.3 --region-faces 100 --job '" + dir + "' -q");
    ASSERT_EQ(r.code, 0) << input << ": " << r.err;
    const meshsimp::TriangleSoup soup = meshsimp::read_triangle_soup(out);
    std::set<std::array<double, 3>> at;
    for (const auto& q : soup.points) at.insert({q[0], q[1], q[2]});
    EXPECT_EQ(at.size(), soup.points.size()) << input << ": vertices at one position (a slit)";
    std::map<std::pair<int, int>, int> edge_faces;
    for (const auto& t : soup.triangles)
      for (int k = 0; k < 3; ++k) ++edge_faces[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    int complex = 0;
    for (const auto& [e, count] : edge_faces) complex += count > 2;
    EXPECT_EQ(complex, 1) << input << ": the fin's edge";
    clean(dir);
  }
}

TEST(Pipeline, FullDiskIsAClearErrorAndResumable) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to mount a small tmpfs";
  const std::string mnt = scratch("tmpfs");
  std::system(("mkdir -p '" + mnt + "'").c_str());
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=96k") != 0) GTEST_SKIP() << "cannot mount tmpfs here";
  struct Unmount {
    std::string path;
    ~Unmount() { ::umount2(path.c_str(), MNT_DETACH); }
  } unmount{mnt};
  const std::string dir = mnt + "/job", out = scratch("fulldisk.ply");
  RunResult r = run("simplify '" + kInput + "' '" + out + "' " + kOptions + " --job '" + dir + "' -q");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  // Grow the file system: the partition goes through; then fill it up so
  // the region stage hits a full disk.
  ASSERT_EQ(::mount("tmpfs", mnt.c_str(), "tmpfs", MS_REMOUNT, "size=16m"), 0);
  r = run("job partition '" + kInput + "' '" + dir + "' " + kOptions + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::system(("dd if=/dev/zero of='" + mnt + "/filler' bs=4k 2>/dev/null").c_str());
  r = run("job simplify '" + dir + "' --all -q");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  // Free the space and run again: it resumes.
  std::remove((mnt + "/filler").c_str());
  r = run("simplify '" + kInput + "' '" + out + "' " + kOptions + " --job '" + dir + "' -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(slurp(out) == reference());
}

}  // namespace
