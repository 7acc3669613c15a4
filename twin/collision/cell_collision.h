#pragma once
// The whole cell's collision query: the robot's links (posed by FK) and its tool against the
// cell's parts, against the die, and against each other (non-adjacent links). A broad phase
// (Bullet's btDbvt, one over the static pieces, one over the die's members) finds the candidate
// pairs; each is then decided by the pierce points, the exact check or the hybrid.
//
// The die is a solid: when its mesh is closed, each triangle becomes a convex prism extruded into
// the solid (a shell that the pierce points can handle, unlike flat triangles), and a robot piece
// that crosses no prism but lies in the die's box is tested for lying wholly inside the solid
// (ray parity over the triangles). An open mesh stays a surface of flat triangles.
//
// The model (CellCollision) is constant once built and may serve many threads; each thread
// queries with its own CellCollisionData (Pinocchio's Model/Data split). Queries allocate
// nothing once the data has grown to the cell's size.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "twin/collision/pair_check.h"
#include "twin/core/mesh.h"
#include "twin/core/robot.h"
#include "twin/core/workcell.h"

struct btDbvtNode;

namespace props {

enum class CellBody { kRobot, kPart, kDie };

struct CellCollisionOptions {
  CollisionMethod method = CollisionMethod::kHybrid;
  bool self = true;  // links against each other
  // Links moved by joints this close in the chain (|i - j| <= gap) are adjacent: not checked.
  int adjacent_gap = 1;
  double tip_sphere_tolerance_m = 0.001;  // the tool tip's circumscribed polyhedron
  // Self pairs that collide at this share or more of `self_samples` random configurations
  // within the joint limits (a fixed seed) are left out: their collision geometry overlaps
  // wherever the arm is (as the IRB 2400's wrist links do), which is the model, not the program
  // (MoveIt's setup assistant calls them "always in collision"). 0 samples: every pair checked.
  int self_samples = 1000;
  double always_colliding_share = 0.95;
  // Pieces are split into members no longer than this times their thickness (splitToAspect),
  // which keeps the pierce points honest (the paper's method wants near-spherical objects) and
  // the broad phase tight. 0: pieces as given. 3 measured best on the default cell (see
  // docs/benchmarks.md, 'Collision checking': 1.5 and 2 make many more pairs for little gain).
  double split_aspect = 3.0;
  // Die triangles are halved across their longest edge until no edge is longer than this (CAD
  // meshes of flat faces are long slivers, useless to the pierce points and loose in the broad
  // phase). 0: triangles as given.
  double die_max_edge_m = 0.02;
  // A closed die mesh: each triangle is extruded along its inward normal into a prism this deep
  // (less where the solid is thinner than that). 0: flat triangles.
  double die_shell_depth_m = 0.02;
  // The tool tip against the die: false while polishing (its contact is intended, its press is
  // the compliance); true for moves in the air, where the tip touching the die is a collision.
  bool tip_against_die = false;
};

// A robot piece: one convex polyhedron of a link or of the tool, fixed in a link frame.
struct RobotPiece {
  std::string body;  // link name, "tool:<name>" or "tool_tip"
  int index = 0;     // the piece's number within its body (after splitting)
  int link = 0;      // index into RobotModel::links
  int group = -1;    // the link's moved_by (-1: the base)
  bool tool_tip = false;
};

// One colliding pair: a robot piece against a part piece, the die (other: the first die member
// found, or kInsideDie; one contact per piece and die) or another robot piece.
struct CellContact {
  int robot_piece = 0;
  CellBody other_kind = CellBody::kPart;
  int other = 0;  // static piece, die member or robot piece index
};

// The die contact of a robot piece that lies wholly inside the die's solid (crossing no member).
constexpr int kInsideDie = -1;

// A query's workspace: poses, posed pieces and the broad phase's stack. One per thread.
class CellCollisionData {
 public:
  std::vector<Iso3> X_BL;
  std::vector<Iso3> X_W;        // per robot piece: its link frame in the world
  std::vector<Vec3> low, high;  // per robot piece: its world box
  std::vector<char> posed;
  std::vector<ConvexView> views;
  std::vector<Plane> planes;
  std::vector<Vec3> vertices;
  std::vector<const btDbvtNode*> stack;
  Eigen::VectorXd q;
  long inside_tests = 0;  // point-in-solid tests run (pieces in the die's box crossing no member)
};

struct MotionOptions {
  // Below this bound on how far any point may move between two checked configurations the
  // checker stops refining and reports the stretch as colliding (too close to call safe).
  double resolution_m = 1e-4;
};

struct MotionResult {
  bool collides = false;
  double s = 1.0;    // first colliding fraction of the segment found (1 when free)
  long queries = 0;  // configurations checked
};

class CellCollision {
 public:
  // The die mesh is given in the world frame (DieModel::mesh moved by the cell's X_WD); it may be
  // empty. A closed mesh is a solid (wound either way: its volume's sign orients it). The robot
  // must outlive this model (it is referred to, not copied). Cell parts are posed by their X_WP,
  // the robot by the cell's X_WB, the tool by X_FT.
  CellCollision(const RobotModel& robot, const Workcell& cell, const TriangleMesh& die_W,
                CellCollisionOptions options = {});
  ~CellCollision();
  CellCollision(const CellCollision&) = delete;
  CellCollision& operator=(const CellCollision&) = delete;

  std::unique_ptr<CellCollisionData> makeData() const;

  // Every colliding pair at q (contacts is cleared first); true when there is any.
  bool collides(const Eigen::VectorXd& q, CellCollisionData& data,
                std::vector<CellContact>& contacts) const;
  // Stops at the first colliding pair.
  bool inCollision(const Eigen::VectorXd& q, CellCollisionData& data) const;
  // True when some pair is closer than `clearance` (m) at q: no piece may come nearer. With
  // `contacts`, every such pair (cleared first).
  bool withinClearance(const Eigen::VectorXd& q, double clearance, CellCollisionData& data,
                       std::vector<CellContact>* contacts = nullptr) const;

  // The straight joint-space segment from q_a to q_b. Bisection with a bound on how far any
  // point of any piece moves (from the joint axes' distances): a stretch whose middle
  // configuration is clear by more than that bound is free, so no obstacle is stepped over.
  MotionResult checkMotion(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b,
                           CellCollisionData& data, const MotionOptions& options = {}) const;

  // Bound on how far any point of any robot piece moves along the segment q_a -> q_b.
  double motionBound(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b) const;

  // The pierce-point method's eps_d per pair of parts (eq. 3-5), from calibration; 0 until set.
  void setPierceMargin(int robot_piece, CellBody other_kind, int other, double eps_d);
  double pierceMargin(int robot_piece, CellBody other_kind, int other) const;

  // Every broad-phase candidate pair at q (AABBs within `clearance`), posed: for calibration and
  // benchmarks. The views stay valid until the next query with the same data.
  struct Candidate {
    CellContact pair;
    ConvexView view_a, view_b;
    const ExactShape* shape_a = nullptr;
    const ExactShape* shape_b = nullptr;
    Iso3 X_WA = Iso3::Identity(), X_WB = Iso3::Identity();
  };
  void candidates(const Eigen::VectorXd& q, CellCollisionData& data,
                  std::vector<Candidate>& out) const;

  const CellCollisionOptions& options() const { return options_; }
  void setMethod(CollisionMethod method) { options_.method = method; }
  const std::vector<RobotPiece>& robotPieces() const { return robot_pieces_; }
  int staticPieceCount() const { return static_cast<int>(static_names_.size()); }
  int dieTriangleCount() const;  // die members: prisms (a solid die) or triangles
  bool dieIsSolid() const;
  // True when p lies inside the die's solid (ray parity over its triangles; false for an open
  // die). Uses data's stack only.
  bool insideDie(const Vec3& p_W, CellCollisionData& data) const;
  int selfPairCount() const { return static_cast<int>(self_pairs_.size()); }
  // The robot piece pairs checked against each other (i < j).
  const std::vector<std::pair<int, int>>& selfPairs() const { return self_pairs_; }
  // The self pairs left out as always colliding, with the share of samples they collided in.
  struct IgnoredPair {
    int a = 0, b = 0;  // robot pieces
    double share = 0.0;
  };
  const std::vector<IgnoredPair>& ignoredSelfPairs() const { return ignored_self_; }
  std::string describe(const CellContact& c) const;  // "link_2#0 vs working_table#1"
  // The pair of parts a contact belongs to: "link_2 vs working_table", "tool:holder vs die",
  // "link_1 vs link_4".
  std::string partPair(const CellContact& c) const;

  struct Impl;

 private:
  template <class Visit>
  void visitCandidates(const Eigen::VectorXd& q, double clearance, CellCollisionData& data,
                       Visit&& visit) const;
  bool query(const Eigen::VectorXd& q, double clearance, CellCollisionData& data,
             std::vector<CellContact>* contacts) const;
  void ignoreAlwaysColliding();

  const RobotModel& robot_;
  CellCollisionOptions options_;
  Iso3 X_WB_;
  std::vector<RobotPiece> robot_pieces_;
  std::vector<std::string> static_names_;  // "part#piece"
  std::vector<std::pair<int, int>> self_pairs_;
  std::vector<IgnoredPair> ignored_self_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace props
