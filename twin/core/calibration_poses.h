#pragma once
// Measurement poses for kinematic calibration, chosen for observability (Sun and Hollerbach
// 2008), and a "true" robot made from a nominal one with stated random errors: what tests and
// users without a tracker measure instead of a real cell.

#include <functional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "twin/core/calibration.h"

namespace props {

constexpr double kDegree = 3.14159265358979323846 / 180.0;

enum class PoseCriterion { kO1, kO4, kRandom };

const char* toString(PoseCriterion criterion);

struct PoseSelectionOptions {
  PoseCriterion criterion = PoseCriterion::kO4;
  int exchange_tries = 200;  // per selected pose, candidates tried in its place (0: greedy only)
};

struct PoseSelection {
  std::vector<int> chosen;      // candidate indices, in the order chosen
  Observability observability;  // of the chosen poses, on the identifiable columns, scaled
  int identifiable = 0;         // parameters the candidates identify (structural rank)
};

// Chooses n of the candidate poses: greedily the pose that most raises the criterion, then an
// exchange pass (each chosen pose swapped for the best of `exchange_tries` random candidates
// when that raises it). Until the chosen poses identify every parameter the candidates do, the
// greedy step maximises log det (a regularised O1), whatever the criterion. Columns are scaled
// and the identifiable set found on all the candidates. Throws std::invalid_argument when n
// exceeds the candidates.
PoseSelection selectPoses(const CalibrationModel& model,
                          const std::vector<Eigen::VectorXd>& candidates, int n,
                          const PoseSelectionOptions& options, std::mt19937_64& rng);

// Random configurations within the joint limits (narrowed by margin_rad) that `valid` accepts
// (collision-free, say), up to `count`; gives up after 50 x count draws (`draws`: how many).
std::vector<Eigen::VectorXd> candidatePoses(
    const KinematicChain& chain, int count, double margin_rad,
    const std::function<bool(const Eigen::VectorXd&)>& valid, std::mt19937_64& rng,
    long* draws = nullptr);

// The errors a simulated robot is built with: each component drawn from N(0, sigma).
struct KinematicErrorOptions {
  double origin_sigma_m = 0.001;                 // each joint origin's x, y, z
  double origin_sigma_rad = 0.1 * kDegree;       // each joint origin's roll, pitch, yaw
  double zero_offset_sigma_rad = 0.1 * kDegree;  // each joint's zero (metres if prismatic)
  double target_sigma_m = 0.001;                 // the target's position on the tip link
  Iso3 X_MB = Iso3::Identity();                  // the base in the measuring frame
};

struct TrueRobot {
  std::vector<Iso3> origins;  // per chain joint, the URDF <origin> (parent link to joint)
  Vec3 target_T = Vec3::Zero();
};

// The nominal robot's chain joints' origins perturbed, zero offsets and the base folded in (the
// base into the first joint's origin, as calibratedJointOrigins does). Throws
// std::invalid_argument for a robot without joint frames.
TrueRobot perturbedRobot(const RobotModel& nominal, const Vec3& target_T,
                         const KinematicErrorOptions& options, std::mt19937_64& rng);

}  // namespace props
