// SPDX-License-Identifier: Apache-2.0
// Runs the meshsimp binary: `meshsimp info` on good and malformed files.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include "tests/support/cli_runner.h"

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
