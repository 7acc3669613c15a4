#pragma once
// The cell in Bullet (3.24, single precision): the robot as a fixed-base btMultiBody built from
// the project's RobotModel (one body per chain joint, at its links' combined centre of mass and
// principal axes), the polishing tool as a prismatic link between flange and tip with a spring
// (stiffness, preload, damping) applied as a joint force every substep and stroke limits, the die
// as a static triangle mesh (a ball tip meets its exact surface instead, where one is given: see
// ContactSurface), and tables and stands as static convex hulls.
//
// Only the tip collides, with the die and the static parts (collision filtering); the arm's
// links carry their convex pieces for display but collide with nothing: collision checking is
// the pierce-point checker's job. The arm joints follow commanded positions and velocities
// through btMultiBodyJointMotor constraints, with the inverse dynamics of the commanded motion
// as a feedforward torque; feedforward and servo together within each joint's effort.
//
// Bullet is hidden behind this class: nothing outside twin/physics includes its headers.

#include <memory>
#include <vector>

#include "twin/core/mesh.h"
#include "twin/core/robot.h"
#include "twin/core/workcell.h"

namespace props {

struct PhysicsOptions {
  double substep_hz = 1000.0;
  double gravity_m_s2 = 9.81;          // along the world's -z
  double tip_mass_kg = 0.5;            // the tool's moving part: tip and slide
  bool tip_weight_compensated = true;  // the tool's actuator carries its own moving weight
  double tool_body_mass_kg = 3.0;      // holder and spindle, on the flange
  double disc_thickness_m = 0.005;     // a disc tip's thickness along the axis
  double friction = 0.2;               // tip on die (and on the static parts)
  int solver_iterations = 20;
  // Bullet's internal-edge utility on the die mesh: a tip sliding over the edge between two
  // triangles of one smooth surface sees the surface's normal, not the edge's.
  bool smooth_internal_edges = true;
  double default_link_mass_kg = 1.0;  // for links without an <inertial>
  // How far apart the tip and the die may be for Bullet to make (speculatively) or keep a
  // contact point: the manifolds' contact breaking threshold (0: Bullet's own, 0.2 mm for a 5 mm
  // ball). Wider, and neighbouring facets of the die mesh crowd the tip's four-point manifold,
  // its points are replaced substep after substep and the force spikes; narrower, and a sliding
  // contact's point is dropped so soon that a ball crossing the edge between two coplanar
  // triangles loses contact for a substep. Measured (default scenario, spring-model RMS error;
  // flat-plate test): 0.2 mm 0.276 N, passes; 0.15 mm 0.194 N, passes; 0.12 mm 0.183 N and
  // 0.1 mm 0.155 N, but the plate test loses contact on an edge. simulateRun raises it with the
  // feed (SimulationOptions::contact_travel_substeps).
  double contact_distance_m = 1.5e-4;
  // Bullet's own thresholds for the internal-edge map (the benchmark's "before": an empty map
  // on triangles with legs under about 10 mm); false: thresholds scaled to the die's triangles.
  bool bullet_edge_thresholds = false;
  // Each arm joint gets the inverse dynamics of its commanded motion as a feedforward torque
  // (recursive Newton-Euler on the bodies Bullet simulates), the servo the rest of its effort.
  bool feedforward = true;
};

// The tool and contact state after a substep. Forces are the contact impulses of the substep
// divided by its length; "on the die" is minus the force on the tip.
struct PhysicsState {
  Eigen::VectorXd q;           // the arm's joints
  double compression_m = 0.0;  // of the tool's prismatic joint (0: on the outer stop)
  double compression_rate_m_s = 0.0;
  Iso3 X_WF = Iso3::Identity();     // flange (the chain's tip link)
  Vec3 axis_W = Vec3::UnitZ();      // tool axis, flange to tip
  Vec3 f_W_die = Vec3::Zero();      // total contact force on the die and static parts
  int contacts = 0;                 // contact points carrying force
  Vec3 p_W_contact = Vec3::Zero();  // their force-weighted mean
  Vec3 n_W_contact = Vec3::Zero();  // their normals' force-weighted mean, out of the die (unit)
};

class ContactSurface;

class PhysicsCell {
 public:
  // die_W: the die's mesh in the world frame (may be empty). exact: the die's exact surface in
  // the same place (not owned; may be null), which a ball tip meets instead of the mesh wherever
  // it has a foot point. Throws InputError for a tool whose compliance is unusable (zero axis,
  // stroke or stiffness not positive).
  PhysicsCell(const RobotModel& robot, const Workcell& cell, const TriangleMesh& die_W,
              const PhysicsOptions& options = {}, ContactSurface* exact = nullptr);
  ~PhysicsCell();
  PhysicsCell(const PhysicsCell&) = delete;
  PhysicsCell& operator=(const PhysicsCell&) = delete;

  double substep_s() const;

  // Puts the arm at q at rest, the tool on its outer stop.
  void reset(const Eigen::VectorXd& q);

  // One substep: each arm motor drives its joint to reach q_target + qd_target * dt at the
  // substep's end, and the tool's spring pushes the tip out.
  void step(const Eigen::VectorXd& q_target, const Eigen::VectorXd& qd_target);
  // The same with the commanded acceleration at the substep's end, for the feedforward.
  void step(const Eigen::VectorXd& q_target, const Eigen::VectorXd& qd_target,
            const Eigen::VectorXd& qdd_target);

  // The last substep's feedforward torques and the servos' torques (their impulses over the
  // substep), per arm joint; and the inverse dynamics at a state (gravity included).
  Eigen::VectorXd feedforwardTorques() const;
  Eigen::VectorXd servoTorques() const;
  Eigen::VectorXd inverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  const Eigen::VectorXd& qdd) const;

  // The state after the last substep, into a preallocated `state`.
  void read(PhysicsState& state) const;

  // Poses of the robot's links (RobotModel::links order) in the world, as simulated.
  void linkPoses(std::vector<Iso3>& X_WL) const;
  // The tip body's centre (sphere centre, disc centre) in the world.
  Vec3 tipCentre() const;

  // Whether the tip meets the exact surface, and the substeps so far in which its contact came
  // from the exact surface and from the mesh (where the exact surface had no foot).
  bool exactContact() const;
  long exactContactSubsteps() const;
  long meshContactSubsteps() const;

  // Sets the tool's compression directly (tests of the kinematics).
  void setCompression(double x_m);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace props
