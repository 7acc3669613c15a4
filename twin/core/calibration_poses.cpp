#include "twin/core/calibration_poses.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>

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

// The candidates' Jacobian on the m columns they identify, scaled, and each candidate's share of
// the information.
struct CandidateInformation {
  Eigen::MatrixXd Js;              // 3 rows a candidate
  std::vector<Eigen::MatrixXd> B;  // J_i^T J_i
  int m = 0;
};

// What each candidate pose tells of the parameters the candidates identify.
CandidateInformation candidateInformation(const CalibrationModel& model,
                                          const std::vector<Eigen::VectorXd>& candidates) {
  const int C = static_cast<int>(candidates.size());
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(model.size());
  const Eigen::MatrixXd J = model.identificationJacobian(x0, candidates);
  const Eigen::VectorXd scale = columnScales(J);
  const Eigen::MatrixXd J_all = J * scale.cwiseInverse().asDiagonal();
  std::vector<int> identified, fixed;
  std::vector<std::string> why;
  identifiableSet(J_all, model, 1e-6, identified, fixed, why);
  CandidateInformation info;
  const int m = info.m = static_cast<int>(identified.size());
  info.Js.resize(J_all.rows(), m);
  for (int i = 0; i < m; ++i) info.Js.col(i) = J_all.col(identified[i]);

  // Each candidate's information, J_i^T J_i.
  info.B.resize(static_cast<size_t>(C));
  for (int c = 0; c < C; ++c) {
    const Eigen::MatrixXd Jc = info.Js.middleRows(3 * c, 3);
    info.B[c] = Jc.transpose() * Jc;
  }
  return info;
}

// n candidates in a random order.
std::vector<int> randomChoice(int C, int n, std::mt19937_64& rng) {
  std::vector<int> order(C);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  return std::vector<int>(order.begin(), order.begin() + n);
}

// The poses chosen so far, the candidates taken, and their summed information A.
struct Choice {
  std::vector<int> chosen;
  std::vector<char> taken;
  Eigen::MatrixXd A;
};

// n poses, each the candidate that most raises the criterion with those before it.
Choice greedyChoice(const CandidateInformation& info, int n, PoseCriterion criterion, double mu) {
  const int C = static_cast<int>(info.B.size());
  const int m = info.m;
  Choice choice;
  choice.taken.assign(static_cast<size_t>(C), 0);
  choice.A = Eigen::MatrixXd::Zero(m, m);
  for (int k = 0; k < n; ++k) {
    const bool full_rank = 3 * k >= m + 3;
    const double reg = (criterion == PoseCriterion::kO1 || !full_rank) ? mu : 0.0;
    int best = -1;
    double best_value = -std::numeric_limits<double>::infinity();
    for (int c = 0; c < C; ++c) {
      if (choice.taken[c]) continue;
      const double v = criterionValue(choice.A + info.B[c], criterion, reg);
      if (v > best_value) {
        best_value = v;
        best = c;
      }
    }
    choice.taken[best] = 1;
    choice.A += info.B[best];
    choice.chosen.push_back(best);
  }
  return choice;
}

// Exchange: try random candidates in each chosen pose's place.
void exchangePoses(const CandidateInformation& info, const PoseSelectionOptions& options, double mu,
                   Choice& choice, std::mt19937_64& rng) {
  const int C = static_cast<int>(info.B.size());
  const std::vector<Eigen::MatrixXd>& B = info.B;
  const double reg = options.criterion == PoseCriterion::kO1 ? mu : 0.0;
  std::uniform_int_distribution<int> pick(0, C - 1);
  double value = criterionValue(choice.A, options.criterion, reg);
  for (int& s : choice.chosen) {
    const Eigen::MatrixXd A_without = choice.A - B[s];
    int best = -1;
    for (int t = 0; t < options.exchange_tries; ++t) {
      const int c = pick(rng);
      if (choice.taken[c]) continue;
      const double v = criterionValue(A_without + B[c], options.criterion, reg);
      if (v > value) {
        value = v;
        best = c;
      }
    }
    if (best >= 0) {
      choice.taken[s] = 0;
      choice.taken[best] = 1;
      s = best;
      choice.A = A_without + B[best];
    }
  }
}

// Observability of the chosen poses on columns scaled as calibrate() scales them.
Observability chosenObservability(const CandidateInformation& info, const std::vector<int>& chosen,
                                  int n) {
  Eigen::MatrixXd Jc(3 * n, info.m);
  for (int k = 0; k < n; ++k) Jc.middleRows(3 * k, 3) = info.Js.middleRows(3 * chosen[k], 3);
  const Eigen::VectorXd s = columnScales(Jc);
  return observability(Jc * s.cwiseInverse().asDiagonal(), n);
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
  const CandidateInformation info = candidateInformation(model, candidates);
  const int m = info.m;
  PoseSelection out;
  out.identifiable = m;
  if (options.criterion == PoseCriterion::kRandom) {
    out.chosen = randomChoice(C, n, rng);
  } else {
    // Greedy. A small regulariser (of the mean candidate's information) keeps log det finite
    // while the chosen poses cannot yet see every parameter.
    double mean_trace = 0.0;
    for (const auto& b : info.B) mean_trace += b.trace();
    const double mu = 1e-6 * mean_trace / C / std::max(m, 1);
    Choice choice = greedyChoice(info, n, options.criterion, mu);
    if (3 * n >= m + 3 && options.exchange_tries > 0) exchangePoses(info, options, mu, choice, rng);
    out.chosen = std::move(choice.chosen);
  }
  out.observability = chosenObservability(info, out.chosen, n);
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
