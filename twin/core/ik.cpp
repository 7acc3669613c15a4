#include "twin/core/ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace props {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
constexpr double kPi = kTwoPi / 2.0;
// In path mode a step this small is continuous even where the branch label flips (crossing a
// singular wrist); larger steps must stay on the previous branch.
constexpr double kContinuousStep = 0.1;
// Largest joint change of one Newton step of solveAxisStep: far steps overshoot near singularities.
constexpr double kMaxAxisStepRad = 0.1;
// Newton from a good start converges in a handful of steps; the first pass over the branches
// gives up on one after this many, before trying the slower full method.
constexpr int kQuickNewtonIterations = 12;

using Mat6 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 12, 12>;
using Vec6n = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12, 1>;

// The rotation vector of R (axis times angle), accurate near 0 and near pi.
Vec3 rotationVector(const Mat3& R) {
  const Vec3 w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double s = 0.5 * w.norm();
  const double c = 0.5 * (R.trace() - 1.0);
  if (c < -0.99) {
    const Eigen::AngleAxisd aa(R);
    return aa.axis() * aa.angle();
  }
  const double angle = std::atan2(s, c);
  return s < 1e-15 ? Vec3(0.5 * w) : Vec3(w * (0.5 * angle / s));
}

// e = [p_t - p; rotation vector of R_t R^T]: the twist that would close the gap, base frame.
Eigen::Matrix<double, 6, 1> poseErrorVector(const Iso3& X_target, const Iso3& X) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = X_target.translation() - X.translation();
  e.tail<3>() = rotationVector(X_target.linear() * X.linear().transpose());
  return e;
}

// A small deterministic generator, so that restarts repeat bit for bit.
struct SplitMix {
  std::uint64_t state;
  double uniform() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
  }
};

}  // namespace

const char* toString(IkStatus status) {
  switch (status) {
    case IkStatus::kSolved:
      return "solved";
    case IkStatus::kNotConverged:
      return "not_converged";
    case IkStatus::kBranchChange:
      return "branch_change";
    case IkStatus::kOutOfReach:
      return "out_of_reach";
    case IkStatus::kJointLimits:
      return "joint_limits";
    case IkStatus::kSingular:
      return "singular";
  }
  return "?";
}

std::string describeIkFailure(const IkResult& r, const KinematicChain& chain, double tolerance) {
  std::ostringstream m;
  m.precision(3);
  switch (r.status) {
    case IkStatus::kSolved:
      m << "solved";
      break;
    case IkStatus::kOutOfReach:
      m << "out of reach by " << r.reach_gap_m << " m (the wrist centre beyond the arm's reach)";
      break;
    case IkStatus::kJointLimits: {
      const JointLimits& l = chain.joints.at(static_cast<std::size_t>(r.limit_joint)).limits;
      m << chain.joints[r.limit_joint].name << " would be at " << r.limit_value * 180.0 / kPi
        << " deg, outside its limits [" << l.lower * 180.0 / kPi << ", " << l.upper * 180.0 / kPi
        << "] deg";
      break;
    }
    case IkStatus::kBranchChange:
      m << "reachable only on another branch (the arm would have to turn over)";
      break;
    case IkStatus::kNotConverged:
      m << "no start met the tolerance: position error " << r.position_error_m << " m, rotation "
        << r.rotation_error_rad << " rad (tolerance " << tolerance << ")";
      break;
    case IkStatus::kSingular: {
      m << "the nearest attempt (" << r.position_error_m * 1e3 << " mm, " << r.rotation_error_rad
        << " rad off) is singular: ";
      for (std::size_t i = 0; i < r.singular_joints.size(); ++i) {
        m << (i ? ", " : "")
          << chain.joints.at(static_cast<std::size_t>(r.singular_joints[i])).name;
      }
      m << (r.singular_joints.size() == 1 ? " moves" : " move")
        << " the tool nowhere (the edge of the workspace, or a singular wrist or shoulder)";
      break;
    }
  }
  return m.str();
}

IkSolver::IkSolver(const KinematicChain& chain) : chain_(chain) {
  if (chain_.dof() == 0) throw std::invalid_argument("the chain has no joints to solve for");
  if (VirtualRobot::applicable(chain_)) virtual_.emplace(chain_);
  // Deviation weights: a rotation of 1 rad counts as much as a displacement of an eighth of the
  // arm's size. Measured on the Nachi-like arm (100 poses from the near position): weights of
  // 1, 4, 16, 64 and 256 / reach^2 converged to 1e-8 for 63, 79, 84, 85 and 86 % of the poses
  // within 3,000 sweeps, in 734, 582, 320, 226 and 264 sweeps on average.
  double reach = 0.0;
  for (const ZrpJoint& j : chain_.joints)
    reach = std::max(reach, (j.b_B - chain_.joints[0].b_B).norm());
  reach = std::max({reach, (chain_.X_BT0.translation() - chain_.joints[0].b_B).norm(), 0.1});
  reach_m_ = reach;
  w_position_ = 64.0 / (reach * reach);
  w_rotation_ = 1.0;
  suffix_.resize(chain_.dof());
  J_.resize(6, chain_.dof());
  // The reach shell of the virtual robot's wrist centre. S on axis 2 lies on axis 2, so the
  // distance |W - S| does not change with joint 2 (nor with 1, which turns both): it is a
  // function of joint 3 alone, sampled over its range every 0.05 degree.
  if (virtual_) {
    const KinematicChain& v = virtual_->virtualChain();
    const ZrpJoint &j1 = v.joints[0], &j2 = v.joints[1], &j3 = v.joints[2];
    const Vec3 S = j2.b_B;
    const JointLimits& l3 = j3.limits;
    const double lo = l3.bounded ? l3.lower : -kPi, hi = l3.bounded ? l3.upper : kPi;
    const int n = std::max(2, static_cast<int>((hi - lo) / (0.05 * kPi / 180.0)));
    reach_min_ = std::numeric_limits<double>::infinity();
    reach_max_ = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double q3 = lo + (hi - lo) * i / n;
      const double d = (jointScrew(j3, q3) * virtual_->wristCenter() - S).norm();
      reach_min_ = std::min(reach_min_, d);
      reach_max_ = std::max(reach_max_, d);
    }
    const Vec3 r = S - j1.b_B;
    s_z_ = r.dot(j1.u_B);
    s_rho_ = (r - s_z_ * j1.u_B).norm();
    // Sampling misses at most a chord's sagitta. The real arm's tip is off the virtual one's by
    // at most twice the wrist shifts: a turn about an axis moved by d moves a point by (R - I) d.
    const double step = (hi - lo) / n;
    reach_slack_ =
        reach_max_ * step * step + 2.0 * (virtual_->shift5() + virtual_->shift6()) + 1e-6;
  }
}

double IkSolver::reachGap(const Iso3& X_BT) const {
  if (!virtual_) return 0.0;
  const ZrpJoint& j1 = virtual_->virtualChain().joints[0];
  const Vec3 W = X_BT * virtual_->wristInTip();
  const Vec3 r = W - j1.b_B;
  const double z = r.dot(j1.u_B);
  const double rho = (r - z * j1.u_B).norm();
  // Nearest and farthest points of S's circle.
  const double near = std::hypot(rho - s_rho_, z - s_z_), far = std::hypot(rho + s_rho_, z - s_z_);
  const double gap = std::max(near - reach_max_, reach_min_ - far) - reach_slack_;
  return std::max(gap, 0.0);
}

std::optional<ArmConfig> IkSolver::configOf(const Eigen::VectorXd& q) const {
  if (!virtual_) return std::nullopt;
  return virtual_->configOf(q);
}

void IkSolver::poseError(const Iso3& X_BT, const Eigen::VectorXd& q, double& position_m,
                         double& rotation_rad) const {
  const Iso3 X = forwardKinematics(chain_, q);
  position_m = (X.translation() - X_BT.translation()).norm();
  rotation_rad = rotationDistance(X.linear(), X_BT.linear());
}

void IkSolver::clampToLimits(Eigen::VectorXd& q) const {
  for (int k = 0; k < chain_.dof(); ++k) {
    const JointLimits& lim = chain_.joints[k].limits;
    if (lim.bounded) q[k] = std::clamp(q[k], lim.lower, lim.upper);
  }
}

bool IkSolver::wrapIntoLimits(Eigen::VectorXd& q, const Eigen::VectorXd& reference) const {
  bool inside = true;
  for (int k = 0; k < chain_.dof(); ++k) {
    const ZrpJoint& j = chain_.joints[k];
    if (j.type != JointType::kRevolute) continue;
    // Of q_k + 2 pi m, the one inside the limits nearest the reference.
    const double m0 = std::round((reference[k] - q[k]) / kTwoPi);
    double best = q[k] + m0 * kTwoPi;
    double best_gap = j.limits.bounded ? std::numeric_limits<double>::infinity() : 0.0;
    if (j.limits.bounded) {
      for (int dm = -2; dm <= 2; ++dm) {
        const double v = q[k] + (m0 + dm) * kTwoPi;
        if (v < j.limits.lower || v > j.limits.upper) continue;
        const double gap = std::abs(v - reference[k]);
        if (gap < best_gap) {
          best_gap = gap;
          best = v;
        }
      }
      if (!std::isfinite(best_gap)) inside = false;
    }
    q[k] = best;
  }
  return inside;
}

bool IkSolver::newton(const Iso3& X_BT, Eigen::VectorXd& q, double tolerance, int max_iterations,
                      int& iterations, double lambda_min, double max_step, bool clamp) {
  const int n = chain_.dof();
  Iso3 X;
  forwardKinematicsAndJacobian(chain_, q, X, J_);
  Eigen::Matrix<double, 6, 1> e = poseErrorVector(X_BT, X);
  double cost = e.squaredNorm();
  double lambda = std::max(1e-9, lambda_min);
  Eigen::VectorXd trial(n), step(n);
  for (int it = 0; it < max_iterations; ++it) {
    if (e.head<3>().norm() <= tolerance && e.tail<3>().norm() <= tolerance) return true;
    // Normal equations; a 6-joint arm gets fixed-size matrices (several times faster).
    Eigen::Matrix<double, 6, 6> A6;
    Eigen::Matrix<double, 6, 1> g6;
    Mat6 A;
    Vec6n g;
    if (n == 6) {
      const Eigen::Matrix<double, 6, 6> J6 = J_;
      A6.noalias() = J6.transpose() * J6;
      g6.noalias() = J6.transpose() * e;
    } else {
      A = J_.transpose() * J_;
      g = J_.transpose() * e;
    }
    bool improved = false;
    while (lambda < 1e3) {
      if (n == 6) {
        Eigen::Matrix<double, 6, 6> damped = A6;
        damped.diagonal().array() += lambda * (1.0 + A6.diagonal().array());
        step = damped.ldlt().solve(g6);
      } else {
        Mat6 damped = A;
        damped.diagonal().array() += lambda * (1.0 + A.diagonal().array());
        step = damped.ldlt().solve(g);
      }
      // A trust region: no joint moves more than max_step in one iteration.
      const double largest = step.cwiseAbs().maxCoeff();
      if (largest > max_step) step *= max_step / largest;
      trial = q + step;
      if (clamp) clampToLimits(trial);
      // The trial's FK and Jacobian in one pass: an accepted step has its Jacobian ready.
      Iso3 X_trial;
      forwardKinematicsAndJacobian(chain_, trial, X_trial, J_trial_);
      const Eigen::Matrix<double, 6, 1> e_trial = poseErrorVector(X_BT, X_trial);
      const double c = e_trial.squaredNorm();
      if (c < cost) {
        q = trial;
        e = e_trial;
        cost = c;
        J_.swap(J_trial_);
        lambda = std::max(lambda_min, lambda * 0.1);
        improved = true;
        break;
      }
      lambda *= 10.0;
    }
    ++iterations;
    if (!improved) return false;  // stalled: a limit, a singularity or a local minimum
  }
  return e.head<3>().norm() <= tolerance && e.tail<3>().norm() <= tolerance;
}

void IkSolver::sweep(const Iso3& X_BT, Eigen::VectorXd& q) {
  // One pass of the deviation-function minimizing method: for each joint k, with the others
  // fixed, the tip is A_k S_k(q_k) B_k; the deviation
  //   D(q_k) = w_p |p(q_k) - p_t|^2 + w_r sum_i |r_i(q_k) - t_i|^2   (r_i, t_i frame columns)
  // is a sinusoid K0 - 2 (Kc cos q_k + Ks sin q_k) of a revolute q_k, least at atan2(Ks, Kc),
  // and a parabola of a prismatic q_k, least at a projection. Limits are kept exactly.
  const int n = chain_.dof();
  suffix_[n - 1] = chain_.X_BT0;
  for (int k = n - 1; k > 0; --k) suffix_[k - 1] = jointScrew(chain_.joints[k], q[k]) * suffix_[k];
  Iso3 A = Iso3::Identity();
  for (int k = 0; k < n; ++k) {
    const ZrpJoint& j = chain_.joints[k];
    const Iso3 T = A.inverse() * X_BT;  // the target seen before the joints 0..k-1 move it
    const Iso3& B = suffix_[k];
    const JointLimits& lim = j.limits;
    if (j.type == JointType::kPrismatic) {
      double d = j.u_B.dot(T.translation() - B.translation());
      if (lim.bounded) d = std::clamp(d, lim.lower, lim.upper);
      q[k] = d;
    } else {
      const Vec3& u = j.u_B;
      double kc = 0.0, ks = 0.0;
      auto add = [&](double w, const Vec3& a, const Vec3& v) {
        kc += w * (a.dot(v) - a.dot(u) * u.dot(v));
        ks += w * a.dot(u.cross(v));
      };
      add(w_position_, T.translation() - j.b_B, B.translation() - j.b_B);
      for (int c = 0; c < 3; ++c) add(w_rotation_, T.linear().col(c), B.linear().col(c));
      if (kc != 0.0 || ks != 0.0) {
        const double best = std::atan2(ks, kc);
        // The representative of best + 2 pi m nearest the current value, inside the limits.
        double v = best + std::round((q[k] - best) / kTwoPi) * kTwoPi;
        if (lim.bounded && (v < lim.lower || v > lim.upper)) {
          double chosen = std::numeric_limits<double>::quiet_NaN();
          for (int m = -2; m <= 2; ++m) {
            const double w = v + m * kTwoPi;
            if (w >= lim.lower && w <= lim.upper &&
                (std::isnan(chosen) || std::abs(w - q[k]) < std::abs(chosen - q[k]))) {
              chosen = w;
            }
          }
          if (std::isnan(chosen)) {
            // The free optimum is outside: on a sinusoid the best reachable value is a limit.
            const double at_lo = kc * std::cos(lim.lower) + ks * std::sin(lim.lower);
            const double at_hi = kc * std::cos(lim.upper) + ks * std::sin(lim.upper);
            chosen = at_lo > at_hi ? lim.lower : lim.upper;
          }
          v = chosen;
        }
        q[k] = v;
      }
    }
    A = A * jointScrew(j, q[k]);
  }
}

int IkSolver::deviationSweeps(const Iso3& X_BT, Eigen::VectorXd& q, double criterion,
                              int max_sweeps) {
  for (int s = 0; s <= max_sweeps; ++s) {
    double pe, re;
    poseError(X_BT, q, pe, re);
    if (std::max(pe, re) <= criterion) return s;
    if (s == max_sweeps) break;
    sweep(X_BT, q);
  }
  return max_sweeps + 1;
}

bool IkSolver::nearPosition(const Iso3& X_BT, const Eigen::VectorXd& seed,
                            const std::optional<ArmConfig>& config, int corrections,
                            Eigen::VectorXd& q) {
  if (!virtual_) return false;
  Vec3 shift = Vec3::Zero();
  std::optional<ArmConfig> branch = config;
  Eigen::VectorXd reference = seed;
  for (int c = 0; c <= corrections; ++c) {
    virtual_->solve(X_BT, shift, solutions_);
    double best = std::numeric_limits<double>::infinity();
    bool found = false;
    for (const VirtualSolution& s : solutions_) {
      if (branch && s.config != *branch) continue;
      Eigen::VectorXd candidate = s.q;
      wrapIntoLimits(candidate, reference);
      const double gap = (candidate - reference).squaredNorm();
      if (gap < best) {
        best = gap;
        q = candidate;
        found = true;
      }
    }
    if (!found) return c > 0;
    if (!branch) branch = virtual_->configOf(q);
    reference = q;
    if (c < corrections) {
      // The position-deviation correction: aim the virtual robot past the target by what the
      // real arm's wrist shifts displace it.
      shift += X_BT.translation() - forwardKinematics(chain_, q).translation();
    }
  }
  return true;
}

bool IkSolver::continuation(const Iso3& X_BT, Eigen::VectorXd& q, double tolerance,
                            int& iterations) {
  // Track the target along the straight path (position lerp, rotation slerp) from the pose q
  // already has: each step is small, so Newton stays in its basin, and within the limits.
  constexpr int kSteps = 8;
  const Iso3 X_0 = forwardKinematics(chain_, q);
  const Quat r0(X_0.linear()), r1(X_BT.linear());
  for (int s = 1; s < kSteps; ++s) {
    const double t = static_cast<double>(s) / kSteps;
    Iso3 X = Iso3::Identity();
    X.linear() = r0.slerp(t, r1).toRotationMatrix();
    X.translation() = (1.0 - t) * X_0.translation() + t * X_BT.translation();
    newton(X, q, 1e-4, 4, iterations, 1e-9, 0.3, true);
  }
  return newton(X_BT, q, tolerance, 20, iterations, 1e-12, 0.3, true);
}

bool IkSolver::attempt(const Iso3& X_BT, Eigen::VectorXd& q, const IkOptions& options,
                       int& iterations, bool tracking) {
  // Tracking a path: damping floor and a small trust region keep the solution nearest the
  // previous one. Solving from scratch: plain Newton steps, up to a radian a joint.
  const double lambda_min = tracking ? 1e-10 : 1e-12;
  const double max_step = tracking ? 0.05 : 1.0;
  const int newton_iterations =
      tracking ? 2 * options.max_newton_iterations : options.max_newton_iterations;
  // Converge well past the tolerance (Newton's last steps are cheap): a solution left at the
  // tolerance sits off the true one by tolerance / sigma_min near a singularity, and along a
  // path that offset would accumulate into a drift.
  const double tol = std::max(1e-13, 1e-3 * options.tolerance);
  if (!options.refine) {
    const int used = deviationSweeps(X_BT, q, tol, options.max_sweeps);
    iterations += std::min(used, options.max_sweeps);
    return used <= options.max_sweeps;
  }
  if (newton(X_BT, q, tol, newton_iterations, iterations, lambda_min, max_step)) {
    return true;
  }
  // Newton stalled: sweep towards the basin (the sweeps never need a Jacobian inverse, so
  // singular wrists and limits do not stop them), then finish with Newton again.
  for (int round = 0; round < 4; ++round) {
    const int used = deviationSweeps(X_BT, q, 1e-3, options.max_sweeps / 4);
    iterations += std::min(used, options.max_sweeps / 4);
    if (newton(X_BT, q, tol, newton_iterations, iterations, lambda_min, max_step)) {
      return true;
    }
  }
  return false;
}

IkResult IkSolver::finish(const Iso3& X_BT, const Eigen::VectorXd& q, int iterations,
                          const IkOptions& options) const {
  IkResult r;
  r.q = q;
  r.iterations = iterations;
  poseError(X_BT, q, r.position_error_m, r.rotation_error_rad);
  r.ok = r.position_error_m <= options.tolerance && r.rotation_error_rad <= options.tolerance &&
         withinLimits(chain_, q) && q.allFinite();
  if (r.ok && options.config && virtual_ && virtual_->configOf(q) != *options.config) r.ok = false;
  r.status = r.ok ? IkStatus::kSolved : IkStatus::kNotConverged;
  return r;
}

void IkSolver::markSingular(IkResult& r) const {
  if (r.ok || r.status != IkStatus::kNotConverged || !r.q.allFinite()) return;
  // Below this smallest-over-largest singular value of the Jacobian (its position rows over
  // the arm's size, so that a metre and a radian weigh alike) the configuration is singular.
  constexpr double kSingularRatio = 1e-4;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, chain_.dof());
  jacobian(chain_, r.q, J);
  J.topRows(3) /= reach_m_;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(J), Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  if (s.size() == 0 || !(s[0] > 0.0)) return;
  // The smallest of min(6, dof) values: a chain of fewer than 6 joints cannot span the task and
  // is singular only when its own columns are dependent.
  const Eigen::Index last = std::min<Eigen::Index>(s.size(), J.cols()) - 1;
  const double ratio = s[last] / s[0];
  if (!(ratio < kSingularRatio)) return;
  const Eigen::VectorXd v = svd.matrixV().col(last);
  r.singular_joints.clear();
  for (int k = 0; k < chain_.dof(); ++k) {
    if (std::abs(v[k]) >= 0.3) r.singular_joints.push_back(k);
  }
  r.singular_ratio = ratio;
  r.status = IkStatus::kSingular;
}

std::optional<IkResult> IkSolver::outOfReach(const Iso3& X_BT, const Eigen::VectorXd& q) const {
  const double gap = reachGap(X_BT);
  if (!(gap > 0.0)) return std::nullopt;
  IkResult r;
  r.q = q;
  r.status = IkStatus::kOutOfReach;
  r.reach_gap_m = gap;
  poseError(X_BT, q, r.position_error_m, r.rotation_error_rad);
  return r;
}

// One solve's progress, shared by its phases: the pose, seed and options, the steps so far, the
// best attempt, the nearest start that met the pose outside a joint's limits, and the starts
// the deviation sweeps go from last.
struct IkSolver::SolveState {
  SolveState(const Iso3& pose, const Eigen::VectorXd& start, const IkOptions& opts)
      : X_BT(pose), seed(start), options(opts), tol(std::max(1e-13, 1e-3 * opts.tolerance)) {
    best.q = start;
  }
  const Iso3& X_BT;
  const Eigen::VectorXd& seed;
  const IkOptions& options;
  const double tol;
  int iterations = 0;
  IkResult best;
  double best_err = std::numeric_limits<double>::infinity();
  // A start that meets the pose with a joint outside its limits: the joint farthest out.
  int limit_joint = -1;
  double limit_value = 0.0, limit_excess = 0.0;
  std::vector<std::pair<double, Eigen::VectorXd>> starts;
  std::vector<Eigen::VectorXd> restarts;
};

// Keeps, for the kJointLimits result, the start that met the pose nearest within the limits.
void IkSolver::noteLimits(SolveState& state, const IkResult& r) const {
  const IkOptions& o = state.options;
  if (r.position_error_m > o.tolerance || r.rotation_error_rad > o.tolerance) return;
  // Of this start, the joint farthest out; of the starts, the one that came nearest.
  int joint = -1;
  double worst = 0.0;
  for (int k = 0; k < chain_.dof(); ++k) {
    const JointLimits& l = chain_.joints[k].limits;
    if (!l.bounded) continue;
    const double excess = std::max(l.lower - r.q[k], r.q[k] - l.upper);
    if (excess > worst) joint = k, worst = excess;
  }
  if (joint >= 0 && worst > 1e-9 && (state.limit_joint < 0 || worst < state.limit_excess)) {
    state.limit_joint = joint, state.limit_value = r.q[joint], state.limit_excess = worst;
  }
}

// The full method from one start, kept as the best when it comes nearest; true when it solves.
bool IkSolver::tryFrom(SolveState& state, Eigen::VectorXd q) {
  attempt(state.X_BT, q, state.options, state.iterations);
  IkResult r = finish(state.X_BT, q, state.iterations, state.options);
  const double err = std::max(r.position_error_m, r.rotation_error_rad);
  if (r.ok || err < state.best_err) {
    state.best = r;
    state.best_err = err;
  }
  return r.ok;
}

// Newton runs free of the limits here: a branch's virtual start may lie outside them while
// its real solution lies inside (it is wrapped and checked at the end).
void IkSolver::freeNewton(SolveState& state, Eigen::VectorXd& q, int max_iterations) {
  newton(state.X_BT, q, state.tol, max_iterations, state.iterations, 1e-12, 1.0, false);
  Eigen::VectorXd wrapped = q;
  if (wrapIntoLimits(wrapped, state.seed)) q = wrapped;
}

// The near-position starts: the virtual robot's branches (kept in branches_), nearest the seed
// first, those outside the limits or inexact last.
void IkSolver::branchStarts(SolveState& state) {
  const IkOptions& options = state.options;
  const Eigen::VectorXd& seed = state.seed;
  std::vector<std::pair<double, Eigen::VectorXd>>& starts = state.starts;
  virtual_->solve(state.X_BT, Vec3::Zero(), solutions_, options.config.has_value());
  branches_ = solutions_;
  for (const VirtualSolution& s : branches_) {
    if (options.config && s.config != *options.config) continue;
    Eigen::VectorXd q = s.q;
    // A branch whose virtual solution lies outside the limits is tried last.
    const bool inside = wrapIntoLimits(q, seed);
    starts.emplace_back((q - seed).squaredNorm() + (inside ? 0.0 : 1e6) + (s.exact ? 0.0 : 1e3), q);
  }
  std::stable_sort(starts.begin(), starts.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  if (options.max_branches > 0 && starts.size() > static_cast<std::size_t>(options.max_branches)) {
    starts.resize(static_cast<std::size_t>(options.max_branches));
  }
}

// First Newton alone from every branch (a branch whose real solution lies outside the
// limits fails fast), then the full method from each: the solution, when one is met.
std::optional<IkResult> IkSolver::newtonFromStarts(SolveState& state) {
  const IkOptions& options = state.options;
  for (auto& start : state.starts) {
    if (!options.refine) break;  // the deviation-function method alone: step 3 only
    freeNewton(state, start.second, kQuickNewtonIterations);
    IkResult r = finish(state.X_BT, start.second, state.iterations, options);
    if (r.ok) return r;
    noteLimits(state, r);
    start.first = std::max(r.position_error_m, r.rotation_error_rad);
  }
  // Then more Newton steps from where each stopped, nearest the goal first, and only then the
  // deviation sweeps.
  if (options.refine) {
    std::stable_sort(state.starts.begin(), state.starts.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  for (auto& start : state.starts) {
    if (!options.refine) break;
    freeNewton(state, start.second, options.max_newton_iterations);
    IkResult r = finish(state.X_BT, start.second, state.iterations, options);
    if (r.ok) return r;
    noteLimits(state, r);
  }
  return std::nullopt;
}

// Large wrist shifts leave some branches' starts far off: the position-deviation correction
// (the paper's second step of the near-position method) re-aims each branch of the virtual
// robot by the real arm's miss, and Newton goes again from the corrected starts.
std::optional<IkResult> IkSolver::newtonFromCorrectedBranches(SolveState& state) {
  const IkOptions& options = state.options;
  const Eigen::VectorXd& seed = state.seed;
  if (options.max_branches > 0) {  // the nearest the seed first, as the starts
    std::stable_sort(branches_.begin(), branches_.end(),
                     [&](const VirtualSolution& a, const VirtualSolution& b) {
                       return (a.q - seed).squaredNorm() < (b.q - seed).squaredNorm();
                     });
  }
  int corrected = 0;
  for (const VirtualSolution& s : branches_) {
    if (!options.refine) break;
    if (options.config && s.config != *options.config) continue;
    if (options.max_branches > 0 && corrected++ >= options.max_branches) break;
    Eigen::VectorXd q;
    if (!nearPosition(state.X_BT, s.q, virtual_->configOf(s.q), 2, q)) continue;
    freeNewton(state, q, options.max_newton_iterations);
    IkResult r = finish(state.X_BT, q, state.iterations, options);
    if (r.ok) return r;
  }
  return std::nullopt;
}

// The seed itself, then deterministic restarts within the limits, each carried to the target
// by continuation (cheap when it fails): the solution, when one is met; the restarts are kept
// for the deviation sweeps.
std::optional<IkResult> IkSolver::newtonFromRestarts(SolveState& state) {
  const IkOptions& options = state.options;
  const Iso3& X_BT = state.X_BT;
  const double tol = state.tol;
  SplitMix rng{0x5eedull};
  for (int r = -1; r < options.max_restarts; ++r) {
    Eigen::VectorXd q(chain_.dof());
    for (int k = 0; k < chain_.dof(); ++k) {
      const JointLimits& lim = chain_.joints[k].limits;
      const double lo = lim.bounded ? lim.lower : -kTwoPi / 2,
                   hi = lim.bounded ? lim.upper : kTwoPi / 2;
      q[k] = lo + (hi - lo) * rng.uniform();
    }
    if (r < 0) q = state.seed;
    if (!options.refine) {
      state.restarts.push_back(q);
      continue;
    }
    const Eigen::VectorXd start = q;
    newton(X_BT, q, tol, options.max_newton_iterations, state.iterations, 1e-12, 1.0, false);
    Eigen::VectorXd wrapped = q;
    if (wrapIntoLimits(wrapped, state.seed)) q = wrapped;
    IkResult r_quick = finish(X_BT, q, state.iterations, options);
    if (r_quick.ok) return r_quick;
    Eigen::VectorXd tracked = start;
    continuation(X_BT, tracked, tol, state.iterations);
    r_quick = finish(X_BT, tracked, state.iterations, options);
    if (r_quick.ok) return r_quick;
    state.restarts.push_back(q);
  }
  return std::nullopt;
}

IkResult IkSolver::solve(const Iso3& X_BT, const Eigen::VectorXd& seed, const IkOptions& options) {
  if (seed.size() != chain_.dof()) {
    throw std::invalid_argument("expected " + std::to_string(chain_.dof()) +
                                " seed joint values, got " + std::to_string(seed.size()));
  }
  // A pose whose wrist centre lies beyond the arm's reach is refused before any iteration.
  if (const auto far = outOfReach(X_BT, seed)) return *far;
  SolveState state(X_BT, seed, options);

  // 1. The near-position starts: the virtual robot's branches, nearest the seed first.
  if (virtual_ && options.near_position) {
    branchStarts(state);
    if (const auto r = newtonFromStarts(state)) return *r;
    if (const auto r = newtonFromCorrectedBranches(state)) return *r;
  }
  // 2. The seed itself, then deterministic restarts within the limits, each carried to the
  // target by continuation (cheap when it fails); 3. the full method (deviation sweeps) from the
  // branches, then from the restarts.
  if (const auto r = newtonFromRestarts(state)) return *r;
  for (auto& start : state.starts) {
    if (!options.sweep_fallback && options.refine) break;
    if (tryFrom(state, start.second)) return state.best;
  }
  for (const Eigen::VectorXd& q : state.restarts) {
    if (!options.sweep_fallback && options.refine) break;
    if (tryFrom(state, q)) return state.best;
  }
  IkResult& best = state.best;
  best.iterations = state.iterations;
  if (state.limit_joint >= 0) {  // the pose is met, but only outside a joint's limits
    best.status = IkStatus::kJointLimits;
    best.limit_joint = state.limit_joint;
    best.limit_value = state.limit_value;
  }
  markSingular(best);
  return best;
}

// solveAxisStep's task (the point X_TC * origin at p_B, the unit axis axis_T of the tool turned
// onto target) and its workspace.
struct IkSolver::AxisTask {
  AxisTask(const Vec3& point_B, const Iso3& X_TC_tool, const Vec3& tool_axis_T,
           const Vec3& unit_axis_B, const Eigen::VectorXd& start, int n)
      : p_B(point_B),
        X_TC(X_TC_tool),
        axis_T(tool_axis_T),
        target(unit_axis_B),
        previous(start),
        A(6, n),
        trial(n) {}
  const Vec3& p_B;
  const Iso3& X_TC;
  const Vec3 axis_T;
  const Vec3 target;
  const Eigen::VectorXd& previous;
  Iso3 X_BT;
  Eigen::Matrix<double, 6, 1> e;
  Eigen::Matrix<double, 6, Eigen::Dynamic> A;
  Eigen::VectorXd trial;
};

namespace {

// The task leaves the roll free: move along it, by at most max_step_rad (limit_margin_step_rad),
// towards the middle of the joint ranges, so that a long path does not carry a joint onto its
// limit.
void addLimitMarginStep(const KinematicChain& chain, const Eigen::VectorXd& q,
                        const Eigen::Matrix<double, 6, Eigen::Dynamic>& A,
                        const Eigen::LDLT<Mat6>& solver, double max_step_rad, Eigen::VectorXd& dq) {
  const int n = chain.dof();
  Eigen::VectorXd z(n);
  for (int i = 0; i < n; ++i) {
    const JointLimits& l = chain.joints[i].limits;
    const double half = 0.5 * (l.upper - l.lower);
    z[i] = l.bounded && std::isfinite(half) && half > 0.0
               ? -(q[i] - 0.5 * (l.upper + l.lower)) / (half * half)
               : 0.0;
  }
  const Eigen::VectorXd free = z - A.transpose() * solver.solve(A * z);
  const double size = free.cwiseAbs().maxCoeff();
  if (size > 0.0) dq += free * std::min(1.0, max_step_rad / size);
}

}  // namespace

// The task error at q: the point's offset and the axis' turn (a rotation vector across it),
// returns the squared error.
double IkSolver::axisTaskError(AxisTask& task, const Eigen::VectorXd& q, bool with_jacobian,
                               double& position, double& angle) {
  if (with_jacobian) {
    forwardKinematicsAndJacobian(chain_, q, task.X_BT, J_);
  } else {
    task.X_BT = forwardKinematics(chain_, q);
  }
  const Vec3 p = task.X_BT * task.X_TC.translation();
  const Vec3 a = task.X_BT.linear() * task.axis_T;
  const Vec3 turn = a.cross(task.target);
  angle = std::atan2(turn.norm(), a.dot(task.target));
  task.e.head<3>() = task.p_B - p;
  task.e.tail<3>() = turn.norm() > 0.0 ? Vec3(angle * turn.normalized()) : Vec3::Zero();
  position = task.e.head<3>().norm();
  return task.e.squaredNorm();
}

// Levenberg-Marquardt from `previous` until both errors are within tolerance; the damping
// grows where a step fails to reduce the error.
bool IkSolver::axisTaskNewton(AxisTask& task, IkResult& r, const IkOptions& options) {
  Iso3& X_BT = task.X_BT;
  Eigen::Matrix<double, 6, Eigen::Dynamic>& A = task.A;
  r.q = task.previous;
  double lambda = 1e-9;
  double cost = axisTaskError(task, r.q, true, r.position_error_m, r.rotation_error_rad);
  for (int it = 0; it < 4 * options.max_newton_iterations; ++it) {
    if (r.position_error_m <= options.tolerance && r.rotation_error_rad <= options.tolerance) {
      return true;
    }
    ++r.iterations;
    // The point's velocity is v + w x arm; of w only the part across the axis turns it.
    const Vec3 arm = X_BT * task.X_TC.translation() - X_BT.translation();
    const Vec3 a = X_BT.linear() * task.axis_T;
    Mat3 arm_cross;  // arm_cross * w = arm x w
    arm_cross << 0.0, -arm.z(), arm.y(), arm.z(), 0.0, -arm.x(), -arm.y(), arm.x(), 0.0;
    A.topRows<3>() = J_.topRows<3>() - arm_cross * J_.bottomRows<3>();
    A.bottomRows<3>() = (Mat3::Identity() - a * a.transpose()) * J_.bottomRows<3>();
    const Eigen::Matrix<double, 6, 1> e_now = task.e;
    const Iso3 X_now = X_BT;
    Mat6 AAt = A * A.transpose();
    AAt.diagonal().array() += lambda;
    const auto solver = AAt.ldlt();
    Eigen::VectorXd dq = A.transpose() * solver.solve(e_now);
    if (it == 0 && options.limit_margin_step_rad > 0.0) {
      addLimitMarginStep(chain_, r.q, A, solver, options.limit_margin_step_rad, dq);
    }
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > kMaxAxisStepRad) dq *= kMaxAxisStepRad / largest;
    task.trial = r.q + dq;
    clampToLimits(task.trial);
    double position = 0.0, angle = 0.0;
    if (axisTaskError(task, task.trial, false, position, angle) < cost) {
      r.q = task.trial;
      cost = axisTaskError(task, r.q, true, r.position_error_m, r.rotation_error_rad);
      lambda = std::max(1e-12, 0.1 * lambda);
    } else {  // back to q's pose and error (J_ is still q's)
      task.e = e_now;
      X_BT = X_now;
      lambda *= 10.0;
      if (lambda > 1.0) break;  // no step reduces the error: a limit or a singularity holds it
    }
  }
  return false;
}

IkResult IkSolver::solveAxisStep(const Vec3& p_B, const Vec3& axis_B, const Iso3& X_TC,
                                 const Vec3& axis_C, const Eigen::VectorXd& previous,
                                 const IkOptions& options) {
  const int n = chain_.dof();
  if (previous.size() != n) {
    throw std::invalid_argument("expected " + std::to_string(n) + " joint values, got " +
                                std::to_string(previous.size()));
  }
  const Vec3 axis_T = X_TC.linear() * axis_C.normalized();
  const Vec3 target = axis_B.normalized();
  AxisTask task(p_B, X_TC, axis_T, target, previous, n);
  IkResult r;
  r.status = IkStatus::kSolved;
  if (axisTaskNewton(task, r, options)) {
    r.ok = true;
    return r;
  }
  r.ok = false;
  r.status = IkStatus::kNotConverged;
  return r;
}

IkResult IkSolver::solveStep(const Iso3& X_BT, const Eigen::VectorXd& previous,
                             const IkOptions& options, const Eigen::VectorXd* before_previous) {
  if (previous.size() != chain_.dof()) {
    throw std::invalid_argument("expected " + std::to_string(chain_.dof()) + " joint values, got " +
                                std::to_string(previous.size()));
  }
  if (const auto far = outOfReach(X_BT, previous)) return *far;
  const std::optional<ArmConfig> branch = configOf(previous);
  // The joint step the pose step asks for, to first order (damped least squares at the previous
  // solution). A solution much farther than that is another solution, not the path's next one.
  jacobian(chain_, previous, J_);
  const Eigen::Matrix<double, 6, 1> e0 = poseErrorVector(X_BT, forwardKinematics(chain_, previous));
  Mat6 A = J_.transpose() * J_;
  A.diagonal().array() += 1e-6;
  const double predicted =
      Eigen::VectorXd(A.ldlt().solve(J_.transpose() * e0)).cwiseAbs().maxCoeff();
  // The predictor: the last joint step repeated, when the previous two solutions are known.
  Eigen::VectorXd start = previous;
  double extrapolated = 0.0;
  if (before_previous && before_previous->size() == previous.size()) {
    start = 2.0 * previous - *before_previous;
    clampToLimits(start);
    extrapolated = (start - previous).cwiseAbs().maxCoeff();
  }
  auto continuous = [&](const Eigen::VectorXd& q) {
    const double step = (q - previous).cwiseAbs().maxCoeff();
    if (step > 2.0 * std::max(predicted, extrapolated) + 0.02) return false;
    return step <= kContinuousStep || !branch || configOf(q) == branch;
  };
  int iterations = 0;
  IkOptions local = options;
  local.config.reset();
  // From the predicted (else the previous) solution: Newton, then the deviation sweeps and Newton.
  Eigen::VectorXd q = start;
  if (attempt(X_BT, q, local, iterations, true)) {
    IkResult r = finish(X_BT, q, iterations, local);
    if (r.ok && continuous(q)) return r;
  }
  if (before_previous) {
    q = previous;
    if (attempt(X_BT, q, local, iterations, true)) {
      IkResult r = finish(X_BT, q, iterations, local);
      if (r.ok && continuous(q)) return r;
    }
  }
  // From the near position on the same branch.
  if (branch) {
    Eigen::VectorXd near;
    if (nearPosition(X_BT, previous, branch, 0, near)) {
      q = near;
      if (attempt(X_BT, q, local, iterations, true)) {
        IkResult r = finish(X_BT, q, iterations, local);
        if (r.ok && continuous(q)) return r;
      }
    }
  }
  // Not reachable on this branch: say whether it is reachable at all (and if not, why: the
  // single-pose solve's status), and do not switch: the result keeps the previous joints.
  IkResult r = finish(X_BT, previous, iterations, local);
  r.ok = false;
  const IkResult elsewhere = solve(X_BT, previous, local);
  if (elsewhere.ok) {
    r.status = IkStatus::kBranchChange;
  } else {
    const Eigen::VectorXd kept = r.q;
    r = elsewhere;
    r.q = kept;
  }
  r.iterations = iterations + elsewhere.iterations;
  return r;
}

IkResult IkPath::next(const Iso3& X_BT) {
  IkResult r;
  if (first_) {
    if (near_) r = solver_.solveStep(X_BT, previous_, options_);
    if (!r.ok) r = solver_.solve(X_BT, previous_, options_);
    first_ = false;
  } else {
    r = solver_.solveStep(X_BT, previous_, options_, have_before_ ? &before_ : nullptr);
  }
  if (r.ok) {
    // The extrapolation needs two solutions of the path: not the start, which may be no pose of it.
    have_before_ = solved_ > 0;
    before_ = previous_;
    previous_ = r.q;
    ++solved_;
  } else {
    have_before_ = false;
  }
  return r;
}

}  // namespace props
