#pragma once
// Frames and rotations. Names carry frames (Drake): X_AB is the pose of frame B in frame A,
// p_AP a point P in A, R_AB a rotation. Lengths are metres, angles radians.

#include <Eigen/Geometry>

namespace props {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Iso3 = Eigen::Isometry3d;
using Quat = Eigen::Quaterniond;

// URDF's roll-pitch-yaw: fixed axes X, then Y, then Z, so R = Rz(yaw) Ry(pitch) Rx(roll).
Mat3 rotationFromRpy(const Vec3& rpy);
// The roll, pitch and yaw (URDF's fixed x-y-z angles) of a rotation: rotationFromRpy's inverse,
// pitch within [-pi/2, pi/2].
Vec3 rpyFromRotation(const Mat3& R);
Iso3 poseFromXyzRpy(const Vec3& xyz, const Vec3& rpy);

// Rotation by `angle` about the unit axis u (Rodrigues).
Mat3 rotationAbout(const Vec3& u, double angle);

// The angle of R_a^T R_b, in [0, pi]: how far apart two orientations are.
double rotationDistance(const Mat3& R_a, const Mat3& R_b);

// A unit quaternion with w >= 0, so that one rotation always prints the same.
Quat canonicalQuaternion(const Mat3& R);

// Shortest distance between the lines {b1 + t u1} and {b2 + s u2} (u unit); parallel lines too.
double lineDistance(const Vec3& u1, const Vec3& b1, const Vec3& u2, const Vec3& b2);

}  // namespace props
