// The CAD adapter against OpenCASCADE used as an independent reference: the file re-read here,
// points projected on each face's surface (ShapeAnalysis_Surface), normals from
// GeomLProp_SLProps, and the trim from BRepClass_FaceClassifier (not the classifier the tool
// paths use).

#include <gtest/gtest.h>
#include <BRepBuilderAPI_MakeVertex.hxx>
#include <BRepClass_FaceClassifier.hxx>
#include <BRepExtrema_DistShapeShape.hxx>
#include <BRepGProp.hxx>
#include <BRep_Tool.hxx>
#include <GProp_GProps.hxx>
#include <GeomAPI_ProjectPointOnSurf.hxx>
#include <GeomLProp_SLProps.hxx>
#include <Geom_Surface.hxx>
#include <IGESControl_Reader.hxx>
#include <Interface_Static.hxx>
#include <STEPControl_Reader.hxx>
#include <ShapeAnalysis_Surface.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>
#include <set>
#include <sstream>

#include "twin/cad/die_model.h"
#include "twin/core/error.h"

namespace props {
namespace {

namespace fs = std::filesystem;

const std::string kSource = PROPS_SOURCE_DIR;
const std::string kCube = kSource + "/models/dies/rounded_cube/single_rounded_cube.iges";
const std::string kPhoneStep = kSource + "/models/dies/phone_cover/phone_cover.step";
const std::string kPhoneIges = kSource + "/models/dies/phone_cover/phone_cover.iges";
const std::vector<int> kPocket = {6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22};

std::vector<TopoDS_Face> referenceFaces(const std::string& path) {
  TopoDS_Shape shape;
  if (path.size() > 5 && path.substr(path.size() - 5) == ".step") {
    STEPControl_Reader r;
    Interface_Static::SetCVal("xstep.cascade.unit", "M");
    r.ReadFile(path.c_str());
    r.TransferRoots();
    shape = r.OneShape();
  } else {
    IGESControl_Reader r;
    Interface_Static::SetCVal("xstep.cascade.unit", "M");
    r.ReadFile(path.c_str());
    r.SetReadVisible(Standard_True);
    r.TransferRoots();
    shape = r.OneShape();
  }
  std::vector<TopoDS_Face> faces;
  for (TopExp_Explorer e(shape, TopAbs_FACE); e.More(); e.Next()) {
    faces.push_back(TopoDS::Face(e.Current()));
  }
  return faces;
}

std::string tempFile(const std::string& name, const std::string& content) {
  const fs::path p = fs::temp_directory_path() / ("props_cad_test_" + name);
  std::ofstream(p, std::ios::binary) << content;
  return p.string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CadImport, RoundedCubeMatchesOpenCascadeAreasAndBounds) {
  const DieModel die = importDie(kCube);
  EXPECT_EQ(die.format, "iges");
  EXPECT_EQ(die.file_unit, "mm");
  ASSERT_EQ(die.faces.size(), 7u);
  const auto ref = referenceFaces(kCube);
  ASSERT_EQ(ref.size(), 7u);
  double total = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    GProp_GProps g;
    BRepGProp::SurfaceProperties(ref[i], g);
    EXPECT_NEAR(die.faces[i].area_m2, g.Mass(), 1e-12);
    total += g.Mass();
    EXPECT_GT(die.faces[i].triangle_count, 0);
    EXPECT_LE(die.faces[i].mesh_max_dev_m, 1.5 * die.chordal_tol_m);
  }
  EXPECT_NEAR(die.area_m2, total, 1e-3 * total);
  EXPECT_NEAR(die.bounds.min().x(), -0.025, 1e-6);
  EXPECT_NEAR(die.bounds.max().z(), 0.025, 1e-6);
  int bspline = 0;
  for (const DieFace& f : die.faces) bspline += f.surface_type == "bspline";
  EXPECT_EQ(bspline, 6);
  EXPECT_TRUE(die.faces[6].trimmed);  // the fillet, a surface of revolution trimmed by 144
}

TEST(CadImport, FacesOrientedIntoAClosedPartAreTurnedOutward) {
  // The IGESio cube's shell has 6 of its 7 faces oriented inwards (IGES does not orient a shell):
  // after import every face's normal, and so every tool path's, points out of the cube (away from
  // its centre), the faces keep their order and areas, and a warning names the ones turned. The
  // phone cover (oriented already) and an open surface (pyIGES' 128-000) are left alone.
  const DieModel die = importDie(kCube);
  ASSERT_EQ(die.faces.size(), 7u);
  bool named = false;
  for (const std::string& w : die.import_warnings)
    named |= w.find("6 of 7 faces were oriented into the part") != std::string::npos &&
             w.find("faces 0, 1, 2, 3, 4, 6") != std::string::npos;
  EXPECT_TRUE(named);
  ToolPathOptions o;
  o.tip_radius_m = 0.003;
  o.step_over_m = 0.004;
  o.spacing_m = 0.002;
  int points = 0;
  for (const ToolPath& path : planToolPaths(die, o)) {
    for (const ToolPathPoint& p : path.points) {
      if (p.kind != MoveKind::kPolish) continue;
      EXPECT_GT(p.p_P.dot(p.n_P), 0.0) << "face " << path.face_index;  // the cube is centred
      ++points;
    }
  }
  EXPECT_GT(points, 100);
  for (const DieFace& f : die.faces) {  // the mesh is wound outward too
    const auto& t = die.mesh.triangles[static_cast<std::size_t>(f.first_triangle)];
    const Vec3 &a = die.mesh.vertices[t[0]], &b = die.mesh.vertices[t[1]],
               &c = die.mesh.vertices[t[2]];
    EXPECT_GT((b - a).cross(c - a).dot((a + b + c) / 3.0), 0.0) << f.index;
  }
  for (const std::string& file : {kSource + "/models/dies/phone_cover/phone_cover.step",
                                  std::string(PROPS_TEST_DATA) + "/cad/128-000.igs"}) {
    for (const std::string& w : importDie(file).import_warnings)
      EXPECT_EQ(w.find("oriented into the part"), std::string::npos) << file << ": " << w;
  }
}

// Every face's mesh within the chordal tolerance, on every part in models/dies and tests/data/cad
// but the 38 m hammer: by the import's own measure, and at triangle centroids against the file
// read again by OpenCASCADE (BRepExtrema to the trimmed face). surf128.igs was measured 1.4 mm off
// before the import checked its local projections exactly (they stopped at extrema that are not
// the nearest: 3 um exactly), and its face 0 strays 0.66 mm from BRepMesh's own mesh: meshed
// again alone, finer, it is within 0.1 mm.
TEST(CadImport, EveryMeshMeetsItsChordalTolerance) {
  for (const std::string& file :
       {kPhoneStep, kPhoneIges, kCube, std::string(PROPS_TEST_DATA) + "/cad/128-000.igs",
        std::string(PROPS_TEST_DATA) + "/cad/surf128.igs"}) {
    const DieModel die = importDie(file);
    EXPECT_LE(die.mesh_max_dev_m, die.chordal_tol_m) << file;
    const std::vector<TopoDS_Face> reference = referenceFaces(file);
    ASSERT_EQ(reference.size(), die.faces.size()) << file;
    double worst = 0.0;
    for (const DieFace& f : die.faces) {
      EXPECT_LE(f.mesh_max_dev_m, die.chordal_tol_m) << file << " face " << f.index;
      ShapeAnalysis_Surface analysis(
          BRep_Tool::Surface(reference[static_cast<std::size_t>(f.index)]));
      const int stride = std::max(1, f.triangle_count / 100);
      for (int t = f.first_triangle; t < f.first_triangle + f.triangle_count; t += stride) {
        const Eigen::Vector3i& tri = die.mesh.triangles[static_cast<std::size_t>(t)];
        const Vec3 c =
            (die.mesh.vertices[tri[0]] + die.mesh.vertices[tri[1]] + die.mesh.vertices[tri[2]]) /
            3.0;
        analysis.ValueOfUV(gp_Pnt(c.x(), c.y(), c.z()), 1e-9);
        worst = std::max(worst, analysis.Gap());
      }
    }
    EXPECT_LE(worst, die.chordal_tol_m) << file;
  }
}

TEST(CadImport, InchFileIsConvertedToMetres) {
  const DieModel die = importDie(std::string(PROPS_TEST_DATA) + "/cad/128-000.igs");
  EXPECT_EQ(die.file_unit, "in");
  // Its control points run from x = 7.5 to 8.5 inch.
  EXPECT_NEAR(die.bounds.max().x(), 8.5 * 0.0254, 1e-6);
}

TEST(CadImport, PhoneCoverStepAndIgesAgree) {
  const DieModel step = importDie(kPhoneStep), iges = importDie(kPhoneIges);
  ASSERT_EQ(step.faces.size(), iges.faces.size());
  EXPECT_GE(step.faces.size(), 20u);
  EXPECT_NEAR(step.area_m2, iges.area_m2, 1e-6 * step.area_m2);
  EXPECT_EQ(step.faces[22].surface_type, "bspline");  // the free-form floor
  for (int f : kPocket) {
    EXPECT_NEAR(step.faces[static_cast<std::size_t>(f)].area_m2,
                iges.faces[static_cast<std::size_t>(f)].area_m2, 1e-6);
  }
  // The pocket: 32 mm deep below the top face at 60 mm, the block 220 x 140.
  EXPECT_NEAR(step.bounds.max().x() - step.bounds.min().x(), 0.22, 1e-6);
  EXPECT_NEAR(step.bounds.max().z(), 0.06, 1e-6);
}

TEST(CadImport, BadFilesAreClearErrors) {
  const std::string cube = slurp(kCube);
  // Truncated: cut in the parameter data.
  const std::string truncated = tempFile("truncated.iges", cube.substr(0, cube.size() * 2 / 3));
  EXPECT_NE(errorOf([&] { importDie(truncated); }).find("truncated"), std::string::npos);
  // Unknown units: flag 3 with a name IGES does not know, and a flag out of range.
  std::string named = cube;
  named.replace(named.find("1.,2,2HMM,"), 10, "1.,3,2HXX,");
  EXPECT_NE(errorOf([&] { importDie(tempFile("unit_name.iges", named)); }).find("unit name 'xx'"),
            std::string::npos);
  std::string flag = cube;
  flag.replace(flag.find("1.,2,2HMM,"), 10, "1.,0,2HMM,");
  EXPECT_NE(errorOf([&] { importDie(tempFile("unit_flag.iges", flag)); }).find("units flag '0'"),
            std::string::npos);
  // A STEP file with a point and no faces.
  const std::string no_faces = tempFile("no_faces.step",
                                        "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\n"
                                        "FILE_NAME('','',(''),(''),'','','');\n"
                                        "FILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\nENDSEC;\nDATA;\n"
                                        "#1=CARTESIAN_POINT('',(0.,0.,0.));\nENDSEC;\n"
                                        "END-ISO-10303-21;\n");
  const std::string e = errorOf([&] { importDie(no_faces); });
  EXPECT_NE(e.find("no_faces.step"), std::string::npos) << e;
  EXPECT_FALSE(e.empty());
  EXPECT_NE(errorOf([&] {
              importDie(tempFile("cut.step", "ISO-10303-21;\nHEADER;\n"));
            }).find("truncated"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { importDie("/does/not/exist.iges"); }).find("cannot open"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { importDie(tempFile("x.obj", "v 0 0 0\n")); }).find("unknown CAD format"),
            std::string::npos);
}

// Numbers no part can have (NaN, infinity, beyond 1e100) are refused by the scan before
// OpenCASCADE sees them, naming the line and column: it would work on them until its limit.
TEST(CadImport, AbsurdNumbersAreRefusedBeforeTheReader) {
  const std::string step = slurp(kPhoneStep);
  const std::size_t at = step.find("CARTESIAN_POINT('',(");
  ASSERT_NE(at, std::string::npos);
  const std::size_t open = step.find('(', step.find('(', at) + 1) + 1;
  for (const std::string bad : {"NAN", "-inf", "1.E+300"}) {
    std::string damaged = step;
    damaged.insert(open, bad + ",");
    const std::string e = errorOf([&] { importDie(tempFile("absurd.step", damaged)); });
    EXPECT_NE(e.find("absurd.step:"), std::string::npos) << e;
    EXPECT_TRUE(e.find("is not a number a part can have") != std::string::npos ||
                e.find("is beyond any part") != std::string::npos)
        << e;
  }
  // Large and small numbers a part can have pass the scan: the file imports.
  EXPECT_EQ(importDie(kPhoneStep).faces.size(), 23u);
}

// A STEP file whose shell names a face that is not in the file: OpenCASCADE drops the face and
// goes on; the import refuses it, naming the entity, unless it is lenient.
TEST(CadImport, LostEntitiesAreReportedNotDropped) {
  std::string step = slurp(kPhoneStep);
  const std::size_t at = step.find("#16 = CLOSED_SHELL('',(#17,#137,");
  ASSERT_NE(at, std::string::npos);
  step.replace(at, 32, "#16 = CLOSED_SHELL('',(#17,#99137,");
  const std::string dangling = tempFile("dangling.step", step);
  const std::string e = errorOf([&] { importDie(dangling); });
  EXPECT_NE(e.find("dangling.step: the file is damaged"), std::string::npos) << e;
  EXPECT_NE(e.find("#16"), std::string::npos) << e;
  EXPECT_NE(e.find("the file holds 23 faces, 22 came through"), std::string::npos) << e;
  CadImportOptions lenient;
  lenient.lenient = true;
  const DieModel die = importDie(dangling, lenient);
  EXPECT_EQ(die.faces.size(), 22u);
  ASSERT_FALSE(die.import_warnings.empty());
  EXPECT_NE(die.import_warnings.back().find("22 came through"), std::string::npos);
  // The undamaged files carry no warning, but for the cube's faces turned outward.
  EXPECT_TRUE(importDie(kPhoneStep).import_warnings.empty());
  EXPECT_TRUE(importDie(kPhoneIges).import_warnings.empty());
  const std::vector<std::string> cube = importDie(kCube).import_warnings;
  ASSERT_EQ(cube.size(), 1u);
  EXPECT_NE(cube[0].find("oriented into the part"), std::string::npos) << cube[0];
}

// What the child process hands back is the die the reader built: the same faces, areas, mesh and
// exact surfaces as OpenCASCADE's own reading of the file here.
TEST(CadImport, ChildProcessHandsBackTheWholeDie) {
  const DieModel die = importDie(kPhoneStep);
  const std::vector<TopoDS_Face> ref = referenceFaces(kPhoneStep);
  ASSERT_EQ(die.faces.size(), ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    GProp_GProps g;
    BRepGProp::SurfaceProperties(ref[i], g);
    EXPECT_NEAR(die.faces[i].area_m2, g.Mass(), 1e-12 * std::max(1.0, g.Mass()));
  }
  int triangles = 0;
  for (const DieFace& f : die.faces) triangles += f.triangle_count;
  EXPECT_EQ(static_cast<std::size_t>(triangles), die.mesh.triangles.size());
  const auto patches = dieFacePatches(die, {6});
  ASSERT_TRUE(patches[6]);
}

TEST(CadImport, OnlyRegularFilesOfSaneSizeAreRead) {
  const std::string e = errorOf([&] { importDie("/dev/zero"); });
  EXPECT_NE(e.find("/dev/zero: cannot read the CAD file: it is a character device"),
            std::string::npos)
      << e;
  const fs::path link = fs::path(::testing::TempDir()) / "zero.stl";
  fs::remove(link);
  fs::create_symlink("/dev/zero", link);
  const std::string l = errorOf([&] { importDie(link.string()); });
  EXPECT_NE(l.find("it is a character device"), std::string::npos) << l;
  const std::string d = errorOf([&] { importDie(::testing::TempDir()); });
  EXPECT_NE(d.find("it is a folder"), std::string::npos) << d;
}

// A reader that runs past its limits ends in an error naming the file: here the limits are set
// so low that the phone cover's reading cannot finish within them.
TEST(CadImport, LimitsEndTheReaderNotTheProgram) {
  CadImportOptions quick;
  quick.time_limit_s = 1e-3;
  const std::string t = errorOf([&] { importDie(kPhoneStep, quick); });
  EXPECT_NE(t.find("phone_cover.step: reading, healing and meshing the file took longer"),
            std::string::npos)
      << t;
  CadImportOptions small;
  small.memory_limit_mib = 1.0;
  // OpenCASCADE's mesher swallows some allocation failures, so the message may be the memory
  // limit or what failed for want of memory; either way an error naming the file.
  const std::string m = errorOf([&] { importDie(kPhoneStep, small); });
  EXPECT_EQ(m.find(kPhoneStep + ": "), 0u) << m;
}

// die.unit over a file's own unit (a part exported in the wrong unit) and die.scale (a part
// modelled at another size): the shape scaled before it is measured and meshed, and a warning
// naming both units.
TEST(CadImport, UnitOverTheFilesOwnAndScale) {
  const DieModel mm = importDie(kPhoneStep);
  EXPECT_EQ(mm.unit, "mm");
  CadImportOptions in;
  in.unit_override = LengthUnit::kInch;
  const DieModel inch = importDie(kPhoneStep, in);
  EXPECT_EQ(inch.file_unit, "mm");
  EXPECT_EQ(inch.unit, "in");
  EXPECT_NEAR(inch.area_m2, mm.area_m2 * 25.4 * 25.4, 1e-9 * inch.area_m2);
  EXPECT_NEAR(inch.bounds.max().x(), mm.bounds.max().x() * 25.4, 1e-6);
  // The unit named first; at 25.4 times its size one fillet's mesh stays 0.19 mm from it, which
  // meshing it again finer does not mend: said too.
  ASSERT_EQ(inch.import_warnings.size(), 2u);
  EXPECT_NE(inch.import_warnings[1].find("face 15: its mesh stays"), std::string::npos)
      << inch.import_warnings[1];
  EXPECT_NE(inch.import_warnings[0].find(
                "the file states its unit as mm; its coordinates are read in in as asked"),
            std::string::npos)
      << inch.import_warnings[0];
  CadImportOptions twice;
  twice.scale = 2.0;
  const DieModel big = importDie(kPhoneStep, twice);
  EXPECT_EQ(big.faces.size(), mm.faces.size());
  EXPECT_NEAR(big.area_m2, 4.0 * mm.area_m2, 1e-9);
  EXPECT_NEAR(big.bounds.min().x(), 2.0 * mm.bounds.min().x(), 1e-6);
  EXPECT_TRUE(big.import_warnings.empty());
  CadImportOptions same;
  same.unit_override = LengthUnit::kMillimetre;
  EXPECT_TRUE(importDie(kPhoneStep, same).import_warnings.empty());
  CadImportOptions bad;
  bad.scale = -1.0;
  EXPECT_NE(errorOf([&] { importDie(kPhoneStep, bad); }).find("the scale must be a positive"),
            std::string::npos);
}

TEST(CadToolPaths, FaceOutOfRangeIsAnError) {
  const DieModel die = importDie(kCube);
  ToolPathOptions o;
  o.faces = {0, 7};
  EXPECT_NE(errorOf([&] { planToolPaths(die, o); }).find("face 7 is out of range"),
            std::string::npos);
}

// Every polish point on its face's exact surface, its normal the surface's outward normal and
// the point inside the trim, by OpenCASCADE's own evaluation.
// The faces the import turned outward, from its warning ("... they were turned outward: faces
// 19, 20, ...").
std::set<int> turnedFaces(const DieModel& die) {
  std::set<int> turned;
  const std::string key = "they were turned outward: faces ";
  for (const std::string& w : die.import_warnings) {
    const auto at = w.find(key);
    if (at == std::string::npos) continue;
    std::stringstream list(w.substr(at + key.size()));
    for (std::string item; std::getline(list, item, ',');) turned.insert(std::stoi(item));
  }
  return turned;
}

void expectOnTheExactFaces(const std::string& file, const DieModel& die,
                           const std::vector<ToolPath>& paths) {
  const auto ref = referenceFaces(file);
  const std::set<int> turned = turnedFaces(die);  // the file's orientation, turned outward
  ASSERT_EQ(ref.size(), die.faces.size());
  double worst_d = 0.0, worst_angle = 0.0;
  int outside = 0, points = 0, worst_face = -1;
  Vec3 worst_point = Vec3::Zero();
  for (const ToolPath& path : paths) {
    const TopoDS_Face& face = ref[static_cast<std::size_t>(path.face_index)];
    const Handle(Geom_Surface) surface = BRep_Tool::Surface(face);
    ShapeAnalysis_Surface analysis(surface);
    const bool reversed =
        (face.Orientation() == TopAbs_REVERSED) != (turned.count(path.face_index) > 0);
    for (const ToolPathPoint& p : path.points) {
      if (p.kind != MoveKind::kPolish) continue;
      ++points;
      const gp_Pnt P(p.p_P.x(), p.p_P.y(), p.p_P.z());
      // ShapeAnalysis_Surface projects onto the bounded surface, its borders included (where
      // GeomAPI_ProjectPointOnSurf only finds interior extrema).
      const gp_Pnt2d uv = analysis.ValueOfUV(P, 1e-9);
      const double gap = analysis.Gap();
      if (gap > worst_d) {
        worst_d = gap;
        worst_face = path.face_index;
        worst_point = p.p_P;
      }
      const double u = uv.X(), v = uv.Y();
      GeomLProp_SLProps props(surface, u, v, 1, 1e-9);
      if (props.IsNormalDefined()) {
        gp_Dir n = props.Normal();
        if (reversed) n.Reverse();
        const Vec3 nr(n.X(), n.Y(), n.Z());
        worst_angle = std::max(worst_angle, std::acos(std::clamp(nr.dot(p.n_P), -1.0, 1.0)));
        EXPECT_NEAR((p.axis_P + p.n_P).norm(), 0.0, 1e-12);  // no lead or tilt: along -n
      }
      BRepClass_FaceClassifier classify(face, P, 1e-7);
      if (classify.State() == TopAbs_OUT) ++outside;
    }
  }
  EXPECT_GT(points, 0);
  std::printf(
      "%s: %d polish points, largest distance from the surface %.3g m, largest normal "
      "error %.3g deg, %d outside the trim\n",
      fs::path(file).filename().c_str(), points, worst_d, worst_angle * 180.0 / M_PI, outside);
  EXPECT_LE(worst_d, 1e-6) << file << " face " << worst_face << " at " << worst_point.transpose();
  EXPECT_LE(worst_angle * 180.0 / M_PI, 0.01) << file;
  EXPECT_EQ(outside, 0) << file;
}

TEST(CadToolPaths, EveryPatternOnThePhoneCoverPocket) {
  const DieModel die = importDie(kPhoneStep);
  for (const std::string pattern : {"zigzag", "oneway", "contour", "spiral"}) {
    SCOPED_TRACE(pattern);
    ToolPathOptions o;
    o.pattern = pattern;
    o.faces = kPocket;
    o.tip_radius_m = 0.008;
    o.step_over_m = stepOverFor(o.tip_radius_m, 0.25);  // 12 mm
    o.spacing_m = 0.002;
    const std::vector<ToolPath> paths = planToolPaths(die, o);
    expectOnTheExactFaces(kPhoneStep, die, paths);
    const std::vector<double> coverage = faceCoverage(die, paths, kPocket, o.tip_radius_m);
    for (std::size_t k = 0; k < kPocket.size(); ++k) {
      EXPECT_GE(coverage[k], 0.995) << "face " << kPocket[k];
    }
    // Every face once, each path starting in the air and ending with a retract.
    std::set<int> faces;
    for (const ToolPath& p : paths) {
      EXPECT_TRUE(faces.insert(p.face_index).second);
      EXPECT_EQ(p.points.back().kind, MoveKind::kRetract);
      EXPECT_NE(p.points.front().kind, MoveKind::kPolish);
      for (std::size_t i = 1; i < p.points.size(); ++i) {
        if (p.points[i].kind == MoveKind::kPolish && p.points[i - 1].kind == MoveKind::kPolish) {
          EXPECT_LE((p.points[i].p_P - p.points[i - 1].p_P).norm(), o.spacing_m + 1e-9);
        }
      }
    }
    EXPECT_EQ(faces.size(), kPocket.size());
  }
}

TEST(CadToolPaths, TrimmedFacesOfTheRoundedCube) {
  const DieModel die = importDie(kCube);
  for (const std::string pattern : {"zigzag", "contour"}) {
    ToolPathOptions o;
    o.pattern = pattern;
    o.tip_radius_m = 0.003;
    o.step_over_m = 0.004;
    o.spacing_m = 0.001;
    const std::vector<ToolPath> paths = planToolPaths(die, o);
    expectOnTheExactFaces(kCube, die, paths);
    std::vector<int> all(die.faces.size());
    std::iota(all.begin(), all.end(), 0);
    for (double c : faceCoverage(die, paths, all, o.tip_radius_m)) EXPECT_GE(c, 0.995);
  }
}

TEST(CadToolPaths, HammerPointsStayInsideTheTrims) {
  const std::string hammer = std::string(PROPS_TEST_DATA) + "/cad/hammer.iges";
  CadImportOptions io;
  io.chordal_tol_m = 0.01;  // the hammer is some 38 m long
  const DieModel die = importDie(hammer, io);
  ASSERT_EQ(die.faces.size(), 45u);
  for (const DieFace& f : die.faces) EXPECT_TRUE(f.trimmed);
  for (const std::string pattern : {"zigzag", "contour"}) {
    ToolPathOptions o;
    o.pattern = pattern;
    o.tip_radius_m = 0.3;
    o.step_over_m = 0.4;
    o.spacing_m = 0.25;
    o.approach_height_m = 0.3;
    expectOnTheExactFaces(hammer, die, planToolPaths(die, o));
  }
}

TEST(CadToolPaths, LeadAndTiltTurnTheAxis) {
  const DieModel die = importDie(kPhoneStep);
  ToolPathOptions o;
  o.faces = {22};
  o.lead_rad = 10.0 * M_PI / 180.0;
  const std::vector<ToolPath> paths = planToolPaths(die, o);
  int n = 0;
  for (const ToolPathPoint& p : paths[0].points) {
    if (p.kind != MoveKind::kPolish) continue;
    EXPECT_NEAR(std::acos(std::clamp(-p.axis_P.dot(p.n_P), -1.0, 1.0)), o.lead_rad, 1e-6);
    ++n;
  }
  EXPECT_GT(n, 100);
}

TEST(CadToolPaths, TheAxisLeansNoFartherThanTheTiltLimit) {
  // The fillets' normals lean up to 84 degrees; with a 30 degree limit about an axis 15 degrees
  // off plumb, every axis lies within 30 degrees of it (to rounding), the axes already inside
  // are left along -n, and the clamped ones turn in the plane of -n and the cone's axis.
  const DieModel die = importDie(kPhoneStep);
  ToolPathOptions o;
  o.faces = {14, 15, 16, 17, 18, 19, 20, 21};
  o.tip_radius_m = 0.005;
  o.max_tilt_rad = 30.0 * M_PI / 180.0;
  const double lean = 15.0 * M_PI / 180.0;
  o.tilt_axis = Vec3(-std::sin(lean), 0.0, -std::cos(lean));
  int clamped = 0, kept = 0;
  for (const ToolPath& path : planToolPaths(die, o)) {
    for (const ToolPathPoint& p : path.points) {
      const double tilt = std::acos(std::clamp(p.axis_P.dot(o.tilt_axis), -1.0, 1.0));
      EXPECT_LE(tilt, o.max_tilt_rad + 1e-9);
      if (p.kind != MoveKind::kPolish) continue;
      if ((p.axis_P + p.n_P).norm() < 1e-12) {
        ++kept;
      } else {
        ++clamped;
        EXPECT_NEAR(tilt, o.max_tilt_rad, 1e-9);
        EXPECT_NEAR(p.axis_P.dot((-p.n_P).cross(o.tilt_axis).normalized()), 0.0, 1e-9);
      }
    }
  }
  EXPECT_GT(clamped, 100);
  EXPECT_GT(kept, 10);
}

TEST(CadToolPaths, Deterministic) {
  const DieModel die = importDie(kPhoneStep);
  ToolPathOptions o;
  o.pattern = "spiral";
  o.faces = kPocket;
  const auto a = planToolPaths(die, o), b = planToolPaths(die, o);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].points.size(), b[i].points.size());
    for (std::size_t k = 0; k < a[i].points.size(); ++k) {
      EXPECT_EQ(a[i].points[k].p_P, b[i].points[k].p_P);
    }
  }
}

TEST(CadSurfaceGrid, PointsOnTheFacesWithNormals) {
  const DieModel die = importDie(kPhoneStep);
  const auto grid = surfaceGrid(die, 0.005, {22});
  // The floor is about 0.0099 m^2: some 400 points at 5 mm.
  EXPECT_GT(grid.size(), 300u);
  EXPECT_LT(grid.size(), 600u);
  for (const SurfaceGridPoint& g : grid) {
    EXPECT_EQ(g.face, 22);
    EXPECT_GT(g.n.z(), 0.9);  // the floor faces up, out of the steel
  }
}

}  // namespace
}  // namespace props

namespace props {
namespace {

// The tilt cone's axis (process.approach_axis): given in the die's frame it turns with the die,
// so the paths relative to the die are the same wherever the die is turned; given in the world
// it stays there (a part placed on its side is still worked from above); the lean towards the
// robot is measured in the world.
TEST(ToolAxisCone, FollowsTheFrameItIsGivenIn) {
  const DieModel none;  // no faces: the default axis is the die's -z
  Scenario s;
  s.cell.robot.X_WB = Iso3::Identity();
  s.cell.die.X_WD = poseFromXyzRpy(Vec3(1.25, 0, 0.75), Vec3::Zero());
  s.process.max_tool_tilt_rad = 0.5;
  s.process.tool_lean_rad = 15.0 * M_PI / 180.0;
  const Vec3 legacy = toolPathOptions(s, none).tilt_axis;  // die -z leaned towards the robot
  s.process.approach_axis_given = true;
  s.process.approach_axis = -Vec3::UnitZ();
  EXPECT_LT((toolPathOptions(s, none).tilt_axis - legacy).norm(), 1e-12);
  s.process.approach_axis_in_world = true;
  EXPECT_LT((toolPathOptions(s, none).tilt_axis - legacy).norm(), 1e-12);
  // Turned about x, about y and about z: in the die's frame the axis is the same, unleaned.
  s.process.tool_lean_rad = 0.0;
  for (const Vec3& rpy : {Vec3(M_PI / 2, 0, 0), Vec3(0, M_PI / 2, 0), Vec3(0, 0, M_PI / 6)}) {
    s.cell.die.X_WD = poseFromXyzRpy(Vec3(1.25, 0, 0.75), rpy);
    s.process.approach_axis_in_world = false;
    EXPECT_LT((toolPathOptions(s, none).tilt_axis - -Vec3::UnitZ()).norm(), 1e-12)
        << rpy.transpose();
    // In the world: the world's -z seen from the turned die.
    s.process.approach_axis_in_world = true;
    const Vec3 expected = s.cell.die.X_WD.linear().transpose() * -Vec3::UnitZ();
    EXPECT_LT((toolPathOptions(s, none).tilt_axis - expected).norm(), 1e-12) << rpy.transpose();
  }
  // The lean in the world: towards the robot, whichever way the die is turned about z.
  s.process.tool_lean_rad = 15.0 * M_PI / 180.0;
  s.process.approach_axis_in_world = true;
  s.cell.die.X_WD = poseFromXyzRpy(Vec3(1.25, 0, 0.75), Vec3(0, 0, M_PI / 6));
  const Vec3 axis_W = s.cell.die.X_WD.linear() * toolPathOptions(s, none).tilt_axis;
  EXPECT_LT(
      (axis_W - Vec3(-std::sin(s.process.tool_lean_rad), 0, -std::cos(s.process.tool_lean_rad)))
          .norm(),
      1e-12)
      << axis_W.transpose();
}

// The default cone's axis is against what the polished faces open towards, found from the die:
// a part modelled with its opening along y gets the die's -y; a closed solid (its normals
// cancel) the die's -z; the phone cover's pocket its -z.
TEST(ToolAxisCone, TheDefaultAxisIsThePolishedFacesOpening) {
  DieModel side;  // one face, two triangles, outward normal +y
  side.mesh.vertices = {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(1, 0, 1)};
  side.mesh.triangles = {Eigen::Vector3i(0, 1, 2), Eigen::Vector3i(2, 1, 3)};
  side.faces.resize(1);
  side.faces[0].triangle_count = 2;
  const OpeningDirection open = openingDirection(side, {});
  EXPECT_LT((open.n_D - Vec3::UnitY()).norm(), 1e-12);
  EXPECT_NEAR(open.strength, 1.0, 1e-12);
  Scenario s;
  s.cell.die.X_WD = poseFromXyzRpy(Vec3(1.25, 0, 0.75), Vec3(M_PI / 2, 0, 0));
  s.process.max_tool_tilt_rad = 0.5;
  const ToolPathOptions o = toolPathOptions(s, side);
  EXPECT_LT((o.tilt_axis + Vec3::UnitY()).norm(), 1e-12);
  // Placed with that opening up (90 degrees about x), the cone stands plumb in the world.
  EXPECT_LT((s.cell.die.X_WD.linear() * o.tilt_axis + Vec3::UnitZ()).norm(), 1e-12);
  EXPECT_NE(o.tilt_axis_from.find("opening"), std::string::npos) << o.tilt_axis_from;
  EXPECT_FALSE(o.tilt_axis_fallback);

  const DieModel cube = importDie(kCube);
  EXPECT_LT(openingDirection(cube, {}).strength, kMinOpeningStrength);
  EXPECT_LT((toolPathOptions(s, cube).tilt_axis + Vec3::UnitZ()).norm(), 1e-12);
  EXPECT_NE(toolPathOptions(s, cube).tilt_axis_from.find("die's -z"), std::string::npos);
  EXPECT_TRUE(toolPathOptions(s, cube).tilt_axis_fallback);

  const DieModel phone = importDie(kPhoneStep);
  const OpeningDirection pocket = openingDirection(phone, kPocket);
  EXPECT_GT(pocket.strength, 0.5);
  EXPECT_GT(pocket.n_D.z(), std::cos(2.0 * M_PI / 180.0)) << pocket.n_D.transpose();
}

// The phone cover's pocket on a die turned 90 degrees about x, about y and 30 degrees about z:
// the paths relative to the die and the coverage are those of the unturned die. Unleaned, the
// axes too; leaned 15 degrees towards the robot (in the world), every axis within the tilt limit
// of the cone and the cone at most 15 degrees from the opening.
TEST(ToolAxisCone, ARotatedDieGetsTheSamePathsRelativeToIt) {
  const DieModel die = importDie(kPhoneStep);
  Scenario s;
  s.cell.robot.X_WB = Iso3::Identity();
  s.cell.tool.tip_radius_m = 0.005;
  s.process.faces = kPocket;
  s.process.step_over_m = 0.008;
  s.process.spacing_m = 0.004;
  s.process.max_tool_tilt_rad = 30.0 * M_PI / 180.0;
  const Vec3 at(1.25, 0, 0.75);
  for (double lean_deg : {0.0, 15.0}) {
    s.process.tool_lean_rad = lean_deg * M_PI / 180.0;
    s.cell.die.X_WD = poseFromXyzRpy(at, Vec3::Zero());
    const std::vector<ToolPath> ref = planToolPaths(die, toolPathOptions(s, die));
    const std::vector<double> ref_cover = faceCoverage(die, ref, kPocket, s.cell.tool.tip_radius_m);
    for (const Vec3& rpy : {Vec3(M_PI / 2, 0, 0), Vec3(0, M_PI / 2, 0), Vec3(0, 0, M_PI / 6)}) {
      s.cell.die.X_WD = poseFromXyzRpy(at, rpy);
      const ToolPathOptions o = toolPathOptions(s, die);
      // No lean where the robot stands on the cone's axis (the die turned about y opens away
      // from it); else the lean, to the opening's 1 degree off the die's z.
      EXPECT_LE(std::acos(std::clamp(o.tilt_axis.dot(-Vec3::UnitZ()), -1.0, 1.0)),
                s.process.tool_lean_rad + 0.035)
          << rpy.transpose();
      // The program the run gets (in the world), taken back into the die frame.
      std::vector<ToolPath> got = planScenarioToolPaths(s, die);
      transformToolPaths(got, s.cell.die.X_WD.inverse(), PathFrame::kDie);
      ASSERT_EQ(got.size(), ref.size()) << rpy.transpose();
      for (std::size_t i = 0; i < got.size(); ++i) {
        ASSERT_EQ(got[i].points.size(), ref[i].points.size()) << rpy.transpose() << " path " << i;
        for (std::size_t k = 0; k < got[i].points.size(); ++k) {
          const ToolPathPoint &a = got[i].points[k], &b = ref[i].points[k];
          ASSERT_LT((a.p_P - b.p_P).norm(), 1e-9) << rpy.transpose() << " path " << i;
          if (lean_deg == 0.0) {
            ASSERT_LT((a.axis_P - b.axis_P).norm(), 1e-9) << rpy.transpose() << " path " << i;
          } else {
            ASSERT_LE(std::acos(std::clamp(a.axis_P.dot(o.tilt_axis), -1.0, 1.0)),
                      s.process.max_tool_tilt_rad + 1e-9);
          }
        }
      }
      const std::vector<double> cover = faceCoverage(die, got, kPocket, s.cell.tool.tip_radius_m);
      for (std::size_t f = 0; f < cover.size(); ++f) EXPECT_NEAR(cover[f], ref_cover[f], 1e-12);
    }
  }
}

}  // namespace
}  // namespace props
