#pragma once
// Kinematic calibration of a serial robot from measured positions of a target on its flange (a
// laser tracker's reflector), in the paper's ZRP form (section 3.3).
//
// The error model: each joint's home line (its axis direction u_k and a point b_k) moved by a
// small rigid correction C_k (two rotations normal to u_k about b_k, two translations normal to
// u_k), a zero offset d_k added to the joint's reading, the base's pose X_MB in the measuring
// frame M, and the target's position t on the tip link. The target's position in M at the
// readings q is
//   p_M(q) = [prod_k exp(xi'_k (q_k + d_k))] E_n X_BT0 t,   E_k = X_MB C_k,
// where xi'_k is the screw of the line E_k (u_k, b_k). The parameters are redundant on purpose
// (base and first joint, zero offsets and later lines, last line and target): identification
// keeps, in a stated order of preference, only those the measurements see.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "twin/core/robot.h"

namespace props {

enum class CalibrationParameterKind {
  kBaseTranslation,  // metres, along M's x, y, z
  kBaseRotation,     // radians, about M's x, y, z
  kZeroOffset,       // radians (metres for a prismatic joint)
  kTarget,           // metres, along the tip link's x, y, z
  kAxisDirection,    // radians, a tilt of u_k about e1 or e2 (both normal to u_k)
  kAxisPoint,        // metres, a shift of the line along e1 or e2 (and, for the last joint,
                     // of its link along the axis: component 2)
};

struct CalibrationParameter {
  CalibrationParameterKind kind = CalibrationParameterKind::kZeroOffset;
  int joint = -1;     // chain index, -1 for the base and the target
  int component = 0;  // 0..2
  std::string name;   // e.g. "joint_2.zero_offset", "base.x", "joint_3.axis_point.e1"
  bool length() const;
};

// A constant model: the nominal chain and the parameterisation about it.
class CalibrationModel {
 public:
  // target_T: the target's nominal position on the tip link; X_MB: the base's nominal pose in M.
  CalibrationModel(const KinematicChain& nominal, const Vec3& target_T, const Iso3& X_MB);

  // In the order of preference: base, zero offsets, target, axis directions and points.
  const std::vector<CalibrationParameter>& parameters() const { return parameters_; }
  int size() const { return static_cast<int>(parameters_.size()); }
  const KinematicChain& nominal() const { return nominal_; }
  const Iso3& nominalBase() const { return X_MB_; }

  // The calibrated chain for parameter values x: in M, taking joint readings (zero offsets
  // folded into the home lines and tip), so forwardKinematics() applies to it unchanged.
  KinematicChain chain(const Eigen::VectorXd& x) const;
  Vec3 target(const Eigen::VectorXd& x) const;
  Iso3 base(const Eigen::VectorXd& x) const;               // X_MB
  Iso3 correction(const Eigen::VectorXd& x, int k) const;  // E_k = X_MB C_k
  double zeroOffset(const Eigen::VectorXd& x, int k) const;

  // The target in M at readings q.
  Vec3 position(const Eigen::VectorXd& x, const Eigen::VectorXd& q) const;
  // The target at each of the poses (3 x poses).
  Eigen::Matrix3Xd positions(const Eigen::VectorXd& x, const std::vector<Eigen::VectorXd>& q) const;
  // dp/dx at every pose (3 rows a pose, size() columns), by central differences.
  Eigen::MatrixXd identificationJacobian(const Eigen::VectorXd& x,
                                         const std::vector<Eigen::VectorXd>& q) const;

 private:
  KinematicChain nominal_;
  Vec3 target_T_;
  Iso3 X_MB_;
  std::vector<CalibrationParameter> parameters_;
  std::vector<std::pair<Vec3, Vec3>> normals_;  // per joint: e1, e2 normal to u_k
  std::vector<int> axis_first_;                 // per joint: index of its first axis parameter
  int offsets_first_ = 6;
  int target_first_ = 0;
};

// The URDF joint origins (parent link to joint frame, X_PJ) that realise the model at x for a
// robot loaded from a URDF: the base folded into the first joint's origin, the zero offsets
// into every joint's. Forward kinematics of the rewritten file from the same base link to the
// same tip link gives the tip in M. Throws std::invalid_argument for a robot without joint
// frames or another chain.
std::vector<Iso3> calibratedJointOrigins(const RobotModel& robot, const CalibrationModel& model,
                                         const Eigen::VectorXd& x);

// One measurement: the joint readings and the target's measured position in M.
struct PositionMeasurement {
  Eigen::VectorXd q;
  Vec3 p_M = Vec3::Zero();
};

// Observability of the parameters from a (column-scaled) identification Jacobian: singular
// values s_1 >= ... >= s_m of m columns over P poses (Sun and Hollerbach 2008).
struct Observability {
  double o1 = 0.0;    // (s_1 ... s_m)^(1/m) / sqrt(P)
  double o2 = 0.0;    // s_m / s_1
  double o3 = 0.0;    // s_m
  double o4 = 0.0;    // s_m^2 / s_1, noise amplification
  double cond = 0.0;  // s_1 / s_m
};
Observability observability(const Eigen::MatrixXd& J_scaled, int poses);

struct CalibrationOptions {
  int max_iterations = 100;
  // A parameter whose scaled column keeps less than this share of its norm once the columns
  // kept before it are projected out is fixed (at its nominal value). 1 %: near the nominal,
  // parallel axes make some parameters all but redundant (their own effect, at 0.1 deg, is
  // below a micrometre), and fitting them only carries the noise along them (measured on the
  // six robots in models/: at 0.1 % the fit wandered 97 mm along such a direction, cond 6e9).
  double rank_tolerance = 1e-2;
  // The target's place on the tip link is known (a nest on a fixture): it is not fitted, and the
  // tip's place along the last axis, which otherwise only the target explains, is.
  bool fix_target = false;
};

struct CalibrationResult {
  Eigen::VectorXd x;            // every parameter; fixed ones are 0
  std::vector<int> identified;  // parameter indices
  std::vector<int> fixed;       // parameter indices, with why_fixed
  std::vector<std::string> why_fixed;
  Eigen::VectorXd std_dev;     // per parameter (0 for fixed ones), from the covariance
  Eigen::MatrixXd covariance;  // identified x identified, in parameter units
  double sigma_m = 0.0;        // the residuals' standard deviation (rms over m - p)
  double rms_before_m = 0.0, max_before_m = 0.0;  // nominal kinematics, base fitted
  double rms_after_m = 0.0, max_after_m = 0.0;
  double predicted_rms_m = 0.0, predicted_max_m = 0.0;  // the estimate's own position std dev
  Observability observability;                          // of the identified columns, scaled
  int iterations = 0;
  bool converged = false;
};

// Identifies the parameters from the measurements by Levenberg-Marquardt, from the nominal
// kinematics with the base pose fitted first (Kabsch on the nominal positions). Throws
// std::invalid_argument for fewer than 3 measurements or readings of another size.
CalibrationResult calibrate(const CalibrationModel& model,
                            const std::vector<PositionMeasurement>& measurements,
                            const CalibrationOptions& options = {});

// The rigid transform that best maps points a onto points b (least squares, Kabsch).
Iso3 fitRigid(const std::vector<Vec3>& a, const std::vector<Vec3>& b);

// Each column's norm (1 where the column is rounding, below 1e-9 m a unit at every pose):
// dividing by it makes the columns comparable.
Eigen::VectorXd columnScales(const Eigen::MatrixXd& J);

// The parameters the poses identify, in the model's order of preference, by Gram-Schmidt on the
// columns scaled by columnScales (one still below 1e-6 has no effect); the others go to
// `fixed`, each with the parameters it depends on.
void identifiableSet(const Eigen::MatrixXd& J_scaled, const CalibrationModel& model,
                     double tolerance, std::vector<int>& identified, std::vector<int>& fixed,
                     std::vector<std::string>& why_fixed);

}  // namespace props
