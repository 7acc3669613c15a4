#pragma once
// Inside the CAD adapter only: the OpenCASCADE shape behind a DieModel, in metres.

#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>
#include <vector>

#include "twin/core/die.h"

namespace props {

class CadShape {
 public:
  TopoDS_Shape shape;
  std::vector<TopoDS_Face> faces;  // TopExp_Explorer order, DieFace::index into it
};

}  // namespace props
