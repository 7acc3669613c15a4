// Rendering (twin/render): triangulated parts, camera framing, path colours, the motion along a
// path, and offscreen images through EGL: a known box scene matches its stored image, a blank or
// black image fails that check, and the same scene renders bit-identically.

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "twin/core/primitives.h"
#include "twin/png/png_reader.h"
#include "twin/render/caption.h"
#include "twin/render/cell_scene.h"
#include "twin/render/gl_renderer.h"
#include "twin/render/image_check.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace props {
namespace {

namespace fs = std::filesystem;
const std::string kSource = PROPS_SOURCE_DIR;
const std::string kReference = std::string(PROPS_TEST_DATA) + "/render/box_scene.png";

double area(const MeshData& m) {
  double a = 0.0;
  for (std::size_t i = 0; i < m.positions_M.size(); i += 3) {
    const Eigen::Vector3f e1 = m.positions_M[i + 1] - m.positions_M[i];
    const Eigen::Vector3f e2 = m.positions_M[i + 2] - m.positions_M[i];
    a += 0.5 * e1.cross(e2).norm();
  }
  return a;
}

TEST(Triangulate, BoxHasTwelveOutwardTrianglesAndItsArea) {
  const MeshData m = triangulate(makeBox(Vec3(1.0, 2.0, 3.0)));
  ASSERT_EQ(m.triangleCount(), 12u);
  EXPECT_NEAR(area(m), 2.0 * (1 * 2 + 2 * 3 + 1 * 3), 1e-5);
  for (std::size_t i = 0; i < m.positions_M.size(); i += 3) {
    const Eigen::Vector3f c = (m.positions_M[i] + m.positions_M[i + 1] + m.positions_M[i + 2]) / 3;
    const Eigen::Vector3f n =
        (m.positions_M[i + 1] - m.positions_M[i]).cross(m.positions_M[i + 2] - m.positions_M[i]);
    EXPECT_GT(n.dot(c), 0.0f) << "triangle " << i / 3 << " winds inward";
    EXPECT_GT(n.normalized().dot(m.normals_M[i]), 0.999f);
  }
}

TEST(Triangulate, PyramidAndCylinderKeepTheirSurfaceArea) {
  // A frustum 2 x 2 below, 1 x 1 on top, 1 high: slant height sqrt(1 + 0.25).
  const MeshData f = triangulate(makePyramid(2.0, 2.0, 1.0, 1.0, 1.0));
  EXPECT_NEAR(area(f), 4.0 + 1.0 + 4.0 * 1.5 * std::sqrt(1.25), 1e-5);
  const ConvexPolyhedron c = makeCylinder(0.5, 1.0, 1e-3);
  EXPECT_GT(triangulate(c).triangleCount(), 30u);
}

// Two triangles sharing the edge x = 0, folded by `fold` about it.
TriangleMesh foldedPair(double fold) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {std::cos(fold), 0, std::sin(fold)}};
  m.triangles = {{0, 1, 2}, {0, 3, 1}};
  return m;
}

TEST(Triangulate, MeshNormalsAreSmoothWithinTheCreaseAngleOnly) {
  const double crease = 30.0 * M_PI / 180.0;
  const MeshData gentle = triangulate(foldedPair(0.2), crease);
  ASSERT_EQ(gentle.triangleCount(), 2u);
  // The shared corners get the mean normal; the lone corner keeps its face's.
  EXPECT_TRUE(gentle.normals_M[0].isApprox(gentle.normals_M[3], 1e-5f));
  EXPECT_NEAR(gentle.normals_M[0].z(), std::cos(0.1), 1e-5);
  EXPECT_NEAR(gentle.normals_M[2].z(), 1.0, 1e-6);
  const MeshData sharp = triangulate(foldedPair(1.0), crease);
  EXPECT_NEAR(sharp.normals_M[0].z(), 1.0, 1e-6);
  EXPECT_NEAR(sharp.normals_M[3].z(), std::cos(1.0), 1e-5);
  const MeshData flat = triangulate(foldedPair(0.2));
  EXPECT_NEAR(flat.normals_M[0].z(), 1.0, 1e-6);
}

TEST(Camera, PresetsFitTheBoxInsideTheImage) {
  const Eigen::AlignedBox3d box(Vec3(-1.0, -0.5, 0.0), Vec3(2.0, 1.5, 1.2));
  for (const std::string& view : presetViews()) {
    const Camera cam = presetCamera(view, box, 16.0 / 9.0);
    const Eigen::Matrix4f vp = cam.projection(16.0 / 9.0) * cam.view();
    double reach = 0.0;
    for (int i = 0; i < 8; ++i) {
      const Vec3 c = box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i));
      const Eigen::Vector4f p = vp * c.homogeneous().cast<float>();
      const Eigen::Vector3f ndc = p.head<3>() / p.w();
      EXPECT_LE(std::abs(ndc.x()), 1.0f) << view;
      EXPECT_LE(std::abs(ndc.y()), 1.0f) << view;
      EXPECT_LE(std::abs(ndc.z()), 1.0f) << view << ": corner clipped in depth";
      reach = std::max({reach, std::abs(double(ndc.x())), std::abs(double(ndc.y()))});
    }
    EXPECT_GT(reach, 0.85) << view << ": the box should fill the image";
  }
  EXPECT_THROW(presetCamera("below", box, 1.0), std::invalid_argument);
}

TEST(PathColors, KindForceAndCollisionColours) {
  ToolPath path;
  for (MoveKind k : {MoveKind::kApproach, MoveKind::kPolish, MoveKind::kLink, MoveKind::kRetract}) {
    ToolPathPoint p;
    p.kind = k;
    path.points.push_back(p);
  }
  PathColoring c;
  const std::vector<Rgb8> kinds = pathPointColors({path}, c);
  ASSERT_EQ(kinds.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) EXPECT_NE(kinds[i], kinds[j]);
  }
  c.by = ColorBy::kForce;
  c.force_n = {0.0, 20.0, 40.0, std::nan("")};
  const std::vector<Rgb8> force = pathPointColors({path}, c);
  EXPECT_GT(force[0][2], force[0][0]);  // low force: blue
  EXPECT_GT(force[2][0], force[2][2]);  // high force: red
  EXPECT_EQ(force[3], (Rgb8{150, 150, 150}));
  c.by = ColorBy::kCollision;
  c.collision = {0, 1};
  try {
    pathPointColors({path}, c);
    FAIL() << "two marks for four points were accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "expected 4 collision marks, got 2");
  }
  EXPECT_EQ(colorByFromString("force"), ColorBy::kForce);
  EXPECT_THROW(colorByFromString("speed"), std::invalid_argument);
}

TEST(Caption, SaysTimePointAndForce) {
  Caption c;
  c.t_s = 12.345;
  c.point_index = 122;
  c.point_count = 4567;
  c.force_n = 19.84;
  EXPECT_EQ(captionText(c), "t 12.35 s   point 123/4567   force 19.8 N");
  c.force_n = std::nan("");
  c.note = "IK failed";
  EXPECT_EQ(captionText(c), "t 12.35 s   point 123/4567   force -   IK failed");
}

// The default cell's robot follows a straight 10 cm polish line in front of it: every frame's
// tool centre lies on the line, at the place its feed rate says.
// A known scene: a box, a frustum beside it and a line over them, seen from the iso preset.
Scene boxScene() {
  Scene s;
  s.meshes.push_back({"box",
                      triangulate(makeBox(Vec3(0.6, 0.4, 0.3))),
                      {200, 90, 40},
                      Iso3(Eigen::Translation3d(0.0, 0.0, 0.15))});
  s.meshes.push_back({"frustum",
                      triangulate(makePyramid(0.4, 0.4, 0.5, 0.15, 0.15)),
                      {70, 110, 160},
                      Iso3(Eigen::Translation3d(0.7, 0.3, 0.0))});
  ScenePolyline line;
  line.points_W = {{-0.3f, -0.2f, 0.35f}, {0.3f, 0.2f, 0.35f}, {0.7f, 0.3f, 0.6f}};
  line.colors = {{20, 170, 60}, {20, 170, 60}, {240, 160, 20}};
  line.width_px = 3.0f;
  s.lines.push_back(line);
  s.geometryChanged();
  return s;
}

RgbImage renderBoxScene() {
  RendererOptions o;
  o.width = 320;
  o.height = 240;
  GlRenderer r(o);
  const Scene s = boxScene();
  return r.render(s, presetCamera("iso", s.bounds(), 320.0 / 240.0));
}

TEST(GlRenderer, BoxSceneMatchesItsStoredImage) {
  const RgbImage image = renderBoxScene();
  if (std::getenv("PROPS_UPDATE_REFERENCE_IMAGES")) writePng(kReference, image);
  const RgbImage reference = readPng(kReference);
  const std::string why = checkAgainstReference(image, reference);
  if (!why.empty())
    writePng((fs::temp_directory_path() / "props_box_scene_actual.png").string(), image);
  EXPECT_EQ(why, "") << "see " << (fs::temp_directory_path() / "props_box_scene_actual.png");
}

TEST(GlRenderer, BlankBlackOrWrongImagesFailTheCheck) {
  const RgbImage reference = readPng(kReference);
  ASSERT_EQ(blankness(reference), "");
  const RgbImage black(reference.width, reference.height, 0);
  EXPECT_EQ(checkAgainstReference(black, reference), "the image is black");
  RgbImage blank(reference.width, reference.height, 0);
  for (std::size_t i = 0; i < blank.rgb.size(); i += 3) {
    blank.rgb[i] = 236;
    blank.rgb[i + 1] = 239;
    blank.rgb[i + 2] = 243;
  }
  EXPECT_EQ(checkAgainstReference(blank, reference), "the image is blank");
  // The scene drawn from another side has content but is not the reference.
  RendererOptions o;
  o.width = reference.width;
  o.height = reference.height;
  GlRenderer r(o);
  const Scene s = boxScene();
  const RgbImage top = r.render(s, presetCamera("top", s.bounds(), 320.0 / 240.0));
  EXPECT_EQ(blankness(top), "");
  EXPECT_NE(checkAgainstReference(top, reference), "");
}

TEST(GlRenderer, SameSceneRendersBitIdentically) {
  const RgbImage a = renderBoxScene();
  const RgbImage b = renderBoxScene();
  EXPECT_TRUE(a.rgb == b.rgb);
}

// A closed box as an indexed mesh (a stand-in for an imported die), centred on x-y, base at z = 0.
TriangleMesh boxMesh(const Vec3& size) {
  const MeshData soup = triangulate(makeBox(size, Iso3(Eigen::Translation3d(0, 0, size.z() / 2))));
  TriangleMesh m;
  for (std::size_t i = 0; i < soup.positions_M.size(); i += 3) {
    const int k = static_cast<int>(m.vertices.size());
    for (int j = 0; j < 3; ++j) m.vertices.push_back(soup.positions_M[i + j].cast<double>());
    m.triangles.emplace_back(k, k + 1, k + 2);
  }
  return m;
}

// The default cell with a synthetic die and a polish zigzag on its top: seen from above, the
// path's green lies on the die, and the die lies where its pose puts it.
TEST(CellScene, PathIsDrawnOnTheDieWhereThePosesPutThem) {
  Scenario s = loadScenario(kSource + "/scenarios/default.yaml");
  const RobotModel robot = loadUrdfRobot(s.cell.robot.urdf_file);
  const Vec3 die_size(0.30, 0.20, 0.06);
  CellScene cell(s.cell, robot);
  cell.setDie(boxMesh(die_size));
  ToolPath path;
  for (int row = 0; row < 5; ++row) {
    for (int end = 0; end < 2; ++end) {
      ToolPathPoint p;
      const double x = ((row % 2) ^ end ? 1.0 : -1.0) * 0.12;
      p.p_P = Vec3(x, -0.08 + 0.04 * row, die_size.z() + 0.01);  // tip centre above the top
      p.kind = MoveKind::kPolish;
      path.points.push_back(p);
    }
  }
  PathColoring coloring;
  cell.setToolPaths({path}, s.cell.die.X_WD, coloring);
  const int w = 640, h = 360;
  RendererOptions o;
  o.width = w;
  o.height = h;
  GlRenderer r(o);
  const Camera cam = presetCamera("top", cell.bounds(), static_cast<double>(w) / h);
  const RgbImage img = r.render(cell.scene(), cam);
  ASSERT_EQ(blankness(img), "");
  // Pixel bounds of the die's top, from its pose.
  const Eigen::Matrix4f vp = cam.projection(static_cast<double>(w) / h) * cam.view();
  double u0 = w, u1 = 0, v0 = h, v1 = 0;
  for (double sx : {-0.5, 0.5}) {
    for (double sy : {-0.5, 0.5}) {
      const Vec3 p_W = s.cell.die.X_WD * Vec3(sx * die_size.x(), sy * die_size.y(), die_size.z());
      const Eigen::Vector4f c = vp * p_W.homogeneous().cast<float>();
      const double u = (c.x() / c.w() + 1) / 2 * w, v = (1 - c.y() / c.w()) / 2 * h;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
  }
  const Rgb8 green = kindColor(MoveKind::kPolish);
  int inside = 0, outside = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* p = &img.rgb[3u * (static_cast<std::size_t>(y) * w + x)];
      if (std::abs(p[0] - green[0]) > 12 || std::abs(p[1] - green[1]) > 12 ||
          std::abs(p[2] - green[2]) > 12) {
        continue;
      }
      (x >= u0 && x <= u1 && y >= v0 && y <= v1 ? inside : outside)++;
    }
  }
  EXPECT_GT(inside, 200) << "the path should be drawn on the die";
  EXPECT_EQ(outside, 0) << "no path pixel off the die";
  // The die's centre pixel is the die's colour family (blue-grey), not the table's brown.
  const std::uint8_t* c =
      &img.rgb[3u * (static_cast<std::size_t>((v0 + v1) / 2 + 0.02 * (v1 - v0)) * w +
                     static_cast<std::size_t>((u0 + u1) / 2))];
  EXPECT_GT(int(c[2]), int(c[0])) << "die centre " << int(c[0]) << "," << int(c[1]) << ","
                                  << int(c[2]);
}

TEST(GlRenderer, TwoRenderersAtOnceEachDrawTheirOwnFrame) {
  RendererOptions o;
  o.width = 320;
  o.height = 240;
  GlRenderer a(o);
  o.width = 160;
  o.height = 120;
  GlRenderer b(o);
  const Scene s = boxScene();
  const RgbImage from_b = b.render(s, presetCamera("top", s.bounds(), 160.0 / 120.0));
  const RgbImage from_a = a.render(s, presetCamera("iso", s.bounds(), 320.0 / 240.0));
  EXPECT_EQ(from_b.width, 160);
  EXPECT_EQ(blankness(from_b), "");
  EXPECT_EQ(checkAgainstReference(from_a, readPng(kReference)), "");
}

TEST(GlRenderer, RejectsSizesOutOfRange) {
  RendererOptions o;
  o.width = 8;
  EXPECT_THROW(GlRenderer{o}, std::invalid_argument);
}

}  // namespace
}  // namespace props
