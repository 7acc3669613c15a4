// Nachi AX/FD: programs are numbered files ROBOT-A.NNN (ROBOT the robot's name, 8 characters;
// NNN the program number, 001 the main program, 002, 003, ... its parts, which it calls in order
// with CALLP). MOVEX moves mechanism 1: M1J joint targets in degrees, reached in the move's time
// (T=, seconds); M1X Cartesian targets in the robot's base frame (the FD has no work object in a
// step), mm and degrees (x, y, z, roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)), linear (L)
// at S= mm/s, with CONF=abcd (back, elbow down, wrist flipped, joint 6 beyond +-180 degrees).
// H=1 selects tool 1, whose TCP the program states in a comment line ('TOOL 1 ...), as it states
// the die's frame ('BASE ...) for the operator. Accuracy A=1 stops; A=3 blends polish points.
#include <cmath>

#include "twin/core/error.h"
#include "twin/export/export_support.h"

namespace props::exporting {

const LanguageSpec& nachiLanguage();

namespace {

std::string frameLine(const std::string& what, const Iso3& X) {
  return "'" + what + " " + xyzRxRyRz(X) + "\n";
}

std::string fileName(const std::string& robot, std::size_t number) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%03zu", number);
  return robot + "-A." + buf;
}

std::string program(const RobotProgram& p, std::size_t begin, std::size_t end,
                    const std::vector<std::size_t>& calls) {
  std::string text;
  for (const std::string& l : headerLines(p)) text += "'" + l + "\n";
  text += frameLine("TOOL 1", p.X_FC) + frameLine("BASE", p.X_BU);
  for (std::size_t s = begin; s < end; ++s) {
    const ProgramStep& step = p.steps[s];
    switch (step.type) {
      case ProgramStep::Type::kComment:
        text += "'" + safeComment(step.comment) + "\n";
        break;
      case ProgramStep::Type::kToolOn:
        text += "SET O" + std::to_string(p.tool_output) + "\n";
        break;
      case ProgramStep::Type::kToolOff:
        text += "RESET O" + std::to_string(p.tool_output) + "\n";
        break;
      case ProgramStep::Type::kMove: {
        const ProgramMove& m = p.moves[static_cast<std::size_t>(step.move)];
        if (m.joint) {
          std::string a;
          for (int j = 0; j < m.q.size(); ++j) a += (j ? "," : "") + deg(m.q[j]);
          text += "MOVEX A=1,AC=0,SM=0,M1J,P,(" + a + "),T=" + fixed(std::max(m.time_s, 0.01), 3) +
                  ",H=1,MS\n";
        } else {
          const std::vector<int> f = configFlags(&nachiLanguage(), m.q, m.config);
          text += std::string("MOVEX A=") + (m.zone_m > 0.0 ? "3" : "1") + ",AC=0,SM=0,M1X,L,(" +
                  xyzRxRyRz(m.X_BC) + "),S=" + fixed(std::max(0.1, m.speed_m_per_s * 1000.0), 2) +
                  ",H=1,MS,CONF=" + std::to_string(f[0]) + std::to_string(f[1]) +
                  std::to_string(f[2]) + std::to_string(f[3]) + "\n";
        }
        break;
      }
    }
  }
  for (std::size_t c : calls) text += "CALLP " + std::to_string(c) + "\n";
  return text + "END\n";
}

}  // namespace

ExportedProgram writeNachi(const RobotProgram& p, const ExportSettings& settings) {
  const LanguageLimits& limits = nachiLanguage().limits;
  ExportedProgram out;
  out.program_name =
      safeIdentifier(p.robot.empty() ? p.name : p.robot, limits.max_name_chars, true, "PROPS");
  const auto parts = splitSteps(p, limits, settings, {1, 200, 1, 200, 20, 4096});
  if (parts.size() == 1) {
    out.files.push_back({fileName(out.program_name, 1), program(p, 0, p.steps.size(), {})});
    return out;
  }
  if (parts.size() + 1 > 999) throw std::invalid_argument("more than 998 Nachi programs");
  std::vector<std::size_t> numbers;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    numbers.push_back(k + 2);
    out.files.push_back(
        {fileName(out.program_name, k + 2), program(p, parts[k].first, parts[k].second, {})});
  }
  out.files.insert(out.files.begin(), {fileName(out.program_name, 1), program(p, 0, 0, numbers)});
  out.parts = parts.size();
  return out;
}

ReadProgram readNachi(const std::vector<ExportFile>& files, bool lenient) {
  ReadProgram read;
  ReadUnit unit;
  for (const ExportFile& file : files) {
    // The program number from the name (ROBOT-A.NNN), else the file's name.
    std::string proc = file.name;
    const std::size_t dot = file.name.rfind('.');
    if (dot != std::string::npos) proc = std::to_string(leadingInt(file.name.c_str() + dot + 1));
    unit.proc(proc);
    const auto lines = splitLines(file.text);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const int ln = static_cast<int>(i + 1);
      const std::string t = trim(lines[i]);
      if (t.empty()) continue;
      const std::string u = upper(t);
      std::vector<double> v;
      if (startsWith(u, "'TOOL 1 ") || startsWith(u, "'BASE ")) {
        const std::size_t at = u[1] == 'T' ? 8 : 6;
        if (!parseNumbers(t.substr(at), v) || v.size() != 6) {
          badLine(read, lenient, file.name, ln, lines[i], "expected six numbers");
          continue;
        }
        (u[1] == 'T' ? read.X_FC : read.X_BU) = poseFromXyzRxRyRz(v);
      } else if (u[0] == '\'') {
        ++read.comments;
      } else if (startsWith(u, "MOVEX ")) {
        const std::size_t m1 = u.find("M1");
        const std::size_t open = u.find('(', m1), close = u.find(')', open);
        if (m1 == std::string::npos || open == std::string::npos || close == std::string::npos ||
            !parseNumbers(u.substr(open + 1, close - open - 1), v)) {
          badLine(read, lenient, file.name, ln, lines[i], "expected M1J or M1X and a position");
          continue;
        }
        ReadMove rm;
        rm.file = file.name;
        rm.line = ln;
        rm.linear = u.compare(m1, 6, "M1X,L,") == 0 || u.compare(m1, 6, "M1J,L,") == 0;
        if (u.compare(m1, 3, "M1J") == 0) {
          rm.joint_target = true;
          rm.q.resize(static_cast<Eigen::Index>(v.size()));
          for (std::size_t j = 0; j < v.size(); ++j) rm.q[j] = v[j] * kDeg;
        } else if (v.size() >= 6) {
          rm.X_RC = poseFromXyzRxRyRz(v);
          rm.in_wobj = false;
          const std::size_t conf = u.find("CONF=", close);
          if (conf != std::string::npos) {
            for (std::size_t k = conf + 5;
                 k < u.size() && std::isdigit(static_cast<unsigned char>(u[k])); ++k) {
              rm.flags.push_back(u[k] - '0');
            }
            rm.has_flags = !rm.flags.empty();
          }
        } else {
          badLine(read, lenient, file.name, ln, lines[i], "expected six values");
          continue;
        }
        unit.proc(proc).push_back({static_cast<int>(unit.moves.size()), ""});
        unit.moves.push_back(rm);
      } else if (startsWith(u, "CALLP ")) {
        unit.proc(proc).push_back({-1, std::to_string(leadingInt(u.c_str() + 6))});
      } else if (startsWith(u, "SET O")) {
        ++read.tool_on;
      } else if (startsWith(u, "RESET O")) {
        ++read.tool_off;
      } else if (u != "END") {
        skipLine(read, file.name, ln, lines[i]);
      }
    }
  }
  if (!unit.procs.empty()) read.name = unit.procs.front().first;
  expandCalls(unit, read.name, read);
  return read;
}

namespace {

std::vector<int> nachiFlags(const Eigen::VectorXd& q, const ArmConfig& c) {
  return {c.front ? 0 : 1, c.up ? 0 : 1, c.noflip ? 0 : 1, beyondHalfTurn(jointOr0(q, 5))};
}

std::optional<ArmConfig> nachiBranch(const std::vector<int>& f) {
  if (f.size() < 3) return std::nullopt;
  ArmConfig c;
  c.front = f[0] == 0, c.up = f[1] == 0, c.noflip = f[2] == 0;
  return c;
}

}  // namespace

// The language's row in the table (languages.cpp). Its limits: what the controller's manual
// states, and where it states none, a bound of ours that the controller loads easily.
// Nachi AX/FD: program numbers 1-9999 (file ROBOT-A.NNN), at most 9,999 steps a program.
const LanguageSpec& nachiLanguage() {
  static const LanguageSpec spec = {
      "nachi", {8, 9999, 9999, 1 * kMiB, 0}, writeNachi, readNachi, nachiFlags, nachiBranch};
  return spec;
}

}  // namespace props::exporting
