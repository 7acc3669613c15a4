#include "twin/core/scenario.h"
#include "twin/core/tool_path.h"

namespace props {

template <>
const std::vector<std::pair<LengthUnit, const char*>>& enumNames<LengthUnit>() {
  static const std::vector<std::pair<LengthUnit, const char*>> t = {
      {LengthUnit::kMetre, "m"}, {LengthUnit::kMillimetre, "mm"}, {LengthUnit::kInch, "in"}};
  return t;
}

const char* toString(LengthUnit unit) {
  return enumName(unit);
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
  return enumFrom(name, unit);
}

template <>
const std::vector<std::pair<PartKind, const char*>>& enumNames<PartKind>() {
  static const std::vector<std::pair<PartKind, const char*>> t = {
      {PartKind::kTable, "table"},
      {PartKind::kToolStand, "tool_stand"},
      {PartKind::kFixture, "fixture"}};
  return t;
}

const char* toString(PartKind kind) {
  return enumName(kind);
}

template <>
const std::vector<std::pair<TipShape, const char*>>& enumNames<TipShape>() {
  static const std::vector<std::pair<TipShape, const char*>> t = {{TipShape::kSphere, "sphere"},
                                                                  {TipShape::kDisc, "disc"}};
  return t;
}

const char* toString(TipShape shape) {
  return enumName(shape);
}

template <>
const std::vector<std::pair<PlannerKind, const char*>>& enumNames<PlannerKind>() {
  static const std::vector<std::pair<PlannerKind, const char*>> t = {
      {PlannerKind::kRrtConnect, "rrtconnect"},
      {PlannerKind::kBiTrrt, "bitrrt"},
      {PlannerKind::kLazyPrm, "lazyprm"},
      {PlannerKind::kPrm, "prm"}};
  return t;
}

const char* toString(PlannerKind kind) {
  return enumName(kind);
}

template <>
const std::vector<std::pair<MoveKind, const char*>>& enumNames<MoveKind>() {
  static const std::vector<std::pair<MoveKind, const char*>> t = {{MoveKind::kApproach, "approach"},
                                                                  {MoveKind::kPolish, "polish"},
                                                                  {MoveKind::kLink, "link"},
                                                                  {MoveKind::kRetract, "retract"}};
  return t;
}

const char* toString(MoveKind kind) {
  return enumName(kind);
}

}  // namespace props
