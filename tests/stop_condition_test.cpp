// SPDX-License-Identifier: Apache-2.0
// The stop conditions (local_simplify/stop_condition.h): which target a
// ratio and a vertex count give, the order targets are reported in, the
// schedule's vertex equivalent of a face target, and the deviation bound's stop.
#include "local_simplify/stop_condition.h"

#include <gtest/gtest.h>

#include <cmath>

namespace meshsimp {
namespace {

TEST(StopCondition, VertexTargetIsTheLargerOfCountAndRatio) {
  SimplifyOptions o;
  o.target_ratio = 0.1;
  EXPECT_EQ(StopCondition(o, 1005).target_vertices, 101u);  // rounded: 100.5 -> 101
  o.target_vertices = 150;
  EXPECT_EQ(StopCondition(o, 1000).target_vertices, 150u);
  o.target_vertices = 50;
  EXPECT_EQ(StopCondition(o, 1000).target_vertices, 100u);
  EXPECT_FALSE(StopCondition(o, 1000).has_max_error());
  o.max_error = 0.5;
  EXPECT_TRUE(StopCondition(o, 1000).has_max_error());
}

TEST(StopCondition, ReachedReportsTheVertexTargetFirst) {
  SimplifyOptions o;
  o.target_vertices = 100;
  o.target_faces = 180;
  const StopCondition stop(o, 1000);
  EXPECT_EQ(stop.reached(101, 181), StopReason::not_run);
  EXPECT_EQ(stop.reached(100, 181), StopReason::target_vertices);
  EXPECT_EQ(stop.reached(100, 150), StopReason::target_vertices);
  EXPECT_EQ(stop.reached(101, 180), StopReason::target_faces);
  SimplifyOptions none;
  none.max_error = 1;
  EXPECT_EQ(StopCondition(none, 1000).reached(0, 0), StopReason::not_run);  // no target set: never reached
}

TEST(StopCondition, FaceTargetCountsAsHalfAsManyVertices) {
  SimplifyOptions o;
  o.target_faces = 500;
  EXPECT_EQ(StopCondition(o, 1000).vertex_equivalent(), 250u);
  o.target_vertices = 300;
  EXPECT_EQ(StopCondition(o, 1000).vertex_equivalent(), 300u);
}

TEST(StopCondition, AnEmptyQueueWithBoundRefusalsIsTheBoundsStop) {
  EXPECT_EQ(final_reason(StopReason::no_valid_collapse, 3), StopReason::max_deviation);
  EXPECT_EQ(final_reason(StopReason::no_valid_collapse, 0), StopReason::no_valid_collapse);
  EXPECT_EQ(final_reason(StopReason::target_vertices, 3), StopReason::target_vertices);
  EXPECT_TRUE(target_reached(StopReason::max_deviation));
  EXPECT_FALSE(target_reached(StopReason::no_valid_collapse));
}

}  // namespace
}  // namespace meshsimp
