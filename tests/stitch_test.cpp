// SPDX-License-Identifier: Apache-2.0
// stitch/: merging by global id is watertight (hand-made regions and real
// region results), seam positions are checked, region simplification keeps
// frozen vertices exactly, the soup builder keeps every face, the stitch's
// replays write the same pieces wherever they run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <tuple>

#include "distance/surface_index.h"
#include "mesh/errors.h"
#include "mesh/io/mesh_io.h"
#include "mesh/soup_mesh.h"
#include "partition/partition.h"
#include "pipeline/pipeline.h"
#include "region/region_simplify.h"
#include "stitch/seam_pass.h"
#include "stitch/stitch.h"
#include "tests/support/cli_runner.h"

namespace meshsimp {
namespace {

const std::string kData = MESHSIMP_TEST_DATA;

// Directed edge counts: a closed, consistently oriented manifold has every
// directed edge once and its reverse once.
void expect_closed(const MeshPiece& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (std::size_t f = 0; f < m.triangles.size(); f += 3)
    for (int k = 0; k < 3; ++k) ++directed[{m.triangles[f + k], m.triangles[f + (k + 1) % 3]}];
  std::size_t open = 0, doubled = 0;
  for (const auto& [e, n] : directed) {
    if (n > 1) ++doubled;
    if (!directed.count({e.second, e.first})) ++open;
  }
  EXPECT_EQ(open, 0u) << "boundary (crack) edges";
  EXPECT_EQ(doubled, 0u) << "edges used twice in the same direction";
  std::set<std::uint64_t> ids(m.ids.begin(), m.ids.end());
  EXPECT_EQ(ids.size(), m.ids.size()) << "duplicated vertices";
}

// Octahedron: 0 top, 5 bottom, 1..4 the equator. Top half in one piece,
// bottom half in another, equator shared and frozen.
MeshPiece half(bool top) {
  MeshPiece p;
  const double eq[4][3] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  p.ids = {top ? 0u : 5u, 1, 2, 3, 4};
  p.positions = {0, 0, top ? 1.0 : -1.0};
  for (auto& e : eq) p.positions.insert(p.positions.end(), {e[0], e[1], e[2]});
  p.frozen = {0, 1, 1, 1, 1};
  for (std::uint32_t i = 0; i < 4; ++i) {
    const std::uint32_t a = 1 + i, b = 1 + (i + 1) % 4;
    if (top)
      p.triangles.insert(p.triangles.end(), {0, a, b});
    else
      p.triangles.insert(p.triangles.end(), {0, b, a});
  }
  return p;
}

TEST(Stitch, HandMadeHalvesCloseUp) {
  const MeshPiece pieces[2] = {half(true), half(false)};
  const MeshPiece s = stitch_pieces(2, [&](std::size_t i) { return pieces[i]; });
  EXPECT_EQ(s.vertex_count(), 6u);
  EXPECT_EQ(s.face_count(), 8u);
  EXPECT_EQ(s.ids, (std::vector<std::uint64_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(s.frozen, (std::vector<std::uint8_t>{0, 1, 1, 1, 1, 0}));
  expect_closed(s);
  // Region order does not matter for the vertex table.
  const MeshPiece r = stitch_pieces(2, [&](std::size_t i) { return pieces[1 - i]; });
  EXPECT_EQ(r.ids, s.ids);
  EXPECT_EQ(r.positions, s.positions);
}

TEST(Stitch, SeamVertexAtTwoPositionsIsALogicError) {
  MeshPiece a = half(true), b = half(false);
  b.positions[3] += 1e-9;  // vertex 1 moved in one region only
  EXPECT_THROW(stitch_pieces(2, [&](std::size_t i) { return i ? b : a; }), std::logic_error);
}

TEST(Stitch, SimplifiedRegionsOfAClosedMeshCloseUp) {
  const std::string dir = test::scratch_path("stitch");
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "/regions'").c_str());
  PartitionOptions po;
  po.region_faces = 1500;
  const PartitionSummary s = partition_mesh(kData + "/fandisk.off", dir, po);  // closed, one component
  ASSERT_GE(s.regions, 8u);
  RegionSimplifyOptions ro;
  ro.engine.metric = Metric::qem;  // fast; the metric does not matter here
  ro.keep_fraction = 0.05;
  std::vector<MeshPiece> pieces;
  std::size_t frozen_total = 0;
  for (std::size_t r = 0; r < s.regions; ++r) {
    const RegionData region = read_region(region_path(dir, r), 0, r);
    MeshPiece p = simplify_region(region, ro);
    // Every boundary vertex is still there, at its original position.
    std::map<std::uint64_t, std::size_t> at;
    for (std::size_t i = 0; i < p.ids.size(); ++i) at[p.ids[i]] = i;
    for (std::size_t i = 0; i < region.ids.size(); ++i) {
      if (region.roles[i] != kBoundary) continue;
      ++frozen_total;
      ASSERT_TRUE(at.count(region.ids[i])) << "frozen vertex removed";
      const std::size_t j = at[region.ids[i]];
      for (int k = 0; k < 3; ++k) EXPECT_EQ(p.positions[3 * j + k], region.positions[3 * i + k]);
      EXPECT_EQ(p.frozen[j], 1);
    }
    EXPECT_LT(p.face_count(), region.triangles.size() / 3);
    pieces.push_back(std::move(p));
  }
  EXPECT_GT(frozen_total, 0u);
  const MeshPiece stitched = stitch_pieces(pieces.size(), [&](std::size_t i) { return pieces[i]; });
  expect_closed(stitched);
  // Euler characteristic of fandisk (genus 0): V - E + F = 2.
  EXPECT_EQ(static_cast<long>(stitched.vertex_count()) - static_cast<long>(stitched.face_count() * 3 / 2) +
                static_cast<long>(stitched.face_count()),
            2);
  // The seam pass releases the seams and reaches the target.
  SimplifyOptions so;
  so.metric = Metric::qem;
  so.target_vertices = 300;
  const TriMesh out = seam_pass(stitched, so);
  EXPECT_EQ(out.n_vertices(), 300u);
  for (auto h : out.halfedges()) EXPECT_FALSE(out.is_boundary(h));
}

TEST(SoupMesh, NonManifoldFacesGetCopiesAndKeepTheirSource) {
  // Three triangles on one edge (0,1): the third cannot link.
  const std::vector<double> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1};
  const std::vector<std::uint32_t> t = {0, 1, 2, 1, 0, 3, 0, 1, 4};
  const SoupMesh s = build_soup_mesh(p, t);
  EXPECT_EQ(s.mesh.n_faces(), 3u);
  EXPECT_EQ(s.split_faces, 1u);
  EXPECT_GT(s.mesh.n_vertices(), 5u);
  // Faces keep their soup order: the third face is the copied one.
  std::vector<std::uint32_t> third;
  for (auto v : s.mesh.fv_range(TriMesh::FaceHandle(2))) third.push_back(s.mesh.property(s.source, v));
  std::sort(third.begin(), third.end());
  EXPECT_EQ(third, (std::vector<std::uint32_t>{0, 1, 4}));
  for (auto v : s.mesh.vertices()) {
    const std::uint32_t src = s.mesh.property(s.source, v);
    ASSERT_LT(src, 5u);
    EXPECT_EQ(s.mesh.point(v), Vec3(p[3 * src], p[3 * src + 1], p[3 * src + 2]));
  }
}

}  // namespace
}  // namespace meshsimp

namespace meshsimp {
namespace {

TEST(TargetSplit, OneCostThresholdForAllRegions) {
  const std::vector<CurveSamples> curves = {sample_curve({1, 2, 3, 4}, 1), sample_curve({0.5, 10, 11}, 1)};
  EXPECT_EQ(split_by_threshold(curves, 4), (std::vector<std::size_t>{3, 1}));  // t = 3
  EXPECT_EQ(split_by_threshold(curves, 0), (std::vector<std::size_t>{0, 0}));
  EXPECT_EQ(split_by_threshold(curves, 100), (std::vector<std::size_t>{4, 3}));  // curves end first
  // The running maximum makes a cheaper later collapse ride along with the
  // dearer one before it; equal values are taken together.
  const std::vector<CurveSamples> bumpy = {sample_curve({1, 0.2, 5}, 1), sample_curve({1, 7}, 1)};
  EXPECT_EQ(split_by_threshold(bumpy, 1), (std::vector<std::size_t>{2, 1}));
  // Strided samples: exact to the stride, the last collapse always a sample.
  const CurveSamples s = sample_curve({1, 2, 3, 4, 5}, 2);
  EXPECT_EQ(s.counts, (std::vector<std::size_t>{2, 4, 5}));
  EXPECT_EQ(s.values, (std::vector<double>{2, 4, 5}));
}

TEST(TargetSplit, ReplayEqualsTheEngineStoppedThere) {
  // Replaying k collapses of a curve gives the mesh the engine leaves when
  // told to stop after k collapses.
  const std::string dir = test::scratch_path("replay");
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "/regions'").c_str());
  PartitionOptions po;
  po.region_faces = 3000;
  partition_mesh(kData + "/bun_zipper_res4.ply", dir, po);
  const RegionData region = read_region(region_path(dir, 0), 0, 0);
  RegionSimplifyOptions ro;
  ro.engine.metric = Metric::amqe;
  ro.keep_fraction = 0.4;
  const RegionCurve curve = region_curve(region, ro);
  ASSERT_GT(curve.size(), 100u);
  const std::size_t free = curve.free_vertices, k = free - static_cast<std::size_t>(std::llround(0.4 * free));
  ASSERT_LE(k, curve.size());
  const MeshPiece replayed = replay_region(region, curve, k);
  // The engine on the region's own faces, measured against own + halo faces,
  // stopped at k collapses.
  SoupMesh soup = build_soup_mesh(region.positions, region.triangles);
  std::vector<Vec3> points;
  for (std::size_t i = 0; i < region.vertex_count(); ++i)
    points.emplace_back(region.positions[3 * i], region.positions[3 * i + 1], region.positions[3 * i + 2]);
  std::vector<std::array<std::uint32_t, 3>> reference_faces;
  for (const auto* list : {&region.triangles, &region.halo})
    for (std::size_t f = 0; f < list->size(); f += 3)
      reference_faces.push_back({(*list)[f], (*list)[f + 1], (*list)[f + 2]});
  const SurfaceIndex reference(std::move(points), std::move(reference_faces));
  SimplifyOptions so;
  so.metric = Metric::amqe;
  so.reference = &reference;
  for (auto v : soup.mesh.vertices()) {
    const std::uint32_t src = soup.mesh.property(soup.source, v);
    so.frozen.push_back(region.roles[src] != kInterior || soup.split_source[src]);
  }
  so.target_vertices = soup.mesh.n_vertices() - k;
  simplify(soup.mesh, so);
  using P = std::array<double, 3>;
  std::multiset<std::array<P, 3>> engine_faces, replay_faces;
  for (auto f : soup.mesh.faces()) {
    std::array<P, 3> t;
    int c = 0;
    for (auto v : soup.mesh.fv_range(f)) {
      const Vec3 q = soup.mesh.point(v);
      t[c++] = {q[0], q[1], q[2]};
    }
    std::sort(t.begin(), t.end());
    engine_faces.insert(t);
  }
  for (std::size_t f = 0; f < replayed.triangles.size(); f += 3) {
    std::array<P, 3> t;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = replayed.triangles[f + c];
      t[c] = {replayed.positions[3 * v], replayed.positions[3 * v + 1], replayed.positions[3 * v + 2]};
    }
    std::sort(t.begin(), t.end());
    replay_faces.insert(t);
  }
  EXPECT_EQ(replay_faces.size(), engine_faces.size());
  EXPECT_TRUE(replay_faces == engine_faces);
}

// Squared distances of a piece to the original region (own faces) and back,
// each side area-weighted: face corners and centroid forward against own +
// halo, the region's own vertices backward against the piece.
double two_sided_error(const RegionData& region, const MeshPiece& p) {
  std::vector<Vec3> points, piece_points;
  for (std::size_t i = 0; i < region.vertex_count(); ++i)
    points.emplace_back(region.positions[3 * i], region.positions[3 * i + 1], region.positions[3 * i + 2]);
  std::vector<std::array<std::uint32_t, 3>> faces, piece_faces;
  for (const auto* list : {&region.triangles, &region.halo})
    for (std::size_t f = 0; f < list->size(); f += 3) faces.push_back({(*list)[f], (*list)[f + 1], (*list)[f + 2]});
  for (std::size_t i = 0; i < p.vertex_count(); ++i)
    piece_points.emplace_back(p.positions[3 * i], p.positions[3 * i + 1], p.positions[3 * i + 2]);
  for (std::size_t f = 0; f < p.triangles.size(); f += 3)
    piece_faces.push_back({p.triangles[f], p.triangles[f + 1], p.triangles[f + 2]});
  const SurfaceIndex original(points, faces), piece(piece_points, piece_faces);
  double e = 0;
  for (const auto& t : piece_faces) {
    const Vec3 &a = piece_points[t[0]], &b = piece_points[t[1]], &c = piece_points[t[2]];
    const double area = 0.5 * OpenMesh::cross(b - a, c - a).norm();
    for (const Vec3& q : {a, b, c, (a + b + c) / 3, (a + b) / 2, (b + c) / 2, (c + a) / 2})
      e += area / 7 * original.closest(q).distance2;
  }
  for (std::size_t f = 0; f < region.triangles.size(); f += 3) {
    const Vec3 &a = points[region.triangles[f]], &b = points[region.triangles[f + 1]], &c = points[region.triangles[f + 2]];
    const double area = 0.5 * OpenMesh::cross(b - a, c - a).norm();
    e += area * piece.closest((a + b + c) / 3).distance2;
  }
  return e;
}

TEST(TargetSplit, ReplayWithTheFitKeepsTheBorderAndLowersTheError) {
  // The fitting pass after a replay (local_simplify/fitting_pass.h) moves only free
  // vertices, keeps the face count, brings the pieces closer to the
  // original, and the fitted pieces still close up.
  const std::string dir = test::scratch_path("replay_fit");
  std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "/regions'").c_str());
  PartitionOptions po;
  po.region_faces = 1500;
  const PartitionSummary s = partition_mesh(kData + "/fandisk.off", dir, po);
  ASSERT_GE(s.regions, 8u);
  RegionSimplifyOptions ro;
  ro.engine.metric = Metric::qem;  // the fit matters most after the cheap metric
  ro.keep_fraction = 0.1;
  FittingPassOptions fit;
  fit.iterations = 8;
  // Plain least squares: the fit then minimises the squared distance that
  // two_sided_error measures, in every region. The quartic term trades some
  // regions' squared error for their largest distances (2 of these 9 rose).
  fit.quartic = 0;
  double plain_total = 0, fitted_total = 0;
  std::size_t lower = 0, moved = 0;
  std::vector<MeshPiece> pieces;
  for (std::size_t r = 0; r < s.regions; ++r) {
    const RegionData region = read_region(region_path(dir, r), 0, r);
    const RegionCurve curve = region_curve(region, ro);
    const std::size_t keep = static_cast<std::size_t>(std::llround(0.1 * curve.free_vertices));
    const std::size_t k = std::min(curve.size(), curve.free_vertices - keep);
    const MeshPiece plain = replay_region(region, curve, k);
    MeshPiece fitted = replay_region(region, curve, k, fit);
    ASSERT_EQ(fitted.ids, plain.ids);
    EXPECT_EQ(fitted.face_count(), plain.face_count());
    for (std::size_t i = 0; i < plain.vertex_count(); ++i) {
      bool same = true;
      for (int c = 0; c < 3; ++c) same = same && fitted.positions[3 * i + c] == plain.positions[3 * i + c];
      if (plain.frozen[i])
        EXPECT_TRUE(same) << "frozen vertex " << plain.ids[i] << " moved in region " << r;
      else
        moved += !same;
    }
    const double e0 = two_sided_error(region, plain), e1 = two_sided_error(region, fitted);
    plain_total += e0;
    fitted_total += e1;
    lower += e1 < e0;
    EXPECT_EQ(replay_region(region, curve, k, fit).positions, fitted.positions) << "deterministic";
    pieces.push_back(std::move(fitted));
  }
  EXPECT_GT(moved, 0u);
  EXPECT_LT(fitted_total, 0.9 * plain_total);
  EXPECT_GE(lower, s.regions - 1) << "regions whose error the fit lowered";
  expect_closed(stitch_pieces(pieces.size(), [&](std::size_t i) { return pieces[i]; }));
}

TEST(TargetSplit, StitchReplaysHandedOutWriteTheSamePieces) {
  // job_stitch's region_replays (what meshsimp-mpi spreads over ranks): the
  // pieces written by job_stitch_region, here in reverse order, hold the
  // same vertices and faces as the stitch's own TBB loop's; a replay that was not done is an
  // error naming the piece, not a stitch of fewer regions.
  const std::string dir = test::scratch_path("stitch_handed_out");
  std::system(("rm -rf '" + dir + "'").c_str());
  JobOptions o;
  o.ratio = 0.1;
  o.region_faces = 1500;
  o.fit_iterations = 8;  // the replay's expensive part, and what it adds to the piece
  job_partition(kData + "/fandisk.off", dir, o);
  ASSERT_TRUE(job_simplify_regions(dir).errors.empty());
  const StitchStage own = job_stitch(dir);
  const std::size_t regions = read_manifest(dir).region_count;
  ASSERT_GE(regions, 8u);
  // The pieces' mesh arrays (their stats hold the fit's seconds).
  const std::uint64_t key = job_key(read_manifest(dir));
  const auto arrays = [&](std::size_t r) {
    const MeshPiece p = read_piece(stitched_path(dir, r), key, r);
    return std::make_tuple(p.positions, p.ids, p.frozen, p.triangles, p.position, p.wedge);
  };
  std::vector<decltype(arrays(0))> own_pieces;
  for (std::size_t r = 0; r < regions; ++r) own_pieces.push_back(arrays(r));
  const auto remove_pieces = [&] {
    for (std::size_t r = 0; r < regions; ++r) std::remove(stitched_path(dir, r).c_str());
  };
  remove_pieces();
  std::vector<std::size_t> handed;
  const StitchStage elsewhere =
      job_stitch(dir, {}, [&](const std::vector<std::size_t>& todo, const std::vector<std::size_t>& collapses) {
        ASSERT_EQ(todo.size(), collapses.size());
        for (std::size_t i = todo.size(); i-- > 0;)
          job_stitch_region(dir, todo[i], collapses[i]), handed.push_back(todo[i]);
      });
  EXPECT_EQ(handed.size(), regions);
  for (std::size_t r = 0; r < regions; ++r) EXPECT_TRUE(arrays(r) == own_pieces[r]) << "piece " << r;
  EXPECT_EQ(elsewhere.vertices, own.vertices);
  EXPECT_EQ(elsewhere.faces, own.faces);
  EXPECT_EQ(elsewhere.seam_vertices, own.seam_vertices);
  remove_pieces();
  try {
    job_stitch(dir, {}, [](const std::vector<std::size_t>&, const std::vector<std::size_t>&) {});
    ADD_FAILURE() << "a stitch whose replays were not done succeeded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(stitched_dir(dir)), std::string::npos) << e.what();
  }
  EXPECT_THROW(job_stitch_region(dir, regions, 0), OptionError);
  std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace
}  // namespace meshsimp
