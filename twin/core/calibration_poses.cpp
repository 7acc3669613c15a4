#include "twin/core/calibration_poses.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace props {
namespace {

// The criterion from the information matrix A = J^T J (its eigenvalues are the singular values
// squared): log O1 up to a constant, or O4 = s_min^2 / s_max.
double criterionValue(const Eigen::MatrixXd& A, PoseCriterion criterion, double regulariser) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd& l = eig.eigenvalues();  // ascending
  if (criterion == PoseCriterion::kO4 && regulariser == 0.0) {
    const double lmin = std::max(l[0], 0.0), lmax = std::max(l[l.size() - 1], 1e-300);
    return lmin / std::sqrt(lmax);
  }
  double s = 0.0;
  for (int i = 0; i < l.size(); ++i) s += std::log(std::max(l[i], 0.0) + regulariser);
  return s;
}

}  // namespace

const char* toString(PoseCriterion criterion) {
  switch (criterion) {
    case PoseCriterion::kO1:
      return "o1";
    case PoseCriterion::kO4:
      return "o4";
    case PoseCriterion::kRandom:
      return "random";
  }
  return "?";
}

PoseSelection selectPoses(const CalibrationModel& model,
                          const std::vector<Eigen::VectorXd>& candidates, int n,
                          const PoseSelectionOptions& options, std::mt19937_64& rng) {
  const int C = static_cast<int>(candidates.size());
  if (n > C || n < 1) {
    throw std::invalid_argument("pose selection: expected 1 to " + std::to_string(C) +
                                " poses, got " + std::to_string(n));
  }
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(model.size());
  const Eigen::MatrixXd J = model.identificationJacobian(x0, candidates);
  const Eigen::VectorXd scale = columnScales(J);
  const Eigen::MatrixXd J_all = J * scale.cwiseInverse().asDiagonal();
  std::vector<int> identified, fixed;
  std::vector<std::string> why;
  identifiableSet(J_all, model, 1e-6, identified, fixed, why);
  const int m = static_cast<int>(identified.size());
  Eigen::MatrixXd Js(J_all.rows(), m);
  for (int i = 0; i < m; ++i) Js.col(i) = J_all.col(identified[i]);

  // Each candidate's information, J_i^T J_i.
  std::vector<Eigen::MatrixXd> B(C);
  for (int c = 0; c < C; ++c) {
    const Eigen::MatrixXd Jc = Js.middleRows(3 * c, 3);
    B[c] = Jc.transpose() * Jc;
  }
  PoseSelection out;
  out.identifiable = m;
  std::vector<char> taken(C, 0);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m, m);
  if (options.criterion == PoseCriterion::kRandom) {
    std::vector<int> order(C);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    out.chosen.assign(order.begin(), order.begin() + n);
  } else {
    // Greedy. A small regulariser (of the mean candidate's information) keeps log det finite
    // while the chosen poses cannot yet see every parameter.
    double mean_trace = 0.0;
    for (const auto& b : B) mean_trace += b.trace();
    const double mu = 1e-6 * mean_trace / C / std::max(m, 1);
    for (int k = 0; k < n; ++k) {
      const bool full_rank = 3 * k >= m + 3;
      const double reg = (options.criterion == PoseCriterion::kO1 || !full_rank) ? mu : 0.0;
      int best = -1;
      double best_value = -std::numeric_limits<double>::infinity();
      for (int c = 0; c < C; ++c) {
        if (taken[c]) continue;
        const double v = criterionValue(A + B[c], options.criterion, reg);
        if (v > best_value) {
          best_value = v;
          best = c;
        }
      }
      taken[best] = 1;
      A += B[best];
      out.chosen.push_back(best);
    }
    // Exchange: try random candidates in each chosen pose's place.
    if (3 * n >= m + 3 && options.exchange_tries > 0) {
      const double reg = options.criterion == PoseCriterion::kO1 ? mu : 0.0;
      std::uniform_int_distribution<int> pick(0, C - 1);
      double value = criterionValue(A, options.criterion, reg);
      for (int& s : out.chosen) {
        const Eigen::MatrixXd A_without = A - B[s];
        int best = -1;
        for (int t = 0; t < options.exchange_tries; ++t) {
          const int c = pick(rng);
          if (taken[c]) continue;
          const double v = criterionValue(A_without + B[c], options.criterion, reg);
          if (v > value) {
            value = v;
            best = c;
          }
        }
        if (best >= 0) {
          taken[s] = 0;
          taken[best] = 1;
          s = best;
          A = A_without + B[best];
        }
      }
    }
  }
  Eigen::MatrixXd Jc(3 * n, m);
  for (int k = 0; k < n; ++k) Jc.middleRows(3 * k, 3) = Js.middleRows(3 * out.chosen[k], 3);
  // Observability of the chosen poses on columns scaled as calibrate() scales them.
  const Eigen::VectorXd s = columnScales(Jc);
  out.observability = observability(Jc * s.cwiseInverse().asDiagonal(), n);
  return out;
}

std::vector<Eigen::VectorXd> candidatePoses(
    const KinematicChain& chain, int count, double margin_rad,
    const std::function<bool(const Eigen::VectorXd&)>& valid, std::mt19937_64& rng, long* draws) {
  std::vector<Eigen::VectorXd> out;
  long tries = 0;
  for (; tries < 50L * count && static_cast<int>(out.size()) < count; ++tries) {
    Eigen::VectorXd q = randomConfiguration(chain, rng, margin_rad);
    if (!valid || valid(q)) out.push_back(std::move(q));
  }
  if (draws) *draws = tries;
  return out;
}

TrueRobot perturbedRobot(const RobotModel& nominal, const Vec3& target_T,
                         const KinematicErrorOptions& options, std::mt19937_64& rng) {
  const KinematicChain& chain = nominal.chain;
  if (nominal.joint_frames.size() != chain.joints.size()) {
    throw std::invalid_argument("calibration: the robot has no joint frames");
  }
  std::normal_distribution<double> unit(0.0, 1.0);
  TrueRobot out;
  for (int k = 0; k < chain.dof(); ++k) {
    const ChainJointFrames& F = nominal.joint_frames[k];
    Iso3 origin = F.X_BP0.inverse() * F.X_BJ0;
    Vec3 dxyz, drpy;
    for (int c = 0; c < 3; ++c) dxyz[c] = options.origin_sigma_m * unit(rng);
    for (int c = 0; c < 3; ++c) drpy[c] = options.origin_sigma_rad * unit(rng);
    const double zero = options.zero_offset_sigma_rad * unit(rng);
    origin = origin * poseFromXyzRpy(dxyz, drpy);
    Iso3 motion = Iso3::Identity();
    if (chain.joints[k].type == JointType::kPrismatic) {
      motion.translation() = zero * F.axis_J;
    } else {
      motion.linear() = rotationAbout(F.axis_J, zero);
    }
    origin = origin * motion;
    // The base: what the first joint hangs from stands at X_MB X_BP0 in M, while the file
    // keeps the fixed links before it where they were.
    if (k == 0) origin = F.X_BP0.inverse() * options.X_MB * F.X_BP0 * origin;
    out.origins.push_back(origin);
  }
  out.target_T = target_T;
  for (int c = 0; c < 3; ++c) out.target_T[c] += options.target_sigma_m * unit(rng);
  return out;
}

}  // namespace props
