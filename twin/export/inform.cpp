// Yaskawa INFORM (.JBI): the job NAME, and for a long program the jobs NAME01, NAME02, ... that
// it calls in order (CALL JOB:). Names are 8 characters. Each move has its own C position, used
// exactly once: joint targets in pulses (///PULSE; degrees times the robot's pulses per degree
// of each axis, the export settings), Cartesian ones in user frame 1 (///USER 1, ///RECTAN) in
// mm and degrees (R = Rz(Rz) Ry(Ry) Rx(Rx)) with ///RCONF flip, lower arm, back, R >= 180,
// T >= 180, S >= 180, 0, 0. On a Yaskawa the tool and the user frame live in the controller's
// files, not in a job: the job states them in comment lines ('TOOL 1 ... and 'USER 1 ...) to be
// entered there, and the reader takes them from those lines.
#include <cmath>
#include <map>

#include "twin/core/error.h"
#include "twin/export/export_support.h"

namespace props::exporting {

const LanguageSpec& informLanguage();

namespace {

std::string cId(int n) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "C%05d", n);
  return buf;
}

std::string frameLine(const std::string& what, const Iso3& X) {
  return "'" + what + " " + xyzRxRyRz(X);
}

std::string job(const RobotProgram& program, const std::string& name, std::size_t begin,
                std::size_t end, const std::vector<std::string>& calls,
                const std::vector<double>& ppd) {
  std::string pos, inst;
  int n = 0;
  std::string type;  // the ///POSTYPE in force
  std::vector<int> rconf;
  for (std::size_t s = begin; s < end; ++s) {
    const ProgramStep& step = program.steps[s];
    switch (step.type) {
      case ProgramStep::Type::kComment:
        inst += "'" + safeComment(step.comment, 32) + "\n";
        break;
      case ProgramStep::Type::kToolOn:
      case ProgramStep::Type::kToolOff:
        inst += "DOUT OT#(" + std::to_string(program.tool_output) + ") " +
                (step.type == ProgramStep::Type::kToolOn ? "ON" : "OFF") + "\n";
        break;
      case ProgramStep::Type::kMove: {
        const ProgramMove& m = program.moves[static_cast<std::size_t>(step.move)];
        const std::string id = cId(n++);
        if (m.joint) {
          if (type != "PULSE") {
            pos += "///POSTYPE PULSE\n///PULSE\n";
            type = "PULSE";
          }
          std::string v;
          for (int j = 0; j < m.q.size(); ++j) {
            v += (j ? "," : "") + std::to_string(std::llround(m.q[j] / kDeg * ppd[j]));
          }
          pos += id + "=" + v + "\n";
          inst += "MOVJ " + id + " VJ=" + fixed(std::max(0.01, 100.0 * m.joint_speed_fraction), 2) +
                  "\n";
        } else {
          const std::vector<int> f = configFlags(&informLanguage(), m.q, m.config);
          if (type != "USER") {
            pos += "///USER 1\n///TOOL 1\n///POSTYPE USER\n///RECTAN\n";
            type = "USER";
            rconf.clear();
          }
          if (f != rconf) {
            std::string r;
            for (std::size_t k = 0; k < f.size(); ++k) r += (k ? "," : "") + std::to_string(f[k]);
            pos += "///RCONF " + r + "\n";
            rconf = f;
          }
          pos += id + "=" + xyzRxRyRz(m.X_UC) + "\n";
          inst += "MOVL " + id + " V=" + fixed(std::max(0.1, m.speed_m_per_s * 1000.0), 1) +
                  (m.zone_m > 0.0 ? " PL=1" : "") + "\n";
        }
        break;
      }
    }
  }
  for (const std::string& c : calls) inst += "CALL JOB:" + c + "\n";
  std::string head =
      "/JOB\n//NAME " + name + "\n//POS\n///NPOS " + std::to_string(n) + ",0,0,0,0,0\n";
  std::string text = head + pos + "//INST\n///DATE 2026/01/01 00:00\n";
  text += "///ATTR SC,RW\n///GROUP1 RB1\nNOP\n";
  for (const std::string& l : headerLines(program)) text += "'" + safeComment(l, 32) + "\n";
  std::string ppd_text;
  for (std::size_t j = 0; j < ppd.size(); ++j) ppd_text += (j ? "," : "") + fixed(ppd[j], 4);
  text += "'pulses per degree " + ppd_text + "\n";
  text += frameLine("TOOL 1", program.X_FC) + "\n" + frameLine("USER 1", program.X_BU) + "\n";
  text += inst + "END\n";
  return text;
}

}  // namespace

ExportedProgram writeInform(const RobotProgram& program, const ExportSettings& settings) {
  const LanguageLimits& limits = informLanguage().limits;
  ExportedProgram out;
  out.program_name = safeIdentifier(program.name, limits.max_name_chars, true, "PROPS");
  // Letters and digits only: an underscore is not in every controller's character set.
  std::string base;
  for (char c : out.program_name) {
    if (c != '_') base += c;
  }
  out.program_name = base;
  const std::vector<double> ppd = informPulsesPerDeg(settings, program.dof());
  const auto parts = splitSteps(program, limits, settings, {4, 200, 7, 260, 40, 4096});
  if (parts.size() == 1) {
    out.files.push_back({out.program_name + ".JBI",
                         job(program, out.program_name, 0, program.steps.size(), {}, ppd)});
    return out;
  }
  const std::size_t digits = parts.size() < 100 ? 2 : parts.size() < 1000 ? 3 : 4;
  const std::string stem = out.program_name.substr(0, limits.max_name_chars - digits);
  std::vector<std::string> names;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    std::string num = std::to_string(p + 1);
    num.insert(0, digits - num.size(), '0');
    names.push_back(stem + num);
    out.files.push_back({names.back() + ".JBI",
                         job(program, names.back(), parts[p].first, parts[p].second, {}, ppd)});
  }
  // The main job: no steps, the calls.
  out.files.insert(out.files.begin(),
                   {out.program_name + ".JBI", job(program, out.program_name, 0, 0, names, ppd)});
  out.parts = parts.size();
  return out;
}

namespace {

// Where the reader stands in one job (its name, the section, the position type and RCONF that
// the next C positions take) and the positions its moves refer to.
struct JobReader {
  ReadProgram& read;
  ReadUnit& unit;
  const std::string& file;
  bool lenient;
  std::string name{}, section{}, type = "PULSE";
  bool user = false;
  std::vector<int> rconf{};
  std::vector<double> ppd{};
  std::map<std::string, ReadMove> positions{};
  std::map<std::string, std::vector<double>> pulses{};
};

// A C position of //POS (u: the line trimmed, upper case), for the moves that name it.
void readPosition(JobReader& r, int ln, const std::string& line, const std::string& t,
                  const std::string& u) {
  std::vector<double> v;
  if (!parseNumbers(t.substr(7), v) || v.size() < 6) {
    badLine(r.read, r.lenient, r.file, ln, line, "expected six numbers");
    return;
  }
  ReadMove rm;
  if (r.type == "PULSE") {
    rm.joint_target = true;
    r.pulses[u.substr(0, 6)] = v;
  } else {
    rm.X_RC = poseFromXyzRxRyRz(v);
    rm.in_wobj = r.user;
    rm.flags = r.rconf;
    rm.has_flags = !r.rconf.empty();
  }
  r.positions[u.substr(0, 6)] = rm;
}

// A MOVJ or MOVL: a copy of its position, joint pulses turned into radians.
void readJobMove(JobReader& r, int ln, const std::string& line, const std::string& u) {
  const std::string id = u.substr(5, 6);
  const auto it = r.positions.find(id);
  if (it == r.positions.end()) {
    badLine(r.read, r.lenient, r.file, ln, line, "a move to an undeclared position");
    return;
  }
  ReadMove rm = it->second;
  if (rm.joint_target) {
    const std::vector<double>& p = r.pulses[id];
    if (r.ppd.size() < p.size()) r.ppd.resize(p.size(), 1000.0);
    rm.q.resize(static_cast<Eigen::Index>(p.size()));
    for (std::size_t j = 0; j < p.size(); ++j) {
      rm.q[j] = p[j] / (r.ppd[j] > 0.0 ? r.ppd[j] : 1000.0) * kDeg;
    }
  }
  rm.linear = u[3] == 'L';
  rm.file = r.file;
  rm.line = ln;
  r.unit.proc(r.name).push_back({static_cast<int>(r.unit.moves.size()), ""});
  r.unit.moves.push_back(rm);
}

// A line of //INST: the comments that state the frames and pulses, moves, calls, outputs.
void readInstruction(JobReader& r, int ln, const std::string& line, const std::string& t,
                     const std::string& u) {
  std::vector<double> v;
  if (startsWith(u, "'PULSES PER DEGREE ")) {
    parseNumbers(t.substr(19), r.ppd);
  } else if (startsWith(u, "'TOOL 1 ") || startsWith(u, "'USER 1 ")) {
    if (!parseNumbers(t.substr(8), v) || v.size() != 6) {
      badLine(r.read, r.lenient, r.file, ln, line, "expected six numbers");
      return;
    }
    (u[1] == 'T' ? r.read.X_FC : r.read.X_BU) = poseFromXyzRxRyRz(v);
  } else if (u[0] == '\'') {
    ++r.read.comments;
  } else if (startsWith(u, "MOVJ C") || startsWith(u, "MOVL C")) {
    readJobMove(r, ln, line, u);
  } else if (startsWith(u, "CALL JOB:")) {
    std::string callee = upper(trim(t.substr(9)));
    callee = callee.substr(0, callee.find_first_of(" \t"));
    r.unit.proc(r.name).push_back({-1, callee});
  } else if (startsWith(u, "DOUT OT#(")) {
    (u.find(" ON") != std::string::npos ? r.read.tool_on : r.read.tool_off)++;
  } else if (!(u == "NOP" || u == "END")) {
    skipLine(r.read, r.file, ln, line);
  }
}

// One line of a job: its name, a section's head, a position's type and RCONF, a C position, or
// a line of //INST.
void readJobLine(JobReader& r, int ln, const std::string& line) {
  const std::string t = trim(line);
  if (t.empty()) return;
  const std::string u = upper(t);
  std::vector<double> v;
  if (startsWith(u, "//NAME ")) {
    r.name = upper(trim(t.substr(7)));
    r.unit.proc(r.name);
  } else if (startsWith(u, "//INST")) {
    r.section = "INST";
  } else if (startsWith(u, "///POSTYPE ")) {
    r.type = upper(trim(t.substr(11)));
    r.user = r.type == "USER" || r.type == "BASE" || r.type == "ROBOT";
  } else if (startsWith(u, "///RCONF ")) {
    if (!parseNumbers(t.substr(9), v)) {
      badLine(r.read, r.lenient, r.file, ln, line, "expected the RCONF numbers");
      return;
    }
    r.rconf.clear();
    for (double x : v) r.rconf.push_back(wholeNumber(x, 1 << 20));
  } else if (startsWith(u, "///")) {
    // ///NPOS, ///USER, ///TOOL, ///RECTAN, ///PULSE, ///DATE, ///ATTR, ///GROUP1 ...
  } else if (startsWith(u, "//") || u == "/JOB") {
    // //POS, //ARGINFO ...: sections whose lines are skipped one by one
  } else if (r.section != "INST" && u.size() > 6 && u[0] == 'C' && u.find('=') == 6) {
    readPosition(r, ln, line, t, u);
  } else if (r.section != "INST") {
    skipLine(r.read, r.file, ln, line);
  } else {
    readInstruction(r, ln, line, t, u);
  }
}

}  // namespace

ReadProgram readInform(const std::vector<ExportFile>& files, bool lenient) {
  ReadProgram read;
  ReadUnit unit;
  for (const ExportFile& file : files) {
    const auto lines = splitLines(file.text);
    JobReader r{read, unit, file.name, lenient};
    for (std::size_t i = 0; i < lines.size(); ++i) {
      readJobLine(r, static_cast<int>(i + 1), lines[i]);
    }
  }
  if (!unit.procs.empty()) read.name = unit.procs.front().first;
  expandCalls(unit, read.name, read);
  return read;
}

namespace {

// The type word: flip, up, front, axes 4, 6 and 1 beyond half a turn, and two unused.
std::vector<int> informFlags(const Eigen::VectorXd& q, const ArmConfig& c) {
  return {c.noflip ? 0 : 1,
          c.up ? 0 : 1,
          c.front ? 0 : 1,
          beyondHalfTurn(jointOr0(q, 3)),
          beyondHalfTurn(jointOr0(q, 5)),
          beyondHalfTurn(jointOr0(q, 0)),
          0,
          0};
}

// Joints are written in pulses: half a pulse of the coarsest axis.
double informJointQuantum(const ExportSettings& settings, int dof) {
  double quantum = 0.0;
  for (double ppd : informPulsesPerDeg(settings, dof))
    quantum = std::max(quantum, 0.5 * kDeg / ppd);
  return quantum;
}

}  // namespace

// The language's row in the table (languages.cpp). Its limits: what the controller's manual
// states, and where it states none, a bound of ours that the controller loads easily.
// Yaskawa INFORM: job names of 8 characters, C00000-C09998, 9,999 lines a job.
const LanguageSpec& informLanguage() {
  static const LanguageSpec spec = {"inform",    {8, 9999, 9999, 2 * kMiB, 0},
                                    writeInform, readInform,
                                    informFlags, flipUpFrontBranch,
                                    nullptr,     informJointQuantum};
  return spec;
}

}  // namespace props::exporting
