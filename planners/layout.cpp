#include "planners/layout.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include <Eigen/Eigenvalues>

#include "twin/collision/cell_collision.h"
#include "twin/core/error.h"
#include "twin/core/kinematics.h"
#include "twin/core/mesh.h"
#include "twin/toolpath/plan.h"
#include "twin/toolpath/tool_path_options.h"

namespace props {

template <>
const std::vector<std::pair<LayoutVary, const char*>>& enumNames<LayoutVary>() {
  static const std::vector<std::pair<LayoutVary, const char*>> names = {
      {LayoutVary::kDie, "die"}, {LayoutVary::kRobot, "robot"}, {LayoutVary::kBoth, "both"}};
  return names;
}

const char* toString(LayoutVary vary) {
  return enumName(vary);
}

namespace {

// The bonus of the tie-breakers (margin, dexterity, speed) over the reachable fraction.
constexpr double kBonus = 0.01;
// A grid larger than this is refused (about an hour and a half of marking on two cores).
constexpr double kMaxGridPlacements = 2e6;

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double yawOf(const Mat3& R) {
  return std::atan2(R(1, 0), R(0, 0));
}

// The die's table: the table piece whose top the die stands on at the scenario's pose (its box's
// bottom within kStandsOn of the top, its centre over it).
constexpr double kStandsOn = 0.01;
struct Support {
  bool found = false;
  int part = -1, piece = -1;
  Eigen::AlignedBox2d top;
};

Support findSupport(const Scenario& s, const DieModel& die) {
  const Eigen::AlignedBox3d die_W = placedBox(die.bounds, s.cell.die.X_WD);
  const Eigen::Vector2d c = die_W.center().head<2>();
  Support best;
  double best_z = -1e9;
  for (std::size_t p = 0; p < s.cell.parts.size(); ++p) {
    const CellPart& part = s.cell.parts[p];
    if (part.kind != PartKind::kTable) continue;
    for (std::size_t k = 0; k < part.shape_P.pieces.size(); ++k) {
      const Eigen::AlignedBox3d b = placedBox(part.shape_P.pieces[k].bounds(), part.X_WP);
      const double top = b.max().z();
      if (c.x() < b.min().x() || c.x() > b.max().x() || c.y() < b.min().y() ||
          c.y() > b.max().y() || std::abs(top - die_W.min().z()) > kStandsOn || top <= best_z) {
        continue;
      }
      best = {true, static_cast<int>(p), static_cast<int>(k),
              Eigen::AlignedBox2d(b.min().head<2>(), b.max().head<2>())};
      best_z = top;
    }
  }
  return best;
}

bool overlaps(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b, double shrink) {
  return (a.min().array() + shrink < b.max().array()).all() &&
         (b.min().array() + shrink < a.max().array()).all();
}

// Why the placement is not allowed (empty: it is): the die off its table or into a part, the
// robot's base into a part or the die.
std::string placementProblem(const RobotModel& robot, const Scenario& s, const DieModel& die,
                             const Support& support, const Placement& p, LayoutVary body) {
  constexpr double kTouch = 1e-3;  // boxes may touch (the die stands on its table)
  const Eigen::AlignedBox3d die_W = placedBox(die.bounds, p.X_WD);
  std::ostringstream why;
  if (body != LayoutVary::kRobot && support.found) {
    const Eigen::AlignedBox2d& t = support.top;
    const double out = std::max({t.min().x() - die_W.min().x(), t.min().y() - die_W.min().y(),
                                 die_W.max().x() - t.max().x(), die_W.max().y() - t.max().y()});
    if (out > 1e-9) {
      why << "the die's box leaves " << s.cell.parts[support.part].name << "'s top by " << 1e3 * out
          << " mm";
      return why.str();
    }
  }
  for (std::size_t q = 0; q < s.cell.parts.size(); ++q) {
    const CellPart& part = s.cell.parts[q];
    for (std::size_t k = 0; k < part.shape_P.pieces.size(); ++k) {
      if (static_cast<int>(q) == support.part && static_cast<int>(k) == support.piece) continue;
      const Eigen::AlignedBox3d b = placedBox(part.shape_P.pieces[k].bounds(), part.X_WP);
      if (body != LayoutVary::kRobot && overlaps(die_W, b, kTouch)) {
        return "the die runs into " + part.name;
      }
    }
  }
  if (body != LayoutVary::kDie) {
    for (const RobotLink& link : robot.links) {
      if (link.moved_by >= 0) continue;
      for (const ConvexPolyhedron& piece : link.collision_L.pieces) {
        const Eigen::AlignedBox3d b = placedBox(piece.bounds(), p.X_WB * link.X_BL0);
        if (overlaps(b, die_W, kTouch)) return "the robot's base runs into the die";
        for (const CellPart& part : s.cell.parts) {
          for (const ConvexPolyhedron& pp : part.shape_P.pieces) {
            if (overlaps(b, placedBox(pp.bounds(), part.X_WP), kTouch)) {
              return "the robot's base runs into " + part.name;
            }
          }
        }
      }
    }
  }
  return {};
}

// The paths at the placement, in the world: the tool axes set by the cone the placement gives
// (setToolAxes), every `stride`-th polish point of each path kept.
std::vector<ToolPath> placedPaths(const Scenario& s, const DieModel& die,
                                  const std::vector<ToolPath>& paths_D, const Placement& p,
                                  int stride) {
  Scenario placed = s;
  placed.cell.die.X_WD = p.X_WD;
  placed.cell.robot.X_WB = p.X_WB;
  const ToolPathOptions o = toolPathOptions(placed, die);
  std::vector<ToolPath> out = paths_D;
  for (ToolPath& path : out) {
    if (stride > 1) {
      std::vector<ToolPathPoint> kept;
      int k = 0;
      for (const ToolPathPoint& pt : path.points) {
        if (pt.kind == MoveKind::kPolish && k++ % stride != 0) continue;
        kept.push_back(pt);
      }
      path.points = std::move(kept);
    }
    setToolAxes(path, o);
  }
  return toolPathsInWorld(std::move(out), p.X_WD);
}

// An upper bound of the arm's reach from its first joint axis: the joints' distances along the
// chain and the tool centre point's from the last.
double chainReach(const KinematicChain& chain, const Tool& tool) {
  double r = 0.0;
  for (int j = 1; j < chain.dof(); ++j) r += (chain.joints[j].b_B - chain.joints[j - 1].b_B).norm();
  const Vec3 tcp = (chain.X_BT0 * tool.X_FT * tool.X_TC).translation();
  return r + (tcp - chain.joints[chain.dof() - 1].b_B).norm();
}

// The least joint margin at q, as a share of each bounded joint's half range (1: mid-range).
double jointMargin(const KinematicChain& chain, const Eigen::VectorXd& q) {
  double least = 1.0;
  for (int j = 0; j < chain.dof(); ++j) {
    const JointLimits& lim = chain.joints[j].limits;
    if (!lim.bounded || !(lim.upper > lim.lower)) continue;
    const double half = 0.5 * (lim.upper - lim.lower);
    least = std::min(least, std::min(q[j] - lim.lower, lim.upper - q[j]) / half);
  }
  return least;
}

// The dexterity at q (the eigenvalues of J J^T, 6 x 6, the linear rows over the reach); J is
// the caller's workspace.
double dexterityAt(const KinematicChain& chain, const Eigen::VectorXd& q, double reach,
                   Eigen::Matrix<double, 6, Eigen::Dynamic>& J) {
  jacobian(chain, q, J);
  J.topRows<3>() /= std::max(reach, 1e-3);
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(JJt, Eigen::EigenvaluesOnly);
  const auto& ev = eig.eigenvalues();  // ascending
  return ev(5) > 0.0 ? std::sqrt(std::max(0.0, ev(0)) / ev(5)) : 0.0;
}

// A polishing step between two free points of a path: the feed's time, and the step's (the
// longer of that and the slowest joint's).
struct PolishStep {
  double feed_s = 0.0, step_s = 0.0;
};

PolishStep polishStep(const KinematicChain& chain, const TrajectoryOptions& topt,
                      const ToolPathPoint& pt, const PointRecord& prev, const PointRecord& r) {
  const double feed = pt.feed_m_per_s > 0.0 ? pt.feed_m_per_s : topt.default_feed_m_per_s;
  const double t_feed = (r.p_W - prev.p_W).norm() / feed;
  double t = t_feed;
  for (int j = 0; j < chain.dof(); ++j) {
    const double v = chain.joints[j].limits.velocity * topt.joint_speed_fraction;
    if (v > 0.0) t = std::max(t, std::abs(r.q[j] - prev.q[j]) / v);
  }
  return {t_feed, t};
}

// Counts a point that is not free on its face and in the score; false when it is free.
bool countNotFree(const PointRecord& r, FaceShare& f, PlacementScore& s) {
  if (r.mark == PointMark::kColliding) {
    ++f.colliding;
    ++s.colliding;
    return true;
  }
  if (r.mark == PointMark::kUnreachable) {
    ++f.unreachable;
    ++s.unreachable;
    if (r.ik_status == IkStatus::kJointLimits) {
      ++f.joint_limits;
      ++s.joint_limits;
    }
    return true;
  }
  return false;
}

// The sums over the free points that the tie-breakers are made of.
struct FreeSums {
  double margin = 0.0, dexterity = 0.0, polish_time = 0.0, cycle = 0.0;
  long dexterity_n = 0;
};

// The score's shares and tie-breakers from the counts and the sums.
void finishScore(const FreeSums& sums, PlacementScore& s) {
  s.reachable_fraction =
      s.points ? static_cast<double>(s.free) / static_cast<double>(s.points) : 0.0;
  s.margin = s.free ? sums.margin / static_cast<double>(s.free) : 0.0;
  s.dexterity = sums.dexterity_n ? sums.dexterity / static_cast<double>(sums.dexterity_n) : 0.0;
  s.cycle_time_s = sums.cycle;
  s.speed = sums.cycle > 0.0 ? sums.polish_time / sums.cycle : 0.0;
  s.score = s.reachable_fraction + kBonus * (s.margin + s.dexterity + s.speed) / 3.0;
}

// The score of marked points: counts, per face, and the tie-breakers over the free points.
void summarize(const RobotModel& robot, const std::vector<ToolPath>& paths_W,
               const PolishMarks& marks, const LayoutOptions& options, double reach,
               PlacementScore& s) {
  const KinematicChain& chain = robot.chain;
  const TrajectoryOptions& topt = options.marking.trajectory;
  s.points = static_cast<long>(marks.points.size());
  s.marked = static_cast<long>(marks.marked);
  s.complete = marks.marked == marks.points.size();
  std::map<int, FaceShare> faces;
  FreeSums sums;
  const long dex_stride = std::max<long>(1, static_cast<long>(marks.points.size()) / 200);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, chain.dof());
  const PointRecord* prev = nullptr;
  for (std::size_t i = 0; i < marks.points.size(); ++i) {
    const PointRecord& r = marks.points[i];
    FaceShare& f = faces[r.face];
    f.face = r.face;
    ++f.points;
    if (i >= marks.marked) continue;
    if (r.mark != PointMark::kFree && f.why.empty()) f.why = r.reason;
    if (countNotFree(r, f, s)) {
      prev = nullptr;
      continue;
    }
    ++f.free;
    ++s.free;
    sums.margin += std::max(0.0, jointMargin(chain, r.q));
    // Dexterity on every dex_stride-th free point (the eigenvalues of J J^T, 6 x 6).
    if (s.free % dex_stride == 1 || dex_stride == 1) {
      sums.dexterity += dexterityAt(chain, r.q, reach, J);
      ++sums.dexterity_n;
    }
    // The step from the free point before: polishing along the path at the longer of the feed
    // time and the slowest joint's, or a joint-space move from rest to rest.
    if (prev && prev->path == r.path) {
      const PolishStep step = polishStep(chain, topt, paths_W[r.path].points[r.point], *prev, r);
      sums.polish_time += step.feed_s;
      sums.cycle += step.step_s;
    } else if (prev) {
      sums.cycle += easedMoveTime(chain, topt, r.q - prev->q);
    }
    prev = &r;
  }
  for (auto& [face, share] : faces) s.faces.push_back(share);
  finishScore(sums, s);
}

// Everything one evaluation needs, shared by the threads (constant).
struct Evaluator {
  const RobotModel& robot;
  const Scenario& scenario;
  const DieModel& die;
  const std::vector<ToolPath>& paths_D;
  const Eigen::VectorXd& home;
  const LayoutOptions& options;
  Support support;
  double reach = 1.0;
  GoodPathOptions survey_marking;  // the grid's (LayoutOptions::grid_*)
  std::atomic<long> evaluations{0};

  Evaluator(const RobotModel& r, const Scenario& s, const DieModel& d,
            const std::vector<ToolPath>& p, const Eigen::VectorXd& h, const LayoutOptions& o)
      : robot(r), scenario(s), die(d), paths_D(p), home(h), options(o) {
    support = findSupport(s, d);
    reach = chainReach(r.chain, s.cell.tool);
    survey_marking = o.marking;
    survey_marking.tilt_rings = std::min(o.marking.tilt_rings, o.grid_tilt_rings);
    survey_marking.trajectory.ik.max_branches = o.grid_ik_branches;
  }
  // The collision models of the last placements checked (building one, mostly the die's solid,
  // takes longer than marking every point of a placement the arm reaches), shared by threads.
  struct KeptModel {
    Iso3 X_WD, X_WB;
    std::shared_ptr<const CellCollision> model;
  };
  static constexpr std::size_t kModelsKept = 12;
  std::mutex models_mutex;
  std::vector<KeptModel> models;

  std::shared_ptr<const CellCollision> modelAt(const Placement& p) {
    {
      std::lock_guard<std::mutex> lock(models_mutex);
      for (const KeptModel& k : models) {
        if (k.X_WD.isApprox(p.X_WD, 1e-12) && k.X_WB.isApprox(p.X_WB, 1e-12)) return k.model;
      }
    }
    Workcell cell = scenario.cell;
    cell.die.X_WD = p.X_WD;
    cell.robot.X_WB = p.X_WB;
    auto m = std::make_shared<const CellCollision>(robot, cell, transformedMesh(die.mesh, p.X_WD));
    std::lock_guard<std::mutex> lock(models_mutex);
    if (models.size() >= kModelsKept) models.erase(models.begin());
    models.push_back({p.X_WD, p.X_WB, m});
    return m;
  }

  // The placement scored: `stride` as in placedPaths, `faces` (non-empty) the paths of those
  // faces only, given up once it cannot beat `beat` (< kBonus: never) or once the share free
  // falls below `at_least` (0: never).
  PlacementScore score(const Placement& p, LayoutVary body, int stride, bool collision,
                       double beat = -1.0, const std::vector<int>& only_faces = {},
                       double at_least = 0.0, bool survey = false) {
    const auto t0 = Clock::now();
    ++evaluations;
    PlacementScore s;
    s.collision = collision;
    s.infeasible = placementProblem(robot, scenario, die, support, p, body);
    if (!s.infeasible.empty()) {
      s.feasible = false;
      s.eval_ms = msSince(t0);
      return s;
    }
    std::vector<ToolPath> paths_W = placedPaths(scenario, die, paths_D, p, stride);
    if (!only_faces.empty()) {
      std::vector<ToolPath> kept;
      for (ToolPath& path : paths_W) {
        if (std::find(only_faces.begin(), only_faces.end(), path.face_index) != only_faces.end())
          kept.push_back(std::move(path));
      }
      paths_W = std::move(kept);
    }
    long total = 0;
    for (const ToolPath& path : paths_W) {
      for (const ToolPathPoint& pt : path.points) total += pt.kind == MoveKind::kPolish;
    }
    // More points not free than this and the score stays below `beat` whatever the rest are.
    long max_not_free =
        beat < kBonus
            ? -1
            : static_cast<long>(std::floor(static_cast<double>(total) * (1.0 + kBonus - beat)));
    if (at_least > 0.0) {
      const long cap = static_cast<long>(std::floor(static_cast<double>(total) * (1.0 - at_least)));
      max_not_free = max_not_free < 0 ? cap : std::min(max_not_free, cap);
    }
    Workcell cell = scenario.cell;
    cell.die.X_WD = p.X_WD;
    cell.robot.X_WB = p.X_WB;
    std::shared_ptr<const CellCollision> model;
    if (collision) {
      const auto m0 = Clock::now();
      model = modelAt(p);
      s.model_ms = msSince(m0);
    }
    const PolishMarks marks =
        markPolishPoints(robot, cell, model.get(), paths_W, home,
                         survey ? survey_marking : options.marking, max_not_free);
    summarize(robot, paths_W, marks, options, reach, s);
    s.eval_ms = msSince(t0);
    return s;
  }
};

// f(i) for i in [0, n) on `threads` threads; the first exception is rethrown after all end.
template <class F>
void parallelFor(std::size_t n, int threads, F&& f) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex m;
  auto work = [&] {
    for (std::size_t i; (i = next++) < n;) {
      try {
        f(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(m);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// The distance between two placements for "nearest": position, and yaw at 0.1 m a radian.
double placementDistance(const Placement& a, const Placement& b) {
  const double dyaw = std::remainder(a.yaw - b.yaw, 2.0 * M_PI);
  return std::hypot(a.x - b.x, a.y - b.y) + 0.1 * std::abs(dyaw);
}

// Minimises -score over (x, y, yaw) scaled by (grid, grid, yaw step) from `start` (Nelder-Mead,
// at most `evaluations` scores); returns the best placement and its score.
LayoutSample refine(Evaluator& ev, LayoutVary body, const LayoutSample& start, int evaluations) {
  const LayoutOptions& o = ev.options;
  const Eigen::Vector3d scale(o.grid_m, o.grid_m, o.yaw_step_rad);
  auto at = [&](const Eigen::Vector3d& u) {
    const Eigen::Vector3d v = u.cwiseProduct(scale);
    return placementAt(ev.scenario, body, v.x(), v.y(), v.z());
  };
  struct Vertex {
    Eigen::Vector3d u;
    LayoutSample s;
    double f() const { return s.score.feasible ? -s.score.score : 10.0; }
  };
  int used = 0;
  std::vector<Vertex> v;
  // A trial that cannot beat the worst vertex is given up early: it is treated as worse than
  // the worst, which is what the method compares it with.
  auto eval = [&](const Eigen::Vector3d& u) {
    ++used;
    const Placement p = at(u);
    const double beat = v.size() == 4 ? v.back().s.score.score : -1.0;
    Vertex out{u, {p, ev.score(p, body, 1, false, beat)}};
    if (!out.s.score.complete) out.s.score.feasible = false;  // worse than the worst
    return out;
  };
  const Eigen::Vector3d u0(start.placement.x / scale.x(), start.placement.y / scale.y(),
                           start.placement.yaw / scale.z());
  v.push_back(eval(u0));
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d u = u0;
    u[k] += 0.5;
    v.push_back(eval(u));
  }
  auto order = [&] {
    std::sort(v.begin(), v.end(), [](const Vertex& a, const Vertex& b) { return a.f() < b.f(); });
  };
  order();
  while (used + 2 <= evaluations &&
         (v.back().f() - v.front().f() > 1e-6 || (v.back().u - v.front().u).norm() > 0.05)) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) c += v[k].u / 3.0;
    const Vertex r = eval(c + (c - v[3].u));
    if (r.f() < v[0].f()) {
      const Vertex e = eval(c + 2.0 * (c - v[3].u));
      v[3] = e.f() < r.f() ? e : r;
    } else if (r.f() < v[2].f()) {
      v[3] = r;
    } else {
      const Vertex k = eval(c + 0.5 * (v[3].u - c));
      if (k.f() < v[3].f()) {
        v[3] = k;
      } else {
        for (int i = 1; i < 4 && used < evaluations; ++i)
          v[i] = eval(v[0].u + 0.5 * (v[i].u - v[0].u));
      }
    }
    order();
  }
  return v.front().s;
}

// The search over one body's placement, from `from` (the other body where it stands there).
struct BodySearch {
  std::vector<LayoutSample> grid;
  LayoutSample best, given;  // both marked with the collision model (LayoutOptions::collision)
  Eigen::AlignedBox2d region;
  double grid_ms = 0.0;  // sum over the grid's placements
  double grid_wall_s = 0.0;
};

// The region the body's placements are drawn from: the die's table for the die, the square
// of the arm's reach around the die's centre for the robot.
Eigen::AlignedBox2d searchRegion(const Evaluator& ev, LayoutVary body,
                                 const Scenario& at_scenario) {
  if (body == LayoutVary::kDie) return ev.support.top;
  const Eigen::Vector2d c = at_scenario.cell.die.X_WD.translation().head<2>();
  const Eigen::Vector2d r(ev.reach, ev.reach);
  return Eigen::AlignedBox2d(c - r, c + r);
}

// The stride of the grid's subsample, so that it marks about LayoutOptions::coarse_points.
int gridStride(const std::vector<ToolPath>& paths_D, const LayoutOptions& o) {
  // An even subsample of the points for the grid.
  long total = 0;
  for (const ToolPath& path : paths_D) {
    for (const ToolPathPoint& pt : path.points) total += pt.kind == MoveKind::kPolish;
  }
  return o.coarse_points > 0 ? std::max<int>(1, static_cast<int>(total / o.coarse_points)) : 1;
}

// The grid's allowed placements, the given one first and then nearest it first: good
// placements early give up the bad ones sooner. Throws when the grid would be too large.
std::vector<Placement> gridCandidates(const Evaluator& ev, LayoutVary body,
                                      const Scenario& at_scenario, const LayoutOptions& o,
                                      const Eigen::AlignedBox2d& region, const Placement& given) {
  // The placements: positions every grid_m across the region (centred), yaws every step.
  std::vector<Placement> cand;
  const Eigen::Vector2d size = region.sizes();
  const int nx = std::max(1, static_cast<int>(std::floor(size.x() / o.grid_m)) + 1);
  const int ny = std::max(1, static_cast<int>(std::floor(size.y() / o.grid_m)) + 1);
  const Eigen::Vector2d first = region.center() - 0.5 * o.grid_m * Eigen::Vector2d(nx - 1, ny - 1);
  const int nyaw = std::max(1, static_cast<int>(std::lround(2.0 * M_PI / o.yaw_step_rad)));
  const double placements = static_cast<double>(nx) * ny * nyaw;
  if (placements > kMaxGridPlacements) {
    std::ostringstream e;
    e << "layout: the grid would hold " << placements << " placements (" << nx << " x " << ny
      << " positions " << 1e3 * o.grid_m << " mm apart, " << nyaw << " yaws), more than "
      << kMaxGridPlacements << ": use a larger --grid-mm or --yaw-step-deg";
    throw InputError(e.str());
  }
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      const double x = first.x() + ix * o.grid_m, y = first.y() + iy * o.grid_m;
      if (body != LayoutVary::kDie &&
          std::hypot(x - region.center().x(), y - region.center().y()) > ev.reach) {
        continue;  // beyond the arm's reach of the die's centre
      }
      for (int k = 0; k < nyaw; ++k) {
        const Placement p = placementAt(at_scenario, body, x, y, given.yaw + k * o.yaw_step_rad);
        if (placementProblem(ev.robot, ev.scenario, ev.die, ev.support, p, body).empty()) {
          cand.push_back(p);
        }
      }
    }
  }
  // The given placement first (it sets the bar), then nearest it first: good placements early
  // give up the bad ones sooner.
  std::sort(cand.begin(), cand.end(), [&](const Placement& a, const Placement& b) {
    return placementDistance(a, given) < placementDistance(b, given);
  });
  cand.insert(cand.begin(), given);
  return cand;
}

// The grid's placements scored on the subsample, on `threads` threads, each given up once it
// cannot beat the best complete one so far; sets the search's grid and its times.
void scoreGrid(Evaluator& ev, LayoutVary body, const std::vector<Placement>& cand, int stride,
               int threads, BodySearch& out) {
  out.grid.resize(cand.size());
  const auto grid_t0 = Clock::now();
  std::mutex m;
  double best = -1.0;
  parallelFor(cand.size(), threads, [&](std::size_t i) {
    double beat;
    {
      std::lock_guard<std::mutex> lock(m);
      beat = best;
    }
    PlacementScore s = ev.score(cand[i], body, stride, false, beat, {}, 0.0, true);
    std::lock_guard<std::mutex> lock(m);
    if (s.feasible && s.complete) best = std::max(best, s.score);
    out.grid[i] = {cand[i], std::move(s)};
  });
  out.grid_wall_s = msSince(grid_t0) / 1e3;
  for (const LayoutSample& g : out.grid) out.grid_ms += g.score.eval_ms;
}

// The grid's feasible, complete placements, best first (ties in grid order).
std::vector<const LayoutSample*> rankedGrid(const std::vector<LayoutSample>& grid) {
  std::vector<const LayoutSample*> ranked;
  for (const LayoutSample& g : grid) {
    if (g.score.feasible && g.score.complete) ranked.push_back(&g);
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const LayoutSample* a, const LayoutSample* b) {
    return a->score.score > b->score.score;
  });
  return ranked;
}

// The starts of the refinement: the best ranked placements, a grid step and a half apart.
std::vector<LayoutSample> refineStarts(const std::vector<const LayoutSample*>& ranked,
                                       const LayoutOptions& o) {
  std::vector<LayoutSample> starts;
  for (const LayoutSample* g : ranked) {
    if (static_cast<int>(starts.size()) >= o.refine_starts) break;
    bool near = false;
    for (const LayoutSample& s : starts)
      near |= placementDistance(s.placement, g->placement) < 1.5 * o.grid_m;
    if (!near) starts.push_back(*g);
  }
  return starts;
}

// The placements scored last, with the collision model: the refined ones, the next best of the
// grid, and the given placement last.
std::vector<Placement> finalPlacements(const std::vector<LayoutSample>& refined,
                                       const std::vector<const LayoutSample*>& ranked,
                                       const Placement& given, const LayoutOptions& o) {
  std::vector<Placement> finals;
  for (const LayoutSample& r : refined) finals.push_back(r.placement);
  for (const LayoutSample* g : ranked) {
    if (static_cast<int>(finals.size()) >= o.refine_starts + o.final_candidates) break;
    finals.push_back(g->placement);
  }
  finals.push_back(given);
  return finals;
}

BodySearch searchBody(Evaluator& ev, LayoutVary body, const Scenario& at_scenario,
                      const LayoutOptions& o, int threads) {
  BodySearch out;
  const Placement given = givenPlacement(at_scenario, body);
  out.region = searchRegion(ev, body, at_scenario);
  const int stride = gridStride(ev.paths_D, o);
  const std::vector<Placement> cand = gridCandidates(ev, body, at_scenario, o, out.region, given);
  scoreGrid(ev, body, cand, stride, threads, out);
  // The best grid placements, a grid step apart, refined on every point.
  const std::vector<const LayoutSample*> ranked = rankedGrid(out.grid);
  const std::vector<LayoutSample> starts = refineStarts(ranked, o);
  std::vector<LayoutSample> refined(starts.size());
  parallelFor(starts.size(), threads, [&](std::size_t i) {
    refined[i] = refine(ev, body, starts[i], o.refine_evaluations);
  });
  // The refined ones and the given placement with the collision model, the best kept.
  const std::vector<Placement> finals = finalPlacements(refined, ranked, given, o);
  std::vector<LayoutSample> scored(finals.size());
  parallelFor(finals.size(), threads, [&](std::size_t i) {
    scored[i] = {finals[i], ev.score(finals[i], body, 1, o.collision)};
  });
  out.given = scored.back();
  out.best = scored.back();  // the given placement, unless another beats it
  for (const LayoutSample& s : scored) {
    if (s.score.feasible && s.score.score > out.best.score.score + 1e-12) out.best = s;
  }
  if (!out.best.score.feasible) out.best = scored.front();
  return out;
}

// The nearest placement of the grid where each failing face of `s` is worked.
void nearestForFailingFaces(Evaluator& ev, LayoutVary body, const Placement& from,
                            PlacementScore& s, const std::vector<LayoutSample>& grid, int threads) {
  const LayoutOptions& o = ev.options;
  std::vector<FaceShare*> failing;
  for (FaceShare& f : s.faces) {
    if (f.share() < o.face_ok_share) failing.push_back(&f);
  }
  std::vector<const Placement*> order;
  for (const LayoutSample& g : grid) {
    // Not the placement itself: marked on its own, a face may be free there from another start
    // of the arm (the marks follow the arm from the face before), which names no move.
    if (g.score.feasible && placementDistance(g.placement, from) > 1e-9) {
      order.push_back(&g.placement);
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](const Placement* a, const Placement* b) {
    return placementDistance(*a, from) < placementDistance(*b, from);
  });
  // Thinned: neighbours of the grid a few steps apart, so that the few tried cover more ground
  // (and every face tries the same ones: their collision models are shared).
  std::vector<const Placement*> spread;
  for (const Placement* p : order) {
    bool near = false;
    for (const Placement* k : spread) {
      near = std::hypot(p->x - k->x, p->y - k->y) < o.nearest_spread_steps * o.grid_m - 1e-9 &&
             std::abs(std::remainder(p->yaw - k->yaw, 2.0 * M_PI)) < 2.0 * o.yaw_step_rad - 1e-9;
      if (near) break;
    }
    if (!near) spread.push_back(p);
  }
  order = std::move(spread);
  parallelFor(failing.size(), threads, [&](std::size_t i) {
    FaceShare& f = *failing[i];
    int tried = 0, checked = 0;
    for (const Placement* p : order) {
      if (tried++ >= o.nearest_evaluations) break;
      // Reach first; where the face is reached, with the collision model (when one is used).
      const PlacementScore reach = ev.score(*p, body, 1, false, -1.0, {f.face}, o.face_ok_share);
      if (reach.points == 0 || reach.reachable_fraction < o.face_ok_share) continue;
      if (o.collision) {
        if (checked++ >= o.nearest_collision_checks) break;
        const PlacementScore free = ev.score(*p, body, 1, true, -1.0, {f.face}, o.face_ok_share);
        if (free.reachable_fraction < o.face_ok_share) continue;
      }
      f.nearest = *p;
      break;
    }
  });
}

// The name of the die's table; an InputError when the die stands on none (so it cannot be
// varied).
std::string supportName(const Evaluator& ev, const Scenario& scenario) {
  if (!ev.support.found) {
    throw InputError(scenario.file + ": die.pose: the die stands on no table (no part of kind " +
                     "table has its top under the die's box), so there is no table to place " +
                     "it on; move it onto one, or vary the robot (--vary robot)");
  }
  return scenario.cell.parts[ev.support.part].name;
}

// The searches of --vary both after the die's: the robot, with the die at X_WD (where it was
// found best), then the die again, with the robot where that search found it best.
struct RobotThenDie {
  BodySearch robot, die;
};

RobotThenDie searchRobotThenDie(Evaluator& ev, const Scenario& scenario, const Iso3& X_WD,
                                const LayoutOptions& options, int threads) {
  RobotThenDie out;
  Scenario moved = scenario;
  moved.cell.die.X_WD = X_WD;
  out.robot = searchBody(ev, LayoutVary::kRobot, moved, options, threads);
  moved.cell.robot.X_WB = out.robot.best.placement.X_WB;
  out.die = searchBody(ev, LayoutVary::kDie, moved, options, threads);
  return out;
}

// What a person reads of the result: whether the best placement works every planned face, or
// the face that limits it.
struct Verdict {
  bool works = false;
  std::string text;
};

Verdict verdictOf(const LayoutResult& out, const LayoutOptions& options) {
  Verdict verdict;
  // The verdict: works, or the face that limits the best placement.
  const FaceShare* limiting = nullptr;
  for (const FaceShare& f : out.best.faces) {
    if (!limiting || f.share() < limiting->share()) limiting = &f;
  }
  verdict.works = out.best.feasible && limiting && limiting->share() >= options.face_ok_share;
  std::ostringstream v;
  v.precision(4);
  bool given_works = out.given.feasible && !out.given.faces.empty();
  for (const FaceShare& f : out.given.faces) given_works &= f.share() >= options.face_ok_share;
  if (verdict.works) {
    v << "the best placement reaches " << 100.0 * out.best.reachable_fraction
      << " % of the polish points and works every planned face";
    if (given_works) {
      v << " (so does the given one, at " << 100.0 * out.given.reachable_fraction
        << " %: the best has the larger joint margin, dexterity and speed)";
    }
  } else if (!limiting) {
    v << "no placement was evaluated";
  } else {
    v << "no placement works every planned face: the best reaches "
      << 100.0 * out.best.reachable_fraction << " % of the polish points; the limiting face is "
      << limiting->face << " (" << limiting->free << " of " << limiting->points << " points free, "
      << limiting->unreachable << " unreachable, " << limiting->colliding << " colliding)";
  }
  verdict.text = v.str();
  return verdict;
}

// The options with the layout's IK limits in the marking's IK options.
LayoutOptions withLayoutIk(LayoutOptions o) {
  IkOptions& ik = o.marking.trajectory.ik;
  ik.max_restarts = std::min(ik.max_restarts, o.ik_max_restarts);
  ik.max_newton_iterations = std::min(ik.max_newton_iterations, o.ik_max_newton_iterations);
  ik.sweep_fallback = false;
  o.marking.tilt_rings = std::min(o.marking.tilt_rings, o.tilt_rings);
  o.marking.azimuths = std::min(o.marking.azimuths, o.azimuths);
  return o;
}

}  // namespace

Eigen::AlignedBox3d placedBox(const Eigen::AlignedBox3d& b_L, const Iso3& X_WL) {
  Eigen::AlignedBox3d out;
  for (int k = 0; k < 8; ++k) {
    out.extend(X_WL * b_L.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
  }
  return out;
}

Placement placementAt(const Scenario& scenario, LayoutVary body, double x, double y, double yaw) {
  Placement p;
  p.x = x;
  p.y = y;
  p.yaw = yaw;
  p.X_WD = scenario.cell.die.X_WD;
  p.X_WB = scenario.cell.robot.X_WB;
  Iso3& X = body == LayoutVary::kDie ? p.X_WD : p.X_WB;
  const double turn = yaw - yawOf(X.linear());
  X.linear() = Eigen::AngleAxisd(turn, Vec3::UnitZ()).toRotationMatrix() * X.linear();
  X.translation().x() = x;
  X.translation().y() = y;
  return p;
}

Placement givenPlacement(const Scenario& scenario, LayoutVary body) {
  const Iso3& X = body == LayoutVary::kDie ? scenario.cell.die.X_WD : scenario.cell.robot.X_WB;
  return placementAt(scenario, body, X.translation().x(), X.translation().y(), yawOf(X.linear()));
}

PlacementScore scorePlacement(const RobotModel& robot, const Scenario& scenario,
                              const DieModel& die, const std::vector<ToolPath>& paths_D,
                              const Eigen::VectorXd& home, const Placement& placement,
                              LayoutVary body, const LayoutOptions& options, bool collision) {
  const LayoutOptions o = withLayoutIk(options);
  Evaluator ev(robot, scenario, die, paths_D, home, o);
  return ev.score(placement, body, 1, collision);
}

LayoutResult planLayout(const RobotModel& robot, const Scenario& scenario, const DieModel& die,
                        const std::vector<ToolPath>& paths_D, const Eigen::VectorXd& home,
                        const LayoutOptions& layout_options) {
  const auto t0 = Clock::now();
  const LayoutOptions options = withLayoutIk(layout_options);
  LayoutResult out;
  out.vary = options.vary;
  out.threads = options.threads > 0
                    ? options.threads
                    : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (!(options.grid_m > 0.0) || !(options.yaw_step_rad > 0.0)) {
    throw InputError("layout: the grid and the yaw step must be positive");
  }
  Evaluator ev(robot, scenario, die, paths_D, home, options);
  if (options.vary != LayoutVary::kRobot) out.support = supportName(ev, scenario);
  const LayoutVary first =
      options.vary == LayoutVary::kRobot ? LayoutVary::kRobot : LayoutVary::kDie;
  out.given_placement = givenPlacement(scenario, first);
  BodySearch search = searchBody(ev, first, scenario, options, out.threads);
  out.region = search.region;
  out.grid = search.grid;
  double grid_ms = search.grid_ms;
  out.grid_s = search.grid_wall_s;
  std::size_t grid_n = search.grid.size();
  out.given = search.given.score;
  out.best_placement = search.best.placement;
  out.best = search.best.score;
  if (options.vary == LayoutVary::kBoth) {
    // Then the robot, with the die where it was found best, and the die again.
    const RobotThenDie both =
        searchRobotThenDie(ev, scenario, out.best_placement.X_WD, options, out.threads);
    grid_ms += both.robot.grid_ms;
    out.grid_s += both.robot.grid_wall_s;
    grid_n += both.robot.grid.size();
    grid_ms += both.die.grid_ms;
    out.grid_s += both.die.grid_wall_s;
    grid_n += both.die.grid.size();
    const BodySearch& last =
        both.die.best.score.score >= both.robot.best.score.score ? both.die : both.robot;
    if (last.best.score.score > out.best.score) {
      out.best_placement = last.best.placement;
      out.best = last.best.score;
    }
  }
  nearestForFailingFaces(ev, first, out.given_placement, out.given, out.grid, out.threads);
  nearestForFailingFaces(ev, first, out.best_placement, out.best, out.grid, out.threads);
  out.placements_evaluated = ev.evaluations;
  out.eval_ms_mean = grid_n ? grid_ms / static_cast<double>(grid_n) : 0.0;
  const Verdict verdict = verdictOf(out, options);
  out.works = verdict.works;
  out.verdict = verdict.text;
  out.search_s = msSince(t0) / 1e3;
  return out;
}

}  // namespace props
