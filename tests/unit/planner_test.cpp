// The good path (planners/): the OMPL repair of moves that a straight joint move cannot make, and
// the marking and cutting of polish points, on the default cell with synthetic obstacles.

#include "planners/good_path.h"

#include <gtest/gtest.h>

#include <fstream>

#include "planners/joint_planner.h"
#include "tests/unit/default_cell.h"
#include "twin/collision/cell_collision.h"
#include "twin/core/error.h"
#include "twin/core/kinematics.h"
#include "twin/core/primitives.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

using Cell = DefaultCell;

// The default arm reaching forward with its tool pointing down, turned by q1.
Eigen::VectorXd reach(double q1) {
  Eigen::VectorXd q(6);
  q << q1, 0.5, -0.3, 0.0, -1.2, 0.0;
  return q;
}

Vec3 tcp(const Cell& c, const Eigen::VectorXd& q) {
  const Tool& t = c.scenario.cell.tool;
  return (c.scenario.cell.robot.X_WB * forwardKinematics(c.robot.chain, q) * t.X_FT * t.X_TC)
      .translation();
}

// A box part named `name`, of size `size`, centred at `centre` (world).
void addBox(Cell& c, const std::string& name, const Vec3& size, const Vec3& centre) {
  CellPart p;
  p.name = name;
  p.kind = PartKind::kFixture;
  p.X_WP.translation() = centre;
  p.shape_P.pieces.push_back(makeBox(size));
  c.scenario.cell.parts.push_back(p);
}

// A thin wall across y = 0 in front of the arm, from the floor to `top`, x from x0 to x1.
void addWall(Cell& c, double x0, double x1, double top) {
  addBox(c, "wall", Vec3(x1 - x0, 0.02, top), Vec3(0.5 * (x0 + x1), 0.0, 0.5 * top));
}

// The good path of one tool path in the cell (no die), home at mid-range, no baseline.
GoodPath plan(const Cell& c, const ToolPath& path) {
  const CellCollision polish(c.robot, c.scenario.cell, TriangleMesh{});
  CellCollisionOptions air_options;
  air_options.tip_against_die = true;
  const CellCollision air(c.robot, c.scenario.cell, TriangleMesh{}, air_options);
  GoodPathOptions o;
  o.baseline = false;
  return planGoodPath(c.robot, c.scenario.cell, polish, air, {path}, midRange(c.robot.chain), o);
}

bool allSegmentsFree(const CellCollision& cc, const std::vector<Eigen::VectorXd>& path) {
  auto data = cc.makeData();
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (cc.checkMotion(path[i - 1], path[i], *data).collides) return false;
  }
  return true;
}

// marks.csv: its reader gives back what its writer wrote (the reason's commas made ';').
TEST(GoodPath, MarksCsvReadsBackWhatWasWritten) {
  PointRecord a, b;
  a.face = 6;
  a.pass = 2;
  a.global_point = 17;
  a.p_W = Vec3(1.25, -0.125, 0.8125);
  b.face = 22;
  b.global_point = 18;
  b.mark = PointMark::kColliding;
  b.reason = "link_5 vs die, tool:holder vs die";
  const std::string file = ::testing::TempDir() + "props_marks.csv";
  std::ofstream(file) << marksCsv({a, b});
  const std::vector<PointRecord> back = readMarksCsv(file);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].face, 6);
  EXPECT_EQ(back[0].pass, 2);
  EXPECT_EQ(back[0].global_point, 17);
  EXPECT_EQ(back[0].p_W, a.p_W);
  EXPECT_EQ(back[0].mark, PointMark::kFree);
  EXPECT_EQ(back[1].mark, PointMark::kColliding);
  EXPECT_EQ(back[1].reason, "link_5 vs die; tool:holder vs die");
  std::ofstream(file) << "face,pass,idx,x,y,z,mark,reason\n1,0,3,0,0,0,7,\n";
  EXPECT_THROW(readMarksCsv(file), InputError);
}

TEST(JointPlanner, AWallForcesADetourAndTheSameSeedGivesTheSamePath) {
  Cell c;
  const Vec3 mid = tcp(c, reach(0.0));
  addWall(c, mid.x() - 0.5, mid.x() + 0.5, mid.z() + 0.15);
  const CellCollision cc(c.robot, c.scenario.cell, TriangleMesh{});
  auto data = cc.makeData();
  const Eigen::VectorXd a = reach(-0.6), b = reach(0.6);
  ASSERT_FALSE(cc.inCollision(a, *data));
  ASSERT_FALSE(cc.inCollision(b, *data));
  ASSERT_TRUE(cc.checkMotion(a, b, *data).collides) << "the straight move must meet the wall";
  RepairOptions o;
  o.seed = 11;
  JointPlanner planner(c.robot, cc, o);
  const RepairResult r = planner.plan(a, b);
  ASSERT_TRUE(r.solved) << r.failure;
  EXPECT_FALSE(r.direct);
  EXPECT_TRUE(r.planned);
  ASSERT_GE(r.path.size(), 3u);
  EXPECT_EQ(r.path.front(), a);
  EXPECT_EQ(r.path.back(), b);
  EXPECT_TRUE(allSegmentsFree(cc, r.path));
  EXPECT_GT(r.length_after_rad, (b - a).norm());
  EXPECT_LE(r.length_after_rad, r.length_before_rad + 1e-12);
  for (const Eigen::VectorXd& q : r.path) EXPECT_TRUE(withinLimits(c.robot.chain, q));
  // A second planner with the same seed: the same path, bit for bit.
  JointPlanner again(c.robot, cc, o);
  const RepairResult r2 = again.plan(a, b);
  ASSERT_TRUE(r2.solved);
  ASSERT_EQ(r2.path.size(), r.path.size());
  for (std::size_t i = 0; i < r.path.size(); ++i) EXPECT_EQ(r2.path[i], r.path[i]) << i;
  // The straight move where it is free: OMPL not asked.
  const RepairResult straight = planner.plan(a, reach(-0.5));
  EXPECT_TRUE(straight.solved && straight.direct && !straight.planned);
}

TEST(JointPlanner, AStartInCollisionIsRefusedNamingThePair) {
  Cell c;
  const Vec3 mid = tcp(c, reach(0.0));
  addWall(c, mid.x() - 0.5, mid.x() + 0.5, mid.z() + 0.15);
  const CellCollision cc(c.robot, c.scenario.cell, TriangleMesh{});
  JointPlanner planner(c.robot, cc, RepairOptions{});
  const RepairResult r = planner.plan(reach(0.0), reach(0.6));
  EXPECT_FALSE(r.solved);
  EXPECT_FALSE(r.planned);
  EXPECT_NE(r.failure.find("the start collides: "), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find(" vs wall#"), std::string::npos) << r.failure;
  const RepairResult g = planner.plan(reach(0.6), reach(0.0));
  EXPECT_NE(g.failure.find("the goal collides: "), std::string::npos) << g.failure;
}

TEST(JointPlanner, AnImpossibleQueryFailsWithinItsTimeLimit) {
  // Joint 1 kept within +-0.7 rad and the others within 0.05 rad of the reach: the arm cannot
  // fold or turn round, and a wall from the floor to 3 m across its way parts the two ends.
  Cell c;
  const Eigen::VectorXd a = reach(-0.6), b = reach(0.6);
  for (int j = 0; j < 6; ++j) {
    JointLimits& lim = c.robot.chain.joints[j].limits;
    lim.lower = j == 0 ? -0.7 : a[j] - 0.05;
    lim.upper = j == 0 ? 0.7 : a[j] + 0.05;
  }
  addWall(c, 0.5, 3.0, 3.0);
  const CellCollision cc(c.robot, c.scenario.cell, TriangleMesh{});
  auto data = cc.makeData();
  ASSERT_FALSE(cc.inCollision(a, *data));
  ASSERT_FALSE(cc.inCollision(b, *data));
  RepairOptions o;
  o.time_limit_s = 0.2;
  JointPlanner planner(c.robot, cc, o);
  const RepairResult r = planner.plan(a, b);
  EXPECT_FALSE(r.solved);
  EXPECT_TRUE(r.planned);
  EXPECT_NE(r.failure.find("rrtconnect found no path within"), std::string::npos) << r.failure;
  EXPECT_TRUE(r.path.empty());
}

TEST(GoodPath, AStretchMarkedCollidingIsCutOutAndThePassResumesAfterIt) {
  // One pass along y at the table's middle, the tool pointing down; a plate across it.
  Cell c;
  const double x = 1.25, z = 0.80;
  addBox(c, "plate", Vec3(0.2, 0.02, 0.10), Vec3(x, 0.0, 0.81));
  ToolPath path;
  path.face_index = 3;
  path.pattern = "zigzag";
  path.frame = PathFrame::kWorld;
  for (int i = 0; i <= 40; ++i) {
    ToolPathPoint p;
    p.p_P = Vec3(x, -0.08 + 0.004 * i, z);
    p.feed_m_per_s = 0.03;
    path.points.push_back(p);
  }
  const GoodPath g = plan(c, path);
  ASSERT_TRUE(g.trajectory.ok) << g.trajectory.failure;
  ASSERT_EQ(g.points.size(), path.points.size());
  // Free, then a stretch marked 1 that names the plate, then free again: all contiguous.
  int first_hit = -1, last_hit = -1;
  for (std::size_t i = 0; i < g.points.size(); ++i) {
    const PointRecord& p = g.points[i];
    if (p.mark == PointMark::kColliding) {
      if (first_hit < 0) first_hit = int(i);
      last_hit = int(i);
      EXPECT_NE(p.reason.find("plate"), std::string::npos) << i << ": " << p.reason;
      EXPECT_FALSE(p.polished);
    }
    EXPECT_NE(p.mark, PointMark::kUnreachable) << i;
  }
  ASSERT_GT(first_hit, 0);
  ASSERT_LT(last_hit, int(g.points.size()) - 1);
  for (int i = 0; i < int(g.points.size()); ++i) {
    if (i < first_hit || i > last_hit) {
      EXPECT_EQ(g.points[i].mark, PointMark::kFree) << i;
      EXPECT_TRUE(g.points[i].polished) << i;
    } else {
      EXPECT_EQ(g.points[i].mark, PointMark::kColliding) << i;
    }
  }
  // The tip stands inside the plate at the points over it.
  EXPECT_EQ(g.points[20].mark, PointMark::kColliding);
  // At least one run before the stretch and one after it, all cut from the one planned path.
  EXPECT_GE(g.stats.runs, 2);
  ASSERT_EQ(g.runs_W.size(), std::size_t(g.stats.runs));
  EXPECT_EQ(g.run_source, std::vector<int>(g.runs_W.size(), 0));
  EXPECT_LT(g.runs_W.front().points[1].p_P.y(), g.points[first_hit].p_W.y());
  EXPECT_GT(g.runs_W.back().points[1].p_P.y(), g.points[last_hit].p_W.y());
  EXPECT_EQ(g.stats.final_colliding_configurations, 0);
  EXPECT_GT(g.stats.final_checked_configurations, 0);
  EXPECT_TRUE(g.failed_repairs.empty());
  // The trajectory starts and ends at home and polishes only the free points.
  EXPECT_EQ(g.trajectory.knots.front().q, midRange(c.robot.chain));
  EXPECT_EQ(g.trajectory.knots.back().q, midRange(c.robot.chain));
  for (const TrajectoryKnot& k : g.trajectory.knots) {
    if (k.kind != MoveKind::kPolish) continue;
    const double y = k.X_WC.translation().y();
    EXPECT_TRUE(y < g.points[first_hit].p_W.y() || y > g.points[last_hit].p_W.y()) << y;
  }
  // The marks file has a row per point.
  const std::string csv = marksCsv(g.points);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), long(g.points.size()) + 1);
  EXPECT_EQ(csv.rfind("face,pass,idx,x,y,z,mark,reason\n", 0), 0u);
}

TEST(GoodPath, AHomeInCollisionIsAFailureNamingThePair) {
  Cell c;
  const Vec3 home = tcp(c, midRange(c.robot.chain));
  addBox(c, "block", Vec3(0.3, 0.3, 0.3), home);
  ToolPath path;
  path.frame = PathFrame::kWorld;
  path.face_index = 0;
  ToolPathPoint p;
  p.p_P = Vec3(1.25, 0.0, 0.8);
  path.points = {p, p};
  path.points[1].p_P.y() += 0.004;
  const GoodPath g = plan(c, path);
  EXPECT_FALSE(g.trajectory.ok);
  EXPECT_NE(g.trajectory.failure.find("the arm's home configuration collides: "), std::string::npos)
      << g.trajectory.failure;
  EXPECT_NE(g.trajectory.failure.find("block#"), std::string::npos) << g.trajectory.failure;
}

}  // namespace
}  // namespace props
