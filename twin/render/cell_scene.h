#pragma once
// The cell as a Scene: the robot's links (their collision geometry, triangulated), the tool on
// the flange, the tables and tool stands, the die mesh on its pose, the tool paths as coloured
// lines and a floor grid. Set the joints per frame; the geometry is built once.

#include <optional>
#include <vector>

#include "twin/core/robot.h"
#include "twin/core/tool_path.h"
#include "twin/core/workcell.h"
#include "twin/render/path_colors.h"
#include "twin/render/scene.h"

namespace props {

class CellScene {
 public:
  // The robot stands at cell.robot.X_WB at q = 0; the die and paths are added by the setters.
  CellScene(const Workcell& cell, const RobotModel& robot);

  // The die mesh in the die frame (metres), drawn at cell.die.X_WD.
  void setDie(const TriangleMesh& mesh_D);
  // Tool paths in the frame X_WP places in the world (the die frame: cell.die.X_WD), coloured
  // as `coloring` says. Throws std::invalid_argument for marks of the wrong length.
  void setToolPaths(const std::vector<ToolPath>& paths_P, const Iso3& X_WP,
                    const PathColoring& coloring);
  // Poses the robot and the tool. Throws std::invalid_argument for q of the wrong size.
  void setJoints(const Eigen::VectorXd& q);

  const Scene& scene() const { return scene_; }
  Scene& scene() { return scene_; }
  const Eigen::VectorXd& joints() const { return q_; }
  // What the cameras frame: every mesh at the current pose and the paths (not the floor grid).
  Eigen::AlignedBox3d bounds() const;
  // The tool centre point in the world at the current joints.
  Iso3 toolCentre_W() const;

 private:
  void rebuildFloor();

  const RobotModel& robot_;
  Workcell cell_;
  Scene scene_;
  Eigen::VectorXd q_;
  std::vector<int> link_mesh_;  // scene mesh of each robot link, -1 for links without geometry
  int tool_mesh_ = -1;
  int floor_line_first_ = -1;
  std::vector<Iso3> X_BL_;
};

}  // namespace props
