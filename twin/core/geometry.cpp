#include "twin/core/geometry.h"

#include <algorithm>
#include <cmath>

namespace props {

Mat3 rotationFromRpy(const Vec3& rpy) {
  const Eigen::AngleAxisd roll(rpy.x(), Vec3::UnitX());
  const Eigen::AngleAxisd pitch(rpy.y(), Vec3::UnitY());
  const Eigen::AngleAxisd yaw(rpy.z(), Vec3::UnitZ());
  return (yaw * pitch * roll).toRotationMatrix();
}

Vec3 rpyFromRotation(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  if (std::abs(R(2, 0)) > 1.0 - 1e-12) {  // gimbal lock: the roll folded into the yaw
    return Vec3(0.0, pitch, std::atan2(-R(0, 1), R(1, 1)));
  }
  return Vec3(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
}

Iso3 poseFromXyzRpy(const Vec3& xyz, const Vec3& rpy) {
  Iso3 X = Iso3::Identity();
  X.linear() = rotationFromRpy(rpy);
  X.translation() = xyz;
  return X;
}

Mat3 rotationAbout(const Vec3& u, double angle) {
  // R = I + sin(a) [u]x + (1 - cos(a)) [u]x^2, written out to avoid temporaries.
  const double s = std::sin(angle);
  const double c = std::cos(angle);
  const double v = 1.0 - c;
  Mat3 R;
  R << c + u.x() * u.x() * v, u.x() * u.y() * v - u.z() * s, u.x() * u.z() * v + u.y() * s,
      u.y() * u.x() * v + u.z() * s, c + u.y() * u.y() * v, u.y() * u.z() * v - u.x() * s,
      u.z() * u.x() * v - u.y() * s, u.z() * u.y() * v + u.x() * s, c + u.z() * u.z() * v;
  return R;
}

double rotationDistance(const Mat3& R_a, const Mat3& R_b) {
  // atan2 of the axis-angle parts stays accurate near 0 and pi, unlike acos of the trace.
  const Mat3 R = R_a.transpose() * R_b;
  const Vec3 w(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * w.norm(), 0.5 * (R.trace() - 1.0));
}

Quat canonicalQuaternion(const Mat3& R) {
  Quat q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

double lineDistance(const Vec3& u1, const Vec3& b1, const Vec3& u2, const Vec3& b2) {
  const Vec3 d = b2 - b1;
  const Vec3 n = u1.cross(u2);
  const double sin_angle = n.norm();
  if (sin_angle < 1e-12) return (d - d.dot(u1) * u1).norm();  // parallel
  return std::abs(d.dot(n)) / sin_angle;
}

}  // namespace props
