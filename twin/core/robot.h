#pragma once
// A robot: its kinematic chain in ZRP form and its links' collision geometry as unions of convex
// polyhedra. Built by an adapter (URDF); everything here is independent of the file format.

#include <string>
#include <vector>

#include "twin/core/kinematics.h"
#include "twin/core/polyhedron.h"

namespace props {

// How one collision element of a link became polyhedra, for reports.
struct CollisionSource {
  std::string kind;      // box, cylinder, sphere, mesh
  std::string file;      // resolved mesh path, empty for primitives
  int pieces = 0;        // convex polyhedra made from it
  bool closed = false;   // a mesh that is a closed 2-manifold (its volume is meaningful)
  double concavity = 0;  // 1 - mesh volume / hull volume (closed meshes), else 0
};

struct RobotLink {
  std::string name;
  // The link moves with joints 0..moved_by (screwProduct(chain, q, moved_by + 1)); -1: fixed to
  // the base.
  int moved_by = -1;
  Iso3 X_BL0 = Iso3::Identity();  // link frame in the base frame at q = 0
  ConvexUnion collision_L;        // in the link frame
  // Mass properties from the URDF's <inertial> (zero when it has none): the centre of mass in
  // the link frame and the inertia about it, in the link frame's axes.
  double mass_kg = 0.0;
  Vec3 p_LCm = Vec3::Zero();
  Mat3 I_Cm_L = Mat3::Zero();
  std::vector<CollisionSource> sources;
  std::vector<std::string> missing_visual_meshes;  // tolerated, reported
};

// Where a chain joint sits in its file, at q = 0 in the base frame: what calibration needs to
// write a corrected joint origin back (X_PJ = X_BP0^-1 X_BJ0 is the URDF's <origin>).
struct ChainJointFrames {
  std::string parent_link, child_link;
  Iso3 X_BP0 = Iso3::Identity();  // the parent link's frame
  Iso3 X_BJ0 = Iso3::Identity();  // the joint's frame, which is the child link's
  Vec3 axis_J = Vec3::UnitZ();    // the unit axis in the joint frame
};

struct RobotModel {
  std::string name;
  std::string source_file;
  KinematicChain chain;
  std::vector<ChainJointFrames> joint_frames;  // one per chain joint, in chain order
  // The base, the chain's links and what is fixed to them, sorted by moved_by (chain order).
  std::vector<RobotLink> links;

  // Pose of each link in the base frame at q, written into X_BL (resized to links.size()).
  void linkPoses(const Eigen::VectorXd& q, std::vector<Iso3>& X_BL) const;
};

// Distances between the last three joint axes, the test of a spherical wrist: all zero when the
// axes meet in one point. Defined for chains of at least 3 joints (NaN otherwise).
struct WristAxisDistances {
  double d45 = 0.0, d56 = 0.0, d46 = 0.0;
  bool spherical(double tolerance = 1e-9) const;
};
WristAxisDistances wristAxisDistances(const KinematicChain& chain);

}  // namespace props
