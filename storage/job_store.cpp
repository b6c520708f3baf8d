// SPDX-License-Identifier: Apache-2.0
#include "storage/job_store.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include "mesh/atomic_file.h"
#include "mesh/errors.h"
#include "storage/content_hash.h"

namespace meshsimp {

namespace {

std::string padded(std::size_t region) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%05zu", region);
  return buf;
}

void make_dir(const std::string& path) {
  if (::mkdir(path.c_str(), 0777) != 0 && errno != EEXIST)
    throw OutputError(path + ": cannot create directory: " + std::strerror(errno));
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw OutputError(path + ": exists and is not a directory");
}

// Writes an HDF5 file atomically: `fill` gets the open file under a
// temporary name.
template <class Fill>
void write_h5_atomically(const std::string& path, Fill fill) {
  write_file_atomically(path, [&](const std::string& tmp) {
    H5File file = H5File::create(tmp);
    fill(file);
    file.close();
  });
}

void check_sizes(const std::string& path, bool ok, const char* what) {
  if (!ok) throw StoreCorrupt(path + ": inconsistent " + what);
}

// The attributes that tie a file to its job and slot.
void set_slot(H5File& f, std::uint64_t key, std::size_t index) {
  f.set_attr("job", hex64(key));
  if (index != SIZE_MAX) f.set_attr("region", static_cast<std::uint64_t>(index));
}

void check_slot(const H5File& f, const char* kind, std::uint64_t key, std::size_t index) {
  if (f.attr_string("kind") != kind) throw StoreCorrupt(f.path() + ": not a " + kind + " file");
  if (f.attr_string("job") != hex64(key))
    throw StoreCorrupt(f.path() + ": belongs to another job (another input or other options)");
  if (index != SIZE_MAX && f.attr_u64("region") != index)
    throw StoreCorrupt(f.path() + ": is the file of region " + std::to_string(f.attr_u64("region")) + ", not of region " +
                       std::to_string(index));
}

}  // namespace

std::string hex64(std::uint64_t value) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(value));
  return buf;
}

InputIdentity identify_input(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw InputError(path + ": cannot open: " + std::strerror(errno));
  InputIdentity id;
  id.path = path;
  ContentHash h;
  std::vector<unsigned char> buf(4 << 20);
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw InputError(path + ": cannot read: " + std::strerror(e));
    }
    if (n == 0) break;
    h.add(buf.data(), static_cast<std::size_t>(n));
    id.size += static_cast<std::uint64_t>(n);
  }
  ::close(fd);
  id.hash = h.value();
  return id;
}

std::uint64_t job_key(const Manifest& m) {
  const std::string text = hex64(m.input.hash) + " " + m.options.to_json().dump();
  return content_hash(text.data(), text.size());
}

nlohmann::json JobOptions::to_json() const {
  nlohmann::json j = {{"region_faces", region_faces},
                      {"halo_width", halo_width},
                      {"strip_rings", strip_rings},
                      {"metric", metric},
                      {"ratio", ratio},
                      {"target_vertices", target_vertices},
                      {"target_faces", target_faces},
                      {"optimize_placement", optimize_placement},
                      {"min_subdivision", min_subdivision},
                      {"max_subdivision", max_subdivision}};
  j["max_error"] = max_error;
  if (qem_until > 0) j["qem_until"] = qem_until;
  if (!attribute_weight.empty()) j["attribute_weight"] = attribute_weight;
  if (fit_iterations > 0) {
    j["fit_iterations"] = fit_iterations;
    j["flip_rounds"] = flip_rounds;
    j["fit_quartic"] = fit_quartic;
  }
  return j;
}

JobOptions JobOptions::from_json(const nlohmann::json& j) {
  JobOptions o;
  o.region_faces = j.at("region_faces").get<std::size_t>();
  o.halo_width = j.at("halo_width").get<double>();
  o.strip_rings = j.value("strip_rings", 0);
  o.metric = j.at("metric").get<std::string>();
  o.ratio = j.at("ratio").get<double>();
  o.target_vertices = j.at("target_vertices").get<std::size_t>();
  o.target_faces = j.at("target_faces").get<std::size_t>();
  o.max_error = j.at("max_error").get<std::string>();
  o.optimize_placement = j.at("optimize_placement").get<int>();
  o.min_subdivision = j.at("min_subdivision").get<int>();
  o.max_subdivision = j.at("max_subdivision").get<int>();
  o.qem_until = j.value("qem_until", 0.0);
  o.attribute_weight = j.value("attribute_weight", std::string());
  o.fit_iterations = j.value("fit_iterations", 0);
  o.flip_rounds = j.value("flip_rounds", o.flip_rounds);
  o.fit_quartic = j.value("fit_quartic", o.fit_quartic);
  return o;
}

double resolve_max_error(const std::string& text, double bbox_diagonal) {
  if (text.empty()) return std::numeric_limits<double>::infinity();
  const bool relative = text.back() == '%';
  const std::string number = text.substr(0, text.size() - (relative ? 1 : 0));
  double value = 0;
  try {
    std::size_t used = 0;
    value = std::stod(number, &used);
    if (used != number.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw OptionError("--max-error: not a number: '" + text + "'");
  }
  if (!(value >= 0)) throw OptionError("--max-error must be >= 0");
  return relative ? value / 100 * bbox_diagonal : value;
}

std::string manifest_path(const std::string& dir) { return dir + "/manifest.h5"; }
std::string region_path(const std::string& dir, std::size_t r) { return dir + "/regions/region_" + padded(r) + ".h5"; }
std::string result_path(const std::string& dir, std::size_t r) { return dir + "/results/result_" + padded(r) + ".h5"; }
std::string error_path(const std::string& dir, std::size_t r) {
  return dir + "/results/result_" + padded(r) + ".error";
}
std::string stitched_dir(const std::string& dir) { return dir + "/stitched"; }
std::string stitched_path(const std::string& dir, std::size_t r) {
  return stitched_dir(dir) + "/piece_" + padded(r) + ".h5";
}
std::string seam_dir(const std::string& dir) { return dir + "/seam"; }
std::string seam_path(const std::string& dir, std::size_t round, std::size_t cell, const char* kind) {
  return seam_dir(dir) + "/round_" + std::to_string(round) + "_" + kind + "_" + padded(cell) + ".h5";
}
std::size_t seam_slot(std::size_t round, std::size_t cell) { return ((round + 1) << 32) | cell; }
std::string seam_round_path(const std::string& dir, std::size_t round) {
  return seam_dir(dir) + "/round_" + std::to_string(round) + ".h5";
}

// A directory without a manifest may hold only what a run killed before its
// first manifest write leaves: the lock and the empty regions/ and results/.
// Anything else is someone's data, which a job must not write among (the
// partition clears regions/).
void refuse_foreign_directory(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec) || manifest_exists(dir)) return;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    // A run killed during its first manifest write also leaves manifest.h5.tmp-*.
    const bool ours = name == "lock" || name.rfind("manifest.h5.tmp-", 0) == 0 ||
                      ((name == "regions" || name == "results") && entry.is_directory() &&
                       std::filesystem::is_empty(entry.path(), ec));
    if (!ours)
      throw InputError(dir + ": not a meshsimp job directory (no manifest.h5, and it holds '" + name +
                       "'); give a new or empty directory");
  }
}

void make_job_directory(const std::string& dir) {
  refuse_foreign_directory(dir);
  make_dir(dir);
  make_dir(dir + "/regions");
  make_dir(dir + "/results");
}

bool manifest_exists(const std::string& dir) {
  struct stat st {};
  return ::stat(manifest_path(dir).c_str(), &st) == 0;
}

void write_manifest(const std::string& dir, const Manifest& m) {
  write_h5_atomically(manifest_path(dir), [&](H5File& f) {
    f.set_attr("format", std::string("meshsimp-job"));
    f.set_attr("format_version", m.format_version);
    f.set_attr("meshsimp_version", m.meshsimp_version);
    f.set_attr("input_path", m.input.path);
    f.set_attr("input_size", m.input.size);
    f.set_attr("input_hash", hex64(m.input.hash));
    f.set_attr("options", m.options.to_json().dump());
    f.set_attr("state", m.state);
    f.set_attr("region_count", m.region_count);
    f.set_attr("input_vertices", m.input_vertices);
    f.set_attr("input_faces", m.input_faces);
    f.set_attr("bbox_diagonal", m.bbox_diagonal);
    f.set_attr("mean_edge", m.mean_edge);
    f.set_attr("attributes", m.attributes.dump());
  });
}

Manifest read_manifest(const std::string& dir) {
  const std::string path = manifest_path(dir);
  if (!manifest_exists(dir))
    throw InputError(dir + ": not a meshsimp job directory (no manifest.h5); run `meshsimp job partition IN " + dir +
                     "` first");
  const auto other_version = [&](std::uint64_t version) {
    return InputError(dir + ": job directory has format version " + std::to_string(version) +
                      ", this meshsimp reads version " + std::to_string(kJobFormatVersion) +
                      "; re-run the job in a new directory");
  };
  std::unique_ptr<H5File> file;
  try {
    file = std::make_unique<H5File>(H5File::open(path));
  } catch (const StoreCorrupt& damaged) {
    // Versions up to 3 had no checksum trailer: name the version when the
    // file reads as one of those, rather than calling it damaged.
    std::uint64_t version = kJobFormatVersion;
    try {
      const H5File old = H5File::open_legacy(path);
      if (old.attr_string("format") == "meshsimp-job") version = old.attr_u64("format_version");
    } catch (const StoreCorrupt&) {}
    if (version < kJobFormatVersion) throw other_version(version);
    throw InputError(std::string(damaged.what()) +
                     "; the job manifest is damaged: re-run `meshsimp job partition` into a new directory");
  }
  try {
    const H5File& f = *file;
    if (f.attr_string("format") != "meshsimp-job") throw StoreCorrupt(path + ": not a meshsimp job manifest");
    Manifest m;
    m.format_version = f.attr_u64("format_version");
    if (m.format_version != kJobFormatVersion) throw other_version(m.format_version);
    m.meshsimp_version = f.attr_string("meshsimp_version");
    m.input.path = f.attr_string("input_path");
    m.input.size = f.attr_u64("input_size");
    m.input.hash = std::stoull(f.attr_string("input_hash"), nullptr, 16);
    m.options = JobOptions::from_json(nlohmann::json::parse(f.attr_string("options")));
    m.state = f.attr_string("state");
    m.region_count = f.attr_u64("region_count");
    m.input_vertices = f.attr_u64("input_vertices");
    m.input_faces = f.attr_u64("input_faces");
    m.bbox_diagonal = f.attr_double("bbox_diagonal");
    m.mean_edge = f.attr_double("mean_edge");
    m.attributes = nlohmann::json::parse(f.attr_string("attributes"));
    return m;
  } catch (const StoreCorrupt& e) {
    throw InputError(std::string(e.what()) +
                     "; the job manifest is damaged: re-run `meshsimp job partition` into a new directory");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": damaged options: " + e.what());
  }
}

// Attribute datasets exist only when the job has them; `has_NAME` says so
// (written either way, so a missing dataset is damage, not absence).
template <class T>
void write_optional(H5File& f, const std::string& name, const std::vector<T>& data, std::size_t cols) {
  f.set_attr("has_" + name, static_cast<std::uint64_t>(!data.empty()));
  if (!data.empty()) f.write(name, data, cols);
}

template <class T>
std::vector<T> read_optional(const H5File& f, const std::string& name, std::size_t cols) {
  if (f.attr_u64("has_" + name) == 0) return {};
  return f.read<T>(name, cols);
}

// An optional per-vertex array of `cols` columns: absent or one row per vertex.
bool optional_sized(std::size_t size, std::size_t n) { return size == 0 || size == n; }

void write_region(const std::string& path, const RegionData& r, std::uint64_t key, std::size_t index) {
  write_h5_atomically(path, [&](H5File& f) {
    f.set_attr("kind", std::string("region"));
    set_slot(f, key, index);
    f.write("positions", r.positions, 3);
    f.write("ids", r.ids, 1);
    f.write("roles", r.roles, 1);
    f.write("triangles", r.triangles, 3);
    f.write("halo", r.halo, 3);
    const std::size_t k = r.ids.empty() ? 0 : r.attributes.size() / r.ids.size();
    f.set_attr("attribute_count", static_cast<std::uint64_t>(k));
    write_optional(f, "attributes", r.attributes, std::max<std::size_t>(k, 1));
    write_optional(f, "position", r.position, 1);
    write_optional(f, "wedge", r.wedge, 1);
    write_optional(f, "chart", r.chart, 1);
    write_optional(f, "material", r.material, 1);
  });
}

RegionData read_region(const std::string& path, std::uint64_t key, std::size_t index) {
  const H5File f = H5File::open(path);
  check_slot(f, "region", key, index);
  RegionData r;
  r.positions = f.read<double>("positions", 3);
  r.ids = f.read<std::uint64_t>("ids", 1);
  r.roles = f.read<std::uint8_t>("roles", 1);
  r.triangles = f.read<std::uint32_t>("triangles", 3);
  r.halo = f.read<std::uint32_t>("halo", 3);
  const std::size_t k = f.attr_u64("attribute_count");
  r.attributes = read_optional<double>(f, "attributes", std::max<std::size_t>(k, 1));
  r.position = read_optional<std::uint64_t>(f, "position", 1);
  r.wedge = read_optional<std::uint8_t>(f, "wedge", 1);
  r.chart = read_optional<std::uint32_t>(f, "chart", 1);
  r.material = read_optional<std::uint32_t>(f, "material", 1);
  const std::size_t n = r.ids.size();
  check_sizes(path, r.positions.size() == 3 * n && r.roles.size() == n, "vertex arrays");
  check_sizes(path,
              (k == 0 ? r.attributes.empty() : r.attributes.size() == k * n) && optional_sized(r.position.size(), n) &&
                  r.wedge.size() == r.position.size() && optional_sized(r.chart.size(), n) &&
                  r.material.size() == r.chart.size(),
              "attribute arrays");
  for (std::uint32_t v : r.triangles) check_sizes(path, v < n, "triangle indices");
  for (std::uint32_t v : r.halo) check_sizes(path, v < n, "halo indices");
  return r;
}

void write_piece(const std::string& path, const MeshPiece& p, std::uint64_t key, std::size_t index) {
  write_h5_atomically(path, [&](H5File& f) {
    f.set_attr("kind", std::string("piece"));
    set_slot(f, key, index);
    f.set_attr("stats", p.stats.dump());
    f.write("positions", p.positions, 3);
    f.write("ids", p.ids, 1);
    f.write("frozen", p.frozen, 1);
    f.write("triangles", p.triangles, 3);
    write_optional(f, "position", p.position, 1);
    write_optional(f, "wedge", p.wedge, 1);
  });
}

MeshPiece read_piece(const std::string& path, std::uint64_t key, std::size_t index) {
  const H5File f = H5File::open(path);
  check_slot(f, "piece", key, index);
  MeshPiece p;
  try {
    p.stats = nlohmann::json::parse(f.attr_string("stats"));
  } catch (const nlohmann::json::exception&) {
    throw StoreCorrupt(path + ": damaged stats attribute");
  }
  p.positions = f.read<double>("positions", 3);
  p.ids = f.read<std::uint64_t>("ids", 1);
  p.frozen = f.read<std::uint8_t>("frozen", 1);
  p.triangles = f.read<std::uint32_t>("triangles", 3);
  p.position = read_optional<std::uint64_t>(f, "position", 1);
  p.wedge = read_optional<std::uint8_t>(f, "wedge", 1);
  const std::size_t n = p.ids.size();
  check_sizes(path, p.positions.size() == 3 * n && p.frozen.size() == n, "vertex arrays");
  check_sizes(path, optional_sized(p.position.size(), n) && p.wedge.size() == p.position.size(), "attribute arrays");
  for (std::uint32_t v : p.triangles) check_sizes(path, v < n, "triangle indices");
  return p;
}

bool piece_is_valid(const std::string& path, std::uint64_t key, std::size_t index) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  try {
    read_piece(path, key, index);
    return true;
  } catch (const StoreCorrupt&) {
    return false;
  }
}

}  // namespace meshsimp

namespace meshsimp {

void write_seam_round(const std::string& path, const SeamRoundIndex& x, std::uint64_t key, std::size_t round) {
  write_h5_atomically(path, [&](H5File& f) {
    f.set_attr("kind", std::string("seam_round"));
    set_slot(f, key, seam_slot(round, 0));
    f.set_attr("cells", x.cells);
    f.set_attr("vertices", x.vertices);
    f.set_attr("faces", x.faces);
    f.set_attr("free_vertices", x.free_vertices);
    f.set_attr("seam_vertices", x.seam_vertices);
    f.set_attr("seam_vertices_kept", x.seam_vertices_kept);
    f.set_attr("most_faces_held", x.most_faces_held);
  });
}

bool read_seam_round(const std::string& path, std::uint64_t key, std::size_t round, SeamRoundIndex* x) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  try {
    const H5File f = H5File::open(path);
    check_slot(f, "seam_round", key, seam_slot(round, 0));
    x->cells = f.attr_u64("cells");
    x->vertices = f.attr_u64("vertices");
    x->faces = f.attr_u64("faces");
    x->free_vertices = f.attr_u64("free_vertices");
    x->seam_vertices = f.attr_u64("seam_vertices");
    x->seam_vertices_kept = f.attr_u64("seam_vertices_kept");
    x->most_faces_held = f.attr_u64("most_faces_held");
    return true;
  } catch (const StoreCorrupt&) {
    return false;
  }
}

void write_curve(const std::string& path, const RegionCurve& c, std::uint64_t key, std::size_t index) {
  write_h5_atomically(path, [&](H5File& f) {
    f.set_attr("kind", std::string("curve"));
    set_slot(f, key, index);
    f.set_attr("free_vertices", c.free_vertices);
    f.set_attr("stats", c.stats.dump());
    f.write("removed", c.removed, 1);
    f.write("kept", c.kept, 1);
    f.write("positions", c.positions, 3);
    f.write("costs", c.costs, 1);
  });
}

RegionCurve read_curve(const std::string& path, std::uint64_t key, std::size_t index) {
  const H5File f = H5File::open(path);
  check_slot(f, "curve", key, index);
  RegionCurve c;
  c.free_vertices = f.attr_u64("free_vertices");
  try {
    c.stats = nlohmann::json::parse(f.attr_string("stats"));
  } catch (const nlohmann::json::exception&) {
    throw StoreCorrupt(path + ": damaged stats attribute");
  }
  c.removed = f.read<std::uint32_t>("removed", 1);
  c.kept = f.read<std::uint32_t>("kept", 1);
  c.positions = f.read<double>("positions", 3);
  c.costs = f.read<double>("costs", 1);
  const std::size_t n = c.costs.size();
  check_sizes(path, c.removed.size() == n && c.kept.size() == n && c.positions.size() == 3 * n, "collapse arrays");
  return c;
}

bool curve_is_valid(const std::string& path, std::uint64_t key, std::size_t index) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  try {
    read_curve(path, key, index);
    return true;
  } catch (const StoreCorrupt&) {
    return false;
  }
}

void remove_temporary_files(const std::string& dir) {
  for (const std::string& d : {dir, dir + "/regions", dir + "/results", stitched_dir(dir), seam_dir(dir)}) {
    DIR* handle = ::opendir(d.c_str());
    if (!handle) continue;
    std::vector<std::string> names;
    while (const dirent* e = ::readdir(handle))
      if (std::strstr(e->d_name, ".tmp-")) names.push_back(e->d_name);
    ::closedir(handle);
    for (const std::string& n : names) std::remove((d + "/" + n).c_str());
  }
}

void remove_files_in(const std::string& dir) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  std::vector<std::string> names;
  while (const dirent* e = ::readdir(d))
    if (e->d_name[0] != '.') names.push_back(e->d_name);
  ::closedir(d);
  for (const std::string& n : names) std::remove((dir + "/" + n).c_str());
}

}  // namespace meshsimp
