#include "twin/core/calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>

namespace props {
namespace {

// The rotation by the rotation vector v (angle |v| about v / |v|).
Mat3 rotationVector(const Vec3& v) {
  const double angle = v.norm();
  if (angle < 1e-300) return Mat3::Identity();
  return rotationAbout(v / angle, angle);
}

Vec3 rotationVectorOf(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

// Two unit vectors normal to u and to each other, e1 taken from the base axis least along u.
std::pair<Vec3, Vec3> normalsOf(const Vec3& u) {
  int least = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(u[i]) < std::abs(u[least])) least = i;
  }
  const Vec3 e1 = u.cross(Vec3::Unit(least)).normalized();
  return {e1, u.cross(e1)};
}

// The URDF joint's motion by q about (along) its axis in the joint frame.
Iso3 jointMotion(const Vec3& axis_J, JointType type, double q) {
  Iso3 X = Iso3::Identity();
  if (type == JointType::kPrismatic) {
    X.translation() = q * axis_J;
  } else {
    X.linear() = rotationAbout(axis_J, q);
  }
  return X;
}

const char* const kAxis[3] = {"x", "y", "z"};

}  // namespace

bool CalibrationParameter::length() const {
  return kind == CalibrationParameterKind::kBaseTranslation ||
         kind == CalibrationParameterKind::kTarget || kind == CalibrationParameterKind::kAxisPoint;
}

CalibrationModel::CalibrationModel(const KinematicChain& nominal, const Vec3& target_T,
                                   const Iso3& X_MB)
    : nominal_(nominal), target_T_(target_T), X_MB_(X_MB) {
  using K = CalibrationParameterKind;
  for (int c = 0; c < 3; ++c) {
    parameters_.push_back({K::kBaseTranslation, -1, c, std::string("base.") + kAxis[c]});
  }
  for (int c = 0; c < 3; ++c) {
    parameters_.push_back({K::kBaseRotation, -1, c, std::string("base.r") + kAxis[c]});
  }
  offsets_first_ = size();
  for (int k = 0; k < nominal.dof(); ++k) {
    parameters_.push_back({K::kZeroOffset, k, 0, nominal.joints[k].name + ".zero_offset"});
  }
  target_first_ = size();
  for (int c = 0; c < 3; ++c) {
    parameters_.push_back({K::kTarget, -1, c, std::string("target.") + kAxis[c]});
  }
  for (int k = 0; k < nominal.dof(); ++k) {
    const ZrpJoint& joint = nominal.joints[k];
    normals_.push_back(normalsOf(joint.u_B));
    axis_first_.push_back(size());
    parameters_.push_back({K::kAxisDirection, k, 0, joint.name + ".axis_direction.e1"});
    parameters_.push_back({K::kAxisDirection, k, 1, joint.name + ".axis_direction.e2"});
    if (joint.type == JointType::kRevolute) {
      parameters_.push_back({K::kAxisPoint, k, 0, joint.name + ".axis_point.e1"});
      parameters_.push_back({K::kAxisPoint, k, 1, joint.name + ".axis_point.e2"});
      // The last link's frame moved along its own axis: the line is the same, the tip is not
      // (the flange's place along the last axis; the target's own place along it has the same
      // effect, so only a known target lets it be identified).
      if (k == nominal.dof() - 1) {
        parameters_.push_back({K::kAxisPoint, k, 2, joint.name + ".axis_point.along"});
      }
    }
  }
}

Iso3 CalibrationModel::base(const Eigen::VectorXd& x) const {
  Iso3 X = X_MB_;
  X.linear() = rotationVector(x.segment<3>(3)) * X_MB_.linear();
  X.translation() = X_MB_.translation() + x.head<3>();
  return X;
}

Vec3 CalibrationModel::target(const Eigen::VectorXd& x) const {
  return target_T_ + x.segment<3>(target_first_);
}

double CalibrationModel::zeroOffset(const Eigen::VectorXd& x, int k) const {
  return x[offsets_first_ + k];
}

Iso3 CalibrationModel::correction(const Eigen::VectorXd& x, int k) const {
  const ZrpJoint& joint = nominal_.joints[k];
  const auto& [e1, e2] = normals_[k];
  const int a = axis_first_[k];
  const Mat3 R = rotationVector(x[a] * e1 + x[a + 1] * e2);
  Vec3 shift = Vec3::Zero();
  if (joint.type == JointType::kRevolute) shift = x[a + 2] * e1 + x[a + 3] * e2;
  if (joint.type == JointType::kRevolute && k == nominal_.dof() - 1) {
    shift += x[a + 4] * (R * joint.u_B);
  }
  // C_k = translate(b + shift) R translate(-b): the line turned about b, then moved.
  Iso3 C = Iso3::Identity();
  C.linear() = R;
  C.translation() = joint.b_B + shift - R * joint.b_B;
  return base(x) * C;
}

KinematicChain CalibrationModel::chain(const Eigen::VectorXd& x) const {
  if (x.size() != size()) {
    throw std::invalid_argument("calibration: expected " + std::to_string(size()) +
                                " parameter values, got " + std::to_string(x.size()));
  }
  KinematicChain out = nominal_;
  // The physical chain at zero angles has its lines at E_k; the readings are the angles less
  // the zero offsets. prod_k S_k(q_k + d_k) = prod_k S'_k(q_k) G_n, with G_k = G_(k-1) S_k(d_k)
  // and S'_k the screw of the line G_(k-1) E_k (u_k, b_k).
  Iso3 G = Iso3::Identity();
  for (int k = 0; k < nominal_.dof(); ++k) {
    const Iso3 E = correction(x, k);
    ZrpJoint physical = nominal_.joints[k];
    physical.u_B = E.linear() * nominal_.joints[k].u_B;
    physical.b_B = E * nominal_.joints[k].b_B;
    out.joints[k].u_B = G.linear() * physical.u_B;
    out.joints[k].b_B = G * physical.b_B;
    G = G * jointScrew(physical, zeroOffset(x, k));
  }
  const Iso3 E_n = nominal_.dof() > 0 ? correction(x, nominal_.dof() - 1) : base(x);
  out.X_BT0 = G * E_n * nominal_.X_BT0;
  return out;
}

Vec3 CalibrationModel::position(const Eigen::VectorXd& x, const Eigen::VectorXd& q) const {
  return forwardKinematics(chain(x), q) * target(x);
}

Eigen::Matrix3Xd CalibrationModel::positions(const Eigen::VectorXd& x,
                                             const std::vector<Eigen::VectorXd>& q) const {
  const KinematicChain c = chain(x);
  const Vec3 t = target(x);
  Eigen::Matrix3Xd p(3, static_cast<int>(q.size()));
  for (size_t i = 0; i < q.size(); ++i) p.col(static_cast<int>(i)) = forwardKinematics(c, q[i]) * t;
  return p;
}

Eigen::MatrixXd CalibrationModel::identificationJacobian(
    const Eigen::VectorXd& x, const std::vector<Eigen::VectorXd>& q) const {
  // Central differences: a step of 1e-6 (rad or m) keeps both the truncation (~1e-12 of the
  // curvature) and the rounding (~1e-10) far below what identification resolves.
  constexpr double h = 1e-6;
  const int P = static_cast<int>(q.size());
  Eigen::MatrixXd J(3 * P, size());
  Eigen::VectorXd xp = x, xm = x;
  for (int j = 0; j < size(); ++j) {
    xp[j] = x[j] + h;
    xm[j] = x[j] - h;
    const Eigen::Matrix3Xd d = (positions(xp, q) - positions(xm, q)) / (2.0 * h);
    J.col(j) = Eigen::Map<const Eigen::VectorXd>(d.data(), 3 * P);
    xp[j] = x[j];
    xm[j] = x[j];
  }
  return J;
}

std::vector<Iso3> calibratedJointOrigins(const RobotModel& robot, const CalibrationModel& model,
                                         const Eigen::VectorXd& x) {
  const KinematicChain& chain = model.nominal();
  if (robot.joint_frames.size() != robot.chain.joints.size() || robot.chain.dof() != chain.dof()) {
    throw std::invalid_argument("calibration: the robot has no joint frames of this chain");
  }
  std::vector<Iso3> origins;
  Iso3 E_before = Iso3::Identity();  // the correction of the links before joint k
  for (int k = 0; k < chain.dof(); ++k) {
    if (robot.chain.joints[k].name != chain.joints[k].name) {
      throw std::invalid_argument("calibration: joint " + std::to_string(k) + " is '" +
                                  robot.chain.joints[k].name + "', expected '" +
                                  chain.joints[k].name + "'");
    }
    const ChainJointFrames& F = robot.joint_frames[k];
    const Iso3 E = model.correction(x, k);
    // The parent link at zero angles is E_(k-1) X_BP0, the child E_k X_BJ0; the reading is
    // the angle less d_k, so the origin carries the joint's motion by d_k.
    origins.push_back((E_before * F.X_BP0).inverse() * E * F.X_BJ0 *
                      jointMotion(F.axis_J, chain.joints[k].type, model.zeroOffset(x, k)));
    E_before = E;
  }
  return origins;
}

Observability observability(const Eigen::MatrixXd& J_scaled, int poses) {
  Observability o;
  if (J_scaled.cols() == 0 || J_scaled.rows() < J_scaled.cols()) return o;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J_scaled);
  const Eigen::VectorXd& s = svd.singularValues();
  const double s1 = s[0], sm = s[s.size() - 1];
  double log_sum = 0.0;
  for (int i = 0; i < s.size(); ++i) log_sum += std::log(std::max(s[i], 1e-300));
  o.o1 = std::exp(log_sum / static_cast<double>(s.size())) / std::sqrt(std::max(poses, 1));
  o.o2 = s1 > 0 ? sm / s1 : 0.0;
  o.o3 = sm;
  o.o4 = s1 > 0 ? sm * sm / s1 : 0.0;
  o.cond = sm > 0 ? s1 / sm : std::numeric_limits<double>::infinity();
  return o;
}

Iso3 fitRigid(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  const size_t n = std::min(a.size(), b.size());
  Iso3 X = Iso3::Identity();
  if (n == 0) return X;
  Vec3 ca = Vec3::Zero(), cb = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) {
    ca += a[i];
    cb += b[i];
  }
  ca /= static_cast<double>(n);
  cb /= static_cast<double>(n);
  Mat3 H = Mat3::Zero();
  for (size_t i = 0; i < n; ++i) H += (a[i] - ca) * (b[i] - cb).transpose();
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1.0;
  X.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  X.translation() = cb - X.linear() * ca;
  return X;
}

Eigen::VectorXd columnScales(const Eigen::MatrixXd& J) {
  // A column that moves the target by less than 1e-9 m per unit (m or rad) at every pose is
  // rounding: it keeps scale 1, so it stays below identifiableSet's floor.
  Eigen::VectorXd s(J.cols());
  const double floor = 1e-9 * std::sqrt(static_cast<double>(J.rows()) / 3.0);
  for (int j = 0; j < J.cols(); ++j) {
    const double n = J.col(j).norm();
    s[j] = n > floor ? n : 1.0;
  }
  return s;
}

void identifiableSet(const Eigen::MatrixXd& J_scaled, const CalibrationModel& model,
                     double tolerance, std::vector<int>& identified, std::vector<int>& fixed,
                     std::vector<std::string>& why_fixed) {
  identified.clear();
  fixed.clear();
  why_fixed.clear();
  // Gram-Schmidt in the order of preference (twice, for orthogonality in floating point).
  std::vector<Eigen::VectorXd> basis;
  for (int j = 0; j < J_scaled.cols(); ++j) {
    Eigen::VectorXd r = J_scaled.col(j);
    const double norm = r.norm();
    for (int pass = 0; pass < 2; ++pass) {
      for (const auto& e : basis) r -= e.dot(r) * e;
    }
    if (norm > 1e-6 && r.norm() > tolerance * norm) {
      basis.push_back(r / r.norm());
      identified.push_back(j);
      continue;
    }
    fixed.push_back(j);
    if (norm <= 1e-6) {
      why_fixed.push_back("no effect on the measured positions");
      continue;
    }
    // Which kept parameters reproduce its effect: the largest coefficients of its column in
    // theirs.
    Eigen::MatrixXd K(J_scaled.rows(), static_cast<int>(identified.size()));
    for (size_t i = 0; i < identified.size(); ++i) {
      K.col(static_cast<int>(i)) = J_scaled.col(identified[i]);
    }
    const Eigen::VectorXd c = K.colPivHouseholderQr().solve(J_scaled.col(j));
    std::vector<int> order(identified.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return std::abs(c[a]) > std::abs(c[b]); });
    std::string why = "its effect is that of";
    const double top = order.empty() ? 0.0 : std::abs(c[order[0]]);
    int listed = 0;
    for (int i : order) {
      if (listed == 3 || std::abs(c[i]) < 0.05 * top) break;
      why += std::string(listed ? ", " : " ") + model.parameters()[identified[i]].name;
      ++listed;
    }
    why_fixed.push_back(why);
  }
}

namespace {

// The measured positions' residuals (model - measured), stacked 3 a pose.
Eigen::VectorXd residuals(const CalibrationModel& model, const Eigen::VectorXd& x,
                          const std::vector<Eigen::VectorXd>& q, const Eigen::Matrix3Xd& p_M) {
  const Eigen::Matrix3Xd d = model.positions(x, q) - p_M;
  return Eigen::Map<const Eigen::VectorXd>(d.data(), d.size());
}

void errorStats(const Eigen::VectorXd& r, double& rms, double& max) {
  const int P = static_cast<int>(r.size() / 3);
  double sum = 0.0;
  max = 0.0;
  for (int i = 0; i < P; ++i) {
    const double e = r.segment<3>(3 * i).norm();
    sum += e * e;
    max = std::max(max, e);
  }
  rms = P > 0 ? std::sqrt(sum / P) : 0.0;
}

// The measurements' joint readings and measured positions, stacked.
struct MeasuredPoses {
  std::vector<Eigen::VectorXd> q;
  Eigen::Matrix3Xd p_M;
};

// The measurements stacked, each checked against the model's joint count.
MeasuredPoses measuredPoses(const CalibrationModel& model,
                            const std::vector<PositionMeasurement>& measurements) {
  const int P = static_cast<int>(measurements.size());
  if (P < 3) {
    throw std::invalid_argument("calibration: expected at least 3 measurements, got " +
                                std::to_string(P));
  }
  MeasuredPoses poses;
  poses.p_M.resize(3, P);
  for (int i = 0; i < P; ++i) {
    if (measurements[i].q.size() != model.nominal().dof()) {
      throw std::invalid_argument("calibration: measurement " + std::to_string(i + 1) +
                                  ": expected " + std::to_string(model.nominal().dof()) +
                                  " joint values, got " + std::to_string(measurements[i].q.size()));
    }
    poses.q.push_back(measurements[i].q);
    poses.p_M.col(i) = measurements[i].p_M;
  }
  return poses;
}

// The parameters with only the base fitted: the start of the fit.
Eigen::VectorXd baseFitted(const CalibrationModel& model, const std::vector<Eigen::VectorXd>& q,
                           const Eigen::Matrix3Xd& p_M) {
  const int P = static_cast<int>(p_M.cols());
  // The base first: the rigid fit of the nominal positions onto the measured ones.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model.size());
  const Eigen::Matrix3Xd p0 = model.positions(x, q);
  std::vector<Vec3> a, b;
  for (int i = 0; i < P; ++i) {
    a.push_back(p0.col(i));
    b.push_back(p_M.col(i));
  }
  const Iso3 T = fitRigid(a, b);
  const Iso3 X_MB = T * model.nominalBase();
  x.head<3>() = X_MB.translation() - model.nominalBase().translation();
  x.segment<3>(3) = rotationVectorOf(X_MB.linear() * model.nominalBase().linear().transpose());
  return x;
}

// A calibration in progress: the measured poses, the parameters x with their residuals r and
// cost, the Jacobian J at x, and the column scales and the m parameters identified last round.
struct Calibration {
  Calibration(const CalibrationModel& model_in, const CalibrationOptions& options_in,
              MeasuredPoses poses)
      : model(model_in), options(options_in), q(std::move(poses.q)), p_M(std::move(poses.p_M)) {}

  const CalibrationModel& model;
  const CalibrationOptions& options;
  std::vector<Eigen::VectorXd> q;
  Eigen::Matrix3Xd p_M;
  CalibrationResult out;
  Eigen::VectorXd x, r;
  Eigen::MatrixXd J;
  Eigen::VectorXd scale;
  int m = 0;
  double cost = 0.0;
};

// The identification Jacobian at x, with what is held out of the fit.
Eigen::MatrixXd heldJacobian(const Calibration& c) {
  Eigen::MatrixXd M = c.model.identificationJacobian(c.x, c.q);
  // A target whose place is known is held there: its columns are zeroed, so they are fixed.
  if (!c.options.fix_target) return M;
  for (int j = 0; j < c.model.size(); ++j) {
    if (c.model.parameters()[j].kind == CalibrationParameterKind::kTarget) M.col(j).setZero();
  }
  return M;
}

// The identified parameters' columns of `full`, scaled.
Eigen::MatrixXd gathered(const Calibration& c, const Eigen::MatrixXd& full) {
  Eigen::MatrixXd Js(full.rows(), c.m);
  for (int i = 0; i < c.m; ++i) {
    const int j = c.out.identified[i];
    Js.col(i) = full.col(j) / c.scale[j];
  }
  return Js;
}

// Finds again what the poses identify at x: true when it is the set found before.
bool identifyAgain(Calibration& c) {
  CalibrationResult& out = c.out;
  c.scale = columnScales(c.J);
  const Eigen::MatrixXd J_scaled = c.J * c.scale.cwiseInverse().asDiagonal();
  const std::vector<int> before = out.identified;
  identifiableSet(J_scaled, c.model, c.options.rank_tolerance, out.identified, out.fixed,
                  out.why_fixed);
  for (size_t i = 0; i < out.fixed.size(); ++i) {
    if (c.options.fix_target &&
        c.model.parameters()[out.fixed[i]].kind == CalibrationParameterKind::kTarget) {
      out.why_fixed[i] = "held at the given target place (the target is known)";
    }
  }
  c.m = static_cast<int>(out.identified.size());
  return out.identified == before;
}

// A trial step: the first that lowers the cost, the damping raised tenfold until one does (none
// accepted when none does below a damping of 1e12).
struct DampedStep {
  bool accepted = false;
  Eigen::VectorXd step;
  double cost = 0.0;
  Eigen::VectorXd x, r;
  double lambda = 0.0;  // the damping it was taken with
};

// The damped step from x for the scaled normal equations A step = -g, from damping lambda.
DampedStep dampedStep(const Calibration& c, const Eigen::MatrixXd& A, const Eigen::VectorXd& g,
                      double lambda) {
  DampedStep s;
  s.cost = c.cost;
  while (lambda < 1e12) {
    Eigen::MatrixXd A_damped = A;
    A_damped.diagonal() += lambda * A.diagonal().cwiseMax(1e-12);
    s.step = -A_damped.ldlt().solve(g);
    s.x = c.x;
    for (int i = 0; i < c.m; ++i)
      s.x[c.out.identified[i]] += s.step[i] / c.scale[c.out.identified[i]];
    s.r = residuals(c.model, s.x, c.q, c.p_M);
    s.cost = s.r.squaredNorm();
    if (s.cost < c.cost) {
      s.accepted = true;
      break;
    }
    lambda *= 10.0;
  }
  s.lambda = lambda;
  return s;
}

// Levenberg-Marquardt on the identified parameters until no step lowers the cost, a step is
// negligible or the iterations run out.
void levenbergMarquardt(Calibration& c) {
  CalibrationResult& out = c.out;
  // Scaled: y = x * scale, so that dp/dy has unit columns.
  double lambda = 1e-3;
  for (; out.iterations < c.options.max_iterations; ++out.iterations) {
    const Eigen::MatrixXd Js = gathered(c, c.J);
    const Eigen::MatrixXd A = Js.transpose() * Js;
    const Eigen::VectorXd g = Js.transpose() * c.r;
    const DampedStep s = dampedStep(c, A, g, lambda);
    lambda = s.lambda;
    if (!s.accepted) {
      out.converged = true;  // no step lowers the cost: a minimum to rounding
      break;
    }
    const double drop = c.cost - s.cost;
    c.x = s.x;
    c.r = s.r;
    c.cost = s.cost;
    lambda = std::max(lambda / 10.0, 1e-9);
    c.J = heldJacobian(c);
    if (s.step.norm() < 1e-10 || drop < 1e-16 * std::max(c.cost, 1e-30)) {
      out.converged = true;
      ++out.iterations;
      break;
    }
  }
}

// The estimate's covariance, sigma^2 (J^T J)^-1, and what it means at the measured poses.
void setCovariance(Calibration& c) {
  CalibrationResult& out = c.out;
  const int P = static_cast<int>(c.q.size());
  const int m = c.m;
  const Eigen::MatrixXd Js = gathered(c, c.J);
  out.observability = observability(Js, P);
  const int dof_left = 3 * P - m;
  out.sigma_m = dof_left > 0 ? std::sqrt(c.cost / dof_left) : 0.0;
  const Eigen::MatrixXd A_inv = (Js.transpose() * Js).ldlt().solve(Eigen::MatrixXd::Identity(m, m));
  Eigen::VectorXd s_id(m);
  for (int i = 0; i < m; ++i) s_id[i] = c.scale[out.identified[i]];
  out.covariance = out.sigma_m * out.sigma_m * s_id.cwiseInverse().asDiagonal() * A_inv *
                   s_id.cwiseInverse().asDiagonal();
  out.std_dev = Eigen::VectorXd::Zero(c.model.size());
  for (int i = 0; i < m; ++i) out.std_dev[out.identified[i]] = std::sqrt(out.covariance(i, i));
  double sum = 0.0;
  out.predicted_max_m = 0.0;
  for (int i = 0; i < P; ++i) {
    const Eigen::MatrixXd Ji = Js.middleRows(3 * i, 3);
    const double var = out.sigma_m * out.sigma_m * (Ji * A_inv * Ji.transpose()).trace();
    sum += var;
    out.predicted_max_m = std::max(out.predicted_max_m, std::sqrt(var));
  }
  out.predicted_rms_m = std::sqrt(sum / P);
}

}  // namespace

CalibrationResult calibrate(const CalibrationModel& model,
                            const std::vector<PositionMeasurement>& measurements,
                            const CalibrationOptions& options) {
  Calibration c(model, options, measuredPoses(model, measurements));
  CalibrationResult& out = c.out;
  c.x = baseFitted(model, c.q, c.p_M);
  c.r = residuals(model, c.x, c.q, c.p_M);
  errorStats(c.r, out.rms_before_m, out.max_before_m);

  // What the poses identify, on columns scaled to unit norm, then Levenberg-Marquardt on those.
  // The set is found again at the solution: a parameter that had no effect at the nominal (a
  // joint's rotation when the nominal target lies on its axis) may have one at the solution (the
  // target found off that axis). At most three rounds.
  c.J = heldJacobian(c);
  c.cost = c.r.squaredNorm();
  out.iterations = 0;
  for (int round = 0; round < 3; ++round) {
    const bool same = identifyAgain(c);
    if (round > 0 && same) break;
    if (out.iterations >= options.max_iterations) break;
    out.converged = false;
    levenbergMarquardt(c);
  }
  out.x = c.x;
  errorStats(c.r, out.rms_after_m, out.max_after_m);
  setCovariance(c);
  return out;
}

}  // namespace props
