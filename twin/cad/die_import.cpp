#include <BRepAdaptor_Surface.hxx>
#include <BRepBndLib.hxx>
#include <BRepBuilderAPI_MakeVertex.hxx>
#include <BRepBuilderAPI_Transform.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepExtrema_DistShapeShape.hxx>
#include <BRepGProp.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRepTools.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <BinTools.hxx>
#include <Bnd_Box.hxx>
#include <Extrema_GenLocateExtPS.hxx>
#include <GProp_GProps.hxx>
#include <Geom2d_Curve.hxx>
#include <Geom_Surface.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Reader.hxx>
#include <IGESData_IGESEntity.hxx>
#include <IGESData_IGESModel.hxx>
#include <Interface_Check.hxx>
#include <Interface_CheckIterator.hxx>
#include <Interface_InterfaceModel.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_Printer.hxx>
#include <Poly_Triangulation.hxx>
#include <STEPControl_Reader.hxx>
#include <Standard_Failure.hxx>
#include <StepGeom_BSplineCurveWithKnots.hxx>
#include <StepGeom_BSplineCurveWithKnotsAndRationalBSplineCurve.hxx>
#include <StepGeom_BSplineSurfaceWithKnots.hxx>
#include <StepGeom_BSplineSurfaceWithKnotsAndRationalBSplineSurface.hxx>
#include <StepGeom_RationalBSplineCurve.hxx>
#include <StepGeom_RationalBSplineSurface.hxx>
#include <StepShape_FaceSurface.hxx>
#include <TColStd_HArray1OfInteger.hxx>
#include <TColStd_SequenceOfAsciiString.hxx>
#include <TCollection_HAsciiString.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <Transfer_TransientProcess.hxx>
#include <XSControl_TransferReader.hxx>
#include <XSControl_WorkSession.hxx>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <sstream>

#include "twin/cad/cad_shape.h"
#include "twin/cad/die_model.h"
#include "twin/core/error.h"
#include "twin/core/input_file.h"
#include "twin/process/isolated_call.h"

namespace props {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string extensionOf(const std::string& path) {
  const auto dot = path.find_last_of('.');
  return dot == std::string::npos ? std::string() : lower(path.substr(dot + 1));
}

// OpenCASCADE prints its translation messages to stdout; the program's output is its own.
void silenceOcct() {
  static std::once_flag once;
  std::call_once(once, [] {
    const Handle(Message_Messenger)& m = Message::DefaultMessenger();
    m->RemovePrinters(STANDARD_TYPE(Message_Printer));
  });
}

// IGES is a fixed-format file of 80-column records whose column 73 names the section (S, G, D,
// P, T) and whose columns 74-80 number the records of each section. A file cut short lacks the
// Terminate record or has fewer records than it counts; OpenCASCADE reads such a file in part
// without complaint, so the structure is checked here first.
void checkIgesStructure(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the file");
  std::string line;
  int n = 0;
  char last = 0;
  std::map<char, int> counts;
  std::string terminate;
  const std::string order = "SGDPT";
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() && in.peek() == EOF) break;
    if (line.size() < 73) {
      const bool final_record = in.peek() == EOF;
      throw InputError(placeIn(path, n) +
                       (final_record ? ": truncated IGES file: its last record has "
                                     : ": not an IGES record: it has ") +
                       std::to_string(line.size()) + " columns (fixed-format IGES has 80)");
    }
    for (std::size_t c = 0; c < line.size(); ++c) {
      const auto byte = static_cast<unsigned char>(line[c]);
      if (byte < 0x20 || byte > 0x7e) {
        throw InputError(placeIn(path, n, static_cast<int>(c) + 1) +
                         ": a byte that is not printable ASCII (" + std::to_string(byte) +
                         "): IGES records are ASCII text");
      }
    }
    const char section = line[72];
    if (order.find(section) == std::string::npos) {
      if (section == 'C') {
        throw InputError(placeIn(path, n) + ": compressed IGES is not supported");
      }
      throw InputError(placeIn(path, n) + ": unknown IGES section letter '" +
                       std::string(1, section) + "' in column 73");
    }
    if (last && order.find(section) < order.find(last)) {
      throw InputError(placeIn(path, n) + ": IGES section " + std::string(1, section) +
                       " after section " + std::string(1, last));
    }
    last = section;
    ++counts[section];
    if (section == 'T') terminate = line;
  }
  if (n == 0) throw InputError(path + ": the file is empty");
  if (terminate.empty()) {
    throw InputError(path + ": truncated IGES file: no Terminate (T) record after line " +
                     std::to_string(n) + " (the file ends in section " + std::string(1, last) +
                     ")");
  }
  // The Terminate record: S0000012G0000004D0000094P0000233 (letter and count, 8 columns each).
  for (int k = 0; k < 4; ++k) {
    const std::string field = terminate.substr(static_cast<std::size_t>(8 * k), 8);
    const char letter = field.empty() ? 0 : field[0];
    int stated = -1;
    try {
      stated = std::stoi(field.substr(1));
    } catch (const std::exception&) {
    }
    if (letter != order[static_cast<std::size_t>(k)] || stated < 0) {
      throw InputError(placeIn(path, n) + ": malformed IGES Terminate record");
    }
    if (stated != counts[letter]) {
      throw InputError(path + ": truncated or damaged IGES file: the Terminate record counts " +
                       std::to_string(stated) + " " + std::string(1, letter) +
                       " records, the file has " + std::to_string(counts[letter]));
    }
  }
}

// The IGES global section's parameters, read from the file itself (OpenCASCADE quietly
// replaces a units flag it does not know): the G records' columns 1-72 joined, split at the
// parameter delimiter outside Hollerith strings (nH...).
std::vector<std::string> igesGlobalParameters(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line, text;
  while (std::getline(in, line)) {
    if (line.size() >= 73 && line[72] == 'G') text += line.substr(0, 72);
  }
  char delimiter = ',', end = ';';
  std::size_t i = 0;
  // Parameters 1 and 2 name the delimiters: "1H," "1H;", or empty for the defaults.
  auto readDelimiter = [&](char& d) {
    if (i + 2 < text.size() && text[i] == '1' && text[i + 1] == 'H') {
      d = text[i + 2];
      i += 3;
    }
  };
  readDelimiter(delimiter);
  std::vector<std::string> params{std::string(1, delimiter)};
  if (i < text.size() && text[i] == delimiter) ++i;
  readDelimiter(end);
  params.push_back(std::string(1, end));
  if (i < text.size() && text[i] == delimiter) ++i;
  std::string current;
  while (i < text.size()) {
    const char c = text[i];
    if (std::isdigit(static_cast<unsigned char>(c)) &&
        current.find_first_not_of(" ") == std::string::npos) {
      // A Hollerith string: digits, H, then that many characters.
      std::size_t j = i;
      while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
      if (j < text.size() && text[j] == 'H') {
        const std::size_t n = std::stoul(text.substr(i, j - i));
        current = text.substr(j + 1, n);
        i = j + 1 + n;
        continue;
      }
    }
    if (c == delimiter || c == end) {
      params.push_back(current);
      current.clear();
      ++i;
      if (c == end) break;
      continue;
    }
    current += c;
    ++i;
  }
  return params;
}

// A real or integer as IGES writes it: 12, -3, 0., .5, 1.25E-3, 4.D0.
bool isIgesNumber(const std::string& t) {
  std::size_t i = 0;
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++digits;
  if (i < t.size() && t[i] == '.') {
    ++i;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < t.size() && (t[i] == 'E' || t[i] == 'e' || t[i] == 'D' || t[i] == 'd')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    std::size_t exponent = 0;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++exponent;
    if (exponent == 0) return false;
  }
  return i == t.size();
}

std::string trimmed(const std::string& t) {
  const auto a = t.find_first_not_of(' '), b = t.find_last_not_of(' ');
  return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
}

// One entity's parameters (`params`, 64 columns a record; `lines`, the file line of each record)
// checked one by one: each an integer, a real, a Hollerith string or empty.
void checkIgesParameters(const std::string& path, const std::string& params,
                         const std::vector<int>& lines, char delimiter, char end) {
  std::size_t i = 0;
  auto where = [&](std::size_t at) {
    const std::size_t record = std::min(at / 64, lines.size() - 1);
    return placeIn(path, lines[record], static_cast<int>(at % 64) + 1);
  };
  while (i < params.size()) {
    while (i < params.size() && params[i] == ' ') ++i;
    const std::size_t start = i;
    std::size_t j = i;
    while (j < params.size() && std::isdigit(static_cast<unsigned char>(params[j]))) ++j;
    if (j > i && j < params.size() && params[j] == 'H') {
      const std::size_t count = std::stoul(params.substr(i, j - i));
      i = j + 1 + count;
      if (i > params.size())
        throw InputError(where(start) + ": a Hollerith string runs past its entity");
      while (i < params.size() && params[i] == ' ') ++i;
      if (i < params.size() && params[i] != delimiter && params[i] != end) {
        throw InputError(where(i) + ": expected the parameter delimiter after a Hollerith string");
      }
    } else {
      while (i < params.size() && params[i] != delimiter && params[i] != end) ++i;
      const std::string token = trimmed(params.substr(start, i - start));
      if (!token.empty() && !isIgesNumber(token)) {
        throw InputError(where(start) + ": IGES parameter '" + token +
                         "' is neither a number nor a Hollerith string");
      }
    }
    if (i < params.size() && params[i] == end) break;
    ++i;
  }
}

// One directory record (file line n, padded to 80 columns): its fields integers, as above.
void checkIgesDirectoryRecord(const std::string& path, const std::string& line, int n) {
  const long seq = std::strtol(line.substr(73, 7).c_str(), nullptr, 10);
  const bool first = seq % 2 == 1;
  for (int f = 0; f < (first ? 9 : 5); ++f) {
    const std::string field = trimmed(line.substr(static_cast<std::size_t>(8 * f), 8));
    bool ok = true;
    for (std::size_t k = 0; k < field.size(); ++k) {
      const char c = field[k];
      ok = ok && (std::isdigit(static_cast<unsigned char>(c)) || (k == 0 && c == '-' && f < 8));
    }
    if (!ok) {
      throw InputError(placeIn(path, n, 8 * f + 1) + ": IGES directory field " +
                       std::to_string(first ? f + 1 : f + 11) + " '" + field +
                       "' is not an integer");
    }
  }
}

// Whether an entity's parameter text holds its end: the record delimiter outside a Hollerith
// string, so that a delimiter inside one does not end the entity early.
bool igesParametersClosed(const std::string& text, char delimiter, char end) {
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
    const bool token_start = i == 0 || text[i - 1] == delimiter || text[i - 1] == ' ';
    if (token_start && j > i && j < text.size() && text[j] == 'H') {
      i = j + 1 + std::stoul(text.substr(i, j - i));
      continue;
    }
    if (text[i] == end) return true;
    ++i;
  }
  return false;
}

// The fields of the directory and parameter sections, each of the kind IGES 5.3 gives it
// (section 2.2.4): OpenCASCADE reads "30.32w59" as 30.32 and a letter in a directory field as
// nothing, so a damaged number would pass as another part. Directory entries: on their first
// line fields 1-8 are integers (blank is 0) and field 9 is the status digits; on their second,
// fields 11-15 are integers. Parameters (columns 1-64, joined over an entity's records): each an
// integer, a real, a Hollerith string nH... or empty, between the file's delimiters.
void checkIgesFields(const std::string& path, char delimiter, char end) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  int n = 0;
  std::string params;      // the current entity's parameter text, 64 columns a record
  std::vector<int> lines;  // the file line of each record in `params`
  auto checkParams = [&] {
    checkIgesParameters(path, params, lines, delimiter, end);
    params.clear();
    lines.clear();
  };
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.size() < 80) line.resize(80, ' ');
    const char section = line[72];
    if (section == 'D') {
      checkIgesDirectoryRecord(path, line, n);
    } else if (section == 'P') {
      params += line.substr(0, 64);
      lines.push_back(n);
      if (line.substr(0, 64).find(end) != std::string::npos) {
        // An entity's parameters end at the record delimiter outside a string; check then.
        if (igesParametersClosed(params, delimiter, end)) checkParams();
      }
    }
  }
  if (!params.empty()) checkParams();
}

// IGES global parameters 14 (units flag) and 15 (units name), IGES 5.3 section 2.2.4.3.
std::string igesUnit(const std::string& path) {
  const std::vector<std::string> g = igesGlobalParameters(path);
  if (g.size() < 15) {
    throw InputError(path + ": the IGES global section has " + std::to_string(g.size()) +
                     " parameters; the units are parameters 14 and 15");
  }
  auto trim = [](std::string t) {
    const auto a = t.find_first_not_of(' '), b = t.find_last_not_of(' ');
    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
  };
  const std::string flag_text = trim(g[13]);
  const std::string name = lower(trim(g[14]));
  int flag = 1;  // the standard's default: inches
  if (!flag_text.empty()) {
    try {
      std::size_t used = 0;
      flag = std::stoi(flag_text, &used);
      if (used != flag_text.size()) flag = -1;
    } catch (const std::exception&) {
      flag = -1;
    }
  }
  static const char* const kFlagNames[] = {nullptr, "in", "mm",  nullptr, "ft", "mi",
                                           "m",     "km", "mil", "um",    "cm", "uin"};
  if (flag == 3) {
    static const std::map<std::string, std::string> kNames = {
        {"in", "in"}, {"inch", "in"}, {"mm", "mm"}, {"ft", "ft"}, {"mi", "mi"},  {"m", "m"},
        {"km", "km"}, {"mil", "mil"}, {"um", "um"}, {"cm", "cm"}, {"uin", "uin"}};
    const auto it = kNames.find(name);
    if (it == kNames.end()) {
      throw InputError(path + ": global section parameter 15: unknown unit name '" + name + "'");
    }
    return it->second;
  }
  if (flag < 1 || flag > 11) {
    throw InputError(path + ": global section parameter 14: unknown units flag '" + flag_text +
                     "' (IGES defines 1 to 11)");
  }
  return kFlagNames[flag];
}

// What a file read holds that did not come through to the shape: one line a problem.
struct ReadReport {
  std::vector<std::string> lost;   // refused, unless the import is lenient
  std::vector<std::string> notes;  // accepted, with a warning
  int faces_in_file = 0;           // the face entities the file holds, to compare with the shape's
};

// The failures (not the warnings) of a load or transfer check, each naming its entity.
void addFailures(const Interface_CheckIterator& checks,
                 const Handle(Interface_InterfaceModel) & model, const char* stage,
                 ReadReport& report) {
  for (Interface_CheckIterator it = checks; it.More(); it.Next()) {
    const Handle(Interface_Check)& check = it.Value();
    if (check.IsNull() || !check->HasFailed()) continue;
    std::string entity = "the file";
    const int n = it.Number();
    if (n > 0 && n <= model->NbEntities()) {
      const Handle(Standard_Transient) e = model->Value(n);
      entity = "entity " + std::string(model->StringLabel(e)->ToCString()) + " (" +
               e->DynamicType()->Name() + ")";
    }
    std::string text;
    for (int i = 1; i <= check->NbFails(); ++i) {
      if (i > 1) text += "; ";
      text += check->CFail(i);
    }
    report.lost.push_back(std::string(stage) + ": " + entity + ": " + text);
  }
}

// After the transfer: roots that gave no shape.
void addUntransferredRoots(const XSControl_Reader& reader, int transferred, ReadReport& report) {
  const int roots = const_cast<XSControl_Reader&>(reader).NbRootsForTransfer();
  if (transferred < roots) {
    report.lost.push_back("transfer: " + std::to_string(roots - transferred) + " of " +
                          std::to_string(roots) + " root entities gave no shape");
  }
}

// IGES entity types that are a face of the part when they stand alone (visible and not
// subordinate to another entity): the surfaces of IGES 5.3 section 4.
bool isIgesSurfaceType(int type) {
  switch (type) {
    case 108:
    case 114:
    case 118:
    case 120:
    case 122:
    case 128:
    case 140:
    case 190:
    case 192:
    case 194:
    case 196:
    case 198:
      return true;
    default:
      return false;
  }
}

// The faces an IGES file holds: its Face (510) entities, its visible trimmed (144) and bounded
// (143) surfaces, and its visible surfaces that stand alone.
int igesFacesInFile(const Handle(IGESData_IGESModel) & model) {
  int faces = 0;
  for (int i = 1; i <= model->NbEntities(); ++i) {
    const Handle(IGESData_IGESEntity) e = model->Entity(i);
    const int type = e->TypeNumber();
    const bool visible = e->BlankStatus() == 0;
    if (type == 510 || ((type == 144 || type == 143) && visible) ||
        (isIgesSurfaceType(type) && visible && e->SubordinateStatus() == 0)) {
      ++faces;
    }
  }
  return faces;
}

TopoDS_Shape readIges(const std::string& path, std::string& unit, ReadReport& report) {
  checkIgesStructure(path);
  unit = igesUnit(path);
  {
    const std::vector<std::string> g = igesGlobalParameters(path);
    checkIgesFields(path, g[0][0], g[1][0]);
  }
  IGESControl_Reader reader;
  Interface_Static::SetCVal("xstep.cascade.unit", "M");
  if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) {
    throw InputError(path + ": OpenCASCADE could not read the IGES file");
  }
  const Handle(IGESData_IGESModel) model = reader.IGESModel();
  addFailures(reader.WS()->ModelCheckList(), model, "load", report);
  report.faces_in_file = igesFacesInFile(model);
  reader.SetReadVisible(Standard_True);  // the entities the file shows, not construction ones
  const int transferred = reader.TransferRoots();
  addFailures(reader.WS()->TransferReader()->TransientProcess()->CheckList(Standard_False), model,
              "transfer", report);
  addUntransferredRoots(reader, transferred, report);
  if (reader.NbShapes() == 0) throw InputError(path + ": no IGES entity gave a shape");
  return reader.OneShape();
}

int sum(const Handle(TColStd_HArray1OfInteger) & a) {
  int total = 0;
  if (!a.IsNull()) {
    for (int i = a->Lower(); i <= a->Upper(); ++i) total += a->Value(i);
  }
  return total;
}

// The lists of a STEP B-spline that must agree (ISO 10303-42): as many weights as control
// points, knot multiplicities summing to the control points plus the degree plus one.
// OpenCASCADE takes what it needs from a longer list and ignores the rest, so a damaged list
// would pass as another part.
std::string splineListProblem(const Handle(Standard_Transient) & e) {
  std::ostringstream p;
  auto knots = [&](int multiplicities, int points, int degree, const char* dir) {
    if (multiplicities != points + degree + 1) {
      p << dir << "knot multiplicities sum to " << multiplicities << ", expected " << points
        << " control points + degree " << degree << " + 1; ";
    }
  };
  auto weights = [&](int w, int points, const char* dir) {
    if (w != points) p << w << " " << dir << "weights for " << points << " control points; ";
  };
  if (const auto s =
          Handle(StepGeom_BSplineSurfaceWithKnotsAndRationalBSplineSurface)::DownCast(e)) {
    knots(sum(s->UMultiplicities()), s->NbControlPointsListI(), s->UDegree(), "u ");
    knots(sum(s->VMultiplicities()), s->NbControlPointsListJ(), s->VDegree(), "v ");
    weights(s->NbWeightsDataI(), s->NbControlPointsListI(), "u ");
    weights(s->NbWeightsDataJ(), s->NbControlPointsListJ(), "v ");
  } else if (const auto k = Handle(StepGeom_BSplineSurfaceWithKnots)::DownCast(e)) {
    knots(sum(k->UMultiplicities()), k->NbControlPointsListI(), k->UDegree(), "u ");
    knots(sum(k->VMultiplicities()), k->NbControlPointsListJ(), k->VDegree(), "v ");
  } else if (const auto r = Handle(StepGeom_RationalBSplineSurface)::DownCast(e)) {
    weights(r->NbWeightsDataI(), r->NbControlPointsListI(), "u ");
    weights(r->NbWeightsDataJ(), r->NbControlPointsListJ(), "v ");
  } else if (const auto c =
                 Handle(StepGeom_BSplineCurveWithKnotsAndRationalBSplineCurve)::DownCast(e)) {
    knots(sum(c->KnotMultiplicities()), c->NbControlPointsList(), c->Degree(), "");
    weights(c->NbWeightsData(), c->NbControlPointsList(), "");
  } else if (const auto ck = Handle(StepGeom_BSplineCurveWithKnots)::DownCast(e)) {
    knots(sum(ck->KnotMultiplicities()), ck->NbControlPointsList(), ck->Degree(), "");
  } else if (const auto cr = Handle(StepGeom_RationalBSplineCurve)::DownCast(e)) {
    weights(cr->NbWeightsData(), cr->NbControlPointsList(), "");
  }
  std::string text = p.str();
  if (text.size() >= 2) text.resize(text.size() - 2);
  return text;
}

// The file's text before OpenCASCADE reads it: STEP's first and last lines, and its alphabet.
// Why a STEP parameter that reads as a number (or as NaN or infinity) is none a part can have;
// empty when it is fine or not a number at all (an enumeration, a reference, a keyword).
std::string absurdNumber(const std::string& token) {
  std::string upper = token;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const std::string bare = upper.substr(upper[0] == '+' || upper[0] == '-' ? 1 : 0);
  if (bare == "NAN" || bare == "INF" || bare == "INFINITY") {
    return "'" + token + "' is not a number a part can have";
  }
  if (bare.empty() || !(std::isdigit(static_cast<unsigned char>(bare[0])) || bare[0] == '.')) {
    return "";
  }
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (end != token.c_str() + token.size()) return "";  // not a plain number: let the reader say
  if (!std::isfinite(v) || std::abs(v) > 1e100) {
    return "the number '" + token + "' is beyond any part (at most 1e100 in any unit)";
  }
  return "";
}

void checkStepText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the file");
  std::string head(13, '\0');
  in.read(&head[0], 13);
  if (head != "ISO-10303-21;") {
    throw InputError(placeIn(path, 1) + ": not a STEP file (it must begin 'ISO-10303-21;')");
  }
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  if (text.find("END-ISO-10303-21;") == std::string::npos) {
    throw InputError(path + ": truncated STEP file: no 'END-ISO-10303-21;'");
  }
  // ISO 10303-21 is written in the basic alphabet, 32 to 126, other characters encoded in
  // strings as \X\ escapes; line breaks carry no meaning. Strings and comments are let be
  // (some systems write their names in UTF-8); elsewhere another byte is damage.
  int line = 1, column = 0;
  bool in_string = false, in_comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto byte = static_cast<unsigned char>(text[i]);
    ++column;
    if (byte == '\n') {
      ++line;
      column = 0;
      continue;
    }
    if (in_comment) {
      if (byte == '*' && i + 1 < text.size() && text[i + 1] == '/') in_comment = false;
      continue;
    }
    if (byte == '\'') in_string = !in_string;
    if (in_string) continue;
    if (byte == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      in_comment = true;
      continue;
    }
    if ((byte < 0x20 && byte != '\r' && byte != '\t') || byte > 0x7e) {
      throw InputError(placeIn(path, line, column) + ": a byte outside STEP's alphabet (" +
                       std::to_string(byte) + "): STEP files are ASCII text");
    }
    // A parameter that is no number a part can have (NaN, infinity, beyond 1e100), refused here:
    // OpenCASCADE would work on it until its time limit.
    const bool starts = (i == 0 || std::strchr("(,= \t\r\n", text[i - 1]) != nullptr) &&
                        std::strchr("+-.0123456789NnIi", byte) != nullptr;
    if (starts) {
      std::size_t j = i;
      while (j < text.size() && std::strchr(",() \t\r\n;", text[j]) == nullptr) ++j;
      const std::string why = absurdNumber(text.substr(i, j - i));
      if (!why.empty()) throw InputError(placeIn(path, line, column) + ": " + why);
    }
  }
}

// The loaded entities: the faces counted, and the B-splines whose lists disagree as lost.
void checkStepEntities(const Handle(Interface_InterfaceModel) & model, ReadReport& report) {
  for (int i = 1; i <= model->NbEntities(); ++i) {
    const Handle(Standard_Transient) e = model->Value(i);
    if (e->IsKind(STANDARD_TYPE(StepShape_FaceSurface))) ++report.faces_in_file;
    const std::string problem = splineListProblem(e);
    if (!problem.empty()) {
      report.lost.push_back("load: entity " + std::string(model->StringLabel(e)->ToCString()) +
                            " (" + e->DynamicType()->Name() + "): " + problem);
    }
  }
}

// The length unit the STEP file states, by its short name (mm, in, ...).
std::string stepUnit(STEPControl_Reader& reader, const std::string& path) {
  TColStd_SequenceOfAsciiString lengths, angles, solid_angles;
  reader.FileUnits(lengths, angles, solid_angles);
  if (lengths.IsEmpty()) {
    throw InputError(path + ": the STEP file states no length unit");
  }
  static const std::map<std::string, std::string> kNames = {
      {"millimetre", "mm"}, {"millimeter", "mm"}, {"metre", "m"},       {"meter", "m"},
      {"inch", "in"},       {"foot", "ft"},       {"centimetre", "cm"}, {"centimeter", "cm"},
      {"micrometre", "um"}, {"micrometer", "um"}, {"kilometre", "km"},  {"kilometer", "km"},
      {"mile", "mi"}};
  const std::string name = lower(lengths.First().ToCString());
  const auto it = kNames.find(name);
  if (it == kNames.end()) {
    throw InputError(path + ": unknown STEP length unit '" + name + "'");
  }
  return it->second;
}

TopoDS_Shape readStep(const std::string& path, std::string& unit, ReadReport& report) {
  checkStepText(path);
  STEPControl_Reader reader;
  Interface_Static::SetCVal("xstep.cascade.unit", "M");
  if (reader.ReadFile(path.c_str()) != IFSelect_RetDone) {
    throw InputError(path + ": OpenCASCADE could not read the STEP file");
  }
  const Handle(Interface_InterfaceModel) model = reader.Model();
  addFailures(reader.WS()->ModelCheckList(), model, "load", report);
  checkStepEntities(model, report);
  unit = stepUnit(reader, path);
  const int transferred = reader.TransferRoots();
  addFailures(reader.WS()->TransferReader()->TransientProcess()->CheckList(Standard_False), model,
              "transfer", report);
  addUntransferredRoots(reader, transferred, report);
  if (reader.NbShapes() == 0) throw InputError(path + ": no STEP entity gave a shape");
  return reader.OneShape();
}

std::string surfaceTypeName(GeomAbs_SurfaceType t) {
  switch (t) {
    case GeomAbs_Plane:
      return "plane";
    case GeomAbs_Cylinder:
      return "cylinder";
    case GeomAbs_Cone:
      return "cone";
    case GeomAbs_Sphere:
      return "sphere";
    case GeomAbs_Torus:
      return "torus";
    case GeomAbs_BezierSurface:
      return "bezier";
    case GeomAbs_BSplineSurface:
      return "bspline";
    case GeomAbs_SurfaceOfRevolution:
      return "revolution";
    case GeomAbs_SurfaceOfExtrusion:
      return "extrusion";
    case GeomAbs_OffsetSurface:
      return "offset";
    default:
      return "other";
  }
}

// A face is untrimmed when its one wire runs along the natural boundary of a bounded surface
// (every edge an iso-line at a parameter bound) and covers its whole parameter rectangle.
bool isTrimmed(const TopoDS_Face& face) {
  const Handle(Geom_Surface) s = BRep_Tool::Surface(face);
  double u1, u2, v1, v2;
  s->Bounds(u1, u2, v1, v2);
  if (Precision::IsInfinite(u1) || Precision::IsInfinite(u2) || Precision::IsInfinite(v1) ||
      Precision::IsInfinite(v2)) {
    return true;
  }
  int wires = 0;
  for (TopExp_Explorer w(face, TopAbs_WIRE); w.More(); w.Next()) ++wires;
  if (wires != 1) return true;
  double fu1, fu2, fv1, fv2;
  BRepTools::UVBounds(face, fu1, fu2, fv1, fv2);
  const double tu = 1e-7 * std::max(1.0, u2 - u1), tv = 1e-7 * std::max(1.0, v2 - v1);
  if (std::abs(fu1 - u1) > tu || std::abs(fu2 - u2) > tu || std::abs(fv1 - v1) > tv ||
      std::abs(fv2 - v2) > tv) {
    return true;
  }
  for (TopExp_Explorer e(face, TopAbs_EDGE); e.More(); e.Next()) {
    const TopoDS_Edge& edge = TopoDS::Edge(e.Current());
    if (BRep_Tool::Degenerated(edge)) continue;
    double f, l;
    const Handle(Geom2d_Curve) c = BRep_Tool::CurveOnSurface(edge, face, f, l);
    if (c.IsNull()) return true;
    bool on_boundary = false;
    const gp_Pnt2d a = c->Value(f), m = c->Value(0.5 * (f + l)), b = c->Value(l);
    for (double u : {u1, u2}) {
      if (std::abs(a.X() - u) < tu && std::abs(m.X() - u) < tu && std::abs(b.X() - u) < tu) {
        on_boundary = true;
      }
    }
    for (double v : {v1, v2}) {
      if (std::abs(a.Y() - v) < tv && std::abs(m.Y() - v) < tv && std::abs(b.Y() - v) < tv) {
        on_boundary = true;
      }
    }
    if (!on_boundary) return true;
  }
  return false;
}

// Sample points that the local projection puts beyond the tolerance are measured again exactly
// (the distance to the trimmed face, BRepExtrema), up to this many a face: the local projection
// from the points' (u, v) can stop at an extremum that is not the nearest on a skewed B-spline
// (surf128.igs: 1.4 mm locally, 3 um exactly).
constexpr int kExactChecksPerFace = 2048;

// Appends the face's triangulation to `mesh` (wound by the face's orientation) and, with
// `measure`, returns its deviation from the surface: at each triangle's centroid and edge
// midpoints, the distance to the surface (local projection from the interpolated parameters;
// beyond `tolerance`, checked exactly as above). 0 without measuring.
double appendFaceMesh(const TopoDS_Face& face, TriangleMesh& mesh, int& triangles,
                      bool measure = true, double tolerance = 0.0) {
  TopLoc_Location loc;
  const Handle(Poly_Triangulation) tri = BRep_Tool::Triangulation(face, loc);
  triangles = 0;
  if (tri.IsNull()) return 0.0;
  const gp_Trsf X = loc.Transformation();
  const int base = static_cast<int>(mesh.vertices.size());
  for (int i = 1; i <= tri->NbNodes(); ++i) {
    const gp_Pnt p = tri->Node(i).Transformed(X);
    mesh.vertices.emplace_back(p.X(), p.Y(), p.Z());
  }
  const bool reversed = face.Orientation() == TopAbs_REVERSED;
  BRepAdaptor_Surface surface(face, Standard_True);  // with the face's location
  const bool has_uv = tri->HasUVNodes();
  Extrema_GenLocateExtPS locate(surface, 1e-10, 1e-10);
  double worst = 0.0;
  int exact_checks = 0;
  for (int t = 1; t <= tri->NbTriangles(); ++t) {
    int a, b, c;
    tri->Triangle(t).Get(a, b, c);
    if (reversed) std::swap(b, c);
    mesh.triangles.emplace_back(base + a - 1, base + b - 1, base + c - 1);
    ++triangles;
    if (!has_uv || !measure) continue;
    const int idx[3] = {a, b, c};
    const double weights[4][3] = {
        {1.0 / 3, 1.0 / 3, 1.0 / 3}, {0.5, 0.5, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5}};
    for (const auto& w : weights) {
      gp_XYZ p(0, 0, 0);
      gp_XY uv(0, 0);
      for (int k = 0; k < 3; ++k) {
        p += w[k] * tri->Node(idx[k]).Transformed(X).XYZ();
        uv += w[k] * tri->UVNode(idx[k]).XY();
      }
      const gp_Pnt P(p);
      double d = P.Distance(surface.Value(uv.X(), uv.Y()));  // an upper bound
      try {
        locate.Perform(P, uv.X(), uv.Y());
        if (locate.IsDone()) d = std::min(d, std::sqrt(locate.SquareDistance()));
        if (tolerance > 0.0 && d > tolerance && d > worst && exact_checks++ < kExactChecksPerFace) {
          BRepExtrema_DistShapeShape exact(BRepBuilderAPI_MakeVertex(P).Vertex(), face);
          if (exact.IsDone() && exact.NbSolution() > 0) d = std::min(d, exact.Value());
        }
      } catch (const Standard_Failure&) {
      }
      worst = std::max(worst, d);
    }
  }
  return worst;
}

// Refinement of a face's mesh stops before the die's mesh would pass this many triangles.
constexpr std::size_t kMaxRefinedTriangles = 1000000;

// Whether a ray from o along d (unit) crosses the triangle a b c beyond t_min (Moller-Trumbore).
bool rayCrosses(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c,
                double t_min) {
  const Vec3 e1 = b - a, e2 = c - a, h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-300) return false;
  const Vec3 s = o - a;
  const double u = s.dot(h) / det;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0.0 || u + v > 1.0) return false;
  return e2.dot(q) / det > t_min;
}

// The faces of a shell whose normals point into the part (a shell read from IGES need not be
// oriented consistently, nor sewn): from each face's largest triangle, rays along its normal (and
// two tilted 6 degrees) cross the faces' mesh an odd number of times, and rays the other way an
// even number. Where any face has the inside on neither side (or on both), the faces do not
// close a part, have no inside to tell, and are left as they are.
std::vector<int> facesOrientedInward(const TriangleMesh& mesh, const std::vector<DieFace>& faces) {
  if (faces.empty() || mesh.triangles.empty()) return {};
  Eigen::AlignedBox3d box;
  for (const Vec3& v : mesh.vertices) box.extend(v);
  const double eps = 1e-7 * box.diagonal().norm();
  std::vector<int> inward;
  for (const DieFace& f : faces) {
    int best = -1;
    double area = 0.0;
    for (int t = f.first_triangle; t < f.first_triangle + f.triangle_count; ++t) {
      const auto& tri = mesh.triangles[static_cast<std::size_t>(t)];
      const double a = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                           .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]])
                           .norm();
      if (a > area) {
        area = a;
        best = t;
      }
    }
    if (best < 0) continue;
    const auto& tri = mesh.triangles[static_cast<std::size_t>(best)];
    const Vec3 &a = mesh.vertices[tri[0]], &b = mesh.vertices[tri[1]], &c = mesh.vertices[tri[2]];
    const Vec3 n = (b - a).cross(c - a).normalized();
    const Vec3 centre = (a + b + c) / 3.0;
    const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    // Rays tilted 6 degrees either way about the normal, on the side it points to (+1) and the
    // other (-1): how many of each side's three cross an odd number of triangles.
    auto oddRays = [&](double side) {
      int odd = 0;
      for (const Vec3& tilt : {Vec3::Zero().eval(), Vec3(0.1 * t1), Vec3(0.1 * t2)}) {
        const Vec3 d = (side * n + tilt).normalized();
        int crossings = 0;
        for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
          if (static_cast<int>(k) == best) continue;
          const auto& o = mesh.triangles[k];
          crossings += rayCrosses(centre + side * eps * n, d, mesh.vertices[o[0]],
                                  mesh.vertices[o[1]], mesh.vertices[o[2]], 0.0);
        }
        odd += crossings % 2;
      }
      return odd;
    };
    const int ahead = oddRays(1.0), behind = oddRays(-1.0);
    if (ahead >= 2 && behind <= 1) {
      inward.push_back(f.index);
    } else if (!(ahead <= 1 && behind >= 2)) {
      return {};  // a face with no inside on either side (or both): the shell is open
    }
  }
  return inward;
}

double metresPerUnit(const std::string& unit) {
  static const std::map<std::string, double> kMetres = {
      {"m", 1.0},     {"mm", 1e-3},     {"cm", 1e-2},     {"km", 1e3},  {"in", 0.0254},
      {"ft", 0.3048}, {"mi", 1609.344}, {"mil", 2.54e-5}, {"um", 1e-6}, {"uin", 2.54e-8}};
  return kMetres.at(unit);
}

DieModel importStl(const std::string& path, const CadImportOptions& options) {
  DieModel die;
  die.file = path;
  die.format = "stl";
  const LengthUnit unit =
      options.unit_override.value_or(options.unit_if_unstated.value_or(LengthUnit::kMillimetre));
  die.file_unit = toString(unit);
  die.unit = die.file_unit;
  die.scale = options.scale;
  die.mesh = readStl(path);
  die.mesh.weld();
  const double s = metresPer(unit) * options.scale;
  for (Vec3& v : die.mesh.vertices) v *= s;
  if (die.mesh.triangles.empty()) throw InputError(path + ": the STL file has no triangles");
  DieFace f;
  f.surface_type = "mesh";
  f.triangle_count = static_cast<int>(die.mesh.triangles.size());
  for (const auto& t : die.mesh.triangles) {
    const Vec3& a = die.mesh.vertices[static_cast<std::size_t>(t[0])];
    const Vec3& b = die.mesh.vertices[static_cast<std::size_t>(t[1])];
    const Vec3& c = die.mesh.vertices[static_cast<std::size_t>(t[2])];
    f.area_m2 += 0.5 * (b - a).cross(c - a).norm();
  }
  die.area_m2 = f.area_m2;
  die.faces.push_back(f);
  for (const Vec3& v : die.mesh.vertices) die.bounds.extend(v);
  return die;
}

// A shape's faces meet within their vertex and edge tolerances. Wider than this, healing bridged
// a gap, and the faces are not quite where the file's surfaces put them: a warning, since real
// files do it (OpenCASCADE's hammer.iges reaches 1.005 mm, its healing's cap of 1 file unit).
constexpr double kNoteShapeToleranceM = 1e-4;

// The shape against the file: as many faces as the file holds, a valid B-rep, faces that meet.
void checkShape(const TopoDS_Shape& shape, const std::vector<TopoDS_Face>& faces,
                ReadReport& report) {
  if (static_cast<int>(faces.size()) < report.faces_in_file) {
    report.lost.push_back("shape: the file holds " + std::to_string(report.faces_in_file) +
                          " faces, " + std::to_string(faces.size()) + " came through");
  }
  BRepCheck_Analyzer analyzer(shape, Standard_True);
  bool named = false;
  int wide = 0, widest_face = -1;
  double widest = 0.0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const TopoDS_Face& face = faces[i];
    if (!analyzer.IsValid(face)) {
      report.lost.push_back("shape: face " + std::to_string(i) + " is not a valid B-rep face");
      named = true;
    }
    double tol = BRep_Tool::Tolerance(face);
    for (TopExp_Explorer e(face, TopAbs_EDGE); e.More(); e.Next()) {
      tol = std::max(tol, BRep_Tool::Tolerance(TopoDS::Edge(e.Current())));
    }
    for (TopExp_Explorer v(face, TopAbs_VERTEX); v.More(); v.Next()) {
      tol = std::max(tol, BRep_Tool::Tolerance(TopoDS::Vertex(v.Current())));
    }
    if (!(tol <= kNoteShapeToleranceM)) {
      ++wide;
      if (!(tol <= widest)) {
        widest = tol;
        widest_face = static_cast<int>(i);
      }
    }
  }
  if (wide > 0) {
    std::ostringstream line;
    line << wide << " of " << faces.size() << " faces meet their neighbours only within more than "
         << kNoteShapeToleranceM * 1e3 << " mm (face " << widest_face << ": " << widest * 1e3
         << " mm): healing bridged gaps between them";
    report.notes.push_back(line.str());
  }
  if (!named && !analyzer.IsValid()) {
    report.lost.push_back("shape: not a valid B-rep (an edge, wire or shell fails the check)");
  }
}

// What importOcct builds, phase by phase: the die, its shape and faces, and what the file lost.
struct OcctImport {
  DieModel die;
  TopoDS_Shape shape;
  ReadReport report;
  std::shared_ptr<CadShape> cad;
};

// The file's shape by its format's reader; OpenCASCADE's own failures as input errors.
void readShape(OcctImport& s, const std::string& path, const std::string& ext) {
  DieModel& die = s.die;
  try {
    if (ext == "igs" || ext == "iges") {
      die.format = "iges";
      s.shape = readIges(path, die.file_unit, s.report);
    } else {
      die.format = "step";
      s.shape = readStep(path, die.file_unit, s.report);
    }
  } catch (const Standard_Failure& e) {
    throw InputError(path +
                     ": OpenCASCADE failed to read the file: " + std::string(e.GetMessageString()));
  }
}

// The unit the coordinates are read in (die.unit over the file's) and die.scale: one scaling
// of the shape, before anything is measured or meshed.
void scaleShape(OcctImport& s, const std::string& path, const CadImportOptions& options) {
  DieModel& die = s.die;
  die.unit = options.unit_override ? toString(*options.unit_override) : die.file_unit;
  die.scale = options.scale;
  const double factor = options.scale * metresPerUnit(die.unit) / metresPerUnit(die.file_unit);
  if (die.unit != die.file_unit) {
    std::ostringstream note;
    note << "the file states its unit as " << die.file_unit << "; its coordinates are read in "
         << die.unit << " as asked (die.unit, props import --unit): the part "
         << (factor > options.scale ? "grows" : "shrinks") << " by a factor of "
         << factor / options.scale;
    s.report.notes.push_back(note.str());
  }
  if (factor != 1.0) {
    try {
      gp_Trsf scaling;
      scaling.SetScale(gp_Pnt(0, 0, 0), factor);
      s.shape = BRepBuilderAPI_Transform(s.shape, scaling, Standard_True).Shape();
    } catch (const Standard_Failure& e) {
      throw InputError(path + ": scaling the part failed: " + std::string(e.GetMessageString()));
    }
  }
}

// The shape's faces, in its order, checked against the file (checkShape).
void takeFaces(OcctImport& s, const std::string& path) {
  s.cad = std::make_shared<CadShape>();
  CadShape& cad = *s.cad;
  cad.shape = s.shape;
  for (TopExp_Explorer ex(s.shape, TopAbs_FACE); ex.More(); ex.Next()) {
    cad.faces.push_back(TopoDS::Face(ex.Current()));
  }
  if (cad.faces.empty()) throw InputError(path + ": the file has no faces (surfaces) to polish");
  try {
    checkShape(s.shape, cad.faces, s.report);
  } catch (const Standard_Failure& e) {
    s.report.lost.push_back("shape: the B-rep check failed: " + std::string(e.GetMessageString()));
  }
}

// A damaged file is refused (listing its first problems) unless the import is lenient.
void refuseDamaged(const std::string& path, const ReadReport& report,
                   const CadImportOptions& options) {
  if (!report.lost.empty() && !options.lenient) {
    std::string text = path + ": the file is damaged: " + std::to_string(report.lost.size()) +
                       (report.lost.size() == 1 ? " problem" : " problems");
    const std::size_t shown = std::min<std::size_t>(report.lost.size(), 5);
    text += shown < report.lost.size() ? " (the first " + std::to_string(shown) + "): " : ": ";
    for (std::size_t i = 0; i < shown; ++i) text += (i ? " | " : "") + report.lost[i];
    throw InputError(text +
                     ". A lenient import (props import --lenient, the scenario's die.lenient: "
                     "true) accepts it and lists what was lost");
  }
}

// The whole shape meshed once at the asked tolerances (the faces keep the triangulation).
void meshShape(const TopoDS_Shape& shape, const std::string& path,
               const CadImportOptions& options) {
  try {
    BRepMesh_IncrementalMesh mesher(shape, options.chordal_tol_m, Standard_False,
                                    options.angular_tol_rad, Standard_False);
    (void)mesher;
  } catch (const Standard_Failure& e) {
    throw InputError(path + ": meshing failed: " + std::string(e.GetMessageString()));
  }
}

// The faces (by index) of a closed shell that are oriented into the part, from a provisional
// mesh of them all.
std::vector<int> inwardFaces(const std::vector<TopoDS_Face>& cad_faces) {
  TriangleMesh provisional;
  std::vector<DieFace> ranges;
  for (std::size_t i = 0; i < cad_faces.size(); ++i) {
    DieFace f;
    f.index = static_cast<int>(i);
    f.first_triangle = static_cast<int>(provisional.triangles.size());
    appendFaceMesh(cad_faces[i], provisional, f.triangle_count, false);
    ranges.push_back(f);
  }
  return facesOrientedInward(provisional, ranges);
}

// The faces again, in their order, as one compound, those turned reversed (the shells
// and solids of the file are not kept: the rest of the system works with faces).
void turnFaces(OcctImport& s, const std::vector<int>& inward) {
  const std::shared_ptr<CadShape>& cad = s.cad;
  std::vector<bool> turn(cad->faces.size(), false);
  std::string list;
  for (int f : inward) {
    turn[static_cast<std::size_t>(f)] = true;
    list += (list.empty() ? "" : ", ") + std::to_string(f);
  }
  TopoDS_Compound faces;
  BRep_Builder builder;
  builder.MakeCompound(faces);
  for (std::size_t i = 0; i < cad->faces.size(); ++i) {
    builder.Add(faces,
                turn[i] ? TopoDS_Shape(cad->faces[i].Reversed()) : TopoDS_Shape(cad->faces[i]));
  }
  s.shape = faces;
  cad->shape = s.shape;
  cad->faces.clear();
  for (TopExp_Explorer ex(s.shape, TopAbs_FACE); ex.More(); ex.Next())
    cad->faces.push_back(TopoDS::Face(ex.Current()));
  s.report.notes.push_back(std::to_string(inward.size()) + " of " +
                           std::to_string(cad->faces.size()) +
                           " faces were oriented into the part (their normals pointing inside "
                           "the closed shell); they were turned outward: faces " +
                           list);
}

// A face as the die lists it, before its mesh: its surface's kind and degrees, its trim, its
// area.
DieFace describeFace(const TopoDS_Face& face, std::size_t i) {
  DieFace f;
  f.index = static_cast<int>(i);
  BRepAdaptor_Surface surface(face, Standard_False);
  f.surface_type = surfaceTypeName(surface.GetType());
  if (surface.GetType() == GeomAbs_BSplineSurface || surface.GetType() == GeomAbs_BezierSurface) {
    f.u_degree = surface.UDegree();
    f.v_degree = surface.VDegree();
  }
  f.trimmed = isTrimmed(face);
  GProp_GProps props;
  BRepGProp::SurfaceProperties(face, props);
  f.area_m2 = props.Mass();
  return f;
}

// The largest tolerance of a face's edges.
double edgeTolerance(const TopoDS_Face& face) {
  double edge_tol = 0.0;
  for (TopExp_Explorer e(face, TopAbs_EDGE); e.More(); e.Next()) {
    edge_tol = std::max(edge_tol, BRep_Tool::Tolerance(TopoDS::Edge(e.Current())));
  }
  return edge_tol;
}

// The warning for face i, whose mesh stays beyond the chordal tolerance: how far, how often it
// was meshed again, and what held it (its edges, the die's size limit of `triangles`).
std::string meshDeviationWarning(std::size_t i, const DieFace& f, double edge_tol,
                                 std::size_t triangles, const CadImportOptions& options) {
  std::ostringstream w;
  w << std::setprecision(3) << "face " << i << ": its mesh stays " << f.mesh_max_dev_m * 1e3
    << " mm from its surface, beyond the " << options.chordal_tol_m * 1e3 << " mm asked ("
    << (f.mesh_refinements == 0 ? std::string("not meshed again")
        : f.mesh_refinements == 1
            ? std::string("meshed again once, finer")
            : "meshed again " + std::to_string(f.mesh_refinements) + " times, finer")
    << (edge_tol >= f.mesh_max_dev_m ? "; its edges lie up to " : "; its edges within ")
    << edge_tol * 1e3 << (edge_tol >= f.mesh_max_dev_m ? " mm off it" : " mm of it")
    << (triangles + 4u * static_cast<std::size_t>(f.triangle_count) > kMaxRefinedTriangles
            ? "; the die's mesh is at its size limit"
            : "")
    << ")";
  return w.str();
}

// Face i's mesh appended to the die's, meshed again finer where it strays from its surface
// (with a warning where it still does): the face as the die lists it.
DieFace meshFace(DieModel& die, const TopoDS_Face& face, std::size_t i, const std::string& path,
                 const CadImportOptions& options) {
  DieFace f = describeFace(face, i);
  f.first_triangle = static_cast<int>(die.mesh.triangles.size());
  const std::size_t vertices_before = die.mesh.vertices.size();
  f.mesh_max_dev_m = appendFaceMesh(face, die.mesh, f.triangle_count, true, options.chordal_tol_m);
  // A face whose mesh strays beyond the chordal tolerance (BRepMesh's deflection is a target
  // it does not always meet on B-splines) is meshed again alone, finer, up to four times, as
  // long as the die stays within kMaxRefinedTriangles.
  // The edges bound the mesh: a face whose edges lie off its surface by more than the tolerance
  // (a file healed with a coarse precision) cannot be meshed closer than they are.
  const double edge_tol = edgeTolerance(face);
  double deflection = options.chordal_tol_m;
  for (int round = 0;
       round < 4 && f.mesh_max_dev_m > options.chordal_tol_m && f.mesh_max_dev_m > edge_tol;
       ++round) {
    const double shrink = std::clamp(0.8 * options.chordal_tol_m / f.mesh_max_dev_m, 0.125, 0.5);
    const std::size_t expected =
        die.mesh.triangles.size() + static_cast<std::size_t>(f.triangle_count / (shrink * shrink));
    if (expected > kMaxRefinedTriangles) break;
    deflection *= shrink;
    BRepTools::Clean(face);
    try {
      BRepMesh_IncrementalMesh again(face, deflection, Standard_False, options.angular_tol_rad,
                                     Standard_False);
      (void)again;
    } catch (const Standard_Failure& e) {
      throw InputError(path + ": meshing face " + std::to_string(i) +
                       " again failed: " + std::string(e.GetMessageString()));
    }
    die.mesh.vertices.resize(vertices_before);
    die.mesh.triangles.resize(static_cast<std::size_t>(f.first_triangle));
    const double before = f.mesh_max_dev_m;
    f.mesh_max_dev_m =
        appendFaceMesh(face, die.mesh, f.triangle_count, true, options.chordal_tol_m);
    ++f.mesh_refinements;
    if (f.mesh_max_dev_m >= before) break;  // finer does not help: the surface or the edges
  }
  if (f.mesh_max_dev_m > options.chordal_tol_m) {
    die.import_warnings.push_back(
        meshDeviationWarning(i, f, edge_tol, die.mesh.triangles.size(), options));
  }
  return f;
}

// The shape's box, from its exact geometry (not its mesh, nor its tolerances).
Eigen::AlignedBox3d shapeBounds(const TopoDS_Shape& shape) {
  Bnd_Box box;
  BRepBndLib::AddOptimal(shape, box, Standard_False, Standard_False);
  double x1, y1, z1, x2, y2, z2;
  box.Get(x1, y1, z1, x2, y2, z2);
  return Eigen::AlignedBox3d(Vec3(x1, y1, z1), Vec3(x2, y2, z2));
}

// Everything OpenCASCADE does with the file: read, transfer, heal, check, mesh, measure. Run in
// a child process by importDie.
DieModel importOcct(const std::string& path, const std::string& ext,
                    const CadImportOptions& options) {
  silenceOcct();
  OcctImport s;
  DieModel& die = s.die;
  die.file = path;
  readShape(s, path, ext);
  scaleShape(s, path, options);
  takeFaces(s, path);
  refuseDamaged(path, s.report, options);

  die.chordal_tol_m = options.chordal_tol_m;
  die.angular_tol_rad = options.angular_tol_rad;
  meshShape(s.shape, path, options);

  // Faces of a closed shell oriented into the part are turned outward (their tool paths would
  // be planned inside it), in place: the faces keep their order and their triangulation.
  const std::vector<int> inward = inwardFaces(s.cad->faces);
  if (!inward.empty()) turnFaces(s, inward);
  die.import_warnings = s.report.lost;
  die.import_warnings.insert(die.import_warnings.end(), s.report.notes.begin(),
                             s.report.notes.end());

  for (std::size_t i = 0; i < s.cad->faces.size(); ++i) {
    const DieFace f = meshFace(die, s.cad->faces[i], i, path, options);
    if (f.triangle_count == 0) {
      throw InputError(path + ": face " + std::to_string(i) + " (" + f.surface_type +
                       ") could not be meshed");
    }
    if (!std::isfinite(f.area_m2)) {
      throw InputError(path + ": face " + std::to_string(i) + " (" + f.surface_type +
                       ") has no finite area");
    }
    die.area_m2 += f.area_m2;
    die.mesh_max_dev_m = std::max(die.mesh_max_dev_m, f.mesh_max_dev_m);
    die.faces.push_back(f);
  }
  for (const Vec3& v : die.mesh.vertices) {
    if (!v.allFinite()) throw InputError(path + ": the mesh of its faces has a non-finite vertex");
  }
  die.bounds = shapeBounds(s.shape);
  die.shape = s.cad;
  return std::move(die);
}

// The DieModel as bytes, from the child process to this one: its numbers verbatim, then the
// shape in OpenCASCADE's binary B-rep format with the triangulation.
class Bytes {
 public:
  void put(const void* p, std::size_t n) { s_.append(static_cast<const char*>(p), n); }
  template <class T>  // numbers and fixed-size Eigen vectors
  void put(const T& v) {
    put(&v, sizeof v);
  }
  void putString(const std::string& t) {
    put(static_cast<std::uint64_t>(t.size()));
    put(t.data(), t.size());
  }
  std::string& str() { return s_; }

 private:
  std::string s_;
};

class ByteReader {
 public:
  explicit ByteReader(const std::string& s) : s_(s) {}
  void get(void* p, std::size_t n) {
    PROPS_DEMAND(n <= s_.size() - at_);
    std::memcpy(p, s_.data() + at_, n);
    at_ += n;
  }
  template <class T>
  T get() {
    T v;
    get(&v, sizeof v);
    return v;
  }
  std::string getString() {
    const auto n = get<std::uint64_t>();
    PROPS_DEMAND(n <= s_.size() - at_);
    std::string t = s_.substr(at_, n);
    at_ += n;
    return t;
  }
  std::string rest() const { return s_.substr(at_); }

 private:
  const std::string& s_;
  std::size_t at_ = 0;
};

std::string encodeDie(const DieModel& die) {
  Bytes b;
  b.putString(die.format);
  b.putString(die.file_unit);
  b.putString(die.unit);
  b.put(die.scale);
  b.put(die.chordal_tol_m);
  b.put(die.angular_tol_rad);
  b.put(die.area_m2);
  b.put(die.mesh_max_dev_m);
  b.put(die.bounds.min());
  b.put(die.bounds.max());
  b.put(static_cast<std::uint64_t>(die.import_warnings.size()));
  for (const std::string& w : die.import_warnings) b.putString(w);
  b.put(static_cast<std::uint64_t>(die.faces.size()));
  for (const DieFace& f : die.faces) {
    b.put(f.index);
    b.putString(f.surface_type);
    b.put(f.u_degree);
    b.put(f.v_degree);
    b.put(f.trimmed);
    b.put(f.area_m2);
    b.put(f.first_triangle);
    b.put(f.triangle_count);
    b.put(f.mesh_max_dev_m);
    b.put(f.mesh_refinements);
  }
  b.put(static_cast<std::uint64_t>(die.mesh.vertices.size()));
  for (const Vec3& v : die.mesh.vertices) b.put(v);
  b.put(static_cast<std::uint64_t>(die.mesh.triangles.size()));
  for (const auto& t : die.mesh.triangles) b.put(t);
  std::ostringstream brep(std::ios::binary);
  BinTools::Write(die.shape->shape, brep, Standard_True, Standard_False,
                  BinTools_FormatVersion_CURRENT);
  b.str() += brep.str();
  return std::move(b.str());
}

DieModel decodeDie(const std::string& path, const std::string& bytes) {
  ByteReader r(bytes);
  DieModel die;
  die.file = path;
  die.format = r.getString();
  die.file_unit = r.getString();
  die.unit = r.getString();
  die.scale = r.get<double>();
  die.chordal_tol_m = r.get<double>();
  die.angular_tol_rad = r.get<double>();
  die.area_m2 = r.get<double>();
  die.mesh_max_dev_m = r.get<double>();
  const Vec3 lo = r.get<Vec3>(), hi = r.get<Vec3>();
  die.bounds = Eigen::AlignedBox3d(lo, hi);
  die.import_warnings.resize(r.get<std::uint64_t>());
  for (std::string& w : die.import_warnings) w = r.getString();
  die.faces.resize(r.get<std::uint64_t>());
  for (DieFace& f : die.faces) {
    f.index = r.get<int>();
    f.surface_type = r.getString();
    f.u_degree = r.get<int>();
    f.v_degree = r.get<int>();
    f.trimmed = r.get<bool>();
    f.area_m2 = r.get<double>();
    f.first_triangle = r.get<int>();
    f.triangle_count = r.get<int>();
    f.mesh_max_dev_m = r.get<double>();
    f.mesh_refinements = r.get<int>();
  }
  die.mesh.vertices.resize(r.get<std::uint64_t>());
  for (Vec3& v : die.mesh.vertices) v = r.get<Vec3>();
  die.mesh.triangles.resize(r.get<std::uint64_t>());
  for (auto& t : die.mesh.triangles) t = r.get<Eigen::Vector3i>();
  auto cad = std::make_shared<CadShape>();
  std::istringstream brep(r.rest(), std::ios::binary);
  BinTools::Read(cad->shape, brep);
  for (TopExp_Explorer ex(cad->shape, TopAbs_FACE); ex.More(); ex.Next()) {
    cad->faces.push_back(TopoDS::Face(ex.Current()));
  }
  PROPS_DEMAND(cad->faces.size() == die.faces.size());
  die.shape = cad;
  return die;
}

}  // namespace

DieModel importDie(const std::string& path, const CadImportOptions& options) {
  if (!(options.chordal_tol_m > 0) || !(options.angular_tol_rad > 0)) {
    throw InputError("the mesh tolerances must be positive");
  }
  checkInputFile(path, "CAD file");
  if (!(options.scale > 0.0) || !std::isfinite(options.scale)) {
    throw InputError(path + ": the scale must be a positive number");
  }
  const std::string ext = extensionOf(path);
  if (ext == "stl") return importStl(path, options);
  if (ext != "igs" && ext != "iges" && ext != "stp" && ext != "step") {
    throw InputError(path + ": unknown CAD format '." + ext +
                     "' (expected .iges/.igs, .step/.stp or .stl)");
  }
  if (!(options.time_limit_s > 0) || !(options.memory_limit_mib > 0)) {
    throw InputError(path + ": the import's time and memory limits must be positive");
  }
  const IsolatedResult result =
      runIsolated([&] { return encodeDie(importOcct(path, ext, options)); },
                  IsolationLimits{options.time_limit_s, options.memory_limit_mib});
  std::ostringstream limit;
  switch (result.outcome) {
    case IsolatedOutcome::kOk:
      break;
    case IsolatedOutcome::kFailed:
      throw InputError(result.payload);
    case IsolatedOutcome::kCrashed:
      throw InputError(path + ": the CAD reader (OpenCASCADE) crashed on this file with " +
                       (result.signal ? describeSignal(result.signal) : result.payload) +
                       ": the file is damaged or uses what the reader cannot handle");
    case IsolatedOutcome::kTimedOut:
      limit << options.time_limit_s;
      throw InputError(path + ": reading, healing and meshing the file took longer than its " +
                       limit.str() + " s limit: the file is damaged or too large");
    case IsolatedOutcome::kOutOfMemory:
      limit << options.memory_limit_mib;
      throw InputError(path + ": reading, healing and meshing the file needed more than its " +
                       limit.str() + " MiB memory limit: the file is damaged or too large");
  }
  silenceOcct();
  try {
    return decodeDie(path, result.payload);
  } catch (const Standard_Failure& e) {
    throw std::runtime_error(path +
                             ": the imported shape did not come back from the child "
                             "process: " +
                             std::string(e.GetMessageString()));
  }
}

}  // namespace props
