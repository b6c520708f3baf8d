// SPDX-License-Identifier: Apache-2.0
// What every meshsimp command shares: exit codes, progress on stderr, output
// path checks and JSON reports.
#pragma once

#include <chrono>
#include <exception>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace meshsimp {
struct ReadReport;
}

namespace meshsimp::cli {

// Exit codes, documented in README.md and `meshsimp --help`.
enum ExitCode : int {
  kOk = 0,
  kInternalError = 1,  // a bug: please report it
  kUsageError = 2,     // bad command line (unknown option, missing argument, bad value)
  kInputError = 3,     // an input file is unreadable or not a usable mesh
  kOutputError = 4,    // an output cannot be written, or exists and --overwrite was not given
};

// A command adds its subcommand to `app` and returns the function that runs it
// once the command line is parsed.
using Runner = std::function<int()>;
Runner register_simplify(CLI::App& app);
Runner register_measure(CLI::App& app);
Runner register_info(CLI::App& app);
Runner register_job(CLI::App& app);    // apps/cmd_job.cpp: out-of-core pipeline stages
Runner register_check(CLI::App& app);  // apps/cmd_check.cpp: output audit

// Progress of one long step on stderr: a redrawn bar on a terminal, a plain
// line every 10% otherwise, nothing when quiet.
class Progress {
 public:
  Progress(std::string label, bool quiet);
  ~Progress();
  void update(double fraction);  // 0..1, cheap to call often
  void finish();

 private:
  std::string label_;
  bool quiet_, tty_, finished_ = false;
  int last_step_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

// Prints a status line on stderr unless quiet.
void note(bool quiet, const std::string& message);

// Throws OutputError unless `path` may be written: it must not exist (unless
// overwrite) and must not be one of the inputs.
void check_output_path(const std::string& path, bool overwrite, const std::vector<std::string>& inputs = {});

// Writes `report` (pretty, sorted keys, trailing newline) atomically.
void write_json(const std::string& path, const nlohmann::json& report);

// The end of a read-only command (info, check, measure): `result` as JSON on stdout
// when `json`, else `print_human`; then the --report file when one is named.
void print_result(const nlohmann::json& result, bool json, const std::function<void()>& print_human,
                  const std::string& report, bool quiet);

// What the reader repaired (mesh/io/mesh_io.h), as the reports write it.
nlohmann::json read_report_json(const ReadReport& r);

// The exit code an exception stands for: InputError, OutputError,
// OptionError, anything else an internal error.
int exit_code_of(const std::exception& e);

}  // namespace meshsimp::cli
