// SPDX-License-Identifier: Apache-2.0
#include "mesh/io/scan.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "mesh/errors.h"

namespace meshsimp::io {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

// Parses a whole token as a double (accepts nan/inf so they can be reported).
bool token_to_double(const std::string& token, double* value) {
  if (token.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size();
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

void check_coordinate_range(const std::string& path, const std::vector<Vec3>& points) {
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (std::abs(points[i][c]) > kMaxCoordinate)
        throw InputError(path + ": vertex " + std::to_string(i) + " (counting from 0) has a coordinate beyond 1e18 " +
                         describe_point(points[i]) + "; meshsimp supports |x|, |y|, |z| <= 1e18 (scale the mesh)");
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
