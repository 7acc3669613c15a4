#include "twin/pipeline/layout_pictures.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "twin/pipeline/render_support.h"
#include "twin/png/bitmap_font.h"
#include "twin/render/camera.h"
#include "twin/render/gl_renderer.h"
#include "twin/render/scene.h"

namespace props {
namespace {

constexpr Rgb8 kInk = {30, 30, 30};
constexpr Rgb8 kGrey = {150, 150, 150};
constexpr Rgb8 kGiven = {31, 119, 180};

// Red (0) through yellow (0.5) to green (1).
Rgb8 shareColor(double v) {
  v = std::clamp(v, 0.0, 1.0);
  const double a[3] = {215, 48, 39}, m[3] = {254, 224, 139}, b[3] = {26, 152, 80};
  Rgb8 c;
  for (int k = 0; k < 3; ++k) {
    const double x =
        v < 0.5 ? a[k] + (m[k] - a[k]) * v / 0.5 : m[k] + (b[k] - m[k]) * (v - 0.5) / 0.5;
    c[k] = static_cast<std::uint8_t>(std::lround(x));
  }
  return c;
}

void fillRect(RgbImage& img, int x0, int y0, int x1, int y1, Rgb8 c) {
  for (int y = std::max(0, y0); y <= std::min(img.height - 1, y1); ++y) {
    for (int x = std::max(0, x0); x <= std::min(img.width - 1, x1); ++x)
      img.set(x, y, c[0], c[1], c[2]);
  }
}

void drawLine(RgbImage& img, double x0, double y0, double x1, double y1, Rgb8 c, int width) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::max(1, static_cast<int>(std::ceil(2.0 * len)));
  const int h = width / 2;
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
    const int y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    fillRect(img, x - h, y - h, x - h + width - 1, y - h + width - 1, c);
  }
}

void fillCircle(RgbImage& img, double cx, double cy, double r, Rgb8 c) {
  for (int y = static_cast<int>(cy - r); y <= static_cast<int>(cy + r) + 1; ++y) {
    for (int x = static_cast<int>(cx - r); x <= static_cast<int>(cx + r) + 1; ++x) {
      if (std::hypot(x - cx, y - cy) <= r) img.set(x, y, c[0], c[1], c[2]);
    }
  }
}

std::string fixed(double v, int decimals) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << v;
  return s.str();
}

// The die's box footprint (its lower rectangle's corners) in the world at X_WD, x-y.
std::vector<Eigen::Vector2d> footprint(const DieModel& die, const Iso3& X_WD) {
  const Eigen::AlignedBox3d& b = die.bounds;
  const double z = b.min().z();
  std::vector<Eigen::Vector2d> out;
  for (const auto& [x, y] : {std::pair{b.min().x(), b.min().y()},
                             {b.max().x(), b.min().y()},
                             {b.max().x(), b.max().y()},
                             {b.min().x(), b.max().y()}}) {
    out.push_back((X_WD * Vec3(x, y, z)).head<2>());
  }
  return out;
}

// The share shown for a grid sample: its reachable fraction, or for one given up early the share
// of the points it marked that were free.
double shownShare(const PlacementScore& s) {
  if (s.complete || s.marked == 0) return s.reachable_fraction;
  return static_cast<double>(s.free) / static_cast<double>(s.marked);
}

// The world x-y the map shows, so that nothing the search moves or meets falls off it.
Eigen::AlignedBox2d mapWindow(const LayoutResult& layout, const Scenario& scenario,
                              const DieModel& die) {
  // The window: the region, the robot's base, the parts near it and both die boxes.
  Eigen::AlignedBox2d window = layout.region;
  window.extend(layout.given_placement.X_WB.translation().head<2>());
  window.extend(layout.best_placement.X_WB.translation().head<2>());
  for (const auto* X : {&layout.given_placement.X_WD, &layout.best_placement.X_WD}) {
    for (const Eigen::Vector2d& p : footprint(die, *X)) window.extend(p);
  }
  for (const CellPart& part : scenario.cell.parts) {
    for (const ConvexPolyhedron& piece : part.shape_P.pieces) {
      const Eigen::AlignedBox3d b = placedBox(piece.bounds(), part.X_WP);
      window.extend(b.min().head<2>());
      window.extend(b.max().head<2>());
    }
  }
  const Eigen::Vector2d pad(0.15, 0.15);
  window = Eigen::AlignedBox2d(window.min() - pad, window.max() + pad);
  return window;
}

// The map's window on the picture, so that every layer draws world x-y at the same pixels.
struct MapFrame {
  Eigen::AlignedBox2d window;
  double scale;
  int top, side;
  // World x-y to the picture's pixels (y down).
  Eigen::Vector2d px(const Eigen::Vector2d& w) const {
    return Eigen::Vector2d(side + (w.x() - window.min().x()) * scale,
                           top + (window.max().y() - w.y()) * scale);
  }
};

// The region where the body may stand, and on it each grid position's best share.
void drawShares(RgbImage& img, const MapFrame& f, const LayoutResult& layout, double grid_m) {
  // The region where the body may stand.
  const Eigen::Vector2d r0 = f.px({layout.region.min().x(), layout.region.max().y()});
  const Eigen::Vector2d r1 = f.px({layout.region.max().x(), layout.region.min().y()});
  fillRect(img, static_cast<int>(r0.x()), static_cast<int>(r0.y()), static_cast<int>(r1.x()),
           static_cast<int>(r1.y()), Rgb8{225, 225, 225});
  // Each grid position: the best share over its yaws.
  std::map<std::pair<long, long>, std::pair<Eigen::Vector2d, double>> cells;
  Eigen::Vector2d low(1e9, 1e9);  // the grid's first position: squares keyed from it
  for (const LayoutSample& g : layout.grid) {
    low = low.cwiseMin(Eigen::Vector2d(g.placement.x, g.placement.y));
  }
  for (const LayoutSample& g : layout.grid) {
    if (!g.score.feasible) continue;
    const std::pair<long, long> key{std::lround((g.placement.x - low.x()) / grid_m),
                                    std::lround((g.placement.y - low.y()) / grid_m)};
    auto it = cells.find(key);
    const double v = shownShare(g.score);
    if (it == cells.end()) {
      cells[key] = {Eigen::Vector2d(g.placement.x, g.placement.y), v};
    } else {
      it->second.second = std::max(it->second.second, v);
    }
  }
  const double half = 0.5 * grid_m * f.scale;
  for (const auto& [key, cell] : cells) {
    const Eigen::Vector2d c = f.px(cell.first);
    fillRect(img, static_cast<int>(std::lround(c.x() - half)),
             static_cast<int>(std::lround(c.y() - half)),
             static_cast<int>(std::lround(c.x() + half)) - 1,
             static_cast<int>(std::lround(c.y() + half)) - 1, shareColor(cell.second));
  }
}

// The cell parts' footprints, so that a placement's neighbours show.
void drawParts(RgbImage& img, const MapFrame& f, const Scenario& scenario) {
  // The parts' footprints.
  for (const CellPart& part : scenario.cell.parts) {
    for (const ConvexPolyhedron& piece : part.shape_P.pieces) {
      const Eigen::AlignedBox3d b = placedBox(piece.bounds(), part.X_WP);
      const Eigen::Vector2d a = f.px(b.min().head<2>()), c = f.px(b.max().head<2>());
      drawLine(img, a.x(), a.y(), c.x(), a.y(), kGrey, 1);
      drawLine(img, c.x(), a.y(), c.x(), c.y(), kGrey, 1);
      drawLine(img, c.x(), c.y(), a.x(), c.y(), kGrey, 1);
      drawLine(img, a.x(), c.y(), a.x(), a.y(), kGrey, 1);
    }
  }
}

// The die's box footprint at X_WD, outlined.
void drawOutline(RgbImage& img, const MapFrame& f, const DieModel& die, const Iso3& X_WD,
                 Rgb8 color, int w) {
  const std::vector<Eigen::Vector2d> fp = footprint(die, X_WD);
  for (std::size_t i = 0; i < fp.size(); ++i) {
    const Eigen::Vector2d a = f.px(fp[i]), b = f.px(fp[(i + 1) % fp.size()]);
    drawLine(img, a.x(), a.y(), b.x(), b.y(), color, w);
  }
}

// A robot's base at X_WB: a disc, its x axis and its label.
void drawRobotMark(RgbImage& img, const MapFrame& f, const Iso3& X_WB, Rgb8 color,
                   const std::string& label) {
  const Eigen::Vector2d b = f.px(X_WB.translation().head<2>());
  const double radius = std::max(6.0, 0.08 * f.scale);
  fillCircle(img, b.x(), b.y(), radius, color);
  const Vec3 ahead = X_WB * Vec3(0.25, 0, 0);  // its x axis
  const Eigen::Vector2d a = f.px(ahead.head<2>());
  drawLine(img, b.x(), b.y(), a.x(), a.y(), color, 2);
  drawText(img, static_cast<int>(b.x() - 0.5 * textWidth(label, 2)),
           static_cast<int>(b.y() + radius + 6), label, 2, color);
}

// A placement as the legend states it: x, y and yaw.
std::string placementText(const Placement& p) {
  return "x " + fixed(p.x, 3) + " m, y " + fixed(p.y, 3) + " m, yaw " +
         fixed(std::remainder(p.yaw, 2.0 * M_PI) * 180.0 / M_PI, 1) + " deg";
}

// The title above the map; below it (from row ly) the colour scale, the two placements' figures
// and the verdict.
void drawMapText(RgbImage& img, const LayoutResult& layout, const Scenario& scenario, int side,
                 int ly) {
  const bool die_varied = layout.vary != LayoutVary::kRobot;
  const Placement& best = layout.best_placement;
  // Title, legend and figures.
  drawText(img, side, 14,
           scenario.name + ": reach map, " + toString(layout.vary) + " varied, " +
               std::to_string(layout.grid.size()) + " grid placements",
           2, kInk);
  drawText(img, side, 34,
           "each square: the best share of polish points reached over the yaws at that position", 1,
           kInk);
  drawText(img, side, 45,
           "(the grid is a survey by reach alone; collisions are checked at the final placements)",
           1, kInk);
  for (int i = 0; i <= 200; ++i) {
    const Rgb8 c = shareColor(i / 200.0);
    fillRect(img, side + i * 2, ly, side + i * 2 + 1, ly + 14, c);
  }
  drawText(img, side, ly + 20, "0 %", 1, kInk);
  drawText(img, side + 190, ly + 20, "50 %", 1, kInk);
  drawText(img, side + 380, ly + 20, "100 %", 1, kInk);
  drawText(img, side + 440, ly, "black: best, " + placementText(best), 1, kInk);
  drawText(img, side + 440, ly + 14,
           "  " + fixed(100.0 * layout.best.reachable_fraction, 2) + " % of points free", 1, kInk);
  drawText(img, side + 440, ly + 32, "blue: given, " + placementText(layout.given_placement), 1,
           kGiven);
  drawText(img, side + 440, ly + 46,
           "  " + fixed(100.0 * layout.given.reachable_fraction, 2) + " % of points free", 1,
           kGiven);
  drawText(img, side, ly + 44,
           "grey: parts; light grey: where the " + std::string(die_varied ? "die" : "robot") +
               " may stand",
           1, kInk);
  drawText(img, side, ly + 62, layout.verdict.substr(0, 150), 1, kInk);
}

}  // namespace

RgbImage reachMap(const LayoutResult& layout, const Scenario& scenario, const DieModel& die,
                  double grid_m) {
  const bool die_varied = layout.vary != LayoutVary::kRobot;
  const Eigen::AlignedBox2d window = mapWindow(layout, scenario, die);
  const int width = 960, top = 56, bottom = 120, side = 24;
  const double scale = (width - 2.0 * side) / window.sizes().x();
  const int map_h = static_cast<int>(std::ceil(window.sizes().y() * scale));
  RgbImage img(width, top + map_h + bottom, 255);
  const MapFrame f{window, scale, top, side};
  drawShares(img, f, layout, grid_m);
  drawParts(img, f, scenario);
  drawOutline(img, f, die, layout.given_placement.X_WD, kGiven, 2);
  drawOutline(img, f, die, layout.best_placement.X_WD, kInk, 3);
  // The robot's base, and where the best placement puts it when the robot is varied.
  drawRobotMark(img, f, layout.given_placement.X_WB, die_varied ? kInk : kGiven,
                die_varied ? "robot" : "robot (given)");
  if (!die_varied) drawRobotMark(img, f, layout.best_placement.X_WB, kInk, "robot (best)");
  // The best placement's position marked.
  const Placement& best = layout.best_placement;
  const Eigen::Vector2d bp = f.px({best.x, best.y});
  drawLine(img, bp.x() - 10, bp.y() - 10, bp.x() + 10, bp.y() + 10, kInk, 3);
  drawLine(img, bp.x() - 10, bp.y() + 10, bp.x() + 10, bp.y() - 10, kInk, 3);
  drawMapText(img, layout, scenario, side, top + map_h + 12);
  return img;
}

RgbImage facesPicture(const LayoutResult& layout, const Scenario& scenario, const DieModel& die,
                      bool best) {
  const PlacementScore& score = best ? layout.best : layout.given;
  const Placement& placement = best ? layout.best_placement : layout.given_placement;
  const int view = 560, band = 110;
  std::unique_ptr<GlRenderer> renderer = makeRenderer(2 * view, view);
  Scene scene;
  std::map<int, const FaceShare*> shares;
  for (const FaceShare& f : score.faces) shares[f.face] = &f;
  for (const DieFace& face : die.faces) {
    TriangleMesh m;
    m.vertices = die.mesh.vertices;
    m.triangles.assign(die.mesh.triangles.begin() + face.first_triangle,
                       die.mesh.triangles.begin() + face.first_triangle + face.triangle_count);
    SceneMesh sm;
    sm.name = "face " + std::to_string(face.index);
    sm.mesh = triangulate(m, 0.5);
    auto it = shares.find(face.index);
    sm.color = it == shares.end() ? Rgb8{200, 200, 200} : shareColor(it->second->share());
    sm.X_WM = placement.X_WD;
    scene.meshes.push_back(std::move(sm));
  }
  scene.geometryChanged();
  const Eigen::AlignedBox3d bounds = scene.bounds();
  renderer->clear(scene.background);
  renderer->draw(scene, presetCamera("top", bounds, 1.0), 0, 0, view, view);
  renderer->draw(scene, presetCamera("iso", bounds, 1.0), view, 0, view, view);
  RgbImage frame;
  renderer->read(frame);
  RgbImage img(frame.width, frame.height + band, 255);
  std::copy(frame.rgb.begin(), frame.rgb.end(), img.rgb.begin());
  drawText(img, 12, 10,
           scenario.name + ": the faces of the die at the " + (best ? "best" : "given") +
               " placement (" + fixed(100.0 * score.reachable_fraction, 2) + " % of points free)",
           2, kInk);
  int x = 12, y = frame.height + 10;
  drawText(img, x, y,
           "the share of the polish points of each planned face that are free (red 0 %, green 100 "
           "%; grey: not planned):",
           1, kInk);
  y += 16;
  for (const FaceShare& f : score.faces) {
    const std::string t =
        "face " + std::to_string(f.face) + " " + fixed(100.0 * f.share(), 1) + " %";
    if (x + textWidth(t, 1) + 12 > img.width) {
      x = 12;
      y += 14;
    }
    fillRect(img, x, y - 1, x + 8, y + 7, shareColor(f.share()));
    drawText(img, x + 12, y, t, 1, kInk);
    x += textWidth(t, 1) + 30;
  }
  return img;
}

}  // namespace props
