#pragma once
// The robot-independent program (the paper's good-path data, before it is translated into a
// controller's language, twin/export): the run's one trajectory as motion instructions. Joint
// moves where the trajectory moves in joint space (to and from home, between paths); linear
// moves through TCP poses in the work object (the die's frame) everywhere else; the tool (its
// TCP on the flange and its mass), the work object in the robot's base frame, the force tool
// switched on before each path and off after it, and comments naming the face, path and pass.
//
// The joints are the truth: every Cartesian target is forward kinematics of the good path's
// joints (not the commanded pose, which the IK met to its tolerance only), so a controller that
// decodes a target with its configuration flags lands on the same joints.

#include <optional>
#include <string>
#include <vector>

#include "twin/core/kinematics.h"
#include "twin/core/tool_path.h"
#include "twin/core/trajectory.h"
#include "twin/core/virtual_robot.h"

namespace props {

struct ProgramMove {
  bool joint = false;               // a joint move (the target is q); else linear to X_UC
  Eigen::VectorXd q;                // the good path's joints at the target
  Iso3 X_BC = Iso3::Identity();     // the TCP in the robot's base frame: FK(q) X_FC
  Iso3 X_UC = Iso3::Identity();     // the same in the work object
  std::optional<ArmConfig> config;  // the branch of q (arms with a closed-form start)
  double speed_m_per_s = 0.0;       // linear: the TCP's speed on the move
  double time_s = 0.0;              // the move's duration in the trajectory
  double joint_speed_fraction = 0;  // joint: the peak of the slowest joint, of its limit
  double zone_m = 0.0;              // blending: 0 stops at the target (fine)
  MoveKind kind = MoveKind::kLink;
  int path = -1, pass = 0, point = -1;
};

// One instruction: a move, the force tool switched on or off, or a comment.
struct ProgramStep {
  enum class Type { kMove, kToolOn, kToolOff, kComment };
  Type type = Type::kMove;
  int move = -1;        // kMove: index into RobotProgram::moves
  std::string comment;  // kComment: free text (each language makes it safe)
};

struct RobotProgram {
  std::string name;    // the program's name before a language makes it safe
  std::string header;  // who made it from what (run, task, scenario, trajectory sha256)
  std::string robot;   // the robot's name
  bool validated = false;
  std::string validation;        // "validated" or why not
  Iso3 X_FC = Iso3::Identity();  // TCP on the flange (the chain's tip)
  double tool_mass_kg = 0.0;
  Vec3 tool_com_F = Vec3::Zero();  // the tool's centre of mass on the flange
  Iso3 X_BU = Iso3::Identity();    // the work object (die frame) in the robot's base frame
  int tool_output = 1;             // the digital output that switches the force tool
  std::vector<ProgramMove> moves;
  std::vector<ProgramStep> steps;

  int dof() const { return moves.empty() ? 0 : static_cast<int>(moves.front().q.size()); }
};

struct ProgramOptions {
  double polish_zone_m = 0.0005;       // blending between polish points (a pass ends at rest)
  double tool_mass_kg = 3.5;           // holder, spindle and slide (the physics twin's masses)
  Vec3 tool_com_T = Vec3(0, 0, 0.08);  // in the tool frame
  int tool_output = 1;
};

// The program of a trajectory: knot 0 as a joint move to the start, each later knot the target
// of one move (eased knots and holds, a knot at the joints of the one before: joint moves; the
// rest linear), the tool on before each path's first
// approach and off after its last retract. X_WB, X_WD: the robot's base and the die in the world;
// X_FT, X_TC the tool on the flange and its TCP; path_faces[p] the die face path p polishes (-1
// or absent: none named). Throws std::invalid_argument for knots whose joint count is not the
// chain's.
RobotProgram buildRobotProgram(const Trajectory& trajectory, const KinematicChain& chain,
                               const Iso3& X_WB, const Iso3& X_WD, const Iso3& X_FT,
                               const Iso3& X_TC, const std::vector<int>& path_faces,
                               const ProgramOptions& options);

}  // namespace props
