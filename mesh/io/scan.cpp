// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/scan.h"

#include <cctype>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "mesh/errors.h"
#include "mesh/io/file_bytes.h"

namespace meshsimp::io {

void normalize_text(const std::string& ext, std::string* bytes) {
  std::string& b = *bytes;
  const std::size_t n = b.size();
  if (ext == ".stl" && n >= 84) {
    // Binary STL (its size matches its count) is never rewritten.
    const std::uint64_t count = read_raw<std::uint32_t>(b.data() + 80, !host_is_little_endian());
    if (84 + 50 * count == n) return;
  }
  // Old Mac files end lines with CR alone; a file with any LF keeps its CRs
  // (OpenMesh's OBJ keyword ends at a CR: "f\r1 2 3" is a face).
  if (b.find('\n') == std::string::npos)
    for (char& c : b)
      if (c == '\r') c = '\n';
  if (ext == ".obj") {
    bool comment = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (b[i] == '\n') {
        comment = false;
      } else if (comment) {
        b[i] = ' ';
      } else if (b[i] == '#') {
        // A whole-line comment stays (OpenMesh skips it); after data it goes.
        std::size_t k = i;
        while (k > 0 && b[k - 1] != '\n' && is_space(b[k - 1])) --k;
        if (k > 0 && b[k - 1] != '\n') b[i] = ' ', comment = true;
      } else if (b[i] == '\\') {
        // "\\" then only white space to the end of the line: the line goes on.
        std::size_t k = i + 1;
        while (k < n && b[k] != '\n' && is_space(b[k])) ++k;
        if (k < n && b[k] == '\n')
          for (std::size_t j = i; j <= k; ++j) b[j] = ' ';
      }
    }
  }
  if (ext == ".stl") {
    std::size_t s = 0;
    while (s < n && is_space(b[s])) ++s;
    if (n - s >= 5 && lowercase(b.substr(s, 5)) == "solid" && b.compare(s, 5, "solid") != 0)
      for (char& c : b) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

// Parses a whole token as a double (accepts nan/inf so they can be reported).
bool token_to_double(const std::string& token, double* value) { return chars_to_double(token.data(), token.size(), value); }

// std::from_chars (correctly rounded, like glibc's strtod, and several times
// faster) for the plain decimal numbers files hold; anything else it does not
// take whole or gives as non-finite (a '+' sign, hex, overflow, nan, inf)
// goes to strtod, so what is accepted and its value stay strtod's.
bool chars_to_double(const char* s, std::size_t n, double* value) {
  if (n == 0) return false;
  double v = 0;
  const auto [end, ec] = std::from_chars(s, s + n, v);
  if (ec == std::errc() && end == s + n && std::isfinite(v)) {
    *value = v;
    return true;
  }
  const std::string token(s, n);
  char* stop = nullptr;
  errno = 0;
  *value = std::strtod(token.c_str(), &stop);
  return stop == token.c_str() + token.size();
}

bool token_to_u64(const std::string& token, std::uint64_t* value) {
  if (token.empty() || token.size() > 19) return false;
  std::uint64_t v = 0;
  for (char c : token) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  *value = v;
  return true;
}

std::string describe_point(const Vec3 p) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", p[0], p[1], p[2]);
  return buf;
}

[[noreturn]] void throw_non_finite(const std::string& path, std::size_t index, const Vec3& p) {
  throw InputError(path + ": vertex " + std::to_string(index) + " (counting from 0) has a non-finite coordinate " +
                   describe_point(p));
}

void check_coordinate_range(const std::string& path, std::size_t index, const Vec3& p) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(p[c]) > kMaxCoordinate)
      throw InputError(path + ": vertex " + std::to_string(index) + " (counting from 0) has a coordinate beyond 1e18 " +
                       describe_point(p) + "; meshsimp supports |x|, |y|, |z| <= 1e18 (scale the mesh)");
}
void check_coordinate_range(const std::string& path, const std::vector<Vec3>& points) {
  for (std::size_t i = 0; i < points.size(); ++i) check_coordinate_range(path, i, points[i]);
}

void check_extent(const std::string& path, double extent) {
  if (extent > 0 && extent < kMinExtent) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", extent);
    throw InputError(path + ": the mesh is too small: largest bounding-box extent " + buf +
                     "; meshsimp supports extents from 1e-18 (scale the mesh)");
  }
}

std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}
std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
  return b > std::numeric_limits<std::uint64_t>::max() - a ? std::numeric_limits<std::uint64_t>::max() : a + b;
}

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

std::string shown_token(const std::string& token) {
  std::string out;
  for (std::size_t i = 0; i < token.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  if (token.size() > 40) out += "...";
  return out;
}

bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

}  // namespace meshsimp::io
