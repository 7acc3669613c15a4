#pragma once
// Inside the tool-path planner: level sets of a field sampled over a face's parameter rectangle,
// and curves in the parameter plane resampled into passes.

#include <vector>

#include "twin/toolpath/surface_point.h"

namespace props::toolpath {

// A closed or open curve in the parameter plane.
struct UvCurve {
  std::vector<UvPoint> uv;
  bool closed = false;
};

// Level sets of a scalar field sampled on a regular (nu+1) x (nv+1) grid over the face's
// parameter rectangle, by marching squares; crossings are shared by neighbouring cells, so the
// segments chain into curves exactly.
std::vector<UvCurve> levelCurves(const std::vector<double>& field, int nu, int nv, double level,
                                 const SurfacePatch& f);

// Resamples a parameter-plane curve by its 3D length, at most `spacing` apart, keeping only the
// points inside the trim (a curve that leaves it splits).
std::vector<Pass> curvePasses(const SurfacePatch& f, const UvCurve& c, double spacing,
                              double chord_tol);

// The area a closed curve encloses in the parameter plane (shoelace formula): positive when it
// runs counter-clockwise (u right, v up).
double signedArea(const UvCurve& c);

}  // namespace props::toolpath
