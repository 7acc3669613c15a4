#include "twin/app/collision_stage.h"

#include <chrono>
#include <map>

#include "twin/collision/cell_collision.h"
#include "twin/core/kinematics.h"
#include "twin/core/trajectory.h"

namespace props {
namespace {

// Colliding configurations listed one by one in collisions.json; beyond them, only counted
// (by pair in `pairs`).
constexpr int kListed = 200;

// Every knot's configuration; the colliding ones (up to kListed) with their pairs.
nlohmann::json checkKnots(const CellCollision& cell, const Trajectory& traj,
                          CellCollisionData& data, CollisionStageResult& r,
                          std::map<std::string, long>& by_pair) {
  std::vector<CellContact> contacts;
  nlohmann::json listed = nlohmann::json::array();
  for (std::size_t k = 0; k < traj.knots.size(); ++k) {
    const TrajectoryKnot& knot = traj.knots[k];
    ++r.configurations;
    if (!cell.collides(knot.q, data, contacts)) continue;
    ++r.colliding_configurations;
    nlohmann::json pairs = nlohmann::json::array();
    for (const CellContact& contact : contacts) {
      const std::string name = cell.describe(contact);
      ++by_pair[name];
      pairs.push_back(name);
    }
    if (static_cast<int>(listed.size()) < kListed) {
      listed.push_back({{"knot", k},
                        {"t_s", knot.t_s},
                        {"path", knot.path},
                        {"point", knot.global_point},
                        {"kind", toString(knot.kind)},
                        {"q", std::vector<double>(knot.q.data(), knot.q.data() + knot.q.size())},
                        {"pairs", pairs}});
    }
  }
  return listed;
}

// The joint-space moves between paths (the eased knots): the straight segment in joint space.
nlohmann::json checkMoves(const CellCollision& cell, const Trajectory& traj,
                          CellCollisionData& data, CollisionStageResult& r) {
  nlohmann::json moves = nlohmann::json::array();
  for (std::size_t k = 1; k < traj.knots.size(); ++k) {
    if (!traj.knots[k].eased) continue;
    ++r.moves;
    const MotionResult m = cell.checkMotion(traj.knots[k - 1].q, traj.knots[k].q, data);
    if (!m.collides) continue;
    ++r.colliding_moves;
    moves.push_back({{"from_knot", k - 1},
                     {"to_knot", k},
                     {"to_path", traj.knots[k].path},
                     {"first_colliding_fraction", m.s}});
  }
  return moves;
}

}  // namespace

CollisionStageResult checkRunCollisions(const Scenario& s, const RobotModel& robot,
                                        const TriangleMesh& die_mesh_D,
                                        const std::vector<ToolPath>& paths_W) {
  const auto started = std::chrono::steady_clock::now();
  CollisionStageResult r;
  // The physics stage's trajectory: its feed, the press depth of the target force, its seed.
  const Compliance& c = s.cell.tool.compliance;
  TrajectoryOptions topt;
  topt.default_feed_m_per_s = s.process.feed_rate_m_per_s;
  topt.press_depth_m = (s.process.force_target_n - c.preload_n) / c.stiffness_n_per_m;
  const Trajectory traj = buildTrajectory(robot, s.cell, paths_W, midRange(robot.chain), topt);
  if (!traj.ok) {
    r.status = "skipped";
    r.report = {{"status", r.status}, {"note", traj.failure}};
    return r;
  }

  TriangleMesh die_W = die_mesh_D;
  for (Vec3& v : die_W.vertices) v = s.cell.die.X_WD * v;
  const CellCollision cell(robot, s.cell, die_W);
  auto data = cell.makeData();
  std::map<std::string, long> by_pair;
  const nlohmann::json listed = checkKnots(cell, traj, *data, r, by_pair);
  const nlohmann::json moves = checkMoves(cell, traj, *data, r);
  r.status = r.colliding_configurations + r.colliding_moves > 0 ? "failed" : "ok";
  nlohmann::json pair_counts = nlohmann::json::object();
  for (const auto& [name, count] : by_pair) pair_counts[name] = count;
  nlohmann::json ignored = nlohmann::json::array();
  for (const CellCollision::IgnoredPair& p : cell.ignoredSelfPairs()) {
    ignored.push_back({{"pair", cell.describe({p.a, CellBody::kRobot, p.b})}, {"share", p.share}});
  }
  r.report = {{"status", r.status},
              {"method", toString(cell.options().method)},
              {"configurations_checked", r.configurations},
              {"configurations_colliding", r.colliding_configurations},
              {"colliding_configurations", listed},
              {"colliding_configurations_listed", listed.size()},
              {"pairs", pair_counts},
              {"moves_checked", r.moves},
              {"moves_colliding", r.colliding_moves},
              {"colliding_moves", moves},
              {"skipped_paths", traj.skipped.size()},
              {"die_solid", cell.dieIsSolid()},
              {"self_pairs_always_colliding", ignored},
              {"wall_s",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()}};
  return r;
}

}  // namespace props
