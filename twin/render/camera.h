#pragma once
// Cameras: the multi-view presets of the paper's layout planning (iso, top, front, side), poses
// given in the scenario, and framing that fits a box (the cell) into the image.
//
// World axes: z up. `front` looks along +y (the x-z plane, x to the right), `side` along -x (the
// y-z plane, y to the right), `top` down -z (x to the right, y up), `iso` from (+x, -y, +z)
// towards the centre in perspective. top, front and side are orthographic, as drawings are.

#include <optional>
#include <string>
#include <vector>

#include "twin/core/geometry.h"

namespace props {

struct Camera {
  Vec3 eye_W = Vec3(3, -3, 3);
  Vec3 target_W = Vec3::Zero();
  Vec3 up_W = Vec3::UnitZ();
  bool orthographic = false;
  double fov_y_rad = 0.6;      // perspective
  double half_height_m = 1.0;  // orthographic: half the visible height at the target
  double near_m = 0.01, far_m = 100.0;

  Eigen::Matrix4f view() const;                     // world to camera (OpenGL: looks down -z)
  Eigen::Matrix4f projection(double aspect) const;  // camera to clip space
};

// The preset names, in the order the grid composes them: iso, top, front, side.
const std::vector<std::string>& presetViews();
bool isPresetView(const std::string& name);

// The preset `view` framed so that `bounds` fills the image of this aspect (width / height) with
// a margin of `margin` (0.05: 5 % on each side). Throws std::invalid_argument for another name.
Camera presetCamera(const std::string& view, const Eigen::AlignedBox3d& bounds, double aspect,
                    double margin = 0.05);

// A camera looking from eye to target, its distance or height kept and its near and far planes
// set to the bounds (so a scenario's camera sees the whole cell without clipping).
Camera lookAtCamera(const Vec3& eye_W, const Vec3& target_W, const Vec3& up_W, double fov_y_rad,
                    const Eigen::AlignedBox3d& bounds);

}  // namespace props
