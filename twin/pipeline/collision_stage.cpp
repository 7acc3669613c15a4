// The collision stage: the run's trajectory, configuration by configuration (the hybrid
// collides(q), the tool tip's contact with the die excluded, its holder and spindle not) and
// every joint-space move between paths with checkMotion. A collision is a result, marked in the
// stage's status and written to collisions.json; it is never an exception.

#include <chrono>
#include <map>

#include "twin/collision/cell_collision.h"
#include "twin/core/kinematics.h"
#include "twin/files/atomic_file.h"
#include "twin/pipeline/report.h"
#include "twin/pipeline/reports.h"
#include "twin/pipeline/run_context.h"
#include "twin/pipeline/stages.h"
#include "twin/pipeline/summary.h"

namespace props {

nlohmann::json CollisionReport::json() const {
  return {{"file", file},
          {"configurations", configurations},
          {"colliding_configurations", colliding_configurations},
          {"moves", moves},
          {"colliding_moves", colliding_moves}};
}

std::vector<Metric> CollisionReport::metrics() const {
  return {exactMetric("collision.colliding_configurations", colliding_configurations),
          exactMetric("collision.colliding_moves", colliding_moves),
          exactMetric("collision.configurations", configurations),
          exactMetric("collision.smallest_clearance_m", smallest_clearance_m)};
}

namespace {

// Colliding configurations listed one by one in collisions.json; beyond them, only counted
// (by pair in `pair_counts`).
constexpr std::size_t kListed = 200;

void checkKnots(const CellCollision& cell, const Trajectory& traj, CellCollisionData& data,
                CollisionReport& r, std::map<std::string, long>& by_pair, Progress* progress) {
  std::vector<CellContact> contacts;
  for (std::size_t k = 0; k < traj.knots.size(); ++k) {
    if (progress && k % 64 == 0)
      progress->update("collision", double(k) / double(traj.knots.size()));
    const TrajectoryKnot& knot = traj.knots[k];
    ++r.configurations;
    if (!cell.collides(knot.q, data, contacts)) continue;
    ++r.colliding_configurations;
    CollidingKnot c{k, knot.t_s, knot.path, knot.global_point, knot.kind, knot.q, {}};
    for (const CellContact& contact : contacts) {
      c.pairs.push_back(cell.describe(contact));
      ++by_pair[c.pairs.back()];
    }
    if (r.listed.size() < kListed) r.listed.push_back(std::move(c));
  }
}

// The smallest clearance along the trajectory's knots: the largest c (to the resolution) for
// which no knot has a pair nearer than c, by bisection on the exact within-test. Each round
// starts at the knot found last, which usually answers at once.
void smallestClearance(const CellCollision& cell, const Trajectory& traj, CellCollisionData& data,
                       CollisionReport& r) {
  const std::size_t n = traj.knots.size();
  std::size_t last = 0;
  auto firstWithin = [&](double c) -> long {
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = (last + i) % n;
      if (cell.withinClearance(traj.knots[k].q, c, data)) return static_cast<long>(k);
    }
    return -1;
  };
  double lo = 0.0, hi = kClearanceCeilingM;
  long at = firstWithin(hi);
  if (at < 0) {
    r.smallest_clearance_m = hi;
    return;
  }
  while (hi - lo > kClearanceResolutionM) {
    const double mid = 0.5 * (lo + hi);
    const long k = firstWithin(mid);
    if (k >= 0) {
      hi = mid;
      at = k;
      last = static_cast<std::size_t>(k);
    } else {
      lo = mid;
    }
  }
  r.smallest_clearance_m = lo;
  r.clearance_knot = at;
  std::vector<CellContact> near;
  cell.withinClearance(traj.knots[static_cast<std::size_t>(at)].q, hi, data, &near);
  if (!near.empty()) r.clearance_pair = cell.partPair(near.front());
}

// The joint-space moves between paths (the eased knots): the straight segment in joint space.
void checkMoves(const CellCollision& cell, const Trajectory& traj, CellCollisionData& data,
                CollisionReport& r) {
  for (std::size_t k = 1; k < traj.knots.size(); ++k) {
    if (!traj.knots[k].eased) continue;
    ++r.moves;
    const MotionResult m = cell.checkMotion(traj.knots[k - 1].q, traj.knots[k].q, data);
    if (!m.collides) continue;
    ++r.colliding_moves;
    r.colliding_move_list.push_back({k - 1, k, traj.knots[k].path, m.s});
  }
}

class CollisionStage final : public Stage {
 public:
  const char* name() const override { return "collision"; }
  std::vector<Port> needs() const override { return {Port::kTrajectory}; }
  std::vector<Port> gives() const override { return {Port::kCollisionCheck}; }
  bool usesTrajectory() const override { return true; }

  StageResult run(const RunContext& ctx) override {
    const Trajectory* traj = ctx.followable();
    if (!traj) return {StageStatus::kSkipped, "no trajectory: the arm can follow no path"};
    const auto started = std::chrono::steady_clock::now();
    const CellCollision& cell = ctx.cell->polish();
    auto data = cell.makeData();
    auto report = std::make_shared<CollisionReport>();
    CollisionReport& r = *report;
    r.method = toString(cell.options().method);
    std::map<std::string, long> by_pair;
    checkKnots(cell, *traj, *data, r, by_pair, ctx.progress);
    checkMoves(cell, *traj, *data, r);
    r.pair_counts.assign(by_pair.begin(), by_pair.end());
    for (const CellCollision::IgnoredPair& p : cell.ignoredSelfPairs()) {
      r.self_pairs_always_colliding.emplace_back(cell.describe({p.a, CellBody::kRobot, p.b}),
                                                 p.share);
    }
    if (r.colliding_configurations == 0) smallestClearance(cell, *traj, *data, r);
    r.skipped_paths = traj->skipped.size();
    r.die_solid = cell.dieIsSolid();
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    writeFileAtomically((ctx.staging / r.file).string(), collisionsJson(r).dump(2) + "\n");
    StageResult result;
    if (r.collides()) {
      result.outcome = {StageStatus::kFailed,
                        std::to_string(r.colliding_configurations) + " of " +
                            std::to_string(r.configurations) + " configurations and " +
                            std::to_string(r.colliding_moves) + " of " + std::to_string(r.moves) +
                            " moves between paths collide (see collisions.json)"};
    }
    result.report = std::move(report);
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> makeCollisionStage() {
  return std::make_unique<CollisionStage>();
}

}  // namespace props
