// SPDX-License-Identifier: Apache-2.0
#include "apps/cli.h"

#include <malloc.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "mesh/io/file_bytes.h"
#include "mesh/io/mesh_io.h"

namespace meshsimp::cli {

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)),
      quiet_(quiet),
      tty_(::isatty(2) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(double fraction) {
  if (quiet_ || finished_) return;
  fraction = std::min(1.0, std::max(0.0, fraction));
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ < std::chrono::milliseconds(100) && fraction < 1.0) return;
    last_draw_ = now;
    const int width = 30, filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r%s [%s%s] %3d%%", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, ' ').c_str(), static_cast<int>(fraction * 100));
    std::fflush(stderr);
  } else {
    const int step = static_cast<int>(fraction * 10);
    if (step <= last_step_) return;
    last_step_ = step;
    const double seconds = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "%s: %d%% (%.1f s)\n", label_.c_str(), step * 10, seconds);
  }
}

void Progress::finish() {
  if (quiet_ || finished_) return;
  update(1.0);
  finished_ = true;
  if (tty_) std::fprintf(stderr, "\n");
}

void note(bool quiet, const std::string& message) {
  if (!quiet) std::cerr << message << '\n';
}

void warn_trailing_bytes(bool quiet, const std::string& path, std::uint64_t bytes) {
  if (bytes == 0 || quiet) return;
  std::cerr << "meshsimp: warning: " << path << ": " << bytes
            << " bytes after the records the header declares are ignored (more records than its counts, or "
               "garbage)\n";
}

void check_output_path(const std::string& path, bool overwrite, const std::vector<std::string>& inputs) {
  struct stat out_stat {};
  const bool exists = ::stat(path.c_str(), &out_stat) == 0;
  // A dangling symbolic link exists too: writing through it needs --overwrite.
  if (!exists && ::lstat(path.c_str(), &out_stat) == 0) {
    if (!overwrite) throw OutputError(path + ": already exists (a dangling symbolic link); pass --overwrite to write through it");
    return;
  }
  if (!exists) {
    // Fail before the work, not after it: the folder must exist and be writable.
    const std::size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
    if (::access(dir.c_str(), W_OK) != 0)
      throw OutputError(path + ": cannot write into " + dir + ": " + std::strerror(errno));
    return;
  }
  for (const std::string& input : inputs) {
    struct stat in_stat {};
    if (::stat(input.c_str(), &in_stat) == 0 && in_stat.st_dev == out_stat.st_dev && in_stat.st_ino == out_stat.st_ino)
      throw OutputError(path + ": is also an input; refusing to overwrite it");
  }
  if (!overwrite) throw OutputError(path + ": already exists; pass --overwrite to replace it");
}

namespace {

// The number a option's text spells, if it is one (CLI11 converts later).
bool option_number(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

std::string shown_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

CLI::Validator finite_range(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0;
        if (!option_number(text, &v)) return "";  // not a number: CLI11's conversion says so
        if (!std::isfinite(v) || v < lo || v > hi)
          return "Value " + text + " not in range [" + shown_number(lo) + " - " + shown_number(hi) + "]";
        return "";
      },
      "FLOAT in [" + shown_number(lo) + " - " + shown_number(hi) + "]");
}

CLI::Validator ratio_range() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        if (!option_number(text, &v)) return "";
        if (!(v > 0 && v <= 1)) return "Value " + text + " not in range (0, 1]";
        return "";
      },
      "FLOAT in (0, 1]");
}

CLI::Validator count_range(std::uint64_t lo, std::uint64_t hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const std::string range = "[" + std::to_string(lo) + " - " + std::to_string(hi) + "]";
        bool digits = !text.empty() && text.size() <= 19;
        for (char c : text) digits = digits && c >= '0' && c <= '9';
        if (!digits) return "Value " + text + " is not a whole number in " + range;
        const std::uint64_t v = std::stoull(text);
        if (v < lo || v > hi) return "Value " + text + " not in range " + range;
        return "";
      },
      "UINT in [" + std::to_string(lo) + " - " + std::to_string(hi) + "]");
}

void check_output_format(const std::string& path) {
  io::Format format;
  std::string shown;
  if (!io::parse_format(path, true, &format, &shown) && !(io::parse_format(path, false, &format, &shown) && !format.gz))
    throw OutputError(path + ": unsupported extension '" + shown +
                      "' (supported: .ply .obj .off .stl, optionally .gz; .glb .gltf)");
}

std::string json_text(const nlohmann::json& json, int indent) {
  return json.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

void write_json(const std::string& path, const nlohmann::json& report) {
  write_file_atomically(path, [&](const std::string& tmp) {
    errno = 0;
    std::ofstream out(tmp);
    out << json_text(report) << '\n';
    out.close();
    // The reason (errno) matters: a missing folder, permissions, a full disk.
    if (!out) throw OutputError(path + ": cannot write report: " + std::strerror(errno ? errno : EIO));
  });
}

void print_result(const nlohmann::json& result, bool json, const std::function<void()>& print_human,
                  const std::string& report, bool quiet) {
  if (json)
    std::cout << json_text(result) << '\n';
  else
    print_human();
  std::cout.flush();
  if (!report.empty()) {
    write_json(report, result);
    note(quiet, "wrote " + report);
  }
}

nlohmann::json read_report_json(const ReadReport& r) {
  return {{"polygons_triangulated", r.polygons_triangulated},
          {"degenerate_faces_dropped", r.degenerate_faces_dropped},
          {"duplicate_faces_dropped", r.duplicate_faces_dropped},
          {"faces_reoriented", r.faces_reoriented},
          {"nonmanifold_faces_split", r.nonmanifold_faces_split},
          {"unreferenced_vertices_removed", r.unreferenced_vertices_removed},
          {"vertices_welded", r.vertices_welded},
          {"trailing_bytes_ignored", r.trailing_bytes_ignored}};
}

void keep_freed_memory() {
  // Blocks up to 32 MiB (glibc's largest mmap threshold) come from the heap,
  // and the heap is trimmed only above 1 GiB of free memory at its top.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 16 << 20);
}

int exit_code_of(const std::exception& e) {
  if (dynamic_cast<const InputError*>(&e)) return kInputError;
  if (dynamic_cast<const OutputError*>(&e)) return kOutputError;
  if (dynamic_cast<const OptionError*>(&e)) return kUsageError;
  return kInternalError;
}

}  // namespace meshsimp::cli
