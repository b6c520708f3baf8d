// SPDX-License-Identifier: Apache-2.0
// Runs the meshsimp binary from a test and captures its exit code and output.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/scratch_dir.h"

namespace meshsimp::test {

struct RunResult {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A path in this test process's own folder (mkdtemp, removed at exit), unique
// per process and name: a name holding only the pid met files that an earlier
// process with the same pid left (exit 4 'already exists' in a full ctest run).
inline std::string scratch_path(const std::string& name) {
  static const ScratchDir dir;
  return dir.file(name);
}

inline bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

// The meshsimp binary the CLI tests run: this build's, or the one named by
// MESHSIMP_TEST_BINARY (to check that a test fails on an older build:
// `MESHSIMP_TEST_BINARY=/old/meshsimp build/meshsimp_tests --gtest_filter=...`).
inline const std::string& meshsimp_binary() {
  static const std::string path = [] {
    const char* other = std::getenv("MESHSIMP_TEST_BINARY");
    return std::string(other && *other ? other : MESHSIMP_BINARY);
  }();
  return path;
}

// `args` is appended to the binary path as is (quote paths yourself).
inline RunResult run_meshsimp(const std::string& args) {
  const std::string out = scratch_path("stdout"), err = scratch_path("stderr");
  const std::string command =
      "'" + meshsimp_binary() + "' " + args + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int status = std::system(command.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

// Starts the meshsimp binary with `args` (no shell; its output discarded)
// and SIGKILLs it once `file` exists, or after `timeout`. True when the kill
// ended it, false when it finished (or failed) first: the caller tries again.
inline bool killed_when_file_appears(const std::vector<std::string>& args, const std::string& file,
                                     std::chrono::seconds timeout) {
  std::vector<char*> argv{const_cast<char*>(meshsimp_binary().c_str())};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ADD_FAILURE() << "fork failed";
    return false;
  }
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const auto start = std::chrono::steady_clock::now();
  while (!file_exists(file) && std::chrono::steady_clock::now() - start < timeout)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status);
}

}  // namespace meshsimp::test
