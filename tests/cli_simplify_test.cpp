// SPDX-License-Identifier: Apache-2.0
// `meshsimp simplify` end to end: results, reports, and every error path the
// command line can take.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "mesh/io/mesh_io.h"
#include "tests/support/cli_runner.h"

namespace meshsimp::test {
namespace {

const std::string kBeethoven = std::string(MESHSIMP_TEST_DATA) + "/beethoven.ply";

std::string q(const std::string& path) { return "'" + path + "'"; }

TEST(CliSimplify, WritesTheTargetAndAReport) {
  const std::string out = scratch_path("beethoven-500.ply"), report = scratch_path("beethoven-500.json");
  std::remove(out.c_str());
  std::remove(report.c_str());
  const RunResult r = run_meshsimp("simplify " + q(kBeethoven) + " " + q(out) +
                                   " --vertices 500 --metric smqe --quiet --report " + q(report));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "--quiet printed: " << r.err;
  const TriMesh mesh = read_mesh(out);
  EXPECT_EQ(mesh.n_vertices(), 500u);
  const auto json = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(json["output"]["vertices"], 500);
  EXPECT_EQ(json["metric"], "smqe");
  EXPECT_EQ(json["stop_reason"], "target vertices");
  std::remove(out.c_str());
  std::remove(report.c_str());
}

// --preset fast sets its three options, an explicit option wins over it, and
// the fast output differs from the accurate one (the preset does something).
TEST(CliSimplify, PresetFastSetsItsOptionsAndExplicitOnesWin) {
  const std::string out = scratch_path("beethoven-fast.ply"), report = scratch_path("beethoven-fast.json");
  auto run = [&](const std::string& options) {
    const RunResult r = run_meshsimp("simplify " + q(kBeethoven) + " " + q(out) + " --vertices 250 -q --overwrite " +
                                     options + " --report " + q(report));
    EXPECT_EQ(r.code, 0) << options << ": " << r.err;
    return nlohmann::json::parse(slurp(report));
  };
  const auto accurate = run("");
  EXPECT_EQ(accurate["preset"], "accurate");
  EXPECT_EQ(accurate["qem_until"], 3.0);
  EXPECT_EQ(accurate["fit"], 8);
  EXPECT_EQ(accurate["flip_rounds"], 3);
  const std::string accurate_bytes = slurp(out);
  const auto fast = run("--preset fast");
  EXPECT_EQ(fast["preset"], "fast");
  EXPECT_EQ(fast["metric"], "smqe");
  EXPECT_EQ(fast["qem_until"], 1.3);
  EXPECT_EQ(fast["fit"], 3);
  EXPECT_EQ(fast["flip_rounds"], 1);
  EXPECT_EQ(fast["output"]["vertices"], 250);
  EXPECT_NE(slurp(out), accurate_bytes);
  const auto overridden = run("--preset fast --fit 5 --qem-until 2");
  EXPECT_EQ(overridden["fit"], 5);
  EXPECT_EQ(overridden["qem_until"], 2.0);
  EXPECT_EQ(overridden["flip_rounds"], 1);
  EXPECT_EQ(run_meshsimp("simplify " + q(kBeethoven) + " " + q(out) + " --vertices 250 --preset quick").code, 2);
  std::remove(out.c_str());
  std::remove(report.c_str());
}

// A tetrahedron cannot lose a vertex: the run says so (a warning: not with
// --quiet), the report names the rule, and --strict turns it into exit code 5.
TEST(CliSimplify, AMissedTargetIsReportedAndStrictFailsOnIt) {
  const std::string in = scratch_path("tetra.off"), out = scratch_path("tetra-out.off"),
                    report = scratch_path("tetra.json");
  {
    std::ofstream f(in);
    f << "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  }
  const RunResult lax =
      run_meshsimp("simplify " + q(in) + " " + q(out) + " --vertices 2 --overwrite --report " + q(report));
  ASSERT_EQ(lax.code, 0) << lax.err;
  EXPECT_NE(lax.err.find("target not reached"), std::string::npos) << lax.err;
  EXPECT_NE(lax.err.find("link condition 6"), std::string::npos) << lax.err;
  const auto json = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(json["target_reached"], false);
  EXPECT_EQ(json["stop_reason"], "no valid collapse left");
  EXPECT_EQ(json["refused"]["link condition"], 6);
  // The tetrahedron is the floor of a closed component: the topology forbids 2.
  EXPECT_NE(lax.err.find("topology: 1 component (1 closed), 0 boundary loops, genus 0: at least 4 vertices, above the "
                         "target 2: the topology forbids it"),
            std::string::npos)
      << lax.err;
  EXPECT_EQ(json["topological_floor"]["vertices"], 4);
  EXPECT_EQ(json["topological_floor"]["forbids_target"], true);
  const RunResult strict = run_meshsimp("simplify " + q(in) + " " + q(out) + " --vertices 2 -q --overwrite --strict");
  EXPECT_EQ(strict.code, 5) << strict.err;
  EXPECT_TRUE(strict.err.empty()) << "--quiet printed: " << strict.err;
  EXPECT_EQ(read_mesh(out).n_vertices(), 4u);  // written all the same
  const RunResult reached = run_meshsimp("simplify " + q(in) + " " + q(out) + " --vertices 4 -q --overwrite --strict");
  EXPECT_EQ(reached.code, 0) << reached.err;
  EXPECT_TRUE(reached.err.empty()) << reached.err;
  for (const std::string& p : {in, out, report}) std::remove(p.c_str());
}

// The same out of core: the job's report and exit code say it too.
TEST(CliSimplify, AMissedTargetOutOfCoreIsReportedAndStrictFailsOnIt) {
  const std::string in = scratch_path("tetra-job.off"), out = scratch_path("tetra-job-out.off"),
                    report = scratch_path("tetra-job.json"), job = scratch_path("tetra.job");
  {
    std::ofstream f(in);
    f << "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  }
  const RunResult strict = run_meshsimp("simplify " + q(in) + " " + q(out) + " --vertices 2 -q --strict --job " +
                                        q(job) + " --report " + q(report));
  EXPECT_EQ(strict.code, 5) << strict.err;
  EXPECT_TRUE(strict.err.empty()) << "--quiet printed: " << strict.err;
  const auto json = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(json["target_reached"], false);
  EXPECT_EQ(json["refused"]["link condition"], 6);
  EXPECT_EQ(json["topological_floor"]["vertices"], 4);
  EXPECT_EQ(read_mesh(out).n_vertices(), 4u);
  std::remove(report.c_str());
  std::remove(out.c_str());
  const RunResult reached = run_meshsimp("simplify " + q(in) + " " + q(out) + " --vertices 4 -q --strict --job " +
                                         q(job + "2") + " --report " + q(report));
  EXPECT_EQ(reached.code, 0) << reached.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(report))["target_reached"], true);
  EXPECT_TRUE(nlohmann::json::parse(slurp(report))["topological_floor"].is_null());
  std::filesystem::remove_all(job);
  std::filesystem::remove_all(job + "2");
  for (const std::string& p : {in, out, report}) std::remove(p.c_str());
}

TEST(CliSimplify, SameBytesForOneAndTwoThreads) {
  const std::string one = scratch_path("t1.ply"), two = scratch_path("t2.ply");
  for (const auto& [path, threads] : {std::pair{one, 1}, std::pair{two, 2}}) {
    const RunResult r = run_meshsimp("simplify " + q(kBeethoven) + " " + q(path) +
                                     " --ratio 0.2 --quiet --overwrite --threads " + std::to_string(threads));
    ASSERT_EQ(r.code, 0) << r.err;
  }
  EXPECT_EQ(slurp(one), slurp(two));
  std::remove(one.c_str());
  std::remove(two.c_str());
}

TEST(CliSimplify, MeasurePrintsTheTwoSidedError) {
  const std::string out = scratch_path("measured.off");
  const RunResult r =
      run_meshsimp("simplify " + q(kBeethoven) + " " + q(out) + " --ratio 0.1 --measure --quiet --overwrite");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("hausdorff"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rms"), std::string::npos) << r.out;
  std::remove(out.c_str());
}

TEST(CliSimplify, RefusesToOverwriteWithoutPermission) {
  const std::string out = scratch_path("existing.ply");
  { std::ofstream(out) << "precious"; }
  const RunResult r = run_meshsimp("simplify " + q(kBeethoven) + " " + q(out) + " --ratio 0.5 --quiet");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("already exists; pass --overwrite"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out), "precious");
  std::remove(out.c_str());
}

TEST(CliSimplify, RefusesToWriteOverItsInputEvenWithOverwrite) {
  const std::string copy = scratch_path("input-copy.ply");
  { std::ofstream(copy, std::ios::binary) << slurp(kBeethoven); }
  const RunResult r = run_meshsimp("simplify " + q(copy) + " " + q(copy) + " --ratio 0.5 --quiet --overwrite");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("is also an input"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(copy), slurp(kBeethoven));
  std::remove(copy.c_str());
}

TEST(CliSimplify, UsageErrorsExitWithTwo) {
  const std::string out = scratch_path("never.ply");
  const std::string in = q(kBeethoven), o = q(out);
  for (const std::string args :
       {"simplify " + in + " " + o,                   // no stop condition
        "simplify " + in + " " + o + " --ratio 1.5",  // out of range
        "simplify " + in + " " + o + " --ratio 0.5 --metric foo", "simplify " + in + " " + o + " --max-error abc",
        "simplify " + in + " " + o + " --ratio 0.5 --bogus",
        // NaN passed every range check; unsigned counts wrapped (issue 13 items 7, 8)
        "simplify " + in + " " + o + " --ratio nan", "simplify " + in + " " + o + " --ratio 0",
        "simplify " + in + " " + o + " --ratio inf", "simplify " + in + " " + o + " --vertices -5",
        "simplify " + in + " " + o + " --faces -1", "simplify " + in + " " + o + " --vertices 1e11",
        "simplify " + in + " " + o + " --ratio 0.5 --qem-until nan",
        "simplify " + in + " " + o + " --ratio 0.5 --in-core-limit -1",
        "simplify " + in + " " + o + " --max-error nan", "simplify " + in + " " + o + " --max-error 1x",
        "simplify " + in,  // missing output
        std::string("frobnicate")}) {
    const RunResult r = run_meshsimp(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_FALSE(file_exists(out)) << args;
  }
}

// --max-deviation: the bound in the report (model units), the stop reason,
// measure's Hausdorff under it; a usage error when bad or out of core.
TEST(CliSimplify, MaxDeviationIsReportedKeptAndRefusedOutOfCore) {
  const std::string out = scratch_path("beethoven-dev.ply"), report = scratch_path("beethoven-dev.json"),
                    measured = scratch_path("beethoven-dev-measure.json");
  const RunResult r = run_meshsimp("simplify " + q(kBeethoven) + " " + q(out) +
                                   " --ratio 0.01 --max-deviation 0.5% -q --overwrite --report " + q(report));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const auto json = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(json["stop_reason"], "max deviation");
  EXPECT_EQ(json["target_reached"], true);
  EXPECT_EQ(json["unproved_steps"], 0);
  EXPECT_GT(json["refused"]["max deviation"], 0);
  const double bound = json["max_deviation"];
  const RunResult m = run_meshsimp("measure " + q(kBeethoven) + " " + q(out) + " -q --json");
  ASSERT_EQ(m.code, 0) << m.err;
  const auto d = nlohmann::json::parse(m.out);
  EXPECT_NEAR(bound, 0.005 * d["bbox_diagonal"].get<double>(), 1e-12);
  EXPECT_LE(d["hausdorff"].get<double>(), bound);
  for (const std::string args : {std::string(" --max-deviation abc"), std::string(" --max-deviation -1"),
                                 " --ratio 0.5 --max-deviation 1% --job " + q(scratch_path("dev.job"))}) {
    const RunResult bad = run_meshsimp("simplify " + q(kBeethoven) + " " + q(scratch_path("never-dev.ply")) + args);
    EXPECT_EQ(bad.code, 2) << args << "\n" << bad.err;
  }
  for (const std::string& p : {out, report, measured}) std::remove(p.c_str());
}

// A bad job option is refused before the job directory is touched: a NaN
// halo used to write the manifest first (and poison the directory).
TEST(CliSimplify, BadJobOptionsExitTwoBeforeWritingAnything) {
  const std::string dir = scratch_path("bad-options.job");
  for (const std::string args : {"--ratio nan", "--ratio 0.5 --halo nan", "--ratio 0.5 --halo -1", "--max-error abc",
                                 "--vertices -5", "--ratio 0.5 --region-faces -3", "--ratio 0"}) {
    std::system(("rm -rf " + q(dir)).c_str());
    const RunResult r = run_meshsimp("job partition " + q(kBeethoven) + " " + q(dir) + " " + args + " -q");
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_FALSE(file_exists(dir)) << args << ": the job directory was created";
  }
  const RunResult region = run_meshsimp("job simplify " + q(dir) + " --region -1");
  EXPECT_EQ(region.code, 2) << region.err;
}

// Bad option values are refused before the input is read (`--ratio 0`
// failed only after reading): with a missing input the answer is still the
// usage error, exit 2, not exit 3 for the input.
TEST(CliSimplify, BadValuesAreRefusedBeforeTheInputIsRead) {
  const std::string missing = q(std::string(MESHSIMP_TEST_DATA) + "/missing.ply"), out = q(scratch_path("never.ply"));
  for (const std::string values : {"--ratio 0", "--ratio nan", "--vertices -5", "--ratio 0.5 --qem-until nan"}) {
    for (const std::string job : {std::string(""), " --job " + q(scratch_path("never.job"))}) {
      const RunResult r = run_meshsimp("simplify " + missing + " " + out + " " + values + job + " -q");
      EXPECT_EQ(r.code, 2) << values << job << ": " << r.err;
      EXPECT_EQ(r.err.find("missing.ply"), std::string::npos) << r.err;
      EXPECT_FALSE(file_exists(scratch_path("never.job")));
    }
  }
}

// The output's extension is checked before the input is read (out.xyz
// failed after the whole simplification).
TEST(CliSimplify, UnsupportedOutputExtensionFailsBeforeReading) {
  const std::string missing = std::string(MESHSIMP_TEST_DATA) + "/missing.ply", out = scratch_path("out.xyz");
  for (const std::string extra : {std::string(""), " --job " + q(scratch_path("xyz.job"))}) {
    const RunResult r = run_meshsimp("simplify " + q(missing) + " " + q(out) + " --ratio 0.5 -q" + extra);
    EXPECT_EQ(r.code, 4) << extra << ": " << r.err;
    EXPECT_NE(r.err.find(out + ": unsupported extension '.xyz'"), std::string::npos) << r.err;
    EXPECT_FALSE(file_exists(scratch_path("xyz.job")));
  }
}

// File names need not be UTF-8: every JSON path writes them (as U+FFFD)
// instead of failing with nlohmann's type_error.316 (issue 13 item 6).
TEST(CliSimplify, NonUtf8FileNamesInEveryJsonPath) {
  const std::string name = scratch_path("caf\xe9"), in = name + ".ply", out = name + "-out.ply",
                    report = name + ".json", job = name + ".job";
  std::system(("cp " + q(std::string(MESHSIMP_TEST_DATA) + "/bun_zipper_res4.ply") + " " + q(in) + " && rm -rf " +
               q(job) + " " + q(out) + " " + q(report))
                  .c_str());
  const std::vector<std::string> commands = {
      "info " + q(in) + " --json",
      "check " + q(in) + " --json",
      "measure " + q(in) + " " + q(in) + " --json -q",
      "simplify " + q(in) + " " + q(out) + " --ratio 0.5 -q --overwrite --report " + q(report),
      "job partition " + q(in) + " " + q(job) + " --ratio 0.5 -q --overwrite --report " + q(report),
      "job status " + q(job) + " --json"};
  for (const std::string& command : commands) {
    const RunResult r = run_meshsimp(command);
    EXPECT_EQ(r.code, 0) << command << "\n" << r.err;
    if (command.find("--json") != std::string::npos) {
      EXPECT_NO_THROW(nlohmann::json::parse(r.out)) << command << "\n" << r.out.substr(0, 300);
    } else {
      EXPECT_NO_THROW(nlohmann::json::parse(slurp(report))) << command;
    }
  }
  std::system(("rm -rf " + q(job) + " " + q(in) + " " + q(out) + " " + q(report)).c_str());
}

TEST(CliSimplify, BadInputExitsWithThreeAndWritesNothing) {
  const std::string out = scratch_path("from-bad.ply");
  for (const std::string name :
       {"missing.ply", "defects/nan_coordinate.obj", "defects/truncated_binary.ply", "defects/lying_face_count.ply"}) {
    const std::string path = std::string(MESHSIMP_TEST_DATA) + "/" + name;
    const RunResult r = run_meshsimp("simplify " + q(path) + " " + q(out) + " --ratio 0.5 --quiet");
    EXPECT_EQ(r.code, 3) << name << ": " << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << "message must name the file: " << r.err;
    EXPECT_FALSE(file_exists(out)) << name;
  }
}

TEST(CliSimplify, UnwritableOutputExitsWithFour) {
  const RunResult r = run_meshsimp("simplify " + q(kBeethoven) + " /nonexistent-dir/out.ply --ratio 0.5 --quiet");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("/nonexistent-dir/out.ply"), std::string::npos) << r.err;
}

// A 24 x 24 grid of squares, two triangles each, with a fin (a third face)
// on every third square's diagonal: non-manifold edges all over, as in the
// scans that made every stage print OpenMesh's "complex edge" (issue 12).
void write_finned_grid(const std::string& path) {
  const int n = 24;
  std::string vertices, faces;
  int nv = 0, nf = 0;
  auto vertex = [&](double x, double y, double z) {
    vertices += std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "\n";
    return nv++;
  };
  auto face = [&](int a, int b, int c) {
    faces += "3 " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) + "\n";
    ++nf;
  };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) vertex(i, j, 0.1 * ((i * 7 + j * 3) % 5));
  auto at = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
      if ((i + j) % 3 == 0) face(at(i, j), at(i + 1, j + 1), vertex(i + 0.5, j + 0.5, 2));
    }
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex " << nv
                      << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << nf
                      << "\nproperty list uchar int vertex_indices\nend_header\n"
                      << vertices << faces;
}

TEST(CliSimplify, QuietJobOnANonManifoldMeshPrintsNothing) {
  const std::string in = scratch_path("finned.ply"), out = scratch_path("finned-out.ply"),
                    job = scratch_path("finned.job");
  write_finned_grid(in);
  std::system(("rm -rf " + q(job)).c_str());
  std::remove(out.c_str());
  // The input has non-manifold edges (the reader splits them).
  const RunResult info = run_meshsimp("info " + q(in) + " --json");
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_GT(nlohmann::json::parse(info.out)["read_repairs"]["nonmanifold_faces_split"].get<int>(), 100);
  // In core and through the job stages (partition, regions, stitch, finish).
  for (const std::string extra : {std::string(""), " --job " + q(job) + " --region-faces 200"}) {
    const RunResult r = run_meshsimp("simplify " + q(in) + " " + q(out) + " --ratio 0.3 --quiet --overwrite" + extra);
    EXPECT_EQ(r.code, 0) << extra << ": " << r.err.substr(0, 400);
    EXPECT_EQ(r.out, "") << extra;
    EXPECT_EQ(r.err, "") << extra << ": " << r.err.size() << " bytes, starting " << r.err.substr(0, 200);
    EXPECT_TRUE(file_exists(out)) << extra;
  }
  std::system(("rm -rf " + q(job)).c_str());
  std::remove(in.c_str());
  std::remove(out.c_str());
}

TEST(CliSimplify, HelpAndVersion) {
  EXPECT_EQ(run_meshsimp("--version").code, 0);
  const RunResult help = run_meshsimp("simplify --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--metric"), std::string::npos);
}

}  // namespace
}  // namespace meshsimp::test
