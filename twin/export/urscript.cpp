// URScript: one file NAME.script, the program `def NAME():` with the TCP (set_tcp), the payload
// and the work object (wobj, the die's frame, in the base frame); a long program's moves are in
// functions part_1, part_2, ... that it calls in order. Poses are p[x, y, z, rx, ry, rz] in
// metres and a rotation vector in radians, taken from the rotation's quaternion (exact near 180
// degrees, where acos of the trace is not). movel to pose_trans(wobj, p[...]) at the move's
// speed (v, m/s) blending by r (m) between polish points; movej to joints (radians) in the
// move's time (t). A UR has no configuration flags: movel follows the solution nearest the
// joints it starts from, and so does the reader's decoding.
#include <cmath>

#include "twin/core/error.h"
#include "twin/export/export_support.h"

namespace props::exporting {

const LanguageSpec& urscriptLanguage();

namespace {

std::string poseText(const Iso3& X) {
  const Eigen::AngleAxisd aa(canonicalQuaternion(X.linear()));
  const Vec3 r = aa.axis() * aa.angle();
  const Vec3 p = X.translation();
  return "p[" + fixed(p.x(), 9) + ", " + fixed(p.y(), 9) + ", " + fixed(p.z(), 9) + ", " +
         fixed(r.x(), 12) + ", " + fixed(r.y(), 12) + ", " + fixed(r.z(), 12) + "]";
}

void writeSteps(const RobotProgram& program, std::size_t begin, std::size_t end,
                const std::string& indent, std::string& text) {
  for (std::size_t s = begin; s < end; ++s) {
    const ProgramStep& step = program.steps[s];
    switch (step.type) {
      case ProgramStep::Type::kComment:
        text += indent + "# " + safeComment(step.comment) + "\n";
        break;
      case ProgramStep::Type::kToolOn:
      case ProgramStep::Type::kToolOff:
        text += indent + "set_standard_digital_out(" + std::to_string(program.tool_output) + ", " +
                (step.type == ProgramStep::Type::kToolOn ? "True" : "False") + ")\n";
        break;
      case ProgramStep::Type::kMove: {
        const ProgramMove& m = program.moves[static_cast<std::size_t>(step.move)];
        if (m.joint) {
          std::string a;
          for (int j = 0; j < m.q.size(); ++j) a += (j ? ", " : "") + fixed(m.q[j], 12);
          text += indent + "movej([" + a +
                  "], a=1.4, v=1.05, t=" + fixed(std::max(m.time_s, 0.01), 4) + ", r=0)\n";
        } else {
          text += indent + "movel(pose_trans(wobj, " + poseText(m.X_UC) +
                  "), a=0.5, v=" + fixed(std::max(m.speed_m_per_s, 1e-4), 6) +
                  ", r=" + fixed(m.zone_m, 6) + ")\n";
        }
        break;
      }
    }
  }
}

}  // namespace

ExportedProgram writeUrscript(const RobotProgram& program, const ExportSettings& settings) {
  const LanguageLimits& limits = urscriptLanguage().limits;
  ExportedProgram out;
  out.program_name = safeIdentifier(program.name, limits.max_name_chars, false, "props");
  for (char& c : out.program_name)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto parts = splitSteps(program, limits, settings, {1, 260, 1, 260, 20, 4096});
  std::string text = "def " + out.program_name + "():\n";
  for (const std::string& l : headerLines(program)) text += "  # " + l + "\n";
  const Vec3 c = program.tool_com_F;
  text += "  set_tcp(" + poseText(program.X_FC) + ")\n";
  text += "  set_payload(" + fixed(program.tool_mass_kg, 3) + ", [" + fixed(c.x(), 9) + ", " +
          fixed(c.y(), 9) + ", " + fixed(c.z(), 9) + "])\n";
  // global: the parts' functions read it (a function sees no other function's locals).
  text += "  global wobj = " + poseText(program.X_BU) + "\n";
  if (parts.size() == 1) {
    writeSteps(program, 0, program.steps.size(), "  ", text);
  } else {
    std::string calls;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const std::string part = "part_" + std::to_string(p + 1);
      text += "  def " + part + "():\n";
      writeSteps(program, parts[p].first, parts[p].second, "    ", text);
      text += "  end\n";
      calls += "  " + part + "()\n";
    }
    text += calls;
    out.parts = parts.size();
  }
  text += "end\n" + out.program_name + "()\n";
  out.files.push_back({out.program_name + ".script", text});
  return out;
}

namespace {

// The six numbers of "p[...]" starting at `at`; false when there are not six.
bool poseAt(const std::string& s, std::size_t at, Iso3& X, std::size_t* end_at = nullptr) {
  const std::size_t open = s.find('[', at), close = s.find(']', at);
  std::vector<double> v;
  if (open == std::string::npos || close == std::string::npos ||
      !parseNumbers(s.substr(open + 1, close - open - 1), v) || v.size() != 6) {
    return false;
  }
  X = Iso3::Identity();
  X.translation() = Vec3(v[0], v[1], v[2]);
  const Vec3 r(v[3], v[4], v[5]);
  const double angle = r.norm();
  if (angle > 0.0) X.linear() = Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
  if (end_at) *end_at = close;
  return true;
}

// Where the reader stands in one script: the defs it is in and the blocks open, so that an `end`
// closes the def that opened at its depth.
struct ScriptReader {
  ReadProgram& read;
  ReadUnit& unit;
  const std::string& file;
  bool lenient;
  std::vector<std::string> stack{};  // the defs we are in
  int depth = 0;                     // blocks (if, while, thread, def) open
  std::vector<int> def_depth{};
};

// A movel or movej of the def `proc`: to a pose (in wobj or the base) or to joints.
void readUrMove(ScriptReader& r, int ln, const std::string& line, const std::string& t,
                const std::string& proc) {
  Iso3 X;
  ReadMove rm;
  rm.linear = t[4] == 'l';
  rm.file = r.file;
  rm.line = ln;
  const std::size_t open = t.find('[');
  if (startsWith(t, "movel(pose_trans(wobj, p[") && poseAt(t, open, X)) {
    rm.X_RC = X;
  } else if ((startsWith(t, "movel(p[") || startsWith(t, "movej(p[")) && poseAt(t, open, X)) {
    rm.X_RC = X;
    rm.in_wobj = false;
  } else if (startsWith(t, "movej([")) {
    std::vector<double> v;
    const std::size_t close = t.find(']');
    if (close == std::string::npos || !parseNumbers(t.substr(7, close - 7), v)) {
      badLine(r.read, r.lenient, r.file, ln, line, "expected joint values");
      return;
    }
    rm.joint_target = true;
    rm.q = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  } else {
    skipLine(r.read, r.file, ln, line);  // a target in a variable: not ours to know
    return;
  }
  r.unit.proc(proc).push_back({static_cast<int>(r.unit.moves.size()), ""});
  r.unit.moves.push_back(rm);
}

// One line of a script: a def or a block opened or closed, the frames and payload, a move, an
// output or a call.
void readUrLine(ScriptReader& r, int ln, const std::string& line) {
  const std::string t = trim(line);
  if (t.empty()) return;
  if (t[0] == '#') {
    ++r.read.comments;
    return;
  }
  const std::string proc = r.stack.empty() ? "" : r.stack.back();
  Iso3 X;
  if (startsWith(t, "def ") && t.back() == ':') {
    const std::string name = trim(t.substr(4, t.find('(') - 4));
    r.stack.push_back(name);
    r.def_depth.push_back(++r.depth);
    r.unit.proc(name);
  } else if (t == "end") {
    if (!r.def_depth.empty() && r.def_depth.back() == r.depth) {
      r.def_depth.pop_back();
      r.stack.pop_back();
    }
    --r.depth;
  } else if ((startsWith(t, "if ") || startsWith(t, "while ") || startsWith(t, "thread ")) &&
             t.back() == ':') {
    ++r.depth;
    skipLine(r.read, r.file, ln, line);
  } else if (startsWith(t, "set_tcp(")) {
    if (poseAt(t, 7, X))
      r.read.X_FC = X;
    else
      badLine(r.read, r.lenient, r.file, ln, line, "expected a pose");
  } else if (startsWith(t, "wobj = p[") || startsWith(t, "global wobj = p[")) {
    if (poseAt(t, t.find("p["), X))
      r.read.X_BU = X;
    else
      badLine(r.read, r.lenient, r.file, ln, line, "expected a pose");
  } else if (startsWith(t, "set_payload(")) {
    r.read.tool_mass_kg = std::strtod(t.c_str() + 12, nullptr);
  } else if (startsWith(t, "movel(") || startsWith(t, "movej(")) {
    readUrMove(r, ln, line, t, proc);
  } else if (startsWith(t, "set_standard_digital_out(")) {
    (t.find("True") != std::string::npos ? r.read.tool_on : r.read.tool_off)++;
  } else if (t.size() > 2 && t.compare(t.size() - 2, 2, "()") == 0 &&
             t.find_first_of(" =") == std::string::npos) {
    r.unit.proc(proc).push_back({-1, t.substr(0, t.size() - 2)});
  } else {
    skipLine(r.read, r.file, ln, line);
  }
}

}  // namespace

ReadProgram readUrscript(const std::vector<ExportFile>& files, bool lenient) {
  ReadProgram read;
  ReadUnit unit;
  for (const ExportFile& file : files) {
    const auto lines = splitLines(file.text);
    ScriptReader r{read, unit, file.name, lenient};
    for (std::size_t i = 0; i < lines.size(); ++i) {
      readUrLine(r, static_cast<int>(i + 1), lines[i]);
    }
  }
  // The program is the first def; the call after it at the top level starts it.
  for (const auto& p : unit.procs) {
    if (!p.first.empty()) {
      read.name = p.first;
      break;
    }
  }
  expandCalls(unit, read.name, read);
  return read;
}

namespace {

// No flags: the controller takes the solution nearest the current joints.
std::vector<int> urscriptFlags(const Eigen::VectorXd&, const ArmConfig&) {
  return {};
}

std::optional<ArmConfig> urscriptBranch(const std::vector<int>&) {
  return std::nullopt;
}

}  // namespace

// The language's row in the table (languages.cpp). Its limits: what the controller's manual
// states, and where it states none, a bound of ours that the controller loads easily.
// URScript: one file; each part a function of at most 5,000 moves.
const LanguageSpec& urscriptLanguage() {
  static const LanguageSpec spec = {"urscript",    {64, 4000000, 5000, 512 * kMiB, 0},
                                    writeUrscript, readUrscript,
                                    urscriptFlags, urscriptBranch};
  return spec;
}

}  // namespace props::exporting
