#pragma once
// What `props render`, `props video` and `props run` share: the cell of a scenario made ready to
// draw (the robot, the die mesh and its tool paths when the die can be imported), the views
// rendered and timed, and the run's trajectory made into a video (no IK here: the frames are the
// trajectory's knots, sampled as the physics stage commands them).

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "twin/core/force_run.h"
#include "twin/core/robot.h"
#include "twin/core/scenario.h"
#include "twin/core/trajectory.h"
#include "twin/render/cell_scene.h"
#include "twin/render/gl_renderer.h"

namespace props {

// A scenario's cell for drawing: the die's mesh and its tool paths when the scenario has a die
// (`die_note` says why not otherwise).
struct CellForRender {
  Scenario scenario;
  RobotModel robot;
  std::optional<TriangleMesh> die_mesh_D;  // placed by scenario.cell.die.X_WD
  std::vector<ToolPath> paths_W;           // world frame
  std::string die_note;
};
// The scenario, its robot, its die (twin/cad) and the tool paths it asks for.
CellForRender loadCellForRender(const std::string& scenario_file);
// The same from what is already loaded and planned (props run).
CellForRender prepareCellForRender(Scenario scenario, RobotModel robot, TriangleMesh die_mesh_D,
                                   std::vector<ToolPath> paths_W);

// The cell as a scene at the robot's joints q (empty: at the arm's home, scenarioHome), paths
// coloured by `by`.
CellScene makeCellScene(const CellForRender& cell, ColorBy by, const Eigen::VectorXd& q = {});

// "1280x720" into width and height; throws InputError naming the flag for anything else or for
// odd sizes when `even` (video).
void parseSize(const std::string& text, const std::string& flag, bool even, int& width,
               int& height);

// A comma-separated list; each item must be one of `allowed` (InputError naming the flag).
std::vector<std::string> parseList(const std::string& text, const std::string& flag,
                                   const std::vector<std::string>& allowed);

// The colouring of the cell's paths: the colour bar spans the scenario's force band, with room.
PathColoring pathColoring(const Scenario& s, ColorBy by);

// A renderer, or InputError with the reason when this machine cannot render.
std::unique_ptr<GlRenderer> makeRenderer(int width, int height);

struct RenderedViews {
  std::vector<std::string> views;
  std::vector<RgbImage> images;
  double ms_per_frame = 0.0;  // mean render + read-back time of one frame (5 of each view, after
                              // a warm-up frame)
};

// Renders each view (iso, top, front, side, or grid: the four in a 2x2 composite, framed on the
// cell; or one of the scenario's cameras), with the path legend; each `repeats` times for its
// time (ms_per_frame), after a warm-up frame.
RenderedViews renderViews(GlRenderer& renderer, CellScene& cell,
                          const std::vector<std::string>& views, const PathColoring& coloring,
                          const std::vector<CameraEntry>& cameras = {}, int repeats = 5);

// The views a scenario can be seen from: the presets, grid and its own cameras.
std::vector<std::string> viewNames(const Scenario& s);

// Writes DIR/<view>.png for each image, after every image is made. Returns the paths.
std::vector<std::string> writeViews(const RenderedViews& rendered,
                                    const std::filesystem::path& dir);

// One frame of a video: the arm's joints at a time of the trajectory.
struct MotionFrame {
  double t_s = 0.0;
  Eigen::VectorXd q;
  int point_index = 0;  // the path point the move heads for, over all paths
  double force_n = std::numeric_limits<double>::quiet_NaN();  // NaN: not known
};

struct Motion {
  std::vector<MotionFrame> frames;
  int point_count = 0;
  double duration_s = 0.0;
};

// Frames at 1 / fps over the trajectory, the joints as the physics stage commands them
// (sampleTrajectory); with `samples` (the recorded run at its substep), the force of the last
// sample at or before each frame.
Motion trajectoryMotion(const Trajectory& trajectory, int point_count, double fps,
                        const std::vector<RunSample>& samples = {});

struct VideoStats {
  int frames = 0;
  double duration_s = 0.0;    // of the video
  double wall_s = 0.0;        // to make it
  double ms_per_frame = 0.0;  // render + read-back
};

// Renders the frames (joint vectors, times and caption data) into an MP4 seen from `view`.
VideoStats writeVideo(GlRenderer& renderer, CellScene& cell, const Motion& motion,
                      const std::string& view, const PathColoring& coloring, double fps,
                      const std::string& path, const std::vector<CameraEntry>& cameras = {});

}  // namespace props
