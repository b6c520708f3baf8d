// SPDX-License-Identifier: Apache-2.0
// The job directory against damage and misuse (issue 13), through the
// meshsimp binary: flipped metadata bits, files moved between slots, the
// job's input as its output, a repeated --region, leftovers of killed runs,
// symbolic links as outputs. Each test failed on 48528d1.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.h"

namespace {

using meshsimp::test::file_exists;
using meshsimp::test::RunResult;
using meshsimp::test::slurp;

const std::string kData = MESHSIMP_TEST_DATA;
// bun_zipper_res4 (948 faces) in 300-face regions: 4 regions, a second a job.
const std::string kOptions = "--ratio 0.3 --region-faces 300";

std::string scratch(const std::string& name) { return meshsimp::test::scratch_path("integrity_" + name); }
RunResult run(const std::string& args) { return meshsimp::test::run_meshsimp(args); }
void sh(const std::string& command) { ASSERT_EQ(std::system(command.c_str()), 0) << command; }
void spit(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// A finished job of a private copy of the input (some tests point the output at it).
struct Job {
  std::string input, dir, out;
};
Job finished_job(const std::string& name) {
  Job j{scratch(name + ".ply"), scratch(name + ".job"), scratch(name + "_out.ply")};
  std::system(("rm -rf '" + j.dir + "' '" + j.out + "'").c_str());
  sh("cp '" + kData + "/bun_zipper_res4.ply' '" + j.input + "'");
  const RunResult r = run("simplify '" + j.input + "' '" + j.out + "' " + kOptions + " --job '" + j.dir + "' -q");
  EXPECT_EQ(r.code, 0) << r.err;
  return j;
}

void flip_bit(const std::string& path, std::size_t byte, int bit) {
  std::string bytes = slurp(path);
  ASSERT_LT(byte, bytes.size()) << path;
  bytes[byte] = static_cast<char>(bytes[byte] ^ (1 << bit));
  spit(path, bytes);
}

// Item 1: the repro flipped bit 3 of byte 1678 of stitched.h5 (the
// positions' datatype): `job finish` wrote every vertex at the origin, exit 0.
// The stitched mesh is one piece per region now (format 5).
TEST(JobIntegrity, FlippedMetadataBitIsAnErrorNamingTheFileAndTheStage) {
  const Job j = finished_job("meta");
  const std::string reference = slurp(j.out);
  flip_bit(j.dir + "/stitched/piece_00001.h5", 1678, 3);
  RunResult r = run("job status '" + j.dir + "'");
  EXPECT_NE(r.out.find("stitched no"), std::string::npos) << r.out;
  r = run("job finish '" + j.dir + "' '" + j.out + "' --overwrite -q");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("stitched/piece_00001.h5: damaged"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("meshsimp job stitch"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(j.out), reference) << "the old output is kept";
  // Resuming recomputes the stitched mesh: the same bytes again.
  r = run("simplify '" + j.input + "' '" + j.out + "' " + kOptions + " --job '" + j.dir + "' --overwrite -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(j.out), reference);
  // The manifest (region_count, input_vertices, options were editable): exit 3, never a wrong output.
  flip_bit(j.dir + "/manifest.h5", 1000, 5);
  r = run("job finish '" + j.dir + "' '" + j.out + "' --overwrite -q");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("manifest.h5: damaged"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("meshsimp job partition"), std::string::npos) << r.err;
}

// Item 2: result_00001.h5 over result_00000.h5 was exit 1 while `job status`
// said all done; region_00001.h5 over region_00000.h5 gave another output, exit 0.
TEST(JobIntegrity, FilesCopiedIntoAnotherSlotAreRefused) {
  const Job j = finished_job("slot");
  const std::string reference = slurp(j.out);
  sh("cp '" + j.dir + "/results/result_00001.h5' '" + j.dir + "/results/result_00000.h5'");
  RunResult r = run("job status '" + j.dir + "'");
  EXPECT_NE(r.out.find("regions 3/4 done, 1 damaged"), std::string::npos) << r.out;
  r = run("job simplify '" + j.dir + "' --all");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("1 simplified, 3 already done"), std::string::npos) << r.err;

  sh("cp '" + j.dir + "/regions/region_00001.h5' '" + j.dir + "/regions/region_00000.h5'");
  sh("rm -f '" + j.dir + "/results/result_00000.h5' '" + j.dir + "/stitched/piece_00000.h5'");
  r = run("job simplify '" + j.dir + "' --region 0");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("region_00000.h5: is the file of region 1, not of region 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("meshsimp job partition"), std::string::npos) << r.err;
  // The one-shot command partitions again and gives the same bytes.
  r = run("simplify '" + j.input + "' '" + j.out + "' " + kOptions + " --job '" + j.dir + "' --overwrite");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("partitioning again"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(j.out), reference);
}

// Item 9: `job finish DIR IN --overwrite` replaced the job's own input.
TEST(JobIntegrity, FinishRefusesToOverwriteTheJobsInput) {
  const Job j = finished_job("own_input");
  const std::string input = slurp(j.input);
  for (const std::string& flag : {"", " --overwrite"}) {
    const RunResult r = run("job finish '" + j.dir + "' '" + j.input + "'" + flag + " -q");
    EXPECT_EQ(r.code, 4) << r.err;
    EXPECT_EQ(slurp(j.input), input);
  }
  // Also through another name for the same file, and from another directory.
  const std::string link = scratch("own_input_link.ply");
  std::remove(link.c_str());
  sh("ln '" + j.input + "' '" + link + "'");
  const RunResult r = run("job finish '" + j.dir + "' '" + link + "' --overwrite -q");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("is the job's input"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(j.input), input);
}

// Item 10: `--region 2 --region 2` ran two threads on one temporary file.
TEST(JobIntegrity, RepeatedRegionIsComputedOnce) {
  const Job j = finished_job("repeat");
  const std::string report = scratch("repeat.json");
  std::remove(report.c_str());
  sh("rm '" + j.dir + "/results/result_00002.h5'");
  const RunResult r =
      run("job simplify '" + j.dir + "' --region 2 --region 2 --threads 2 -q --report '" + report + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(slurp(report).find("\"regions\": 1,"), std::string::npos) << slurp(report);
  EXPECT_NE(slurp(report).find("\"computed\": 1,"), std::string::npos) << slurp(report);
}

// Friction: temporary files of killed runs were left for ever, and a
// directory killed during its first manifest write was "not a meshsimp job
// directory"; `--max-error abc` was accepted.
TEST(JobIntegrity, LeftoversOfKilledRunsAreRemovedAndAccepted) {
  const Job j = finished_job("leftovers");
  for (const std::string& f : {"/manifest.h5.tmp-99999", "/stitched/piece_00000.h5.tmp-99999-3",
                               "/results/result_00001.h5.tmp-99999", "/regions/region_00001.h5.tmp-99999-1"})
    spit(j.dir + f, "partial");
  RunResult r = run("job stitch '" + j.dir + "' -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(file_exists(j.dir + "/manifest.h5.tmp-99999"));
  EXPECT_FALSE(file_exists(j.dir + "/stitched/piece_00000.h5.tmp-99999-3"));
  EXPECT_FALSE(file_exists(j.dir + "/results/result_00001.h5.tmp-99999"));
  EXPECT_FALSE(file_exists(j.dir + "/regions/region_00001.h5.tmp-99999-1"));

  const std::string fresh = scratch("killed_first_write.job");
  std::system(("rm -rf '" + fresh + "'").c_str());
  sh("mkdir -p '" + fresh + "/regions' '" + fresh + "/results' && touch '" + fresh + "/lock' '" + fresh +
     "/manifest.h5.tmp-4242'");
  r = run("job partition '" + j.input + "' '" + fresh + "' " + kOptions + " -q");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(file_exists(fresh + "/manifest.h5.tmp-4242"));

  const std::string bad = scratch("max_error_abc.job");
  std::system(("rm -rf '" + bad + "'").c_str());
  r = run("job partition '" + j.input + "' '" + bad + "' --max-error abc -q");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--max-error: not a number: 'abc'"), std::string::npos) << r.err;
  EXPECT_FALSE(file_exists(bad)) << "refused before any work";
}

// Friction: a read-only job directory could not be finished (the lock file
// was opened O_RDWR|O_CREAT; flock works on a read-only descriptor). Root
// ignores file modes, so the directory is made read-only by a read-only bind
// mount in a mount namespace of its own (skipped where that is not allowed).
TEST(JobIntegrity, ReadOnlyJobDirectoryCanBeFinished) {
  const Job j = finished_job("readonly");
  const std::string out = scratch("readonly_out.ply"), script = scratch("readonly.sh");
  std::remove(out.c_str());
  spit(script,
       "set -u\n"
       "mount --bind \"$1\" \"$1\" 2>/dev/null && mount -o remount,ro,bind \"$1\" 2>/dev/null || exit 98\n"
       "if touch \"$1/probe\" 2>/dev/null; then rm -f \"$1/probe\"; exit 99; fi\n"
       "exec \"$2\" job finish \"$1\" \"$3\" -q\n");
  const int status = std::system(("unshare -m sh '" + script + "' '" + j.dir + "' '" + meshsimp::test::meshsimp_binary() +
                                  "' '" + out + "' 2>'" + out + ".err'")
                                     .c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 98 || code == 99 || code == 127 || (code == 1 && !file_exists(out) && slurp(out + ".err").find("unshare") != std::string::npos))
    GTEST_SKIP() << "cannot make a read-only bind mount here (exit " << code << ")";
  EXPECT_EQ(code, 0) << slurp(out + ".err");
  EXPECT_EQ(slurp(out), slurp(j.out));
  std::remove((out + ".err").c_str());
}

// Friction: a symbolic link as the output was replaced by a plain file, a
// dangling one even without --overwrite.
TEST(JobIntegrity, SymbolicLinkOutputIsWrittenThrough) {
  const Job j = finished_job("symlink");
  const std::string target = scratch("symlink_target.ply"), link = scratch("symlink_link.ply");
  std::remove(target.c_str());
  std::remove(link.c_str());
  sh("ln -s '" + target + "' '" + link + "'");
  RunResult r = run("job finish '" + j.dir + "' '" + link + "' -q");
  EXPECT_EQ(r.code, 4) << "a dangling link is an existing name: " << r.err;
  EXPECT_NE(r.err.find("dangling symbolic link"), std::string::npos) << r.err;
  EXPECT_FALSE(file_exists(target));
  r = run("job finish '" + j.dir + "' '" + link + "' --overwrite -q");
  ASSERT_EQ(r.code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::lstat(link.c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode)) << "the link was replaced";
  EXPECT_EQ(slurp(target), slurp(j.out));
}

// Item 14: small regions left the target silently missed ("stopped: seam
// rounds", exit 0): bun_zipper_res4 at 20% (target 91 vertices) gave 177
// vertices at --region-faces 60 and 266 at 20. Now the in-core pass finishes
// what the rounds left (within twice the budget or target), or the size is refused.
TEST(JobIntegrity, SmallRegionsReachTheTargetOrAreRefused) {
  const std::string input = kData + "/bun_zipper_res4.ply";
  const std::string dir = scratch("small60.job"), out = scratch("small60.ply");
  std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
  RunResult r = run("simplify '" + input + "' '" + out + "' --ratio 0.2 --region-faces 60 --job '" + dir + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  // The seam pass finishes in core (to 108 vertices, where this tiny holed
  // mesh has no valid collapse left), not "stopped: seam rounds" at 177.
  EXPECT_NE(r.err.find("the seam pass finishes in core"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("seam pass stopped: seam rounds"), std::string::npos) << r.err;
  const std::string tiny = scratch("small20.job"), tiny_out = scratch("small20.ply");
  std::system(("rm -rf '" + tiny + "' '" + tiny_out + "'").c_str());
  r = run("simplify '" + input + "' '" + tiny_out + "' --ratio 0.2 --region-faces 20 --job '" + tiny + "' -q");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--region-faces 20 is too small for this job"), std::string::npos) << r.err;
  EXPECT_FALSE(file_exists(tiny_out));
}

}  // namespace

namespace {

// `job partition --preset fast` stores the preset's schedule (qem until 1.3x
// a region's share), an explicit --qem-until wins in either order, and the
// regions follow it: the output differs from the metric throughout.
TEST(JobIntegrity, PresetAndQemUntilSetTheRegionsSchedule) {
  const std::string input = kData + "/bun_zipper_res4.ply";
  const auto options_of = [&](const std::string& args) {
    const std::string dir = scratch("schedule.job");
    std::system(("rm -rf '" + dir + "'").c_str());
    RunResult r = run("job partition '" + input + "' '" + dir + "' " + kOptions + " " + args + " -q");
    EXPECT_EQ(r.code, 0) << r.err;
    r = run("job status '" + dir + "' --json");
    EXPECT_EQ(r.code, 0) << r.err;
    const nlohmann::json options = nlohmann::json::parse(r.out).at("options");
    return options.contains("qem_until") ? options.at("qem_until").get<double>() : -1.0;
  };
  EXPECT_EQ(options_of(""), 3.0) << "the in-core default's schedule";
  EXPECT_EQ(options_of("--qem-until 0"), -1.0) << "0: not in the options (the key of older jobs)";
  EXPECT_EQ(options_of("--preset fast"), 1.3);
  EXPECT_EQ(options_of("--preset fast --qem-until 2"), 2.0);
  EXPECT_EQ(options_of("--qem-until 2 --preset fast"), 2.0);
  // `simplify --job` passes the schedule, the in-core default's unless given.
  const auto job_options_of = [&](const std::string& args) {
    const std::string dir = scratch("schedule_simplify.job"), out = scratch("schedule_simplify.ply");
    std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
    RunResult r = run("simplify '" + input + "' '" + out + "' " + kOptions + " --job '" + dir + "' " + args + " -q");
    EXPECT_EQ(r.code, 0) << r.err;
    r = run("job status '" + dir + "' --json");
    const nlohmann::json options = nlohmann::json::parse(r.out).at("options");
    return options.contains("qem_until") ? options.at("qem_until").get<double>() : -1.0;
  };
  EXPECT_EQ(job_options_of(""), 3.0);
  EXPECT_EQ(job_options_of("--preset fast"), 1.3);
  EXPECT_EQ(job_options_of("--qem-until 1.5"), 1.5);
  const auto output_of = [&](const std::string& args) {
    const std::string dir = scratch("schedule_run.job"), out = scratch("schedule_run.ply");
    std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
    for (const std::string& stage : {"job partition '" + input + "' '" + dir + "' " + kOptions + " " + args,
                                     "job simplify '" + dir + "' --all", "job stitch '" + dir + "'",
                                     "job finish '" + dir + "' '" + out + "'"}) {
      const RunResult r = run(stage + " -q");
      EXPECT_EQ(r.code, 0) << stage << ": " << r.err;
    }
    return slurp(out);
  };
  // At --ratio 0.3 the qem phase exists up to about 3x 0.3 of a region (above it: none).
  const std::string metric = output_of("--qem-until 0"), scheduled = output_of("--qem-until 1.5");
  EXPECT_FALSE(metric.empty());
  EXPECT_FALSE(scheduled.empty());
  EXPECT_TRUE(metric != scheduled) << "--qem-until 1.5 changed nothing";
}

TEST(JobIntegrity, TheFittingPassIsAJobOption) {
  // The fitting pass (local_simplify/fitting_pass.h) is in the job's options, with the
  // in-core defaults, a preset's values, or none with --fit 0.
  const std::string input = kData + "/bun_zipper_res4.ply";
  const auto options_of = [&](const std::string& command) {
    const std::string dir = scratch("fit.job"), out = scratch("fit.ply");
    std::system(("rm -rf '" + dir + "' '" + out + "'").c_str());
    RunResult r = run(command == "partition" ? "job partition '" + input + "' '" + dir + "' " + kOptions + " -q"
                                             : "simplify '" + input + "' '" + out + "' " + kOptions + " --job '" + dir +
                                                   "' " + command + " -q");
    EXPECT_EQ(r.code, 0) << r.err;
    r = run("job status '" + dir + "' --json");
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(r.out).at("options");
  };
  const auto fit_of = [](const nlohmann::json& o) {
    return o.contains("fit_iterations") ? std::to_string(o.at("fit_iterations").get<int>()) + " " +
                                              std::to_string(o.at("flip_rounds").get<int>()) + " " +
                                              std::to_string(o.at("fit_quartic").get<double>())
                                        : std::string("none");
  };
  EXPECT_EQ(fit_of(options_of("partition")), "8 3 2.000000");
  EXPECT_EQ(fit_of(options_of("")), "8 3 2.000000");
  EXPECT_EQ(fit_of(options_of("--preset fast")), "3 1 0.000000");
  EXPECT_EQ(fit_of(options_of("--fit 2 --flip-rounds 0")), "2 0 2.000000");
  EXPECT_EQ(fit_of(options_of("--fit 0")), "none");
  const auto partitioned_with = [&](const std::string& args) {
    const std::string dir = scratch("fit_partition.job");
    std::system(("rm -rf '" + dir + "'").c_str());
    RunResult r = run("job partition '" + input + "' '" + dir + "' " + kOptions + " " + args + " -q");
    EXPECT_EQ(r.code, 0) << r.err;
    r = run("job status '" + dir + "' --json");
    return fit_of(nlohmann::json::parse(r.out).at("options"));
  };
  EXPECT_EQ(partitioned_with("--preset fast"), "3 1 0.000000");
  EXPECT_EQ(partitioned_with("--fit 4 --preset fast"), "4 1 0.000000") << "an option given wins over the preset";
  EXPECT_EQ(partitioned_with("--fit 0"), "none");
}

}  // namespace
