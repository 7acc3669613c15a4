#include "twin/core/scenario.h"
#include "twin/core/tool_path.h"

namespace props {

const char* toString(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre:
      return "m";
    case LengthUnit::kMillimetre:
      return "mm";
    case LengthUnit::kInch:
      return "in";
  }
  return "?";
}

double metresPer(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kMetre:
      return 1.0;
    case LengthUnit::kMillimetre:
      return 1e-3;
    case LengthUnit::kInch:
      return 0.0254;
  }
  return 1.0;
}

bool lengthUnitFrom(const std::string& name, LengthUnit& unit) {
  for (LengthUnit u : {LengthUnit::kMetre, LengthUnit::kMillimetre, LengthUnit::kInch}) {
    if (name == toString(u)) {
      unit = u;
      return true;
    }
  }
  return false;
}

const char* toString(PartKind kind) {
  switch (kind) {
    case PartKind::kTable:
      return "table";
    case PartKind::kToolStand:
      return "tool_stand";
    case PartKind::kFixture:
      return "fixture";
  }
  return "?";
}

const char* toString(TipShape shape) {
  return shape == TipShape::kSphere ? "sphere" : "disc";
}

const char* toString(PathPattern pattern) {
  switch (pattern) {
    case PathPattern::kZigzag:
      return "zigzag";
    case PathPattern::kOneway:
      return "oneway";
    case PathPattern::kContour:
      return "contour";
    case PathPattern::kSpiral:
      return "spiral";
  }
  return "?";
}

const char* toString(MoveKind kind) {
  switch (kind) {
    case MoveKind::kApproach:
      return "approach";
    case MoveKind::kPolish:
      return "polish";
    case MoveKind::kLink:
      return "link";
    case MoveKind::kRetract:
      return "retract";
  }
  return "?";
}

}  // namespace props
