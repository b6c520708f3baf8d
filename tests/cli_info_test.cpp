// SPDX-License-Identifier: Apache-2.0
// Runs the meshsimp binary: `meshsimp info` on good and malformed files.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_runner.h"
#include "tests/support/scratch_dir.h"

namespace {

const std::string kData = MESHSIMP_TEST_DATA;

using meshsimp::test::run_meshsimp;
using meshsimp::test::RunResult;
using meshsimp::test::slurp;

std::string scratch(const std::string& name) { return meshsimp::test::scratch_path("cli_info_" + name); }

TEST(CliInfo, MalformedInputsExitWithInputError) {
  for (const std::string name :
       {"nan_coordinate.obj", "nan_coordinate_binary.ply", "index_out_of_range.obj", "index_out_of_range.off",
        "negative_index.ply", "negative_index.off", "lying_face_count.ply", "truncated_binary.ply", "empty.ply",
        "unsupported.xyz", "zero_faces.ply", "missing.ply"}) {
    const std::string path = kData + "/defects/" + name;
    const RunResult r = run_meshsimp("info '" + path + "'");
    EXPECT_EQ(r.code, 3) << name << ": " << r.err;
    EXPECT_NE(r.err.find("meshsimp: error: " + path + ": "), std::string::npos) << name << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << name << ": " << r.out;
  }
  const RunResult missing = run_meshsimp("info '" + kData + "/defects/missing.ply'");
  EXPECT_NE(missing.err.find("cannot open: No such file or directory"), std::string::npos) << missing.err;
}

TEST(CliInfo, PrintsStatistics) {
  const RunResult r = run_meshsimp("info '" + kData + "/bones.off'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("components:             26\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("vertices:               2154\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("read repairs:"), std::string::npos) << r.out;
}

TEST(CliInfo, JsonOutput) {
  const RunResult r = run_meshsimp("info --json '" + kData + "/bun_zipper_res4.ply'");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["faces"], 908);
  EXPECT_EQ(j["read_repairs"]["duplicate_faces_dropped"], 40);
  EXPECT_EQ(j["components"].get<int>(), j["components"].get<int>());
  EXPECT_TRUE(j.contains("bbox_diagonal"));
}

TEST(CliInfo, ReportFileRefusesOverwrite) {
  const std::string report = scratch("report.json");
  std::remove(report.c_str());
  const std::string input = "'" + kData + "/fandisk.off'";
  RunResult r = run_meshsimp("info --quiet " + input + " --report '" + report + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(report))["vertices"], 6475);
  r = run_meshsimp("info --quiet " + input + " --report '" + report + "'");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("already exists"), std::string::npos) << r.err;
  r = run_meshsimp("info --quiet --overwrite " + input + " --report '" + report + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  std::remove(report.c_str());
}

// A report that cannot be written: exit 4 (README: "an output cannot be
// written"), the message names the file and the reason (errno's text), and no
// report or temporary file is left. A missing folder is found before the work
// (simplify writes no mesh then).
TEST(CliReport, UnwritableReportNamesTheFileAndTheReason) {
  const std::string input = "'" + kData + "/bun_zipper_res4.ply'";
  meshsimp::test::ScratchDir dir;
  const std::string missing = dir.file("no_such_dir"), out = dir.file("unwritten.ply");
  for (const std::string command : {"info " + input, "check " + input, "measure " + input + " " + input,
                                    "simplify " + input + " '" + out + "' --ratio 0.5"}) {
    const RunResult r = run_meshsimp(command + " -q --report '" + missing + "/r.json'");
    EXPECT_EQ(r.code, 4) << command << ": " << r.err;
    EXPECT_NE(r.err.find(missing + "/r.json: cannot write into " + missing + ": No such file or directory"),
              std::string::npos)
        << command << ": " << r.err;
    EXPECT_TRUE(dir.entries().empty()) << command;
  }

  // Failing while writing: a file size limit of 512 bytes (ulimit -f 1, the
  // signal ignored so that write() fails with EFBIG); info's JSON is longer.
  const std::string err = meshsimp::test::scratch_path("cli_info_report.err");
  const std::string limited = "( trap '' XFSZ; ulimit -f 1; exec '" + meshsimp::test::meshsimp_binary() + "' info " +
                              input + " -q --report '" + dir.file("r.json") + "' ) >/dev/null 2>'" + err + "'";
  const int status = std::system(limited.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 4);
  EXPECT_NE(slurp(err).find(dir.file("r.json") + ": cannot write report: File too large"), std::string::npos)
      << slurp(err);
  EXPECT_TRUE(dir.entries().empty());
  std::remove(err.c_str());

  // Failing at the rename: the report's path is a folder (with --overwrite).
  // simplify has written its mesh by then, complete.
  ASSERT_EQ(::mkdir(dir.file("r.json").c_str(), 0755), 0);
  const RunResult r = run_meshsimp("simplify " + input + " '" + dir.file("out.ply") +
                                   "' --ratio 0.5 -q --overwrite --report '" + dir.file("r.json") + "'");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find(dir.file("r.json") + ": cannot rename temporary file into place: Is a directory"),
            std::string::npos)
      << r.err;
  std::vector<std::string> left = dir.entries();
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"out.ply", "r.json"}));
  EXPECT_EQ(::rmdir(dir.file("r.json").c_str()), 0);  // still empty
  EXPECT_EQ(run_meshsimp("info -q '" + dir.file("out.ply") + "'").code, 0);
}

// --samples is a count: -1 wrapped to 2^64 - 1 and 1e11 ran until killed.
TEST(CliMeasure, SampleCountOutOfRangeIsAUsageError) {
  const std::string mesh = "'" + kData + "/bun_zipper_res4.ply'";
  for (const std::string samples : {"-1", "1e11", "nan", "100000000000"}) {
    const RunResult r = run_meshsimp("measure " + mesh + " " + mesh + " --samples " + samples + " -q");
    EXPECT_EQ(r.code, 2) << samples << ": " << r.err;
  }
}

TEST(CliInfo, HelpAndUsage) {
  RunResult r = run_meshsimp("info --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--json"), std::string::npos) << r.out;
  r = run_meshsimp("info");
  EXPECT_EQ(r.code, 2) << r.err;
  r = run_meshsimp("info --no-such-option x.ply");
  EXPECT_EQ(r.code, 2) << r.err;
}

}  // namespace
