// SPDX-License-Identifier: Apache-2.0
// What every meshsimp command shares: exit codes, progress on stderr, output
// path checks and JSON reports.
#pragma once

#include <chrono>
#include <cstdint>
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
  kInternalError = 1,     // a bug: please report it
  kUsageError = 2,        // bad command line (unknown option, missing argument, bad value)
  kInputError = 3,        // an input file is unreadable or not a usable mesh
  kOutputError = 4,       // an output cannot be written, or exists and --overwrite was not given
  kTargetNotReached = 5,  // simplify --strict: no valid collapse was left above the target (output written)
};

// Process start, before any thread: glibc's allocator keeps freed memory for
// reuse instead of returning each large block to the system at once. The
// fitting pass and the collapse loop allocate and free blocks of tens of MB
// per solve and refresh; returned, every reuse faults its pages in again
// (horse at 10%, 2 threads, chrt -f 10: 44,879 -> 20,648 minor faults, 2.51 -> 2.27 s).
// The peak barely moves (97.4 against 96.5 MB there): what is kept is what
// the run already used.
void keep_freed_memory();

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

// The reader's warning (unless quiet) when a PLY or OFF file holds data after
// the records its header declares (ReadReport::trailing_bytes_ignored).
void warn_trailing_bytes(bool quiet, const std::string& path, std::uint64_t bytes);

// Throws OutputError unless `path` may be written: it must not exist (unless
// overwrite) and must not be one of the inputs.
void check_output_path(const std::string& path, bool overwrite, const std::vector<std::string>& inputs = {});

// Option values checked as text, before CLI11 converts them (exit 2 with
// the range): NaN passes every CLI::Range (each comparison with it is
// false), and "-5" converts to a huge unsigned count.
CLI::Validator finite_range(double lo, double hi);               // lo <= x <= hi, x finite
CLI::Validator ratio_range();                                     // 0 < x <= 1
CLI::Validator count_range(std::uint64_t lo, std::uint64_t hi);  // digits only, lo..hi

// Vertex and face counts: up to 2^40 (beyond any mesh; 1e11 used to run until killed).
constexpr std::uint64_t kMaxCount = std::uint64_t(1) << 40;
// --max-error's text: a number >= 0 or N% (apps/cmd_simplify.cpp).
CLI::Validator max_error_text();
// --attribute-weight's text: color=W,uv=W,normal=W (local_simplify/attribute_cost.h).
CLI::Validator attribute_weight_text();
extern const char* const kAttributeWeightHelp;

// Throws OutputError unless `path` ends in an extension meshsimp writes:
// checked before the work (out.xyz used to fail after it).
void check_output_format(const std::string& path);

// `json` as text. File names need not be UTF-8 (a Latin-1 "caf\xe9.ply"):
// bytes that are not are written as U+FFFD instead of throwing.
std::string json_text(const nlohmann::json& json, int indent = 2);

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
