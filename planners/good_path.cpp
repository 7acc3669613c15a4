#include "planners/good_path.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "planners/air_moves.h"
#include "twin/core/error.h"
#include "twin/core/ik.h"
#include "twin/core/input_file.h"
#include "twin/core/kinematics.h"

namespace props {

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::ceil(p / 100.0 * double(values.size()));
  const std::size_t i = std::min(values.size() - 1, std::size_t(std::max(1.0, rank)) - 1);
  return values[i];
}

double airTime(const Trajectory& t) {
  double air = 0.0;
  for (std::size_t k = 1; k < t.knots.size(); ++k) {
    if (t.knots[k].kind != MoveKind::kPolish) air += t.knots[k].t_s - t.knots[k - 1].t_s;
  }
  return air;
}

namespace {

// Why a run starts at a point: a stretch of free points begins there, no orientation of it
// follows from one of the point before within kLargeJointStepRad, or the step to it collides.
constexpr char kCutStretch = 1, kCutJump = 2, kCutMotion = 3;
constexpr int kLadderRounds = 20;

struct Node {
  Eigen::VectorXd q;
  Vec3 axis_W;
  double tilt = 0.0;
  bool continuous = false;  // reached by continuation from the point before's first node
};

// The point before, as marked: its first node's configuration and commanded TCP.
struct Previous {
  Eigen::VectorXd q;
  Vec3 p_WC, axis;
};

struct PointMarker {
  const RobotModel& robot;
  const Workcell& cell;
  const CellCollision* collision;  // null: reach only (nothing is marked colliding)
  const GoodPathOptions& options;
  IkSolver ik;
  std::unique_ptr<CellCollisionData> data;
  std::vector<CellContact> contacts;
  Iso3 X_WB, X_BW, X_FC, X_CF;
  Vec3 axis_C;

  PointMarker(const RobotModel& r, const Workcell& c, const CellCollision* cc,
              const GoodPathOptions& o)
      : robot(r),
        cell(c),
        collision(cc),
        options(o),
        ik(r.chain),
        data(cc ? cc->makeData() : nullptr) {
    X_WB = c.robot.X_WB;
    X_BW = X_WB.inverse();
    X_FC = c.tool.X_FC();
    X_CF = X_FC.inverse();
    axis_C = c.tool.complianceAxis_C();
  }

  std::string pairs(const Eigen::VectorXd& q) {
    if (!collision || !collision->collides(q, *data, contacts)) return {};
    std::vector<std::string> names;
    for (const CellContact& c : contacts) {
      std::string n = collision->partPair(c);
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
    }
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : "; ") + n;
    return out;
  }

  // The axes tried at a point: the planned one, then the normal's and the rings about it,
  // nearest the planned axis first.
  std::vector<Vec3> candidateAxes(const ToolPathPoint& pt) const {
    const Vec3 planned = pt.axis_P.normalized();
    const Vec3 n = pt.n_P.normalized();
    std::vector<Vec3> ring = {-n};
    const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    for (int k = 1; k <= options.tilt_rings; ++k) {
      const double t = options.max_tilt_rad * k / options.tilt_rings;
      for (int a = 0; a < options.azimuths; ++a) {
        const double phi = 2.0 * M_PI * a / options.azimuths;
        ring.push_back(
            -(std::cos(t) * n + std::sin(t) * (std::cos(phi) * e1 + std::sin(phi) * e2)));
      }
    }
    std::stable_sort(ring.begin(), ring.end(),
                     [&](const Vec3& a, const Vec3& b) { return a.dot(planned) > b.dot(planned); });
    std::vector<Vec3> out = {planned};
    for (const Vec3& a : ring) {
      if (a.dot(planned) < 1.0 - 1e-9) out.push_back(a);
    }
    return out;
  }

  // From q at the commanded (p0, a0) to (p1, a1) by free-roll continuation, each IK step within
  // kLargeJointStepRad: the stretch halved up to `depth` times where one step would jump (near the
  // wrist singularity), as the trajectory builder follows it.
  bool follow(const Vec3& p0, const Vec3& a0, const Vec3& p1, const Vec3& a1,
              const Eigen::VectorXd& q, int depth, Eigen::VectorXd& out) {
    const IkResult r =
        ik.solveAxisStep(X_BW * p1, X_BW.linear() * a1, X_FC, axis_C, q, options.trajectory.ik);
    if (r.ok && (r.q - q).cwiseAbs().maxCoeff() <= kLargeJointStepRad) {
      out = r.q;
      return true;
    }
    if (depth == 0) return false;
    const Vec3 pm = 0.5 * (p0 + p1), am = (a0 + a1).normalized();
    Eigen::VectorXd qm;
    return follow(p0, a0, pm, am, q, depth - 1, qm) && follow(pm, am, p1, a1, qm, depth - 1, out);
  }

  // The configuration reaching pt with the tool along axis: by continuation from the previous
  // point (prev; `continuous` set), else by the full IK from its configuration or q_seed with
  // the roll the arm has there (R_ref, worked out the first time it is needed: most points
  // follow by continuation and never need it).
  IkResult solve(const ToolPathPoint& pt, const Vec3& axis, const Previous* prev,
                 const Eigen::VectorXd& q_seed, std::optional<Mat3>& R_ref, bool planned,
                 bool& continuous) {
    const Vec3 p_WC = commandedTcp(cell.tool, options.trajectory, pt, axis);
    continuous = false;
    IkResult r;
    if (prev) {
      // The planned axis is followed as the builder follows it; the others in one step.
      const int depth = planned ? options.trajectory.max_step_refinements : 0;
      Eigen::VectorXd q;
      if (follow(prev->p_WC, prev->axis, p_WC, axis, prev->q, depth, q)) {
        r.ok = true;
        r.status = IkStatus::kSolved;
        r.q = q;
        continuous = true;
        return r;
      }
    }
    const Eigen::VectorXd& q_from = prev ? prev->q : q_seed;
    if (!R_ref) R_ref = (X_WB * forwardKinematics(robot.chain, q_from) * X_FC).linear();
    Iso3 X_WC = Iso3::Identity();
    X_WC.linear() = alignAxis(*R_ref, axis_C, axis);
    X_WC.translation() = p_WC;
    return ik.solve(X_BW * X_WC * X_CF, q_from, options.trajectory.ik);
  }

  // Marks one polish point: its free orientations (nodes), or why there are none.
  std::vector<Node> mark(const ToolPathPoint& pt, const Previous* prev,
                         const Eigen::VectorXd& q_seed, PointRecord& rec) {
    std::vector<Node> nodes;
    std::optional<Mat3> R_ref;
    const Vec3 planned = pt.axis_P.normalized();
    std::string collided, ik_status;
    IkStatus first_status = IkStatus::kSolved;
    const std::vector<Vec3> axes = candidateAxes(pt);
    for (std::size_t c = 0; c < axes.size(); ++c) {
      const Vec3& axis = axes[c];
      bool continuous = false;
      const IkResult r = solve(pt, axis, prev, q_seed, R_ref, c == 0, continuous);
      if (!r.ok) {
        if (ik_status.empty()) {
          ik_status = describeIkFailure(r, ik.chain(), options.trajectory.ik.tolerance);
          first_status = r.status;
        }
        continue;
      }
      const std::string p = pairs(r.q);
      if (!p.empty()) {
        if (collided.empty()) collided = p;
        continue;
      }
      nodes.push_back({r.q, axis, std::acos(std::clamp(axis.dot(planned), -1.0, 1.0)), continuous});
      if (nodes.size() == 1 && nodes[0].tilt == 0.0) break;  // the planned axis is free
    }
    if (!nodes.empty()) {
      rec.mark = PointMark::kFree;
      rec.reason.clear();
    } else if (!collided.empty()) {
      rec.mark = PointMark::kColliding;
      rec.reason = collided;
    } else {
      rec.mark = PointMark::kUnreachable;
      rec.reason = ik_status;
      rec.ik_status = first_status;
    }
    return nodes;
  }
};

// The ladder over one stretch of free points [b, e): the nodes minimising joint motion plus the
// price of tilting; cuts where no node of a point follows from any of the one before.
// An edge of the ladder, (point, node at the point before, node at the point).
using Edge = std::tuple<std::size_t, int, int>;

void ladder(const std::vector<std::vector<Node>>& nodes, std::size_t b, std::size_t e,
            double tilt_cost, const std::set<Edge>& forbidden, std::vector<int>& choice,
            std::vector<char>& cut_before) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> cost(e - b);
  std::vector<std::vector<int>> from(e - b);
  for (std::size_t i = b; i < e; ++i) {
    const std::size_t li = i - b;
    cost[li].assign(nodes[i].size(), inf);
    from[li].assign(nodes[i].size(), -1);
    for (std::size_t a = 0; a < nodes[i].size(); ++a) {
      const double own = tilt_cost * nodes[i][a].tilt;
      if (li == 0 || cut_before[i]) {
        cost[li][a] = own;
        continue;
      }
      for (std::size_t p = 0; p < nodes[i - 1].size(); ++p) {
        const double step = (nodes[i][a].q - nodes[i - 1][p].q).cwiseAbs().maxCoeff();
        const bool follows = step <= kLargeJointStepRad || (p == 0 && nodes[i][a].continuous);
        if (!follows || !(cost[li - 1][p] < inf) || forbidden.count({i, int(p), int(a)})) continue;
        const double c = cost[li - 1][p] + step + own;
        if (c < cost[li][a]) {
          cost[li][a] = c;
          from[li][a] = int(p);
        }
      }
    }
    // No node reached from the point before: the stretch is cut here and starts again.
    if (li > 0 && !cut_before[i] &&
        std::none_of(cost[li].begin(), cost[li].end(), [&](double c) { return c < inf; })) {
      cut_before[i] = kCutJump;
      for (std::size_t a = 0; a < nodes[i].size(); ++a) {
        cost[li][a] = tilt_cost * nodes[i][a].tilt;
      }
    }
  }
  // Back from the cheapest end of each cut piece.
  std::size_t i = e;
  while (i > b) {
    --i;
    const std::size_t li = i - b;
    int best = int(std::min_element(cost[li].begin(), cost[li].end()) - cost[li].begin());
    for (;;) {
      choice[i] = best;
      if (i == b || cut_before[i]) break;
      best = from[i - b][best];
      --i;
    }
  }
}

// One run: the path it came from and its points' records.
struct Run {
  ToolPath path;
  int source = -1;             // the planned path
  std::vector<int> record_of;  // per point of `path`: its PointRecord, or the nearest polish one's
};

}  // namespace

std::string marksCsv(const std::vector<PointRecord>& points) {
  std::ostringstream o;
  o << std::setprecision(17) << "face,pass,idx,x,y,z,mark,reason\n";
  for (const PointRecord& r : points) {
    std::string reason = r.reason;
    std::replace(reason.begin(), reason.end(), ',', ';');
    std::replace(reason.begin(), reason.end(), '\n', ' ');
    o << r.face << ',' << r.pass << ',' << r.global_point << ',' << r.p_W.x() << ',' << r.p_W.y()
      << ',' << r.p_W.z() << ',' << int(r.mark) << ',' << reason << '\n';
  }
  return o.str();
}

std::vector<PointRecord> readMarksCsv(const std::string& path) {
  std::istringstream in(readInputFile(path, "marks file"));
  std::string line;
  int n = 0;
  std::vector<PointRecord> marks;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1) {
      if (line.rfind("face,pass,idx,x,y,z,mark", 0) != 0) {
        throw InputError(placeIn(path, 1) +
                         ": expected the header face,pass,idx,x,y,z,mark,reason");
      }
      continue;
    }
    if (line.empty()) continue;
    std::istringstream cells(line);
    std::string cell;
    std::vector<std::string> v;
    while (v.size() < 7 && std::getline(cells, cell, ',')) v.push_back(cell);
    PointRecord m;
    int mark = -1;
    try {
      if (v.size() < 7) throw std::invalid_argument("short");
      m.face = std::stoi(v[0]);
      m.pass = std::stoi(v[1]);
      m.global_point = std::stoi(v[2]);
      m.p_W = Vec3(std::stod(v[3]), std::stod(v[4]), std::stod(v[5]));
      mark = std::stoi(v[6]);
    } catch (const std::exception&) {
      throw InputError(placeIn(path, n) + ": expected face,pass,idx,x,y,z,mark,reason");
    }
    if (mark < 0 || mark > 2 || !m.p_W.allFinite()) {
      throw InputError(placeIn(path, n) + ": a mark is 0, 1 or 2 at a finite point");
    }
    m.mark = static_cast<PointMark>(mark);
    const std::size_t reason_at = [&] {
      std::size_t at = 0;
      for (int commas = 0; commas < 7 && at != std::string::npos; ++commas) {
        at = line.find(',', at);
        if (at != std::string::npos) ++at;
      }
      return at;
    }();
    if (reason_at != std::string::npos) m.reason = line.substr(reason_at);
    marks.push_back(m);
  }
  return marks;
}

std::string goodPathCsv(const Trajectory& t, int dof) {
  std::ostringstream o;
  o << std::setprecision(17) << "t_s,kind,path,point";
  for (int j = 1; j <= dof; ++j) o << ",q" << j;
  o << ",x,y,z,qw,qx,qy,qz\n";
  for (const TrajectoryKnot& k : t.knots) {
    o << k.t_s << ',' << toString(k.kind) << ',' << k.path << ',' << k.point;
    for (int j = 0; j < dof; ++j) o << ',' << k.q[j];
    const Vec3 p = k.X_WC.translation();
    const Quat q(k.X_WC.linear());
    o << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << q.w() << ',' << q.x() << ','
      << q.y() << ',' << q.z() << '\n';
  }
  return o.str();
}

namespace {

// Marks every polish point and chooses its orientation; fills `chosen` (per record: the node,
// -1 when not free) and `cut_before` (per record: a run starts here). Stops once more than
// max_not_free points are not free (-1: never), the rest left unmarked; returns the points marked.
std::size_t markAll(PointMarker& pl, const std::vector<ToolPath>& paths_W,
                    const Eigen::VectorXd& home, std::vector<PointRecord>& recs,
                    std::vector<std::vector<Node>>& nodes, long max_not_free = -1) {
  nodes.assign(recs.size(), {});
  Eigen::VectorXd q_last = home;
  std::size_t r = 0;
  long not_free = 0;
  for (const ToolPath& path : paths_W) {
    bool have_prev = false;
    Previous prev;
    for (const ToolPathPoint& pt : path.points) {
      if (pt.kind != MoveKind::kPolish) continue;
      if (max_not_free >= 0 && not_free > max_not_free) return r;
      PointRecord& rec = recs[r];
      nodes[r] = pl.mark(pt, have_prev ? &prev : nullptr, q_last, rec);
      if (!nodes[r].empty()) {
        const Node& first = nodes[r][0];
        prev = {first.q, commandedTcp(pl.cell.tool, pl.options.trajectory, pt, first.axis_W),
                first.axis_W};
        q_last = first.q;
        have_prev = true;
      } else {
        have_prev = false;
        ++not_free;
      }
      ++r;
    }
  }
  return r;
}

// The records, one per polish point, in the paths' order (unmarked: kFree, no configuration).
std::vector<PointRecord> polishRecords(const std::vector<ToolPath>& paths_W) {
  std::vector<PointRecord> recs;
  int global = 0;
  for (std::size_t pi = 0; pi < paths_W.size(); ++pi) {
    for (std::size_t i = 0; i < paths_W[pi].points.size(); ++i, ++global) {
      const ToolPathPoint& pt = paths_W[pi].points[i];
      if (pt.kind != MoveKind::kPolish) continue;
      PointRecord rec;
      rec.path = int(pi);
      rec.point = int(i);
      rec.global_point = global;
      rec.face = paths_W[pi].face_index;
      rec.pass = pt.pass;
      rec.p_W = pt.p_P;
      recs.push_back(rec);
    }
  }
  return recs;
}

// The point in the air approach_height_m back along p's axis, of kind `kind`.
ToolPathPoint airPoint(ToolPathPoint p, MoveKind kind, const GoodPathOptions& options) {
  p.kind = kind;
  p.p_P -= options.approach_height_m * p.axis_P.normalized();
  return p;
}

// True when the arm reaches the air point of rec (on node n's axis) from n by continuation and
// is free there with air_clearance_m to spare (the tip included); q: that configuration. Else
// `why` says which.
bool airEnd(PointMarker& pl, const CellCollision& air, CellCollisionData& data,
            const std::vector<ToolPath>& paths_W, const PointRecord& rec, const Node& n,
            Eigen::VectorXd& q, std::string& why) {
  ToolPathPoint p = paths_W[rec.path].points[rec.point];
  p.axis_P = n.axis_W;
  const ToolPathPoint a = airPoint(p, MoveKind::kApproach, pl.options);
  const Vec3 from = commandedTcp(pl.cell.tool, pl.options.trajectory, p, n.axis_W);
  const Vec3 to = commandedTcp(pl.cell.tool, pl.options.trajectory, a, n.axis_W);
  if (!pl.follow(from, n.axis_W, to, n.axis_W, n.q, pl.options.trajectory.max_step_refinements,
                 q)) {
    why = "cannot be reached along the axis";
    return false;
  }
  // With room around it: a configuration that grazes something cannot be left by a checked
  // motion (the motion check calls a stretch that close colliding), and the next move starts here.
  std::vector<CellContact> contacts;
  if (!air.withinClearance(q, pl.options.air_clearance_m, data, &contacts)) return true;
  std::vector<std::string> pairs;
  for (const CellContact& c : contacts) {
    const std::string pair = air.partPair(c);
    if (std::find(pairs.begin(), pairs.end(), pair) == pairs.end()) pairs.push_back(pair);
  }
  std::ostringstream m;
  m << "comes within " << 1e3 * pl.options.air_clearance_m << " mm of: ";
  for (std::size_t i = 0; i < pairs.size(); ++i) m << (i ? "; " : "") << pairs[i];
  why = m.str();
  return false;
}

}  // namespace

PolishMarks markPolishPoints(const RobotModel& robot, const Workcell& cell,
                             const CellCollision* polish, const std::vector<ToolPath>& paths_W,
                             const Eigen::VectorXd& home, const GoodPathOptions& options,
                             long max_not_free) {
  PointMarker pl(robot, cell, polish, options);
  PolishMarks out;
  out.points = polishRecords(paths_W);
  std::vector<std::vector<Node>> nodes;
  out.marked = markAll(pl, paths_W, home, out.points, nodes, max_not_free);
  for (std::size_t i = 0; i < out.marked; ++i) {
    if (nodes[i].empty()) continue;
    PointRecord& rec = out.points[i];
    rec.axis_W = nodes[i][0].axis_W;
    rec.tilt_rad = nodes[i][0].tilt;
    rec.q = nodes[i][0].q;
  }
  return out;
}

std::vector<PointRecord> markGrid(const RobotModel& robot, const Workcell& cell,
                                  const CellCollision& polish,
                                  const std::vector<SurfaceGridPoint>& grid_W,
                                  const Eigen::VectorXd& home, const GoodPathOptions& options) {
  PointMarker pl(robot, cell, &polish, options);
  std::vector<PointRecord> out;
  Eigen::VectorXd seed = home;
  for (std::size_t i = 0; i < grid_W.size(); ++i) {
    const SurfaceGridPoint& g = grid_W[i];
    ToolPathPoint pt;
    pt.p_P = g.p;
    pt.n_P = g.n.normalized();
    pt.axis_P = -pt.n_P;
    pt.kind = MoveKind::kPolish;
    PointRecord rec;
    rec.face = g.face;
    rec.pass = -1;
    rec.point = rec.global_point = static_cast<int>(i);
    rec.p_W = g.p;
    const std::vector<Node> nodes = pl.mark(pt, nullptr, seed, rec);
    if (!nodes.empty()) {
      rec.axis_W = nodes[0].axis_W;
      rec.tilt_rad = nodes[0].tilt;
      rec.q = nodes[0].q;
      seed = nodes[0].q;
    }
    out.push_back(std::move(rec));
  }
  return out;
}

DenseCheck denseCheck(const Trajectory& t, const CellCollision& polish, const CellCollision& air,
                      const GoodPathOptions& options) {
  DenseCheck out;
  auto polish_data = polish.makeData();
  auto air_data = air.makeData();
  const auto& knots = t.knots;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const Eigen::VectorXd q0 = k == 0 ? knots[0].q : knots[k - 1].q;
    const Eigen::VectorXd& q1 = knots[k].q;
    const double tcp =
        k == 0 ? 0.0 : (knots[k].X_WC.translation() - knots[k - 1].X_WC.translation()).norm();
    const int steps = k == 0 ? 1
                             : std::max(1, int(std::ceil(std::max(tcp / options.dense_step_m,
                                                                  (q1 - q0).cwiseAbs().maxCoeff() /
                                                                      options.dense_step_rad))));
    // Moves in the air are checked with the tip against the die too.
    const bool in_air = knots[k].kind == MoveKind::kLink;
    const CellCollision& model = in_air ? air : polish;
    CellCollisionData& data = in_air ? *air_data : *polish_data;
    bool hit = false;
    for (int s = 1; s <= steps; ++s) {
      const Eigen::VectorXd q = q0 + (double(s) / steps) * (q1 - q0);
      ++out.checked;
      if (!model.inCollision(q, data)) continue;
      ++out.colliding;
      hit = true;
    }
    if (hit) out.knots.push_back(k);
  }
  return out;
}

namespace {

// What planGoodPath works on, round after round: the marked points with their orientations
// (nodes), the points the dense re-check forced out, and this round's choice of orientation and
// cuts.
struct PlanState {
  const RobotModel& robot;
  const Workcell& cell;
  const CellCollision& polish;
  const CellCollision& air;
  const std::vector<ToolPath>& paths_W;
  const Eigen::VectorXd& home;
  const GoodPathOptions& options;
  PointMarker marker;
  std::unique_ptr<CellCollisionData> air_data;
  JointPlanner joint_planner;
  GoodPath out;
  std::vector<std::vector<Node>> nodes;  // per point, its free orientations
  std::vector<char> forced;              // left out by an earlier round's dense re-check
  std::vector<int> choice;               // per point, the orientation chosen (-1: none)
  std::vector<char> cut_before;          // per point, why a run starts there (0: it does not)
  std::vector<Run> runs;
  std::vector<Eigen::VectorXd> hints;  // per run, the configuration of its approach

  PlanState(const RobotModel& r, const Workcell& c, const CellCollision& p, const CellCollision& a,
            const std::vector<ToolPath>& paths, const Eigen::VectorXd& h, const GoodPathOptions& o)
      : robot(r),
        cell(c),
        polish(p),
        air(a),
        paths_W(paths),
        home(h),
        options(o),
        marker(r, c, &p, o),
        air_data(a.makeData()),
        joint_planner(r, a, o.repair) {}
};

// The arm's home must be free: every move starts there. Empty when it is, else the failure.
std::string homeCollision(PlanState& s) {
  std::vector<CellContact> contacts;
  if (!s.air.collides(s.home, *s.air_data, contacts)) return {};
  std::string pairs;
  for (std::size_t i = 0; i < contacts.size() && i < 3; ++i) {
    pairs += (i ? ", " : "") + s.air.describe(contacts[i]);
  }
  return "the arm's home configuration collides: " + pairs;
}

// A round starts: points the re-check of the round before found colliding are marked 1 and left
// out, the others free until this round's runs leave them out.
void startRound(PlanState& s, int round) {
  s.out.stats = GoodPathStats{};
  s.out.stats.rounds = round;
  s.out.failed_repairs.clear();
  std::vector<PointRecord>& recs = s.out.points;
  for (std::size_t i = 0; i < recs.size(); ++i) {
    if (s.forced[i] && !s.nodes[i].empty()) {
      s.nodes[i].clear();
      recs[i].mark = PointMark::kColliding;
      recs[i].reason = "collides in the dense re-check of the path followed";
    } else if (!s.nodes[i].empty()) {
      recs[i].mark = PointMark::kFree;
      recs[i].reason.clear();
    }
  }
}

// The ladder over one stretch [b, e): its chosen steps, each checked as a joint-space motion; a
// colliding one is taken out of the ladder and the ladder solved again, until the chosen steps
// are free (or, after kLadderRounds, the stretch is cut where they are not).
void solveStretch(PlanState& s, std::size_t b, std::size_t e) {
  s.cut_before[b] = kCutStretch;
  std::set<Edge> forbidden;
  for (int again = 0; again < kLadderRounds; ++again) {
    ladder(s.nodes, b, e, s.options.tilt_cost_per_rad, forbidden, s.choice, s.cut_before);
    bool changed = false;
    for (std::size_t i = b + 1; i < e; ++i) {
      if (s.cut_before[i]) continue;
      const Edge edge{i, s.choice[i - 1], s.choice[i]};
      if (forbidden.count(edge)) continue;
      if (s.polish
              .checkMotion(s.nodes[i - 1][s.choice[i - 1]].q, s.nodes[i][s.choice[i]].q,
                           *s.marker.data)
              .collides) {
        forbidden.insert(edge);
        changed = true;
      }
    }
    if (!changed) break;
  }
  for (std::size_t i = b + 1; i < e; ++i) {
    if (!s.cut_before[i] && forbidden.count({i, s.choice[i - 1], s.choice[i]}))
      s.cut_before[i] = kCutMotion;
  }
}

// The ladder over each stretch of free points that follow one another in a path (an air move of
// the planned path between two polish points ends a stretch).
void solveLadders(PlanState& s) {
  const std::vector<PointRecord>& recs = s.out.points;
  s.choice.assign(recs.size(), -1);
  s.cut_before.assign(recs.size(), 0);
  for (std::size_t b = 0; b < recs.size();) {
    std::size_t e = b;
    while (e < recs.size() && recs[e].path == recs[b].path && !s.nodes[e].empty() &&
           (e == b || recs[e].point == recs[e - 1].point + 1)) {
      ++e;
    }
    if (e == b) {
      ++b;
      continue;
    }
    solveStretch(s, b, e);
    b = e;
  }
  for (char c : s.cut_before) {
    s.out.stats.cuts_jump += c == kCutJump;
    s.out.stats.cuts_motion += c == kCutMotion;
  }
}

// The runs: stretches of chosen points between cuts, [begin, end) each.
std::vector<std::pair<std::size_t, std::size_t>> runSpans(const PlanState& s) {
  const std::vector<PointRecord>& recs = s.out.points;
  std::vector<std::pair<std::size_t, std::size_t>> spans;
  for (std::size_t i = 0; i < recs.size(); ++i) {
    if (s.choice[i] < 0) continue;
    if (s.cut_before[i] || i == 0 || s.choice[i - 1] < 0 || recs[i - 1].path != recs[i].path) {
      spans.emplace_back(i, i);
    }
    spans.back().second = i + 1;
  }
  return spans;
}

// The run of points [b, e) of one planned path: its approach, the points at their chosen
// orientations, its retract; the records told what was chosen.
Run makeRun(PlanState& s, std::size_t b, std::size_t e) {
  std::vector<PointRecord>& recs = s.out.points;
  const ToolPath& src = s.paths_W[recs[b].path];
  Run run;
  run.path.face_index = src.face_index;
  run.path.pattern = src.pattern;
  run.path.frame = src.frame;
  run.source = recs[b].path;
  for (std::size_t i = b; i < e; ++i) {
    const Node& n = s.nodes[i][s.choice[i]];
    ToolPathPoint p = src.points[recs[i].point];
    p.axis_P = n.axis_W;
    if (i == b) run.path.points.push_back(airPoint(p, MoveKind::kApproach, s.options));
    run.path.points.push_back(p);
    if (i == b) run.record_of.push_back(int(i));
    run.record_of.push_back(int(i));
    if (i + 1 == e) {
      run.path.points.push_back(airPoint(p, MoveKind::kRetract, s.options));
      run.record_of.push_back(int(i));
    }
    recs[i].axis_W = n.axis_W;
    recs[i].tilt_rad = n.tilt;
    recs[i].q = n.q;
  }
  return run;
}

// Each run's ends in the air: the approach to its first point and the retract from its last,
// approach_height_m back along the axis, must be free of everything (the tip included); a point
// whose approach or retract collides is left out and the run starts (ends) after it.
void makeRuns(PlanState& s) {
  std::vector<PointRecord>& recs = s.out.points;
  s.runs.clear();
  s.hints.clear();
  for (auto [b, e] : runSpans(s)) {
    Eigen::VectorXd q_in, q_out;
    std::string why;
    const auto leaveOut = [&](std::size_t i, const char* what) {
      recs[i].mark = PointMark::kColliding;
      recs[i].reason = std::string("its ") + what + " in the air " + why;
      s.choice[i] = -1;
    };
    while (b < e && !airEnd(s.marker, s.air, *s.air_data, s.paths_W, recs[b],
                            s.nodes[b][s.choice[b]], q_in, why)) {
      leaveOut(b++, "approach");
    }
    while (e > b && !airEnd(s.marker, s.air, *s.air_data, s.paths_W, recs[e - 1],
                            s.nodes[e - 1][s.choice[e - 1]], q_out, why)) {
      leaveOut(--e, "retract");
    }
    if (b == e) continue;
    s.runs.push_back(makeRun(s, b, e));
    s.hints.push_back(q_in);
  }
}

// The trajectory through the runs from home and back, every move between them planned
// (RepairedAirMoves), with what the moves cost and the ones not found.
void linkRuns(PlanState& s) {
  GoodPath& out = s.out;
  RepairedAirMoves moves(s.joint_planner, s.air, *s.air_data, s.home);
  TrajectoryOptions topt = s.options.trajectory;
  topt.link_lift_m = s.options.lift_m;
  topt.air_moves = &moves;
  topt.start_hints = s.hints;
  out.runs_W.clear();
  out.run_source.clear();
  for (const Run& run : s.runs) {
    out.runs_W.push_back(run.path);
    out.run_source.push_back(run.source);
  }
  out.trajectory = buildTrajectory(s.robot, s.cell, out.runs_W, s.home, topt);
  static_cast<AirMoveStats&>(out.stats) = moves.stats();
  for (const SkippedPath& k : out.trajectory.skipped) {
    out.failed_repairs.push_back("run " + std::to_string(k.path) + " (face " +
                                 std::to_string(out.runs_W[k.path].face_index) + "): " + k.reason);
  }
  if (!out.trajectory.end_note.empty()) {
    out.failed_repairs.push_back("back home: " + out.trajectory.end_note);
  }
}

// The dense re-check of what the arm will do. True when it forced new points out and a round is
// left to plan again; otherwise the points of the runs followed are marked polished.
bool recheck(PlanState& s, bool last_round) {
  GoodPath& out = s.out;
  const auto& knots = out.trajectory.knots;
  const DenseCheck dc = denseCheck(out.trajectory, s.polish, s.air, s.options);
  out.stats.final_checked_configurations = dc.checked;
  out.stats.final_colliding_configurations = dc.colliding;
  bool again = false;
  for (std::size_t k : dc.knots) {
    if (knots[k].path < 0 || knots[k].point < 0) continue;
    const int rec = s.runs[knots[k].path].record_of[knots[k].point];
    if (!s.forced[rec]) {
      s.forced[rec] = 1;
      again = true;
    }
  }
  if (again && !last_round) return true;
  std::vector<char> run_followed(s.runs.size(), 1);
  for (const SkippedPath& k : out.trajectory.skipped) run_followed[k.path] = 0;
  for (std::size_t ri = 0; ri < s.runs.size(); ++ri) {
    if (!run_followed[ri]) continue;
    for (int rec : s.runs[ri].record_of) out.points[rec].polished = true;
  }
  return false;
}

// The figures of the points as they end, and of the trajectory.
void countPoints(GoodPath& out) {
  GoodPathStats& st = out.stats;
  for (const PointRecord& r : out.points) {
    ++st.points;
    st.free += r.mark == PointMark::kFree;
    st.colliding += r.mark == PointMark::kColliding;
    st.unreachable += r.mark == PointMark::kUnreachable;
    st.tilted += r.mark == PointMark::kFree && r.tilt_rad > 0.0;
    st.polished += r.polished;
  }
  st.runs = int(out.runs_W.size());
  st.cycle_time_s = out.trajectory.duration_s();
  st.air_time_s = airTime(out.trajectory);
}

// The same tool paths joined by the fixed lift-and-move links, re-checked as densely: what the
// good path is compared with (GoodPathOptions::baseline).
void addBaseline(const PlanState& s, GoodPathStats& st) {
  const Trajectory base = buildTrajectory(s.robot, s.cell, s.paths_W, s.home, s.options.trajectory);
  st.baseline_planned = true;
  st.baseline_ok = base.ok;
  st.baseline_cycle_time_s = base.duration_s();
  st.baseline_air_time_s = airTime(base);
  const DenseCheck dc = denseCheck(base, s.polish, s.air, s.options);
  st.baseline_checked_configurations = dc.checked;
  st.baseline_colliding_configurations = dc.colliding;
}

}  // namespace

// Phases over one state: mark every point, then in rounds: the ladders, the runs cut from them,
// the moves linking them, the dense re-check (which may force points out for the next round).
GoodPath planGoodPath(const RobotModel& robot, const Workcell& cell, const CellCollision& polish,
                      const CellCollision& air, const std::vector<ToolPath>& paths_W,
                      const Eigen::VectorXd& home, const GoodPathOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  PlanState s(robot, cell, polish, air, paths_W, home, options);
  s.out.trajectory.failure = homeCollision(s);
  if (!s.out.trajectory.failure.empty()) s.out.failed_repairs.push_back(s.out.trajectory.failure);
  // The records, one per polish point, in the paths' order.
  s.out.points = polishRecords(paths_W);
  s.forced.assign(s.out.points.size(), 0);
  markAll(s.marker, paths_W, home, s.out.points, s.nodes);
  const int rounds = s.out.trajectory.failure.empty() ? std::max(1, options.max_rounds) : 0;
  for (int round = 1; round <= rounds; ++round) {
    startRound(s, round);
    solveLadders(s);
    makeRuns(s);
    linkRuns(s);
    if (!recheck(s, round == rounds)) break;
  }
  countPoints(s.out);
  s.out.stats.plan_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (options.baseline) addBaseline(s, s.out.stats);
  return std::move(s.out);
}

}  // namespace props
