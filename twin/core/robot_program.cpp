#include "twin/core/robot_program.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "twin/core/ik.h"

namespace props {

namespace {

// The peak joint speed of an eased move (1.5 x the mean) against each joint's limit: the
// largest share, at least a thousandth and at most all of it.
double easedSpeedFraction(const KinematicChain& chain, const Eigen::VectorXd& dq, double time_s) {
  double fraction = 0.0;
  for (int j = 0; j < chain.dof(); ++j) {
    const double limit = chain.joints[j].limits.velocity;
    if (limit > 0.0 && time_s > 0.0) {
      fraction = std::max(fraction, 1.5 * std::abs(dq[j]) / (time_s * limit));
    }
  }
  return std::clamp(fraction, 1e-3, 1.0);
}

std::string pathComment(const TrajectoryKnot& k, const std::vector<int>& path_faces) {
  std::string c = "path " + std::to_string(k.path);
  if (k.path >= 0 && std::size_t(k.path) < path_faces.size() && path_faces[k.path] >= 0) {
    c = "face " + std::to_string(path_faces[k.path]) + ", " + c;
  }
  return c + ", pass " + std::to_string(k.pass);
}

}  // namespace

RobotProgram buildRobotProgram(const Trajectory& trajectory, const KinematicChain& chain,
                               const Iso3& X_WB, const Iso3& X_WD, const Iso3& X_FT,
                               const Iso3& X_TC, const std::vector<int>& path_faces,
                               const ProgramOptions& options) {
  RobotProgram program;
  program.X_FC = X_FT * X_TC;
  program.X_BU = X_WB.inverse() * X_WD;
  program.tool_mass_kg = options.tool_mass_kg;
  program.tool_com_F = X_FT * options.tool_com_T;
  program.tool_output = options.tool_output;
  const IkSolver solver(chain);
  const Iso3 X_UB = program.X_BU.inverse();
  const auto& knots = trajectory.knots;
  bool tool_on = false;
  int last_path = -2, last_pass = -1;
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const TrajectoryKnot& kn = knots[k];
    if (kn.q.size() != chain.dof()) {
      throw std::invalid_argument("knot " + std::to_string(k) + ": expected " +
                                  std::to_string(chain.dof()) + " joint values, got " +
                                  std::to_string(kn.q.size()));
    }
    ProgramMove m;
    m.q = kn.q;
    m.X_BC = forwardKinematics(chain, kn.q) * program.X_FC;
    m.X_UC = X_UB * m.X_BC;
    m.config = solver.configOf(kn.q);
    m.kind = kn.kind;
    m.path = kn.path;
    m.pass = kn.pass;
    m.point = kn.point;
    // A joint move where the trajectory moves in joint space, and where it holds still (a dwell,
    // a settle): a hold is exactly the joints it holds, where a Cartesian target at a singular
    // wrist (a mid-range home has q5 = 0) would read back onto other joints.
    m.joint = k == 0 || kn.eased || kn.q == knots[k - 1].q;
    if (k > 0) {
      const TrajectoryKnot& before = knots[k - 1];
      m.time_s = kn.t_s - before.t_s;
      if (m.joint) {
        m.joint_speed_fraction = easedSpeedFraction(chain, kn.q - before.q, m.time_s);
      } else {
        const double d = (m.X_BC.translation() - program.moves.back().X_BC.translation()).norm();
        m.speed_m_per_s = m.time_s > 0.0 ? d / m.time_s : 0.0;
      }
    } else {
      m.joint_speed_fraction = 0.1;  // to the start, from wherever the arm stands
    }
    // A polish point blends into the next one of the same pass; everything else stops.
    const bool blends = kn.kind == MoveKind::kPolish && k + 1 < knots.size() &&
                        knots[k + 1].kind == MoveKind::kPolish && knots[k + 1].pass == kn.pass &&
                        knots[k + 1].path == kn.path;
    m.zone_m = blends ? options.polish_zone_m : 0.0;
    // The tool on before a path's first approach, off after its last retract.
    if (kn.kind == MoveKind::kApproach && !tool_on) {
      program.steps.push_back({ProgramStep::Type::kToolOn, -1, ""});
      tool_on = true;
    }
    if (kn.path >= 0 && (kn.path != last_path || kn.pass != last_pass) &&
        kn.kind != MoveKind::kLink) {
      program.steps.push_back({ProgramStep::Type::kComment, -1, pathComment(kn, path_faces)});
      last_path = kn.path;
      last_pass = kn.pass;
    }
    program.steps.push_back({ProgramStep::Type::kMove, static_cast<int>(program.moves.size()), ""});
    program.moves.push_back(std::move(m));
    const bool path_ends = k + 1 == knots.size() || knots[k + 1].path != kn.path;
    if (tool_on && kn.kind == MoveKind::kRetract && path_ends) {
      program.steps.push_back({ProgramStep::Type::kToolOff, -1, ""});
      tool_on = false;
    }
  }
  if (tool_on) program.steps.push_back({ProgramStep::Type::kToolOff, -1, ""});
  return program;
}

}  // namespace props
