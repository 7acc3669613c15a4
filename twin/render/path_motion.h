#pragma once
// The robot along the tool paths, frame by frame: the paths are timed by their feed rates,
// sampled at the video's frame rate, and each sample is solved by the project's IK in path mode
// (IkSolver::solveStep, seeded by the frame before). A sample reachable only on another branch
// is solved there (the robot jumps; counted); one the IK cannot reach at all keeps the previous
// joints and is counted: an unreachable pose is a result, not an error.

#include <limits>
#include <vector>

#include "twin/core/ik.h"
#include "twin/core/tool_path.h"
#include "twin/core/workcell.h"

namespace props {

struct MotionFrame {
  double t_s = 0.0;
  Eigen::VectorXd q;
  int point_index = 0;  // the path point the tool is at or has last passed, over all paths
  double force_n = std::numeric_limits<double>::quiet_NaN();  // NaN: not known
  bool ik_ok = true;
  bool branch_change = false;  // solved only on another branch than the frame before
};

struct MotionOptions {
  double fps = 30.0;
  double default_feed_m_per_s = 0.03;  // for points whose feed is 0 (air moves)
  IkOptions ik;
};

struct Motion {
  std::vector<MotionFrame> frames;
  int point_count = 0;
  int ik_failures = 0;
  int branch_changes = 0;
  double duration_s = 0.0;
};

// Time of each path point from the start (all paths in order), from the distances and feeds.
std::vector<double> pathTimes(const std::vector<ToolPath>& paths, double default_feed_m_per_s);

// Frames at 1 / fps over the whole path. The tool centre is put on each point with its z along
// the point's axis; the rotation about the axis is carried from sample to sample (no twist).
// paths_P are in the frame X_WP places in the world; force_n, when not empty, is one value a
// point (the recorded contact force) and is shown per frame. `seed` starts the IK.
Motion followToolPaths(IkSolver& ik, const Workcell& cell, const std::vector<ToolPath>& paths_P,
                       const Iso3& X_WP, const Eigen::VectorXd& seed,
                       const std::vector<double>& force_n, const MotionOptions& options);

}  // namespace props
