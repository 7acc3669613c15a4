#pragma once
// Inverse kinematics for any 6-joint arm, as the paper does it: the near-position start (the
// virtual simple robot's closed-form branches, virtual_robot.h) and the deviation-function
// minimizing method (Kazerounian 1987), which sets one joint at a time to the exact minimizer of
// a weighted position + orientation deviation, without inverting a Jacobian. Near the solution a
// damped Newton refinement (Levenberg-Marquardt on the geometric Jacobian) finishes in a few
// steps; wherever it stalls (singular wrist, joint limits) the deviation sweeps take over again.
//
// Unreachable poses and poses off the requested branch are results (ok = false), not exceptions.

#include <optional>
#include <vector>

#include "twin/core/virtual_robot.h"

namespace props {

struct IkOptions {
  double tolerance = 1e-5;          // ok: position error <= tol (m) and rotation error <= tol (rad)
  std::optional<ArmConfig> config;  // the branch to solve on; empty: nearest the seed
  bool near_position = true;        // start from the virtual robot's branches (6R arms)
  bool refine = true;               // damped Newton near the solution
  int max_newton_iterations = 30;
  int max_sweeps = 400;   // deviation-function sweeps per attempt
  int max_restarts = 24;  // deterministic restarts after the branches fail
  // solve: last, the full method (Newton between deviation sweeps) from every start, for poses
  // that Newton alone does not reach. false: give up after the Newton starts and restarts (a
  // survey of many poses, where a failure is an answer: planners/layout.h).
  bool sweep_fallback = true;
  // solve: Newton from at most this many of the virtual robot's branches, nearest the seed first
  // (0: every branch), and as many corrected ones.
  int max_branches = 0;
  // solveAxisStep: the largest move per call along the free roll towards the middle of the
  // joint ranges (0: the least joint motion only).
  double limit_margin_step_rad = 0.005;
};

enum class IkStatus {
  kSolved,
  kNotConverged,  // no attempt reached the tolerance
  kBranchChange,  // path mode: the pose is reachable only on another branch
  kOutOfReach,    // the wrist centre lies beyond the arm's reach (or inside its inner shell)
  kJointLimits,   // the pose is met, but only with a joint outside its limits
  kSingular,      // no start met it, and the nearest attempt is a singular configuration (the arm
                  // stretched at the edge of its workspace, a wrist or shoulder singularity)
};
const char* toString(IkStatus status);

struct IkResult {
  bool ok = false;
  IkStatus status = IkStatus::kNotConverged;
  Eigen::VectorXd q;
  int iterations = 0;  // Newton steps plus deviation sweeps
  double position_error_m = 0.0;
  double rotation_error_rad = 0.0;
  double reach_gap_m = 0.0;  // kOutOfReach: how far the wrist centre is beyond reach
  int limit_joint = -1;      // kJointLimits: the joint out of its limits, and its value
  double limit_value = 0.0;
  // kSingular: the joints that move together without moving the tool at the nearest attempt
  // (the large entries of the Jacobian's last right singular vector, its position rows over the
  // arm's reach) and its smallest singular value over its largest.
  std::vector<int> singular_joints;
  double singular_ratio = 0.0;
};

// Why an IK result is not a solution, for a person: "out of reach by 0.31 m (the wrist centre
// beyond the arm's reach)", "joint_4 would be at 200.0 deg, outside its limits [-190, 190] deg",
// "no start met the tolerance: position error 1.17e-05 m, rotation 3e-07 rad (tolerance
// 1e-05)", "reachable only on another branch", "the nearest attempt (0.614 mm, 4.4e-05 rad off)
// is singular: joint_2, joint_3 move the tool nowhere (the edge of the workspace, or a
// singular wrist or shoulder)".
std::string describeIkFailure(const IkResult& r, const KinematicChain& chain, double tolerance);

// The solver: a constant chain and its virtual robot, with a workspace. One per thread.
class IkSolver {
 public:
  // Throws std::invalid_argument for a chain without joints.
  explicit IkSolver(const KinematicChain& chain);

  const KinematicChain& chain() const { return chain_; }
  bool hasNearPosition() const { return virtual_.has_value(); }
  const VirtualRobot* virtualRobot() const { return virtual_ ? &*virtual_ : nullptr; }

  // One pose, seeded by `seed` (which also picks the branch when options.config is empty). In
  // order, until one is ok: Newton from each branch of the virtual robot (nearest the seed
  // first), more Newton from the best of them, Newton from the position-deviation-corrected
  // branches, then the seed and deterministic restarts (Newton, continuation), and last the
  // deviation sweeps from all of these. With options.refine = false only the sweeps run.
  IkResult solve(const Iso3& X_BT, const Eigen::VectorXd& seed, const IkOptions& options);

  // A path step: seeded by the previous solution, and never onto another branch. With the
  // solution before it too, the start is extrapolated (a predictor-corrector continuation), which
  // carries the path through near-singular wrists where the pose alone leaves joints 4 and 6
  // undetermined.
  IkResult solveStep(const Iso3& X_BT, const Eigen::VectorXd& previous, const IkOptions& options,
                     const Eigen::VectorXd* before_previous = nullptr);

  // Path mode for a tool that may turn freely about its axis (a spindle, a ball or disc tip):
  // the point X_TC * origin at p_B with the unit axis X_TC.linear() * axis_C along axis_B, the
  // roll about that axis left free. Damped least squares from `previous` on this five-dimensional
  // task takes the least joint motion, so the wrist passes near its singularity (q5 = 0) without
  // the half turn a fixed roll would force on joints 4 and 6 (where q5 passes 0 itself, this
  // task is singular too: joint 4 must turn first). ok is false (kNotConverged) when no
  // solution within the joint limits meets options.tolerance.
  IkResult solveAxisStep(const Vec3& p_B, const Vec3& axis_B, const Iso3& X_TC, const Vec3& axis_C,
                         const Eigen::VectorXd& previous, const IkOptions& options);

  // The branch of a configuration (front/back, up/down, noflip/flip); nullopt without a
  // virtual robot.
  std::optional<ArmConfig> configOf(const Eigen::VectorXd& q) const;

  // --- The pieces, for studies such as the paper's Fig. 8 ---

  // The near-position start on one branch: the virtual robot's solution nearest the seed (or
  // on options.config), corrected `corrections` times by the real arm's position deviation.
  // False when the virtual robot has no solution there.
  bool nearPosition(const Iso3& X_BT, const Eigen::VectorXd& seed,
                    const std::optional<ArmConfig>& config, int corrections, Eigen::VectorXd& q);

  // Deviation-function sweeps from q until max(position, rotation error) <= criterion; returns
  // the sweeps used (max_sweeps + 1 when it did not converge).
  int deviationSweeps(const Iso3& X_BT, Eigen::VectorXd& q, double criterion, int max_sweeps);

  // Damped Newton (Levenberg-Marquardt) steps from q until both errors are <= tolerance; adds
  // the steps taken to `iterations`. False when it stalls or runs out of steps.
  bool newtonRefine(const Iso3& X_BT, Eigen::VectorXd& q, double tolerance, int max_iterations,
                    int& iterations) {
    return newton(X_BT, q, tolerance, max_iterations, iterations, 1e-12, 1.0);
  }

  // How far the pose's wrist centre lies outside the shell the arm's wrist centre can reach
  // (0 inside it; the wrist shifts of an offset wrist allowed for): a necessary test, so a
  // positive gap proves the pose unreachable. Always 0 without a virtual robot.
  double reachGap(const Iso3& X_BT) const;

  // Pose error of q: position (m) and rotation angle (rad).
  void poseError(const Iso3& X_BT, const Eigen::VectorXd& q, double& position_m,
                 double& rotation_rad) const;

 private:
  // The kOutOfReach result (at q) when reachGap(X_BT) is positive.
  std::optional<IkResult> outOfReach(const Iso3& X_BT, const Eigen::VectorXd& q) const;
  // A not-converged result whose joints are a singular configuration becomes kSingular.
  void markSingular(IkResult& r) const;
  bool attempt(const Iso3& X_BT, Eigen::VectorXd& q, const IkOptions& options, int& iterations,
               bool tracking = false);
  // Levenberg-Marquardt: (J^T J + lambda (1 + diag J^T J)) dq = J^T e, lambda >= lambda_min,
  // steps capped at max_step per joint. A floor on lambda keeps near-singular directions still:
  // in path mode the solution nearest the previous one is the one wanted.
  bool newton(const Iso3& X_BT, Eigen::VectorXd& q, double tolerance, int max_iterations,
              int& iterations, double lambda_min, double max_step, bool clamp = true);
  void sweep(const Iso3& X_BT, Eigen::VectorXd& q);
  bool continuation(const Iso3& X_BT, Eigen::VectorXd& q, double tolerance, int& iterations);
  bool wrapIntoLimits(Eigen::VectorXd& q, const Eigen::VectorXd& reference) const;
  void clampToLimits(Eigen::VectorXd& q) const;
  IkResult finish(const Iso3& X_BT, const Eigen::VectorXd& q, int iterations,
                  const IkOptions& options) const;
  // solve's phases, over one solve's state (defined in ik.cpp).
  struct SolveState;
  void noteLimits(SolveState& state, const IkResult& r) const;
  bool tryFrom(SolveState& state, Eigen::VectorXd q);
  void freeNewton(SolveState& state, Eigen::VectorXd& q, int max_iterations);
  void branchStarts(SolveState& state);
  std::optional<IkResult> newtonFromStarts(SolveState& state);
  std::optional<IkResult> newtonFromCorrectedBranches(SolveState& state);
  std::optional<IkResult> newtonFromRestarts(SolveState& state);
  // solveAxisStep's task error and its Levenberg-Marquardt steps (the task defined in ik.cpp).
  struct AxisTask;
  double axisTaskError(AxisTask& task, const Eigen::VectorXd& q, bool with_jacobian,
                       double& position, double& angle);
  bool axisTaskNewton(AxisTask& task, IkResult& r, const IkOptions& options);

  KinematicChain chain_;
  std::optional<VirtualRobot> virtual_;
  // The reach shell (reachGap): the wrist centre's distance from a point S on axis 2 lies in
  // [reach_min_, reach_max_] over joint 3's range; S turns on a circle (radius s_rho_, height
  // s_z_) about axis 1.
  double reach_min_ = 0.0, reach_max_ = 0.0, s_rho_ = 0.0, s_z_ = 0.0, reach_slack_ = 0.0;
  double reach_m_ = 1.0;     // the arm's size: its joints' and tip's distance from joint 1
  double w_position_ = 1.0;  // deviation weights: 1/m^2 and 1/rad^2
  double w_rotation_ = 1.0;
  // Workspace (no allocation per pose).
  std::vector<VirtualSolution> solutions_;
  std::vector<VirtualSolution> branches_;  // the virtual robot's solutions for the pose at hand
  std::vector<Iso3> suffix_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_, J_trial_;
};

// Path mode as one object (props ik --path): each pose a step from the last solution
// (solveStep, extrapolated from the two before it); a failed step keeps the previous joints and
// breaks the extrapolation. The first pose: with `start_is_a_solution_near` (the caller's own
// joints, e.g. the pose before the path) a step from `start` first, so the path begins on the
// solution nearest its start and not on another of the arm's solutions that the single-pose
// solve may find first (on offset-wrist arms its nearest branch of the virtual robot converges
// to a solution up to pi away); else, or when that step fails, solve() seeded by `start`.
class IkPath {
 public:
  IkPath(IkSolver& solver, const Eigen::VectorXd& start, const IkOptions& options,
         bool start_is_a_solution_near)
      : solver_(solver), options_(options), previous_(start), near_(start_is_a_solution_near) {}

  IkResult next(const Iso3& X_BT);

 private:
  IkSolver& solver_;
  IkOptions options_;
  Eigen::VectorXd previous_, before_;
  bool near_, first_ = true, have_before_ = false;
  int solved_ = 0;
};

}  // namespace props
