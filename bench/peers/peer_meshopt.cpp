// SPDX-License-Identifier: Apache-2.0
// peer_meshopt IN OUT TARGET_VERTICES
// meshoptimizer 0.18 meshopt_simplify (topology-preserving edge collapse,
// default options = 0) driven to a vertex count. meshopt takes an index-count
// target, so the index target is searched (each trial starts from the welded
// input; deterministic) until the referenced vertex count is as close to
// TARGET_VERTICES as meshopt gets. Unreferenced vertices are dropped.
#include "peer_common.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>

namespace {

std::size_t count_referenced(const std::vector<unsigned>& idx, std::size_t n, std::vector<unsigned>& stamp,
                             unsigned& epoch) {
  ++epoch;
  std::size_t c = 0;
  for (unsigned i : idx)
    if (stamp[i] != epoch) {
      stamp[i] = epoch;
      ++c;
    }
  (void)n;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const peers::Args a = peers::parse_args(argc, argv);
  std::vector<peers::Point> pts;
  std::vector<std::array<std::size_t, 3>> tris;
  if (!peers::read_triangle_soup(a.in, pts, tris) || tris.empty()) {
    std::cerr << "peer_meshopt: cannot read triangles from " << a.in << "\n";
    return 1;
  }
  const std::size_t n0 = pts.size();
  std::vector<float> pos0(3 * n0);
  for (std::size_t i = 0; i < n0; ++i) {
    pos0[3 * i] = float(pts[i].x());
    pos0[3 * i + 1] = float(pts[i].y());
    pos0[3 * i + 2] = float(pts[i].z());
  }
  std::vector<unsigned> idx0(3 * tris.size());
  for (std::size_t f = 0; f < tris.size(); ++f)
    for (int k = 0; k < 3; ++k) idx0[3 * f + k] = unsigned(tris[f][k]);

  // Weld: vertices with identical (float) positions become one; this also
  // leaves unreferenced input vertices out of the vertex buffer.
  std::vector<unsigned> remap(n0);
  const std::size_t n =
      meshopt_generateVertexRemap(remap.data(), idx0.data(), idx0.size(), pos0.data(), n0, 3 * sizeof(float));
  std::vector<float> pos(3 * n);
  std::vector<unsigned> idx(idx0.size());
  meshopt_remapVertexBuffer(pos.data(), pos0.data(), n0, 3 * sizeof(float), remap.data());
  meshopt_remapIndexBuffer(idx.data(), idx0.data(), idx0.size(), remap.data());

  std::vector<unsigned> stamp(n, 0);
  unsigned epoch = 0;
  const std::size_t target = a.target;
  std::vector<unsigned> out(idx.size()), best;
  std::size_t best_v = 0;
  long long best_diff = -1;

  auto trial = [&](std::size_t tic) -> std::size_t {
    const std::size_t m = meshopt_simplify(out.data(), idx.data(), idx.size(), pos.data(), n, 3 * sizeof(float), tic,
                                           /*target_error=*/1.0f,
                                           /*options=*/0, nullptr);
    std::vector<unsigned> res(out.begin(), out.begin() + m);
    const std::size_t v = count_referenced(res, n, stamp, epoch);
    const long long d = std::llabs((long long)v - (long long)target);
    if (best_diff < 0 || d < best_diff || (d == best_diff && v < best_v)) {
      best_diff = d;
      best_v = v;
      best.swap(res);
    }
    return v;
  };

  const std::size_t nv_in = count_referenced(idx, n, stamp, epoch);
  if (target >= nv_in) {
    best = idx;
  } else {
    // Index-count search: bracket [lo, hi] in triangles with v(lo) <= target <= v(hi).
    std::size_t lo = 0, hi = idx.size() / 3;
    std::size_t t = std::min(hi, 2 * target);
    for (int it = 0; it < 40 && best_diff != 0; ++it) {
      const std::size_t v = trial(3 * t);
      if (v > target)
        hi = t;
      else
        lo = t;
      if (hi <= lo + 1) break;
      // Secant-like guess from the ratio, kept strictly inside the bracket.
      double g = double(t) * double(target) / double(std::max<std::size_t>(v, 1));
      std::size_t nt = std::size_t(std::llround(g));
      if (nt <= lo || nt >= hi) nt = lo + (hi - lo) / 2;
      if (nt == t) break;
      t = nt;
    }
  }

  // Compact: keep referenced vertices in first-use order.
  std::vector<long long> newid(n, -1);
  std::vector<peers::Point> opts;
  std::vector<std::vector<std::size_t>> ofaces;
  ofaces.reserve(best.size() / 3);
  for (std::size_t f = 0; f + 2 < best.size(); f += 3) {
    std::vector<std::size_t> face(3);
    for (int k = 0; k < 3; ++k) {
      unsigned i = best[f + k];
      if (newid[i] < 0) {
        newid[i] = (long long)opts.size();
        opts.emplace_back(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
      }
      face[k] = std::size_t(newid[i]);
    }
    ofaces.push_back(std::move(face));
  }
  if (!CGAL::IO::write_polygon_soup(a.out, opts, ofaces, CGAL::parameters::stream_precision(17))) {
    std::cerr << "peer_meshopt: cannot write " << a.out << "\n";
    return 1;
  }
  return 0;
}
