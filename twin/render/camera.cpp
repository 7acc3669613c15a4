#include "twin/render/camera.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace props {
namespace {

// A camera basis: right, up and back (towards the eye), from a viewing direction.
struct Basis {
  Vec3 right, up, back;
};

Basis basisOf(const Vec3& forward_W, const Vec3& up_hint_W) {
  Basis b;
  b.back = -forward_W.normalized();
  b.right = up_hint_W.cross(b.back);
  if (b.right.norm() < 1e-9) b.right = b.back.unitOrthogonal();
  b.right.normalize();
  b.up = b.back.cross(b.right);
  return b;
}

std::vector<Vec3> corners(const Eigen::AlignedBox3d& box) {
  std::vector<Vec3> c;
  for (int i = 0; i < 8; ++i)
    c.push_back(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i)));
  return c;
}

// Near and far planes that hold the whole box, seen from the camera.
void fitDepth(Camera& cam, const Eigen::AlignedBox3d& box) {
  const Basis b = basisOf(cam.target_W - cam.eye_W, cam.up_W);
  double lo = 1e30, hi = -1e30;
  for (const Vec3& c : corners(box)) {
    const double depth = -(c - cam.eye_W).dot(b.back);
    lo = std::min(lo, depth);
    hi = std::max(hi, depth);
  }
  const double span = std::max(hi - lo, 1e-3);
  cam.far_m = hi + 0.05 * span;
  cam.near_m = cam.orthographic ? lo - 0.05 * span : std::max(lo - 0.05 * span, 1e-3 * cam.far_m);
}

}  // namespace

Eigen::Matrix4f Camera::view() const {
  const Basis b = basisOf(target_W - eye_W, up_W);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = b.right.transpose();
  m.block<1, 3>(1, 0) = b.up.transpose();
  m.block<1, 3>(2, 0) = b.back.transpose();
  m(0, 3) = -b.right.dot(eye_W);
  m(1, 3) = -b.up.dot(eye_W);
  m(2, 3) = -b.back.dot(eye_W);
  return m.cast<float>();
}

Eigen::Matrix4f Camera::projection(double aspect) const {
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  const double n = near_m, f = far_m;
  if (orthographic) {
    const double t = half_height_m, r = half_height_m * aspect;
    p(0, 0) = 1.0 / r;
    p(1, 1) = 1.0 / t;
    p(2, 2) = -2.0 / (f - n);
    p(2, 3) = -(f + n) / (f - n);
    p(3, 3) = 1.0;
  } else {
    const double t = 1.0 / std::tan(0.5 * fov_y_rad);
    p(0, 0) = t / aspect;
    p(1, 1) = t;
    p(2, 2) = -(f + n) / (f - n);
    p(2, 3) = -2.0 * f * n / (f - n);
    p(3, 2) = -1.0;
  }
  return p.cast<float>();
}

const std::vector<std::string>& presetViews() {
  static const std::vector<std::string> views = {"iso", "top", "front", "side"};
  return views;
}

bool isPresetView(const std::string& name) {
  const auto& v = presetViews();
  return std::find(v.begin(), v.end(), name) != v.end();
}

Camera presetCamera(const std::string& view, const Eigen::AlignedBox3d& bounds, double aspect,
                    double margin) {
  Vec3 forward, up = Vec3::UnitZ();
  Camera cam;
  if (view == "iso") {
    forward = Vec3(-1.0, 1.0, -0.8);
  } else if (view == "top") {
    forward = -Vec3::UnitZ();
    up = Vec3::UnitY();
    cam.orthographic = true;
  } else if (view == "front") {
    forward = Vec3::UnitY();
    cam.orthographic = true;
  } else if (view == "side") {
    forward = -Vec3::UnitX();
    cam.orthographic = true;
  } else {
    throw std::invalid_argument("unknown view '" + view + "'");
  }
  const Basis b = basisOf(forward, up);
  const Vec3 centre = bounds.center();
  const double scale = 1.0 / (1.0 - 2.0 * margin);
  // Extents of the box across the image, around the centre.
  double half_x = 0.0, half_y = 0.0, half_depth = 0.0;
  for (const Vec3& c : corners(bounds)) {
    half_x = std::max(half_x, std::abs((c - centre).dot(b.right)));
    half_y = std::max(half_y, std::abs((c - centre).dot(b.up)));
    half_depth = std::max(half_depth, std::abs((c - centre).dot(b.back)));
  }
  half_x = std::max(half_x, 1e-3);
  half_y = std::max(half_y, 1e-3);
  cam.up_W = b.up;
  cam.target_W = centre;
  if (cam.orthographic) {
    cam.half_height_m = scale * std::max(half_y, half_x / aspect);
    cam.eye_W = centre + b.back * (half_depth + 1.0);
  } else {
    // The nearest distance at which every corner is inside both half-angles.
    const double tan_y = std::tan(0.5 * cam.fov_y_rad) / scale, tan_x = tan_y * aspect;
    double dist = 0.0;
    for (const Vec3& c : corners(bounds)) {
      const Vec3 r = c - centre;
      const double toward = r.dot(b.back);  // corners nearer the eye need more distance
      dist = std::max(dist, std::abs(r.dot(b.right)) / tan_x + toward);
      dist = std::max(dist, std::abs(r.dot(b.up)) / tan_y + toward);
    }
    cam.eye_W = centre + b.back * dist;
  }
  fitDepth(cam, bounds);
  return cam;
}

Camera lookAtCamera(const Vec3& eye_W, const Vec3& target_W, const Vec3& up_W, double fov_y_rad,
                    const Eigen::AlignedBox3d& bounds) {
  Camera cam;
  cam.eye_W = eye_W;
  cam.target_W = target_W;
  cam.up_W = up_W;
  cam.fov_y_rad = fov_y_rad;
  Eigen::AlignedBox3d box = bounds;
  box.extend(target_W);
  fitDepth(cam, box);
  return cam;
}

}  // namespace props
