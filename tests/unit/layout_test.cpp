// Layout planning (planners/layout.h) on the default cell with a synthetic die: a plate 200 by
// 120 by 40 mm whose top holds two short rows of polish points (faces 0 and 1).

#include "planners/layout.h"

#include <gtest/gtest.h>

#include "tests/unit/default_cell.h"
#include "twin/core/error.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

struct LayoutCell : DefaultCell {
  DieModel die;
  std::vector<ToolPath> paths_D;
  Eigen::VectorXd home;

  LayoutCell() {
    die.bounds = Eigen::AlignedBox3d(Vec3(-0.10, -0.06, 0.0), Vec3(0.10, 0.06, 0.04));
    for (int face = 0; face < 2; ++face) {
      ToolPath path;
      path.face_index = face;
      for (int i = 0; i < 10; ++i) {
        ToolPathPoint pt;
        pt.p_P = Vec3(-0.08 + 0.016 * i, face == 0 ? -0.03 : 0.03, 0.04);
        pt.n_P = Vec3::UnitZ();
        pt.axis_P = -Vec3::UnitZ();
        pt.feed_m_per_s = 0.03;
        path.points.push_back(pt);
      }
      paths_D.push_back(path);
    }
    const KinematicChain& chain = robot.chain;
    home.resize(chain.dof());
    for (int j = 0; j < chain.dof(); ++j) {
      home[j] = 0.5 * (chain.joints[j].limits.lower + chain.joints[j].limits.upper);
    }
  }

  LayoutOptions options() const {
    LayoutOptions o;
    o.grid_m = 0.1;
    o.yaw_step_rad = M_PI / 2.0;
    o.threads = 2;
    o.refine_evaluations = 12;
    o.marking.max_tilt_rad = 0.5;
    return o;
  }

  // The table's top (its first piece), world x-y.
  Eigen::AlignedBox2d tableTop() const {
    const CellPart& table = scenario.cell.parts[0];
    const Eigen::AlignedBox3d b = table.shape_P.pieces[0].bounds();
    Eigen::AlignedBox2d out;
    for (int k = 0; k < 8; ++k) {
      out.extend(
          (table.X_WP * b.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k))).head<2>());
    }
    return out;
  }
};

TEST(Layout, APlacementOffItsTableIsRefused) {
  LayoutCell c;
  const Placement off = placementAt(c.scenario, LayoutVary::kDie, 1.25 + 0.5, 0.0, 0.0);
  const PlacementScore s = scorePlacement(c.robot, c.scenario, c.die, c.paths_D, c.home, off,
                                          LayoutVary::kDie, c.options(), false);
  EXPECT_FALSE(s.feasible);
  EXPECT_NE(s.infeasible.find("leaves working_table's top"), std::string::npos) << s.infeasible;
  EXPECT_EQ(s.free, 0);
  // On the table, the same die and points are allowed and worked.
  const Placement on = placementAt(c.scenario, LayoutVary::kDie, 1.25, 0.0, 0.3);
  const PlacementScore t = scorePlacement(c.robot, c.scenario, c.die, c.paths_D, c.home, on,
                                          LayoutVary::kDie, c.options(), true);
  EXPECT_TRUE(t.feasible) << t.infeasible;
  EXPECT_EQ(t.points, 20);
  EXPECT_EQ(t.free, 20);
  EXPECT_NEAR(on.X_WD.translation().z(), c.scenario.cell.die.X_WD.translation().z(), 1e-12);
}

TEST(Layout, TheSearchKeepsTheDieOnItsTableAndFindsAPlacementThatWorks) {
  LayoutCell c;
  // The die at the table's far corner, turned.
  c.scenario.cell.die.X_WD = placementAt(c.scenario, LayoutVary::kDie, 1.55, 0.25, 0.7).X_WD;
  const LayoutResult r = planLayout(c.robot, c.scenario, c.die, c.paths_D, c.home, c.options());
  EXPECT_EQ(r.support, "working_table");
  ASSERT_FALSE(r.grid.empty());
  const Eigen::AlignedBox2d top = c.tableTop();
  long feasible = 0;
  for (const LayoutSample& g : r.grid) {
    if (!g.score.feasible) continue;
    ++feasible;
    for (int k = 0; k < 8; ++k) {
      const Vec3 p =
          g.placement.X_WD * c.die.bounds.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
      EXPECT_TRUE(top.contains(Eigen::Vector2d(p.x(), p.y())))
          << "grid placement x " << g.placement.x << " y " << g.placement.y;
    }
  }
  EXPECT_GT(feasible, 10);
  EXPECT_TRUE(r.best.feasible);
  EXPECT_TRUE(r.best.collision);
  EXPECT_GE(r.best.score, r.given.score);
  EXPECT_GE(r.best.reachable_fraction, 0.995);
  EXPECT_TRUE(r.works) << r.verdict;
  EXPECT_GT(r.placements_evaluated, static_cast<long>(r.grid.size()));
}

TEST(Layout, ACellWhereNoPlacementWorksSaysSoAndNamesTheLimitingFace) {
  LayoutCell c;
  // The table (and the die on it) 4 m out: beyond the arm's reach wherever the die stands.
  c.scenario.cell.parts[0].X_WP.translation().x() = 4.0;
  c.scenario.cell.die.X_WD.translation().x() = 4.0;
  LayoutOptions o = c.options();
  o.grid_m = 0.2;
  const LayoutResult r = planLayout(c.robot, c.scenario, c.die, c.paths_D, c.home, o);
  EXPECT_FALSE(r.works);
  EXPECT_EQ(r.best.free, 0);
  EXPECT_NE(r.verdict.find("no placement works every planned face"), std::string::npos)
      << r.verdict;
  EXPECT_NE(r.verdict.find("the limiting face is 0"), std::string::npos) << r.verdict;
  for (const FaceShare& f : r.given.faces) {
    EXPECT_EQ(f.unreachable, f.points);
    EXPECT_FALSE(f.nearest.has_value());
  }
}

TEST(Layout, ADieThatStandsOnNoTableIsRefused) {
  LayoutCell c;
  c.scenario.cell.die.X_WD.translation().z() = 2.0;
  try {
    planLayout(c.robot, c.scenario, c.die, c.paths_D, c.home, c.options());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stands on no table"), std::string::npos) << e.what();
  }
}

TEST(Layout, TheRobotMayBeVariedOnTheFloorClearOfTheParts) {
  LayoutCell c;
  LayoutOptions o = c.options();
  o.vary = LayoutVary::kRobot;
  o.grid_m = 0.4;
  o.refine_starts = 1;
  const LayoutResult r = planLayout(c.robot, c.scenario, c.die, c.paths_D, c.home, o);
  EXPECT_TRUE(r.works) << r.verdict;
  // The die stays where the scenario has it; the robot's base is moved.
  EXPECT_TRUE(r.best_placement.X_WD.isApprox(c.scenario.cell.die.X_WD));
  // A base on the tool stand is refused.
  const Placement into = placementAt(c.scenario, LayoutVary::kRobot, 0.2, -1.0, 0.0);
  const PlacementScore s = scorePlacement(c.robot, c.scenario, c.die, c.paths_D, c.home, into,
                                          LayoutVary::kRobot, o, false);
  EXPECT_FALSE(s.feasible);
  EXPECT_NE(s.infeasible.find("the robot's base runs into"), std::string::npos) << s.infeasible;
}

}  // namespace
}  // namespace props
