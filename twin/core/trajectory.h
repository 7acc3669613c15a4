#pragma once
// A time-parameterized joint trajectory from tool paths: each path point becomes a commanded
// tool-centre-point pose (the tool axis along the path's axis, the roll carried along the path by
// parallel transport from a start the arm can follow, see roll_candidates), long moves are cut into
// short Cartesian steps, the project's IK follows them point by point (IkSolver::solveStep), and
// each step takes the longer of its feed time and the time the slowest joint needs at its velocity
// limit.
//
// Polish points are pressed into the surface by `press_depth_m` along the tool axis: that is the
// compression the compliant tool needs for the target force. Unreachable points are results.

#include <functional>
#include <string>
#include <vector>

#include "twin/core/ik.h"
#include "twin/core/robot.h"
#include "twin/core/tool_path.h"
#include "twin/core/workcell.h"

namespace props {

// A joint step (radians, largest over the joints) larger than this between neighbouring points of
// a path is not the path's continuation (free roll: the least-motion step is small wherever the
// five-dimensional task is regular). The trajectory builder and the good path both keep it.
constexpr double kLargeJointStepRad = 0.2;

// Plans the moves in the air for the trajectory builder. Each move is tried as, in order, the
// straight joint move (kStraight), a short lift (straight up by link_lift_m above the higher end,
// the straight joint move there, straight down; then the same backing link_lift_m out along the
// tool axis at both ends: kLiftStraight), the same lifts with the move between planned
// (kLiftPlanned), and the move planned from end to end (kPlanned).
class AirMovePlanner {
 public:
  enum class Attempt { kStraight, kLiftStraight, kLiftPlanned, kPlanned };
  // A planned move: the via configurations after its start up to and including its goal, each
  // straight joint-space segment between them collision-free; ok false, with why, when there is
  // none.
  struct Move {
    bool ok = false;
    std::vector<Eigen::VectorXd> via;
    std::string why;
  };
  virtual ~AirMovePlanner() = default;
  virtual Move plan(const Eigen::VectorXd& from, const Eigen::VectorXd& to, Attempt attempt) = 0;
  // True when the arm is free at q in the air (the lifts' Cartesian moves are checked with it,
  // configuration by configuration).
  virtual bool airFree(const Eigen::VectorXd& q) = 0;
};

struct TrajectoryOptions {
  double press_depth_m = 0.0;          // polish points: commanded this far past the surface
  double default_feed_m_per_s = 0.03;  // for points whose feed is 0
  double max_step_m = 0.001;           // longest Cartesian step between knots
  double max_step_rad = 0.01;          // and largest tool-axis turn
  double joint_speed_fraction = 0.5;   // of each joint's velocity limit
  // Joint accelerations are limited to what reaches joint_speed_fraction of the speed limit in
  // this time (0: no limit), by stretching moves (see limitAcceleration in trajectory.cpp).
  double accel_time_s = 0.25;
  // Between paths: straight up by this much above the higher end, the joint-space move up
  // there, straight down (0: the joint-space move from path to path directly), at this feed.
  double link_lift_m = 0.25;
  double link_feed_m_per_s = 0.15;
  double dwell_s = 0.05;  // held still at the start and the end
  double settle_s = 0.2;  // held still after each joint-space move between paths
  // Where a path point sits: true, the tip sphere's (or disc's) centre; false, the contact point
  // on the surface (ToolPathPoint::n_P its normal): a ball's centre is then r along the normal,
  // the TCP r from it along the axis, however the axis leans; a disc's TCP is the point itself.
  bool points_at_tip_centre = false;
  // The tool turns about its own axis freely (a spindle, a ball or disc tip), so the roll a path
  // starts with is ours to choose: when the arm cannot follow a path with the roll carried from
  // the path before (IK fails, or would change branch at a wrist singularity), the path is tried
  // again starting with the roll turned by multiples of 360 / roll_candidates degrees, smallest
  // turns first. 1: the carried roll only.
  int roll_candidates = 4;
  // And the branch a path starts on: nearest the arm's pose first, then (true) each of the
  // eight, so that a path which drives a wrist joint onto its limit from the nearest branch may
  // be followed from another.
  bool try_branches = true;
  // Halvings of a step whose IK would change branch (see Builder::step): 6 lets a 1 mm step
  // shrink to 16 µm, so the wrist may pass within a fraction of a degree of its singularity.
  int max_step_refinements = 6;
  // Along a path, the arm follows the point and the tool axis only, the roll left to it
  // (IkSolver::solveAxisStep): true for an axisymmetric tool, which all polishing tools here are
  // (sphere or disc tip on a spindle). false: the full pose, the roll carried along the path.
  bool free_roll = true;
  IkOptions ik;
  // The moves that are not polishing, planned by the caller (the good path, planners/); null:
  // the paths joined by the fixed lift-and-move links. When set, the trajectory starts at `seed`
  // (home), reaches each path's first point by a planned move and ends back at home.
  AirMovePlanner* air_moves = nullptr;
  // Per path (empty, or shorter than the paths: none): a configuration near the one wanted at
  // the path's first point (the good path's marked one). The first point is then reached from
  // it by a free-roll step, in one attempt, instead of the starts over branches and rolls.
  std::vector<Eigen::VectorXd> start_hints;
};

// One knot: the arm is at q at time t, after moving there from the knot before.
struct TrajectoryKnot {
  double t_s = 0.0;
  Eigen::VectorXd q;
  Iso3 X_WC = Iso3::Identity();  // commanded TCP (zero compression)
  int path = -1;                 // the ToolPath, and the point this knot moves towards
  int point = -1;
  int global_point = -1;  // the point's index counted over every path
  int pass = 0;
  MoveKind kind = MoveKind::kLink;  // of the move ending here (see segmentKind)
  // The move ending here eases in and out (3u^2 - 2u^3 of its time): the joint-space moves
  // between paths, which start and end at rest.
  bool eased = false;
};

// A tool path the arm cannot follow (IK fails or would change branch): left out of the
// trajectory, with the point where it failed.
struct SkippedPath {
  int path = -1;
  int global_point = -1;
  int pass = 0;
  std::string reason;  // the path, point and IK status
};

struct Trajectory {
  bool ok = false;      // at least one path can be followed
  std::string failure;  // why not
  std::vector<TrajectoryKnot> knots;
  std::vector<SkippedPath> skipped;
  std::string end_note;  // with a link planner: why the arm could not be brought back home
  double duration_s() const { return knots.empty() ? 0.0 : knots.back().t_s; }
};

// The move from a point of kind `from` to one of kind `to`: polish between polish points,
// approach into the first polish point, retract out of the last, else the kind it starts from.
MoveKind segmentKind(MoveKind from, MoveKind to);

// The TCP orientation whose compliance axis (Compliance::axis_T seen in the TCP frame) points
// along axis_W, turned from R_WC_ref by the smallest rotation.
Mat3 alignAxis(const Mat3& R_WC_ref, const Vec3& axis_C, const Vec3& axis_W);

// Where the TCP is commanded for path point `pt` with the tool axis along axis_W (unit): a
// ball touches where its centre stands r along the normal, whichever way its axis leans, and the
// TCP (its front point on the axis) is r from that centre along the axis; polish points are
// pressed press_depth_m further along it.
Vec3 commandedTcp(const Tool& tool, const TrajectoryOptions& options, const ToolPathPoint& pt,
                  const Vec3& axis_W);

// The time a joint-space move of `delta` takes from rest to rest, eased (3u^2 - 2u^3): its peak
// speed (1.5 x the mean) at joint_speed_fraction of each joint's limit and its peak acceleration
// (6 delta / T^2) at what reaches that speed in accel_time_s.
double easedMoveTime(const KinematicChain& chain, const TrajectoryOptions& options,
                     const Eigen::VectorXd& delta);

// Builds the trajectory for paths given in the world frame. Each path's first point is solved
// nearest the arm's pose before it (the first from `seed`) and reached by a joint-space move;
// every later point is followed along the path (IkSolver::solveStep). Paths the arm cannot
// follow are left out (Trajectory::skipped).
Trajectory buildTrajectory(const RobotModel& robot, const Workcell& cell,
                           const std::vector<ToolPath>& paths_W, const Eigen::VectorXd& seed,
                           const TrajectoryOptions& options);

// The commanded joint position and velocity at t, from knot `hint` on; returns the knot index the
// time falls before, for the next call's hint (times increasing). Between knots each joint follows
// the monotone cubic through them (PCHIP): velocities are continuous at every knot, so a corner of
// a tool path is not a velocity step (a 90-degree corner at 30 mm/s was one, in one substep: an
// impulse on the tip of 0.021 N s, a one-sample force spike), and no joint leaves the range of
// the two knots it moves between, so the configurations between knots lie in the box the knots
// span. The arm is at rest at the ends, where a joint turns or holds, where the kind of move
// changes (a pass starts and ends at rest) and where a move eased from rest to rest begins or
// ends (that move is 3u^2 - 2u^3 of its time, as before).
std::size_t sampleTrajectory(const Trajectory& trajectory, double t, std::size_t hint,
                             Eigen::VectorXd& q, Eigen::VectorXd& qd);

}  // namespace props
