// SPDX-License-Identifier: Apache-2.0
// Benchmark input generator (not part of meshsimp): reads a triangle PLY
// (ASCII or binary little-endian, optionally gzip; float/double x y z and
// any other scalar vertex properties; faces as a uchar/int list), applies
// `--loop K` rounds of 1:4 Loop subdivision and an optional `--tile NxM`
// tiling (copies side by side in x and y, 5% apart), and writes binary
// little-endian PLY with float coordinates. Loop rules: interior edge point
// 3/8 (a+b) + 1/8 (c+d), boundary or non-manifold edge midpoint; interior
// vertex Warren's beta, boundary vertex 3/4 v + 1/8 of its two boundary
// neighbours, others kept.
//   cmake -B build -DMESHSIMP_BUILD_BENCH_TOOLS=ON && cmake --build build --target loop_subdivide
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

using Vec = std::array<double, 3>;
using Tri = std::array<std::uint32_t, 3>;

[[noreturn]] void die(const std::string& m) {
  std::fprintf(stderr, "loop_subdivide: %s\n", m.c_str());
  std::exit(1);
}

struct Input {
  gzFile f;
  std::string pending;
  std::string line() {
    std::string s;
    int c;
    while ((c = gzgetc(f)) != -1 && c != '\n') s.push_back(static_cast<char>(c));
    if (!s.empty() && s.back() == '\r') s.pop_back();
    return s;
  }
};

void read_ply(const std::string& path, std::vector<Vec>& v, std::vector<Tri>& t) {
  Input in{gzopen(path.c_str(), "rb"), {}};
  if (!in.f) die("cannot open " + path);
  gzbuffer(in.f, 1 << 20);
  if (in.line() != "ply") die("not a PLY file");
  bool ascii = false;
  std::size_t nv = 0, nf = 0;
  std::vector<std::pair<std::string, int>> props;  // vertex properties: name, size (negative = float type)
  std::string element;
  for (;;) {
    const std::string l = in.line();
    std::istringstream w(l);
    std::string k;
    w >> k;
    if (k == "end_header") break;
    if (k == "format") {
      std::string f;
      w >> f;
      ascii = f == "ascii";
      if (!ascii && f != "binary_little_endian") die("unsupported format " + f);
    } else if (k == "element") {
      std::size_t n;
      w >> element >> n;
      if (element == "vertex") nv = n;
      if (element == "face") nf = n;
    } else if (k == "property" && element == "vertex") {
      std::string type, name;
      w >> type >> name;
      const int size = type == "double" || type == "float64"                                    ? -8
                       : type == "float" || type == "float32"                                   ? -4
                       : type == "uchar" || type == "char" || type == "uint8" || type == "int8" ? 1
                       : type == "short" || type == "ushort"                                    ? 2
                                                                                                : 4;
      props.push_back({name, size});
    } else if (k == "property" && element == "face") {
      std::string list, ct, it;
      w >> list >> ct >> it;
      if (list != "list" || (ct != "uchar" && ct != "uint8") || (it != "int" && it != "uint" && it != "int32"))
        die("face list must be uchar/int");
    }
  }
  v.resize(nv);
  t.clear();
  t.reserve(nf);
  std::vector<char> buf;
  for (std::size_t i = 0; i < nv; ++i) {
    if (ascii) {
      std::istringstream w(in.line());
      for (auto& p : props) {
        double x;
        w >> x;
        if (p.first == "x") v[i][0] = x;
        if (p.first == "y") v[i][1] = x;
        if (p.first == "z") v[i][2] = x;
      }
    } else {
      for (auto& p : props) {
        const int size = std::abs(p.second);
        char b[8];
        if (gzread(in.f, b, size) != size) die("truncated");
        double x = 0;
        if (p.second == -8)
          std::memcpy(&x, b, 8);
        else if (p.second == -4) {
          float f;
          std::memcpy(&f, b, 4);
          x = f;
        }
        if (p.first == "x") v[i][0] = x;
        if (p.first == "y") v[i][1] = x;
        if (p.first == "z") v[i][2] = x;
      }
    }
  }
  for (std::size_t i = 0; i < nf; ++i) {
    std::vector<std::uint32_t> c;
    if (ascii) {
      std::istringstream w(in.line());
      int n;
      w >> n;
      c.resize(n);
      for (auto& x : c) w >> x;
    } else {
      unsigned char n;
      if (gzread(in.f, &n, 1) != 1) die("truncated");
      c.resize(n);
      if (gzread(in.f, c.data(), 4 * n) != 4 * n) die("truncated");
    }
    for (std::size_t k = 1; k + 1 < c.size(); ++k)
      if (c[0] != c[k] && c[k] != c[k + 1] && c[0] != c[k + 1]) t.push_back({c[0], c[k], c[k + 1]});
  }
  gzclose(in.f);
}

void loop(std::vector<Vec>& v, std::vector<Tri>& t) {
  // Edges: (lo, hi, face, corner) sorted.
  struct E {
    std::uint32_t a, b, f;
    std::uint8_t k;
  };
  std::vector<E> e;
  e.reserve(t.size() * 3);
  for (std::uint32_t f = 0; f < t.size(); ++f)
    for (std::uint8_t k = 0; k < 3; ++k) {
      std::uint32_t a = t[f][k], b = t[f][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      e.push_back({a, b, f, k});
    }
  std::sort(e.begin(), e.end(), [](const E& x, const E& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.f < y.f;
  });
  const std::size_t nv = v.size();
  std::vector<std::uint32_t> edge_vertex(t.size() * 3);  // per face corner k: vertex on edge (k, k+1)
  std::vector<Vec> out(v.size());
  std::vector<Vec> ring(nv, Vec{0, 0, 0}), bring(nv, Vec{0, 0, 0});
  std::vector<std::uint32_t> valence(nv, 0), bvalence(nv, 0);
  std::vector<Vec> added;
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i;
    while (j < e.size() && e[j].a == e[i].a && e[j].b == e[i].b) ++j;
    const std::uint32_t a = e[i].a, b = e[i].b;
    Vec p;
    if (j - i == 2) {
      auto opp = [&](const E& x) { return t[x.f][(x.k + 2) % 3]; };
      const Vec &c = v[opp(e[i])], &d = v[opp(e[i + 1])];
      for (int q = 0; q < 3; ++q) p[q] = 0.375 * (v[a][q] + v[b][q]) + 0.125 * (c[q] + d[q]);
    } else {
      for (int q = 0; q < 3; ++q) p[q] = 0.5 * (v[a][q] + v[b][q]);
      if (j - i == 1)
        for (int q = 0; q < 3; ++q) bring[a][q] += v[b][q], bring[b][q] += v[a][q];
      if (j - i == 1)
        ++bvalence[a], ++bvalence[b];
      else
        bvalence[a] += 100, bvalence[b] += 100;  // non-manifold: keep
    }
    for (int q = 0; q < 3; ++q) ring[a][q] += v[b][q], ring[b][q] += v[a][q];
    ++valence[a], ++valence[b];
    const std::uint32_t id = static_cast<std::uint32_t>(nv + added.size());
    added.push_back(p);
    for (std::size_t k = i; k < j; ++k) edge_vertex[e[k].f * 3 + e[k].k] = id;
    i = j;
  }
  e = {};
  for (std::size_t i = 0; i < nv; ++i) {
    if (bvalence[i] == 0 && valence[i] > 0) {
      const double n = valence[i], c = 0.375 + 0.25 * std::cos(2 * M_PI / n);
      const double beta = (0.625 - c * c) / n;
      for (int q = 0; q < 3; ++q) out[i][q] = (1 - n * beta) * v[i][q] + beta * ring[i][q];
    } else if (bvalence[i] == 2) {
      for (int q = 0; q < 3; ++q) out[i][q] = 0.75 * v[i][q] + 0.125 * bring[i][q];
    } else {
      out[i] = v[i];
    }
  }
  out.insert(out.end(), added.begin(), added.end());
  std::vector<Tri> nt;
  nt.reserve(t.size() * 4);
  for (std::size_t f = 0; f < t.size(); ++f) {
    const std::uint32_t a = t[f][0], b = t[f][1], c = t[f][2];
    const std::uint32_t ab = edge_vertex[3 * f], bc = edge_vertex[3 * f + 1], ca = edge_vertex[3 * f + 2];
    nt.push_back({a, ab, ca});
    nt.push_back({ab, b, bc});
    nt.push_back({ca, bc, c});
    nt.push_back({ab, bc, ca});
  }
  v.swap(out);
  t.swap(nt);
}

int main(int argc, char** argv) {
  std::string in, out;
  int rounds = 0, tx = 1, ty = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--loop" && i + 1 < argc)
      rounds = std::atoi(argv[++i]);
    else if (a == "--tile" && i + 1 < argc)
      std::sscanf(argv[++i], "%dx%d", &tx, &ty);
    else if (in.empty())
      in = a;
    else
      out = a;
  }
  if (in.empty() || out.empty()) die("usage: loop_subdivide IN.ply[.gz] OUT.ply [--loop K] [--tile NxM]");
  std::vector<Vec> v;
  std::vector<Tri> t;
  read_ply(in, v, t);
  for (int r = 0; r < rounds; ++r) loop(v, t);
  Vec lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (auto& p : v)
    for (int q = 0; q < 3; ++q) lo[q] = std::min(lo[q], p[q]), hi[q] = std::max(hi[q], p[q]);
  const std::size_t copies = static_cast<std::size_t>(tx) * ty;
  std::FILE* f = std::fopen(out.c_str(), "wb");
  if (!f) die("cannot write " + out);
  std::setvbuf(f, nullptr, _IOFBF, 1 << 22);
  std::fprintf(f,
               "ply\nformat binary_little_endian 1.0\ncomment loop_subdivide --loop %d --tile %dx%d\n"
               "element vertex %zu\nproperty float x\nproperty float y\nproperty float z\n"
               "element face %zu\nproperty list uchar int vertex_indices\nend_header\n",
               rounds, tx, ty, v.size() * copies, t.size() * copies);
  for (int j = 0; j < ty; ++j)
    for (int i = 0; i < tx; ++i)
      for (auto& p : v) {
        const float x[3] = {static_cast<float>(p[0] + i * 1.05 * (hi[0] - lo[0])),
                            static_cast<float>(p[1] + j * 1.05 * (hi[1] - lo[1])), static_cast<float>(p[2])};
        std::fwrite(x, 4, 3, f);
      }
  for (std::size_t c = 0; c < copies; ++c)
    for (auto& tri : t) {
      const unsigned char three = 3;
      std::fwrite(&three, 1, 1, f);
      const std::int32_t x[3] = {static_cast<std::int32_t>(tri[0] + c * v.size()),
                                 static_cast<std::int32_t>(tri[1] + c * v.size()),
                                 static_cast<std::int32_t>(tri[2] + c * v.size())};
      std::fwrite(x, 4, 3, f);
    }
  if (std::fclose(f) != 0) die("write failed: " + out);
  std::fprintf(stderr, "loop_subdivide: %s: %zu vertices, %zu faces\n", out.c_str(), v.size() * copies,
               t.size() * copies);
  return 0;
}
