#include "twin/render/cell_scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace props {
namespace {

const Rgb8 kRobotColor = {238, 150, 40};
const Rgb8 kBaseColor = {90, 94, 100};
const Rgb8 kToolColor = {175, 180, 188};
const Rgb8 kTableColor = {150, 128, 104};
const Rgb8 kStandColor = {96, 122, 150};
const Rgb8 kFixtureColor = {120, 140, 120};
const Rgb8 kDieColor = {176, 192, 214};
const Rgb8 kFloorColor = {200, 204, 210};
// Faces of the die meeting at less than this are shaded smooth (a B-spline patch's triangles).
const double kDieCrease = 30.0 * M_PI / 180.0;
// How far the drawn path may stray from its points (well under a pixel in the close views).
const double kPathDrawTol_m = 1e-4;

Rgb8 partColor(PartKind kind) {
  switch (kind) {
    case PartKind::kTable:
      return kTableColor;
    case PartKind::kToolStand:
      return kStandColor;
    case PartKind::kFixture:
      return kFixtureColor;
  }
  return kTableColor;
}

// Ramer-Douglas-Peucker on points [first, last] of one colour: marks the points that keep the
// line within `tol` of the original.
void simplify(const std::vector<Vec3>& p, std::size_t first, std::size_t last, double tol,
              std::vector<char>& keep) {
  std::vector<std::pair<std::size_t, std::size_t>> stack = {{first, last}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    const Vec3 d = p[b] - p[a];
    const double len2 = d.squaredNorm();
    double worst = -1.0;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const Vec3 r = p[i] - p[a];
      const double t = len2 > 0.0 ? std::clamp(r.dot(d) / len2, 0.0, 1.0) : 0.0;
      const double dist = (r - t * d).norm();
      if (dist > worst) {
        worst = dist;
        at = i;
      }
    }
    if (worst > tol) {
      keep[at] = 1;
      stack.push_back({a, at});
      stack.push_back({at, b});
    }
  }
}

}  // namespace

CellScene::CellScene(const Workcell& cell, const RobotModel& robot)
    : robot_(robot), cell_(cell), q_(Eigen::VectorXd::Zero(robot.chain.dof())) {
  for (const CellPart& part : cell.parts) {
    scene_.meshes.push_back(
        {part.name, triangulate(part.shape_P), partColor(part.kind), part.X_WP});
  }
  link_mesh_.assign(robot.links.size(), -1);
  for (std::size_t i = 0; i < robot.links.size(); ++i) {
    const RobotLink& link = robot.links[i];
    if (link.collision_L.empty()) continue;
    link_mesh_[i] = static_cast<int>(scene_.meshes.size());
    scene_.meshes.push_back(
        {link.name, triangulate(link.collision_L), link.moved_by < 0 ? kBaseColor : kRobotColor});
  }
  if (!cell.tool.body_T.empty()) {
    tool_mesh_ = static_cast<int>(scene_.meshes.size());
    scene_.meshes.push_back({cell.tool.name, triangulate(cell.tool.body_T), kToolColor});
  }
  setJoints(q_);
  rebuildFloor();
}

void CellScene::setDie(const TriangleMesh& mesh_D) {
  for (SceneMesh& m : scene_.meshes) {
    if (m.name == "die:" + cell_.die.name) {
      m.mesh = triangulate(mesh_D, kDieCrease);
      scene_.geometryChanged();
      rebuildFloor();
      return;
    }
  }
  scene_.meshes.push_back(
      {"die:" + cell_.die.name, triangulate(mesh_D, kDieCrease), kDieColor, cell_.die.X_WD});
  rebuildFloor();
}

void CellScene::setToolPaths(const std::vector<ToolPath>& paths_P, const Iso3& X_WP,
                             const PathColoring& coloring) {
  const std::vector<Rgb8> colors = pathPointColors(paths_P, coloring);
  // Paths replace earlier ones; the floor grid stays last.
  scene_.lines.erase(std::remove_if(scene_.lines.begin(), scene_.lines.end(),
                                    [](const ScenePolyline& l) { return l.name == "path"; }),
                     scene_.lines.end());
  // One strip over all paths: consecutive paths are joined by the air move between them.
  std::vector<Vec3> p_W;
  for (const ToolPath& path : paths_P) {
    for (const ToolPathPoint& pt : path.points) p_W.push_back(X_WP * pt.p_P);
  }
  // Drawn simplified: within kPathDrawTol_m of every point, and every change of colour kept
  // (a raster pass on a flat face is two points, not hundreds).
  std::vector<char> keep(p_W.size(), 0);
  for (std::size_t a = 0; a < p_W.size();) {
    std::size_t b = a;
    while (b + 1 < p_W.size() && colors[b + 1] == colors[a]) ++b;
    keep[a] = keep[b] = 1;
    if (b + 1 < p_W.size()) keep[b + 1] = 1;
    simplify(p_W, a, b, kPathDrawTol_m, keep);
    a = b + 1;
  }
  ScenePolyline strip;
  strip.name = "path";
  strip.width_px = 2.0f;
  for (std::size_t k = 0; k < p_W.size(); ++k) {
    if (!keep[k]) continue;
    strip.points_W.push_back(p_W[k].cast<float>());
    strip.colors.push_back(colors[k]);
  }
  scene_.lines.insert(scene_.lines.begin(), std::move(strip));
  rebuildFloor();
}

void CellScene::setJoints(const Eigen::VectorXd& q) {
  if (q.size() != robot_.chain.dof()) {
    throw std::invalid_argument("expected " + std::to_string(robot_.chain.dof()) +
                                " joint values, got " + std::to_string(q.size()));
  }
  q_ = q;
  robot_.linkPoses(q, X_BL_);
  for (std::size_t i = 0; i < link_mesh_.size(); ++i) {
    if (link_mesh_[i] >= 0) scene_.meshes[link_mesh_[i]].X_WM = cell_.robot.X_WB * X_BL_[i];
  }
  if (tool_mesh_ >= 0) {
    scene_.meshes[tool_mesh_].X_WM =
        cell_.robot.X_WB * forwardKinematics(robot_.chain, q) * cell_.tool.X_FT;
  }
}

Iso3 CellScene::toolCentre_W() const {
  return cell_.robot.X_WB * forwardKinematics(robot_.chain, q_) * cell_.tool.X_FT * cell_.tool.X_TC;
}

Eigen::AlignedBox3d CellScene::bounds() const {
  Scene without_floor;
  without_floor.meshes = scene_.meshes;
  for (int i = 0; i < floor_line_first_; ++i) without_floor.lines.push_back(scene_.lines[i]);
  return without_floor.bounds();
}

// Floor lines every 0.5 m under the cell, a little wider than it.
void CellScene::rebuildFloor() {
  scene_.lines.erase(std::remove_if(scene_.lines.begin(), scene_.lines.end(),
                                    [](const ScenePolyline& l) { return l.name == "floor"; }),
                     scene_.lines.end());
  floor_line_first_ = static_cast<int>(scene_.lines.size());
  const Eigen::AlignedBox3d box = bounds();
  const double step = 0.5;
  const double x0 = std::floor(box.min().x() / step - 1) * step;
  const double x1 = std::ceil(box.max().x() / step + 1) * step;
  const double y0 = std::floor(box.min().y() / step - 1) * step;
  const double y1 = std::ceil(box.max().y() / step + 1) * step;
  auto add = [&](Vec3 a, Vec3 b) {
    ScenePolyline l;
    l.name = "floor";
    l.points_W = {a.cast<float>(), b.cast<float>()};
    l.colors = {kFloorColor, kFloorColor};
    l.width_px = 1.0f;
    scene_.lines.push_back(std::move(l));
  };
  for (double x = x0; x <= x1 + 1e-9; x += step) add({x, y0, 0}, {x, y1, 0});
  for (double y = y0; y <= y1 + 1e-9; y += step) add({x0, y, 0}, {x1, y, 0});
  scene_.geometryChanged();
}

}  // namespace props
