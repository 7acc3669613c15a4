// ABB RAPID: a main module NAME.mod with the tool (tooldata), the work object (wobjdata, the
// die's frame) and PROC main(), which holds the moves or calls the parts NAME_1, NAME_2, ...
// (one module each). Cartesian targets are robtargets in the work object: millimetres, the
// quaternion [q1, q2, q3, q4] = [w, x, y, z], confdata [cf1, cf4, cf6, cfx] (the quadrants of
// axes 1, 4 and 6, floor(q / 90 deg), and cfx = 4 back + 2 down + 1 flip of our branch). Joint
// targets are jointtargets in degrees, moved to by MoveAbsJ in the move's time (\T). Polish
// moves are MoveL at the move's speed (\V, mm/s) through a zonedata of the program's blending.
#include <cmath>
#include <regex>

#include "twin/core/error.h"
#include "twin/export/export_support.h"

namespace props::exporting {

const LanguageSpec& rapidLanguage();

namespace {

std::string pos(const Vec3& p) {
  return "[" + mm(p.x()) + "," + mm(p.y()) + "," + mm(p.z()) + "]";
}
std::string quat(const Mat3& R) {
  const Quat q = canonicalQuaternion(R);
  return "[" + fixed(q.w(), 12) + "," + fixed(q.x(), 12) + "," + fixed(q.y(), 12) + "," +
         fixed(q.z(), 12) + "]";
}
std::string pose(const Iso3& X) {
  return "[" + pos(X.translation()) + "," + quat(X.linear()) + "]";
}

const char* kExt = "[9E9,9E9,9E9,9E9,9E9,9E9]";

void writeSteps(const RobotProgram& program, std::size_t begin, std::size_t end, std::string& decl,
                std::string& body, const std::string& tool, const std::string& wobj) {
  for (std::size_t s = begin; s < end; ++s) {
    const ProgramStep& step = program.steps[s];
    switch (step.type) {
      case ProgramStep::Type::kComment:
        body += "    ! " + safeComment(step.comment) + "\n";
        break;
      case ProgramStep::Type::kToolOn:
      case ProgramStep::Type::kToolOff:
        body += "    SetDO doTool" + std::to_string(program.tool_output) + ", " +
                (step.type == ProgramStep::Type::kToolOn ? "1" : "0") + ";\n";
        break;
      case ProgramStep::Type::kMove: {
        const ProgramMove& m = program.moves[static_cast<std::size_t>(step.move)];
        const std::string id = (m.joint ? "j" : "p") + std::to_string(step.move);
        if (m.joint) {
          std::string a;
          for (int j = 0; j < m.q.size(); ++j) a += (j ? "," : "") + deg(m.q[j]);
          decl += "  CONST jointtarget " + id + " := [[" + a + "]," + kExt + "];\n";
          body += "    MoveAbsJ " + id + ", v1000\\T:=" + fixed(std::max(m.time_s, 0.01), 4) +
                  ", fine, " + tool + "\\WObj:=" + wobj + ";\n";
        } else {
          const std::vector<int> f = configFlags(&rapidLanguage(), m.q, m.config);
          decl += "  CONST robtarget " + id + " := [" + pos(m.X_UC.translation()) + "," +
                  quat(m.X_UC.linear()) + ",[" + std::to_string(f[0]) + "," + std::to_string(f[1]) +
                  "," + std::to_string(f[2]) + "," + std::to_string(f[3]) + "]," + kExt + "];\n";
          body += "    MoveL " + id + ", v1000\\V:=" + fixed(m.speed_m_per_s * 1000.0, 3) + ", " +
                  (m.zone_m > 0.0 ? "zPolish" : "fine") + ", " + tool + "\\WObj:=" + wobj + ";\n";
        }
        break;
      }
    }
  }
}

}  // namespace

ExportedProgram writeRapid(const RobotProgram& program, const ExportSettings& settings) {
  const LanguageLimits& limits = rapidLanguage().limits;
  ExportedProgram out;
  out.program_name = safeIdentifier(program.name, limits.max_name_chars - 6, false, "Props");
  const std::string tool = "tPolish", wobj = "wDie";
  const auto parts = splitSteps(program, limits, settings, {2, 420, 2, 420, 20, 4096});
  std::string head;
  for (const std::string& l : headerLines(program)) head += "  ! " + l + "\n";
  std::string main = "MODULE " + out.program_name + "\n" + head;
  const Vec3 com = program.tool_com_F;
  main += "  PERS tooldata " + tool + " := [TRUE," + pose(program.X_FC) + ",[" +
          fixed(program.tool_mass_kg, 3) + "," + pos(com) + ",[1,0,0,0],0,0,0]];\n";
  main += "  PERS wobjdata " + wobj + " := [FALSE,TRUE,\"\"," + pose(program.X_BU) +
          ",[[0,0,0],[1,0,0,0]]];\n";
  const double zone = blendZoneMm(program);
  main += "  CONST zonedata zPolish := [FALSE," + fixed(zone, 3) + "," + fixed(1.5 * zone, 3) +
          "," + fixed(1.5 * zone, 3) + ",0.15," + fixed(1.5 * zone, 3) + ",0.15];\n";
  if (parts.size() == 1) {
    std::string decl, body;
    writeSteps(program, 0, program.steps.size(), decl, body, tool, wobj);
    main +=
        decl + "  PROC main()\n    ConfJ\\On;\n    ConfL\\On;\n" + body + "  ENDPROC\nENDMODULE\n";
  } else {
    std::string calls;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const std::string part = out.program_name + "_" + std::to_string(p + 1);
      calls += "    " + part + ";\n";
      std::string decl, body;
      writeSteps(program, parts[p].first, parts[p].second, decl, body, tool, wobj);
      out.files.push_back({part + ".mod", "MODULE " + part + "\n" + head + decl + "  PROC " + part +
                                              "()\n" + body + "  ENDPROC\nENDMODULE\n"});
    }
    main += "  PROC main()\n    ConfJ\\On;\n    ConfL\\On;\n" + calls + "  ENDPROC\nENDMODULE\n";
    out.parts = parts.size();
  }
  out.files.insert(out.files.begin(), {out.program_name + ".mod", main});
  return out;
}

namespace {

// The numbers of a RAPID aggregate "[[1,2,3],[4,5,6,7],...]" in order (9E9 included).
bool aggregateNumbers(const std::string& s, std::vector<double>& v) {
  std::string flat;
  for (char c : s) flat += (c == '[' || c == ']') ? ',' : c;
  std::vector<double> all;
  v.clear();
  std::size_t i = 0;
  while (i < flat.size()) {
    const std::size_t j = flat.find(',', i);
    const std::string tok =
        trim(flat.substr(i, j == std::string::npos ? std::string::npos : j - i));
    i = j == std::string::npos ? flat.size() : j + 1;
    if (tok.empty()) continue;
    if (tok == "TRUE" || tok == "FALSE" || tok.front() == '"') continue;
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0') return false;
    v.push_back(x);
  }
  return true;
}

Iso3 poseOf(const std::vector<double>& v, std::size_t at) {
  Iso3 X = Iso3::Identity();
  X.translation() = Vec3(v[at], v[at + 1], v[at + 2]) / 1000.0;
  X.linear() = Quat(v[at + 3], v[at + 4], v[at + 5], v[at + 6]).normalized().toRotationMatrix();
  return X;
}

// What the RAPID reader gathers across the modules (the targets a move copies may be declared in
// another module) and where it stands: the module being read and the PROC it is in.
struct RapidReader {
  ReadProgram& read;
  ReadUnit& unit;
  bool lenient;
  std::map<std::string, std::size_t> targets{};  // name -> index into unit.moves (as a template)
  std::vector<ReadMove> declared{};
  std::string file{}, proc{};
};

// A declaration (m: decl_re's match): a robtarget or jointtarget a move copies, the tooldata or
// the wobjdata.
void readDeclaration(RapidReader& r, int ln, const std::string& line, const std::smatch& m) {
  const std::string type = m[2].str();
  std::vector<double> v;
  if (!aggregateNumbers(m[4].str(), v)) {
    badLine(r.read, r.lenient, r.file, ln, line, "expected numbers in the " + type);
    return;
  }
  const std::string ltype = upper(type);
  if (ltype == "ROBTARGET" && v.size() >= 11) {
    ReadMove rm;
    rm.X_RC = poseOf(v, 0);
    rm.flags = {wholeNumber(v[7], 1 << 20), wholeNumber(v[8], 1 << 20), wholeNumber(v[9], 1 << 20),
                wholeNumber(v[10], 1 << 20)};
    rm.has_flags = true;
    r.targets[m[3].str()] = r.declared.size();
    r.declared.push_back(rm);
  } else if (ltype == "JOINTTARGET" && v.size() >= 6) {
    ReadMove rm;
    rm.joint_target = true;
    rm.q.resize(6);
    for (int j = 0; j < 6; ++j) rm.q[j] = v[j] * kDeg;
    r.targets[m[3].str()] = r.declared.size();
    r.declared.push_back(rm);
  } else if (ltype == "TOOLDATA" && v.size() >= 8) {
    r.read.X_FC = poseOf(v, 0);
    r.read.tool_mass_kg = v[7];
  } else if (ltype == "WOBJDATA" && v.size() >= 14) {
    r.read.X_BU = poseOf(v, 0) * poseOf(v, 7);
  } else {
    badLine(r.read, r.lenient, r.file, ln, line, "too few values in the " + type);
  }
}

// A MoveL, MoveJ or MoveAbsJ (m: move_re's match): a copy of its declared target.
void readMove(RapidReader& r, int ln, const std::string& line, const std::smatch& m) {
  const auto it = r.targets.find(m[2].str());
  if (it == r.targets.end()) {
    badLine(r.read, r.lenient, r.file, ln, line, "a move to an undeclared target");
    return;
  }
  ReadMove rm = r.declared[it->second];
  rm.linear = upper(m[1].str()) == "MOVEL";
  rm.in_wobj = m[3].str().find("WObj") != std::string::npos;
  rm.file = r.file;
  rm.line = ln;
  r.unit.proc(r.proc).push_back({static_cast<int>(r.unit.moves.size()), ""});
  r.unit.moves.push_back(rm);
}

// One line of a module: a comment, a declaration, a PROC's head, a move, a SetDO or a call.
void readRapidLine(RapidReader& r, int ln, const std::string& line) {
  static const std::regex decl_re(
      R"(^\s*(?:LOCAL\s+)?(CONST|PERS|VAR)\s+(robtarget|jointtarget|tooldata|wobjdata)\s+(\w+)\s*:=\s*(\[.*\])\s*;)",
      std::regex::icase);
  static const std::regex move_re(R"(^\s*(MoveL|MoveJ|MoveAbsJ)\s+(\w+)\s*,(.*);)",
                                  std::regex::icase);
  static const std::regex proc_re(R"(^\s*(?:LOCAL\s+)?PROC\s+(\w+)\s*\(.*)", std::regex::icase);
  static const std::regex call_re(R"(^\s*(\w+)\s*;\s*(!.*)?$)");
  static const std::regex setdo_re(R"(^\s*SetDO\s+\w+\s*,\s*([01])\s*;)", std::regex::icase);
  const std::string t = trim(line);
  std::smatch m;
  if (t.empty()) return;
  const std::string u = upper(t.substr(0, 12));
  const bool decl = startsWith(u, "CONST") || startsWith(u, "PERS") || startsWith(u, "VAR") ||
                    startsWith(u, "LOCAL");
  if (t[0] == '!') {
    ++r.read.comments;
  } else if (decl && std::regex_search(line, m, decl_re)) {
    readDeclaration(r, ln, line, m);
  } else if ((startsWith(u, "PROC") || startsWith(u, "LOCAL")) &&
             std::regex_search(line, m, proc_re)) {
    r.proc = m[1].str();
    r.unit.proc(r.proc);
  } else if (startsWith(u, "MOVE") && std::regex_search(line, m, move_re)) {
    readMove(r, ln, line, m);
  } else if (startsWith(u, "SETDO") && std::regex_search(line, m, setdo_re)) {
    (m[1].str() == "1" ? r.read.tool_on : r.read.tool_off)++;
  } else if (std::regex_search(line, m, call_re) && !r.proc.empty() &&
             upper(m[1].str()) != "ENDPROC" && upper(m[1].str()) != "ENDMODULE") {
    r.unit.proc(r.proc).push_back({-1, m[1].str()});
  } else {
    const std::string ut = upper(t);
    if (!(startsWith(ut, "MODULE") || startsWith(ut, "ENDMODULE") || startsWith(ut, "ENDPROC") ||
          startsWith(ut, "CONFJ") || startsWith(ut, "CONFL") || startsWith(ut, "CONST ZONEDATA"))) {
      skipLine(r.read, r.file, ln, line);
    }
  }
}

}  // namespace

ReadProgram readRapid(const std::vector<ExportFile>& files, bool lenient) {
  ReadProgram read;
  ReadUnit unit;
  RapidReader r{read, unit, lenient};
  for (const ExportFile& f : files) {
    const auto lines = splitLines(f.text);
    r.file = f.name;
    r.proc.clear();
    for (std::size_t i = 0; i < lines.size(); ++i) {
      readRapidLine(r, static_cast<int>(i + 1), lines[i]);
    }
  }
  const bool has_main = std::any_of(unit.procs.begin(), unit.procs.end(),
                                    [](const auto& p) { return upper(p.first) == "MAIN"; });
  if (has_main) {
    for (auto& p : unit.procs) {
      if (upper(p.first) == "MAIN") read.name = p.first;
    }
  } else if (!unit.procs.empty()) {
    read.name = unit.procs.front().first;
  }
  expandCalls(unit, read.name, read);
  return read;
}

namespace {

// confdata: the quadrants of axes 1, 4 and 6 and cfx, the branch.
std::vector<int> rapidFlags(const Eigen::VectorXd& q, const ArmConfig& c) {
  return {quadrant(jointOr0(q, 0)), quadrant(jointOr0(q, 3)), quadrant(jointOr0(q, 5)),
          (c.front ? 0 : 4) + (c.up ? 0 : 2) + (c.noflip ? 0 : 1)};
}

std::optional<ArmConfig> rapidBranch(const std::vector<int>& f) {
  if (f.size() < 4) return std::nullopt;
  ArmConfig c;
  c.front = (f[3] & 4) == 0, c.up = (f[3] & 2) == 0, c.noflip = (f[3] & 1) == 0;
  return c;
}

}  // namespace

// The language's row in the table (languages.cpp). Its limits: what the controller's manual
// states, and where it states none, a bound of ours that the controller loads easily.
// ABB RAPID: identifiers of 32 characters; 5,000 robtargets a module.
const LanguageSpec& rapidLanguage() {
  static const LanguageSpec spec = {
      "rapid", {32, 20000, 5000, 2 * kMiB, 0}, writeRapid, readRapid, rapidFlags, rapidBranch};
  return spec;
}

}  // namespace props::exporting
