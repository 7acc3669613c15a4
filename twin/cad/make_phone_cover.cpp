// props_make_phone_cover OUT_DIR: models the cavity die of a phone cover (the paper's Fig. 2)
// with OpenCASCADE and writes OUT_DIR/phone_cover.iges and OUT_DIR/phone_cover.step.
//
// The die is a steel block with a pocket: drafted side walls around a rounded rectangle, a
// free-form B-spline floor, and fillets between floor and walls. Millimetres, the block's bottom
// centre at the origin, the pocket opening upward (+z). The pocket is deep enough that the tool's
// spindle strikes the walls when the tip polishes the fillets steeply.

#include <BRepAlgoAPI_Common.hxx>
#include <BRepAlgoAPI_Cut.hxx>
#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepFilletAPI_MakeFillet.hxx>
#include <BRepGProp.hxx>
#include <BRepOffsetAPI_ThruSections.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeHalfSpace.hxx>
#include <GC_MakeArcOfCircle.hxx>
#include <GProp_GProps.hxx>
#include <GeomAPI_PointsToBSplineSurface.hxx>
#include <Geom_BSplineSurface.hxx>
#include <IGESControl_Controller.hxx>
#include <IGESControl_Writer.hxx>
#include <Interface_Static.hxx>
#include <STEPControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_ListOfShape.hxx>
#include <TopoDS.hxx>
#include <cmath>
#include <cstdio>
#include <string>

namespace {

// The die's dimensions, millimetres.
constexpr double kBlockLength = 220, kBlockWidth = 140, kBlockHeight = 60;
constexpr double kOpeningLength = 160, kOpeningWidth = 86, kOpeningCorner = 14;
constexpr double kDepth = 32;        // from the top face to the floor's lowest point
constexpr double kDraftDeg = 6;      // side-wall draft from the vertical
constexpr double kFloorDome = 4;     // the floor rises this much from the centre to the ends
constexpr double kFilletRadius = 6;  // between floor and walls

// A rounded rectangle of half-sizes (a, b) and corner radius r at height z.
TopoDS_Wire roundedRectangle(double a, double b, double r, double z) {
  const gp_Pnt c[4] = {gp_Pnt(a - r, b - r, z), gp_Pnt(-a + r, b - r, z), gp_Pnt(-a + r, -b + r, z),
                       gp_Pnt(a - r, -b + r, z)};
  BRepBuilderAPI_MakeWire wire;
  // Counter-clockwise from the +x side: line, arc, line, arc, ...
  auto arc = [&](int k, double ang0) {
    const gp_Pnt p0(c[k].X() + r * std::cos(ang0), c[k].Y() + r * std::sin(ang0), z);
    const double am = ang0 + M_PI / 4, a1 = ang0 + M_PI / 2;
    const gp_Pnt pm(c[k].X() + r * std::cos(am), c[k].Y() + r * std::sin(am), z);
    const gp_Pnt p1(c[k].X() + r * std::cos(a1), c[k].Y() + r * std::sin(a1), z);
    return BRepBuilderAPI_MakeEdge(GC_MakeArcOfCircle(p0, pm, p1).Value()).Edge();
  };
  wire.Add(BRepBuilderAPI_MakeEdge(gp_Pnt(a, -b + r, z), gp_Pnt(a, b - r, z)).Edge());
  wire.Add(arc(0, 0));
  wire.Add(BRepBuilderAPI_MakeEdge(gp_Pnt(a - r, b, z), gp_Pnt(-a + r, b, z)).Edge());
  wire.Add(arc(1, M_PI / 2));
  wire.Add(BRepBuilderAPI_MakeEdge(gp_Pnt(-a, b - r, z), gp_Pnt(-a, -b + r, z)).Edge());
  wire.Add(arc(2, M_PI));
  wire.Add(BRepBuilderAPI_MakeEdge(gp_Pnt(-a + r, -b, z), gp_Pnt(a - r, -b, z)).Edge());
  wire.Add(arc(3, 3 * M_PI / 2));
  return wire.Wire();
}

// The floor: a free-form B-spline through a grid of heights, a shallow dish with a slight twist
// and an off-centre swell (no two of its curvatures alike, as on a real cover).
Handle(Geom_BSplineSurface) floorSurface(double z0) {
  const int nu = 9, nv = 7;
  const double a = 0.5 * kOpeningLength + 10, b = 0.5 * kOpeningWidth + 10;
  TColgp_Array2OfPnt points(1, nu, 1, nv);
  for (int i = 1; i <= nu; ++i) {
    for (int j = 1; j <= nv; ++j) {
      const double x = -a + 2 * a * (i - 1) / (nu - 1), y = -b + 2 * b * (j - 1) / (nv - 1);
      const double u = x / a, v = y / b;
      const double z = z0 + kFloorDome * (0.75 * u * u + 0.5 * v * v) + 0.8 * u * v +
                       1.2 * std::exp(-((u - 0.35) * (u - 0.35) + (v + 0.2) * (v + 0.2)) / 0.08);
      points.SetValue(i, j, gp_Pnt(x, y, z));
    }
  }
  return GeomAPI_PointsToBSplineSurface(points, 3, 3, GeomAbs_C2, 1e-6).Surface();
}

void writeIges(const TopoDS_Shape& shape, const std::string& path) {
  IGESControl_Controller::Init();
  IGESControl_Writer writer("MM", 1);  // B-rep mode: faces as trimmed B-spline surfaces
  writer.AddShape(shape);
  writer.ComputeModel();
  if (!writer.Write(path.c_str())) throw Standard_Failure("cannot write the IGES file");
}

void writeStep(const TopoDS_Shape& shape, const std::string& path) {
  STEPControl_Writer writer;
  Interface_Static::SetCVal("write.step.unit", "MM");
  Interface_Static::SetCVal("write.step.schema", "AP214IS");
  if (writer.Transfer(shape, STEPControl_AsIs) != IFSelect_RetDone ||
      writer.Write(path.c_str()) != IFSelect_RetDone) {
    throw Standard_Failure("cannot write the STEP file");
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: props_make_phone_cover OUT_DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  try {
    const TopoDS_Shape block =
        BRepPrimAPI_MakeBox(gp_Pnt(-0.5 * kBlockLength, -0.5 * kBlockWidth, 0), kBlockLength,
                            kBlockWidth, kBlockHeight)
            .Shape();

    // The pocket's tool: a ruled loft between the opening (above the top face) and a smaller
    // rounded rectangle below the floor, so its side faces are the drafted walls.
    const double t = std::tan(kDraftDeg * M_PI / 180.0);
    const double z_top = kBlockHeight + 2, z_bottom = kBlockHeight - kDepth - 6;
    const double shrink_top = 2 * t, shrink_bottom = (kBlockHeight - z_bottom) * t;
    BRepOffsetAPI_ThruSections loft(Standard_True, Standard_True);
    loft.AddWire(roundedRectangle(0.5 * kOpeningLength + shrink_top,
                                  0.5 * kOpeningWidth + shrink_top, kOpeningCorner + shrink_top,
                                  z_top));
    loft.AddWire(roundedRectangle(0.5 * kOpeningLength - shrink_bottom,
                                  0.5 * kOpeningWidth - shrink_bottom,
                                  kOpeningCorner - shrink_bottom, z_bottom));
    loft.Build();
    const TopoDS_Shape tool = loft.Shape();

    // The floor cuts the tool: keep what lies above the B-spline surface.
    const TopoDS_Face floor =
        BRepBuilderAPI_MakeFace(floorSurface(kBlockHeight - kDepth), 1e-7).Face();
    const TopoDS_Solid above =
        BRepPrimAPI_MakeHalfSpace(floor, gp_Pnt(0, 0, kBlockHeight + 50)).Solid();
    TopoDS_Shape pocket = BRepAlgoAPI_Common(tool, above).Shape();

    // Fillets along the floor's boundary (the pocket's lower edges, convex on the tool).
    TopoDS_Face floor_face;
    double lowest = 1e9;
    for (TopExp_Explorer f(pocket, TopAbs_FACE); f.More(); f.Next()) {
      GProp_GProps g;
      BRepGProp::SurfaceProperties(f.Current(), g);
      if (g.CentreOfMass().Z() < lowest) {
        lowest = g.CentreOfMass().Z();
        floor_face = TopoDS::Face(f.Current());
      }
    }
    BRepFilletAPI_MakeFillet fillet(pocket);
    for (TopExp_Explorer e(floor_face, TopAbs_EDGE); e.More(); e.Next()) {
      fillet.Add(kFilletRadius, TopoDS::Edge(e.Current()));
    }
    fillet.Build();
    if (!fillet.IsDone()) throw Standard_Failure("the floor fillets failed");
    pocket = fillet.Shape();

    const TopoDS_Shape die = BRepAlgoAPI_Cut(block, pocket).Shape();
    if (!BRepCheck_Analyzer(die).IsValid()) throw Standard_Failure("the die is not a valid solid");
    int faces = 0;
    for (TopExp_Explorer f(die, TopAbs_FACE); f.More(); f.Next()) ++faces;
    writeIges(die, dir + "/phone_cover.iges");
    writeStep(die, dir + "/phone_cover.step");
    std::printf("phone_cover: %d faces, written to %s/phone_cover.{iges,step}\n", faces,
                dir.c_str());
  } catch (const Standard_Failure& e) {
    std::fprintf(stderr, "props_make_phone_cover: %s\n", e.GetMessageString());
    return 1;
  }
  return 0;
}
