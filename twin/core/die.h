#pragma once
// The die as the rest of the system sees it: its faces (the polishing patches) and a triangle
// mesh of them, in metres in the die frame. The CAD adapter (twin/cad) builds it from IGES, STEP
// or STL and keeps the exact surfaces behind `shape` for the tool paths.

#include <memory>
#include <string>
#include <vector>

#include "twin/core/mesh.h"
#include "twin/core/tool_path.h"

namespace props {

struct DieFace {
  int index = 0;                     // TopExp_Explorer face order
  std::string surface_type;          // bspline, bezier, plane, cylinder, cone, sphere, torus, ...
  int u_degree = -1, v_degree = -1;  // B-spline and Bezier faces, else -1
  bool trimmed = false;              // bounded by more than the natural boundary of its surface
  double area_m2 = 0.0;              // OpenCASCADE's surface integral (BRepGProp)
  int first_triangle = 0;            // this face's triangles in DieModel::mesh
  int triangle_count = 0;
  double mesh_max_dev_m = 0.0;  // largest measured distance of the face's mesh from its surface
  int mesh_refinements = 0;     // times the face was meshed again, finer, to meet the tolerance
};

class CadShape;  // the exact B-rep, defined and used only by the CAD adapter

struct DieModel {
  std::string file;
  std::string format;     // iges, step, stl
  std::string file_unit;  // the unit the file states (or was given), e.g. mm, in, m
  std::string unit;       // the unit its coordinates were read in: file_unit, or die.unit over it
  double scale = 1.0;     // die.scale: the part made this many times larger
  std::vector<DieFace> faces;
  TriangleMesh mesh;  // every face, die frame, metres; triangles grouped by face, outward wound
  double chordal_tol_m = 0.0, angular_tol_rad = 0.0;  // the meshing tolerances
  double area_m2 = 0.0;
  Eigen::AlignedBox3d bounds;  // of the exact faces (metres)
  double mesh_max_dev_m = 0.0;
  std::vector<std::string> import_warnings;  // what a lenient import let through (see importDie)
  std::shared_ptr<const CadShape> shape;     // null for STL (no exact surfaces)
};

// A point of the surface grid on a face (for collision marks): its parameters, position and the
// face's outward normal, die frame.
struct SurfaceGridPoint {
  int face = 0;
  double u = 0.0, v = 0.0;
  Vec3 p = Vec3::Zero();
  Vec3 n = Vec3::UnitZ();
};

// The share of each face's area (sampled on its mesh, radius / 3 apart) that lies within
// `radius` of a polish point of a tool path on that face: one entry per face in `faces`.
std::vector<double> faceCoverage(const DieModel& die, const std::vector<ToolPath>& paths,
                                 const std::vector<int>& faces, double radius);

}  // namespace props
