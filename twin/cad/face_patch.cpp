#include "twin/cad/face_patch.h"

#include <Standard_Failure.hxx>
#include <memory>
#include <string>

#include "twin/cad/cad_shape.h"
#include "twin/cad/die_model.h"
#include "twin/core/error.h"

namespace props {

Vec3 FacePatch::point(double u, double v) const {
  try {
    return g_.point(u, v);
  } catch (const Standard_Failure& e) {
    throw SurfaceError(e.GetMessageString());
  }
}

void FacePatch::pointNormal(double u, double v, Vec3& p, Vec3& n) const {
  try {
    g_.pointNormal(u, v, p, n);
  } catch (const Standard_Failure& e) {
    throw SurfaceError(e.GetMessageString());
  }
}

void FacePatch::derivatives(double u, double v, SurfaceDerivatives& d) const {
  try {
    g_.derivatives(u, v, d);
  } catch (const Standard_Failure& e) {
    throw SurfaceError(e.GetMessageString());
  }
}

bool FacePatch::inside(double u, double v) const {
  try {
    return g_.inside(u, v);
  } catch (const Standard_Failure& e) {
    throw SurfaceError(e.GetMessageString());
  }
}

std::vector<Vec3> FacePatch::boundaryPoints(double step) const {
  try {
    return g_.boundaryPoints(step);
  } catch (const Standard_Failure& e) {
    throw SurfaceError(e.GetMessageString());
  }
}

std::vector<std::unique_ptr<SurfacePatch>> dieFacePatches(const DieModel& die,
                                                          const std::vector<int>& faces) {
  if (!die.shape) {
    throw InputError(die.file + ": " + die.format +
                     " has no exact surfaces; tool paths need an IGES or STEP die");
  }
  std::vector<std::unique_ptr<SurfacePatch>> patches(die.faces.size());
  for (int f : faces) {
    if (f < 0 || f >= static_cast<int>(die.faces.size())) {
      throw InputError(die.file + ": face " + std::to_string(f) + " is out of range");
    }
    auto& g = patches[static_cast<std::size_t>(f)];
    if (!g) g = std::make_unique<FacePatch>(die.shape->faces[static_cast<std::size_t>(f)]);
  }
  return patches;
}

}  // namespace props
