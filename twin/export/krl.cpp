// KUKA KRL: NAME.src (DEF NAME()) and NAME.dat (DEFDAT NAME, its points), and for a long
// program the parts NAME_1.src/.dat, ... that NAME calls in order. $TOOL is the TCP on the
// flange, $BASE the work object (the die's frame), both FRAMEs in mm and degrees (A, B, C:
// R = Rz(A) Ry(B) Rx(C)); $LOAD the tool's mass. Cartesian points are E6POS in $BASE with S
// (bit 0: back, bit 1: elbow down, bit 2: wrist flipped, of our branch) and T (bit i: axis i+1
// negative); joint points E6AXIS in degrees. LIN at $VEL.CP (m/s) with C_DIS blending
// ($APO.CDIS, mm) between polish points; PTP at $VEL_AXIS (per cent of each axis' speed).
#include <algorithm>
#include <cmath>
#include <map>

#include "twin/core/error.h"
#include "twin/export/export_support.h"

namespace props::exporting {

const LanguageSpec& krlLanguage();

namespace {

std::string frame(const Iso3& X) {
  const Vec3 abc = zyxFromRotation(X.linear());
  const Vec3 p = X.translation();
  return "{X " + mm(p.x()) + ",Y " + mm(p.y()) + ",Z " + mm(p.z()) + ",A " + deg(abc[0]) + ",B " +
         deg(abc[1]) + ",C " + deg(abc[2]) + "}";
}

const char* kAccess = "&ACCESS RVP\n&REL 1\n";

void writeSteps(const RobotProgram& program, std::size_t begin, std::size_t end, std::string& dat,
                std::string& src) {
  double vel_cp = -1.0;
  for (std::size_t s = begin; s < end; ++s) {
    const ProgramStep& step = program.steps[s];
    switch (step.type) {
      case ProgramStep::Type::kComment:
        src += "; " + safeComment(step.comment) + "\n";
        break;
      case ProgramStep::Type::kToolOn:
      case ProgramStep::Type::kToolOff:
        src += "$OUT[" + std::to_string(program.tool_output) +
               "] = " + (step.type == ProgramStep::Type::kToolOn ? "TRUE" : "FALSE") + "\n";
        break;
      case ProgramStep::Type::kMove: {
        const ProgramMove& m = program.moves[static_cast<std::size_t>(step.move)];
        if (m.joint) {
          const std::string id = "XJ" + std::to_string(step.move);
          std::string a;
          for (int j = 0; j < m.q.size(); ++j) {
            a += (j ? ",A" : "A") + std::to_string(j + 1) + " " + deg(m.q[j]);
          }
          dat += "DECL E6AXIS " + id + "={" + a + ",E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}\n";
          // $VEL_AXIS is an INT, per cent of each axis' speed.
          const std::string pct = std::to_string(
              std::clamp(static_cast<int>(std::ceil(100.0 * m.joint_speed_fraction)), 1, 100));
          for (int j = 1; j <= m.q.size(); ++j) {
            src += "$VEL_AXIS[" + std::to_string(j) + "] = " + pct + "\n";
          }
          src += "PTP " + id + "\n";
          vel_cp = -1.0;
        } else {
          const std::string id = "XP" + std::to_string(step.move);
          const std::vector<int> f = configFlags(&krlLanguage(), m.q, m.config);
          std::string p = frame(m.X_UC);
          p.pop_back();
          dat += "DECL E6POS " + id + "=" + p + ",S " + std::to_string(f[0]) + ",T " +
                 std::to_string(f[1]) + ",E1 0.0,E2 0.0,E3 0.0,E4 0.0,E5 0.0,E6 0.0}\n";
          const double v = std::max(m.speed_m_per_s, 1e-4);
          if (std::abs(v - vel_cp) > 1e-3 * v) {
            src += "$VEL.CP = " + fixed(v, 6) + "\n";
            vel_cp = v;
          }
          src += "LIN " + id + (m.zone_m > 0.0 ? " C_DIS" : "") + "\n";
        }
        break;
      }
    }
  }
}

}  // namespace

ExportedProgram writeKrl(const RobotProgram& program, const ExportSettings& settings) {
  const LanguageLimits& limits = krlLanguage().limits;
  ExportedProgram out;
  out.program_name = safeIdentifier(program.name, limits.max_name_chars - 4, false, "props");
  const auto parts = splitSteps(program, limits, settings, {8, 400, 3, 320, 20, 4096});
  std::string head;
  for (const std::string& l : headerLines(program)) head += "; " + l + "\n";
  const double zone = blendZoneMm(program);
  const Vec3 c = program.tool_com_F;
  std::string src = std::string(kAccess) + "DEF " + out.program_name + "( )\n" + head;
  src += "$TOOL = " + frame(program.X_FC) + "\n";
  src += "$LOAD.M = " + fixed(program.tool_mass_kg, 3) + "\n";
  src += "$LOAD.CM = {X " + mm(c.x()) + ",Y " + mm(c.y()) + ",Z " + mm(c.z()) +
         ",A 0.0,B 0.0,C 0.0}\n";
  src += "$BASE = " + frame(program.X_BU) + "\n";
  src += "$APO.CDIS = " + fixed(zone, 3) + "\n";
  std::string dat = std::string(kAccess) + "DEFDAT " + out.program_name + "\n" + head;
  if (parts.size() == 1) {
    writeSteps(program, 0, program.steps.size(), dat, src);
  } else {
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const std::string part = out.program_name + "_" + std::to_string(p + 1);
      src += part + "()\n";
      std::string pdat = std::string(kAccess) + "DEFDAT " + part + "\n" + head;
      std::string psrc = std::string(kAccess) + "DEF " + part + "( )\n" + head;
      writeSteps(program, parts[p].first, parts[p].second, pdat, psrc);
      out.files.push_back({part + ".src", psrc + "END\n"});
      out.files.push_back({part + ".dat", pdat + "ENDDAT\n"});
    }
    out.parts = parts.size();
  }
  out.files.insert(out.files.begin(), {out.program_name + ".dat", dat + "ENDDAT\n"});
  out.files.insert(out.files.begin(), {out.program_name + ".src", src + "END\n"});
  return out;
}

namespace {

// A KRL aggregate "{E6POS: X 1.0,Y 2.0,...}" or "{A1 0, A2 -90}" as key -> value; false when a
// field is not "KEY NUMBER".
bool aggregate(const std::string& text, std::map<std::string, double>& fields) {
  fields.clear();
  const std::size_t b = text.find('{'), e = text.rfind('}');
  if (b == std::string::npos || e == std::string::npos || e < b) return false;
  std::string body = text.substr(b + 1, e - b - 1);
  const std::size_t colon = body.find(':');
  if (colon != std::string::npos) body = body.substr(colon + 1);
  std::size_t i = 0;
  while (i <= body.size()) {
    const std::size_t j = std::min(body.find(',', i), body.size());
    const std::string field = trim(body.substr(i, j - i));
    i = j + 1;
    if (field.empty()) continue;
    const std::size_t sp = field.find_first_of(" \t");
    if (sp == std::string::npos) return false;
    const std::string value = trim(field.substr(sp));
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0') return false;
    fields[upper(field.substr(0, sp))] = v;
  }
  return true;
}

Iso3 frameOf(std::map<std::string, double>& f) {
  Iso3 X = Iso3::Identity();
  X.translation() = Vec3(f["X"], f["Y"], f["Z"]) / 1000.0;
  X.linear() = rotationFromZyx(f["A"] * kDeg, f["B"] * kDeg, f["C"] * kDeg);
  return X;
}

// A point from an aggregate: an axis target when it has A1, a pose when it has X.
bool pointOf(std::map<std::string, double>& f, ReadMove& rm) {
  if (f.count("A1")) {
    rm.joint_target = true;
    int n = 0;
    while (f.count("A" + std::to_string(n + 1))) ++n;
    rm.q.resize(n);
    for (int j = 0; j < n; ++j) rm.q[j] = f["A" + std::to_string(j + 1)] * kDeg;
    return true;
  }
  if (!f.count("X")) return false;
  rm.X_RC = frameOf(f);
  if (f.count("S") && f.count("T")) {
    rm.flags = {wholeNumber(f["S"], 1 << 20), wholeNumber(f["T"], 1 << 20)};
    rm.has_flags = true;
  }
  return true;
}

// What the KRL reader gathers across the files (the points every .src may move to) and where it
// stands: the file being read and the DEF it is in.
struct KrlReader {
  ReadProgram& read;
  ReadUnit& unit;
  bool lenient;
  std::map<std::string, ReadMove> points{};
  std::map<std::string, double> f{};
  std::string file{}, proc{};
};

// A declared point, which the moves of every .src may name (t: the line without its comment).
void readDecl(KrlReader& r, int ln, const std::string& line, const std::string& t, std::size_t eq) {
  // DECL TYPE NAME={...}
  std::string lhs = trim(t.substr(5, eq - 5));
  const std::size_t sp = lhs.find_last_of(" \t");
  const std::string name = upper(sp == std::string::npos ? lhs : lhs.substr(sp + 1));
  ReadMove rm;
  if (!aggregate(t.substr(eq + 1), r.f) || !pointOf(r.f, rm)) {
    if (upper(lhs).find("E6POS") != std::string::npos ||
        upper(lhs).find("E6AXIS") != std::string::npos) {
      badLine(r.read, r.lenient, r.file, ln, line, "expected a point aggregate");
    } else {
      skipLine(r.read, r.file, ln, line);
    }
    return;
  }
  r.points[name] = rm;
}

// A PTP or LIN to an aggregate or to a declared point.
void readKrlMove(KrlReader& r, int ln, const std::string& line, const std::string& t,
                 const std::string& u) {
  std::string target = trim(t.substr(4));
  ReadMove rm;
  if (target[0] == '{') {
    if (!aggregate(target, r.f) || !pointOf(r.f, rm)) {
      badLine(r.read, r.lenient, r.file, ln, line, "expected a point aggregate");
      return;
    }
  } else {
    const std::size_t sp = target.find_first_of(" \t");
    const std::string name = upper(target.substr(0, sp));
    const auto it = r.points.find(name);
    if (it == r.points.end()) {
      badLine(r.read, r.lenient, r.file, ln, line, "a move to an undeclared point");
      return;
    }
    rm = it->second;
  }
  rm.linear = startsWith(u, "LIN");
  rm.file = r.file;
  rm.line = ln;
  r.unit.proc(r.proc).push_back({static_cast<int>(r.unit.moves.size()), ""});
  r.unit.moves.push_back(rm);
}

// One line of a .src or .dat: a declaration, a DEF, a move, a system variable, a call, or a
// point assigned.
void readKrlLine(KrlReader& r, int ln, const std::string& line) {
  std::string t = trim(line);
  const std::size_t semi = t.find(';');
  if (semi != std::string::npos) {
    if (semi == 0) ++r.read.comments;
    t = trim(t.substr(0, semi));
  }
  if (t.empty() || t[0] == '&') return;
  const std::string u = upper(t);
  const std::size_t eq = t.find('=');
  if (startsWith(u, "DECL ") && t.find('{') != std::string::npos && eq != std::string::npos) {
    readDecl(r, ln, line, t, eq);
  } else if (startsWith(u, "DEF ") || startsWith(u, "GLOBAL DEF ")) {
    const std::size_t at = u.find("DEF ") + 4;
    r.proc = upper(trim(t.substr(at, t.find('(', at) - at)));
    r.unit.proc(r.proc);
  } else if (startsWith(u, "PTP ") || startsWith(u, "LIN ")) {
    readKrlMove(r, ln, line, t, u);
  } else if (startsWith(u, "$TOOL") && eq != std::string::npos && aggregate(t.substr(eq), r.f)) {
    r.read.X_FC = frameOf(r.f);
  } else if (startsWith(u, "$BASE") && eq != std::string::npos && aggregate(t.substr(eq), r.f)) {
    r.read.X_BU = frameOf(r.f);
  } else if (startsWith(u, "$LOAD.M") && eq != std::string::npos) {
    r.read.tool_mass_kg = std::strtod(t.c_str() + eq + 1, nullptr);
  } else if (startsWith(u, "$OUT[") && eq != std::string::npos) {
    (upper(trim(t.substr(eq + 1))) == "TRUE" ? r.read.tool_on : r.read.tool_off)++;
  } else if (eq == std::string::npos && t.back() == ')' && !r.proc.empty() &&
             t.find(' ') == std::string::npos) {
    r.unit.proc(r.proc).push_back({-1, upper(trim(t.substr(0, t.find('('))))});
  } else if (eq != std::string::npos && t.find('{') != std::string::npos &&
             aggregate(t.substr(eq + 1), r.f)) {
    ReadMove rm;  // name = {AXIS: ...}: a point assigned in the program
    if (pointOf(r.f, rm)) {
      r.points[upper(trim(t.substr(0, eq)))] = rm;
    } else {
      skipLine(r.read, r.file, ln, line);
    }
  } else if (!(u == "END" || u == "ENDDAT" || startsWith(u, "DEFDAT") || startsWith(u, "$VEL") ||
               startsWith(u, "$APO") || startsWith(u, "$LOAD"))) {
    skipLine(r.read, r.file, ln, line);
  }
}

}  // namespace

ReadProgram readKrl(const std::vector<ExportFile>& files, bool lenient) {
  ReadProgram read;
  ReadUnit unit;
  KrlReader r{read, unit, lenient};
  // The .dat files first: their points serve every .src.
  for (int pass = 0; pass < 2; ++pass) {
    for (const ExportFile& file : files) {
      const bool dat = upper(file.name).size() > 4 &&
                       upper(file.name).substr(upper(file.name).size() - 4) == ".DAT";
      if ((pass == 0) != dat) continue;
      const auto lines = splitLines(file.text);
      r.file = file.name;
      r.proc.clear();
      for (std::size_t i = 0; i < lines.size(); ++i) {
        readKrlLine(r, static_cast<int>(i + 1), lines[i]);
      }
    }
  }
  if (!unit.procs.empty()) read.name = unit.procs.front().first;
  expandCalls(unit, read.name, read);
  return read;
}

namespace {

// S: the branch; T: the joints' signs, a bit each.
std::vector<int> krlFlags(const Eigen::VectorXd& q, const ArmConfig& c) {
  const int s = (c.front ? 0 : 1) | (c.up ? 0 : 2) | (c.noflip ? 0 : 4);
  int t = 0;
  for (int j = 0; j < q.size() && j < 6; ++j) t |= (q[j] < 0.0 ? 1 : 0) << j;
  return {s, t};
}

std::optional<ArmConfig> krlBranch(const std::vector<int>& f) {
  if (f.empty()) return std::nullopt;
  ArmConfig c;
  c.front = (f[0] & 1) == 0, c.up = (f[0] & 2) == 0, c.noflip = (f[0] & 4) == 0;
  return c;
}

std::vector<int> krlFlagBits(const std::vector<int>& flags) {
  std::vector<int> bits;
  for (int f : flags) {
    for (int b = 0; b < 6; ++b) bits.push_back((f >> b) & 1);
  }
  return bits;
}

}  // namespace

// The language's row in the table (languages.cpp). Its limits: what the controller's manual
// states, and where it states none, a bound of ours that the controller loads easily.
// KUKA KRL: names of 24 characters; a KRC4 holds about 4 MB of modules; 2,000 points a module
// pair (.src + .dat) keeps each well under 1 MiB.
const LanguageSpec& krlLanguage() {
  static const LanguageSpec spec = {
      "krl",      {24, 20000, 2000, 1 * kMiB, 4 * kMiB}, writeKrl, readKrl, krlFlags, krlBranch,
      krlFlagBits};
  return spec;
}

}  // namespace props::exporting
