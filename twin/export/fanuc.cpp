// FANUC LS (the text a teach pendant program is kept in): NAME.LS, and for a long program the
// parts NAME_1.LS, ... that NAME calls in order (CALL). The tool and the work object (the die's
// frame) are set as UTOOL[1] and UFRAME[1] from position register 91 (PR[91,1..6] = X, Y, Z,
// W, P, R) and selected (UTOOL_NUM, UFRAME_NUM). /POS holds the points: Cartesian ones in
// UFRAME 1 in mm and degrees (R = Rz(R) Ry(P) Rx(W)) with CONFIG 'F|N U|D T|B, t1, t4, t6'
// (flip, elbow, front, and the turn numbers of J1, J4 and J6: 0 for [-180, 180)); joint ones in
// degrees. L moves at the move's speed (mm/sec) with CNT100 between polish points; J moves at a
// share of the joints' speed.
#include <cmath>
#include <map>

#include "twin/core/error.h"
#include "twin/export/export_support.h"

namespace props::exporting {

const LanguageSpec& fanucLanguage();

namespace {

std::string attr(const std::string& comment, int line_count) {
  return "/ATTR\nOWNER\t\t= MNEDITOR;\nCOMMENT\t\t= \"" + safeComment(comment, 16) +
         "\";\nPROG_SIZE\t= 0;\nCREATE\t\t= DATE 26-01-01  TIME 00:00:00;\nMODIFIED\t= DATE "
         "26-01-01  TIME 00:00:00;\nFILE_NAME\t= ;\nVERSION\t\t= 0;\nLINE_COUNT\t= " +
         std::to_string(line_count) +
         ";\n"
         "MEMORY_SIZE\t= 0;\nPROTECT\t\t= READ_WRITE;\nTCD:  STACK_SIZE\t= 0,\n      "
         "TASK_PRIORITY\t= 50,\n      TIME_SLICE\t= 0,\n      BUSY_LAMP_OFF\t= 0,\n      "
         "ABORT_REQUEST\t= 0,\n      PAUSE_REQUEST\t= 0;\nDEFAULT_GROUP\t= 1,*,*,*,*;\n"
         "CONTROL_CODE\t= 00000000 00000000;\n";
}

struct LsWriter {
  std::string mn, pos;
  int line = 0, point = 0;
  void add(const std::string& instruction) {
    ++line;
    char num[16];
    std::snprintf(num, sizeof num, "%4d:", line);
    mn += std::string(num) + instruction + " ;\n";
  }
};

void setFrame(LsWriter& w, const Iso3& X, const std::string& target) {
  const Vec3 rpw = zyxFromRotation(X.linear());
  const Vec3 p = X.translation();
  const std::string v[6] = {mm(p.x()), mm(p.y()), mm(p.z()), deg(rpw[2]), deg(rpw[1]), deg(rpw[0])};
  w.add("  PR[91]=LPOS");
  for (int k = 0; k < 6; ++k) w.add("  PR[91," + std::to_string(k + 1) + "]=" + v[k]);
  w.add("  " + target + "=PR[91]");
}

void writeSteps(const RobotProgram& program, std::size_t begin, std::size_t end, LsWriter& w) {
  for (std::size_t s = begin; s < end; ++s) {
    const ProgramStep& step = program.steps[s];
    switch (step.type) {
      case ProgramStep::Type::kComment:
        w.add("  ! " + safeComment(step.comment, 32));
        break;
      case ProgramStep::Type::kToolOn:
      case ProgramStep::Type::kToolOff:
        w.add("  DO[" + std::to_string(program.tool_output) +
              "]=" + (step.type == ProgramStep::Type::kToolOn ? "ON" : "OFF"));
        break;
      case ProgramStep::Type::kMove: {
        const ProgramMove& m = program.moves[static_cast<std::size_t>(step.move)];
        const std::string id = "P[" + std::to_string(++w.point) + "]";
        w.pos += id + "{\n   GP1:\n\tUF : 1, UT : 1,";
        if (m.joint) {
          const int pct =
              std::clamp(static_cast<int>(std::ceil(100.0 * m.joint_speed_fraction)), 1, 100);
          w.add("J " + id + " " + std::to_string(pct) + "% FINE");
          w.pos += "\n";
          for (int j = 0; j < m.q.size(); ++j) {
            w.pos += std::string(j % 3 == 0 ? "\t" : "\t") + "J" + std::to_string(j + 1) + "= " +
                     deg(m.q[j]) + " deg" + (j + 1 < m.q.size() ? "," : "") +
                     (j % 3 == 2 || j + 1 == m.q.size() ? "\n" : "");
          }
        } else {
          const std::vector<int> f = configFlags(&fanucLanguage(), m.q, m.config);
          const int speed = std::max(1, static_cast<int>(std::lround(m.speed_m_per_s * 1000.0)));
          w.add("L " + id + " " + std::to_string(speed) + "mm/sec " +
                (m.zone_m > 0.0 ? "CNT100" : "FINE"));
          const Vec3 rpw = zyxFromRotation(m.X_UC.linear());
          const Vec3 p = m.X_UC.translation();
          w.pos += "\t\tCONFIG : '" + std::string(f[0] ? "F" : "N") + " " + (f[1] ? "D" : "U") +
                   " " + (f[2] ? "B" : "T") + ", " + std::to_string(f[3]) + ", " +
                   std::to_string(f[4]) + ", " + std::to_string(f[5]) + "',\n";
          w.pos += "\tX = " + mm(p.x()) + "  mm,\tY = " + mm(p.y()) + "  mm,\tZ = " + mm(p.z()) +
                   "  mm,\n\tW = " + deg(rpw[2]) + " deg,\tP = " + deg(rpw[1]) +
                   " deg,\tR = " + deg(rpw[0]) + " deg\n";
        }
        w.pos += "};\n";
        break;
      }
    }
  }
}

std::string lsFile(const std::string& name, const std::string& comment, const LsWriter& w) {
  return "/PROG  " + name + "\n" + attr(comment, w.line) + "/MN\n" + w.mn + "/POS\n" + w.pos +
         "/END\n";
}

}  // namespace

ExportedProgram writeFanuc(const RobotProgram& program, const ExportSettings& settings) {
  const LanguageLimits& limits = fanucLanguage().limits;
  ExportedProgram out;
  out.program_name = safeIdentifier(program.name, limits.max_name_chars - 6, true);
  const auto parts = splitSteps(program, limits, settings, {7, 320, 7, 320, 80, 8192});
  LsWriter main;
  for (const std::string& l : headerLines(program)) main.add("  ! " + safeComment(l, 32));
  setFrame(main, program.X_FC, "UTOOL[1]");
  setFrame(main, program.X_BU, "UFRAME[1]");
  main.add("  UTOOL_NUM=1");
  main.add("  UFRAME_NUM=1");
  if (parts.size() == 1) {
    writeSteps(program, 0, program.steps.size(), main);
  } else {
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const std::string part = out.program_name + "_" + std::to_string(p + 1);
      main.add("  CALL " + part);
      LsWriter w;
      for (const std::string& l : headerLines(program)) w.add("  ! " + safeComment(l, 32));
      w.add("  UTOOL_NUM=1");
      w.add("  UFRAME_NUM=1");
      writeSteps(program, parts[p].first, parts[p].second, w);
      out.files.push_back({part + ".LS", lsFile(part, "PROPS part", w)});
    }
    out.parts = parts.size();
  }
  out.files.insert(out.files.begin(),
                   {out.program_name + ".LS", lsFile(out.program_name, "PROPS", main)});
  return out;
}

namespace {

// "X = 1.0  mm,  Y = ..." fields of a /POS block as name -> value.
void posFields(const std::string& text, std::map<std::string, double>& f) {
  std::size_t i = 0;
  while ((i = text.find('=', i)) != std::string::npos) {
    std::size_t k = i;
    while (k > 0 && (text[k - 1] == ' ' || text[k - 1] == '\t')) --k;
    std::size_t b = k;
    while (b > 0 && std::isalnum(static_cast<unsigned char>(text[b - 1]))) --b;
    const std::string key = upper(text.substr(b, k - b));
    char* end = nullptr;
    const double v = std::strtod(text.c_str() + i + 1, &end);
    if (end != text.c_str() + i + 1 && !key.empty()) f[key] = v;
    ++i;
  }
}

// Where the reader stands in one LS file (its program, its section, the /POS block open) and
// what the file's /MN has left for /POS to fill in.
struct LsReader {
  ReadProgram& read;
  ReadUnit& unit;
  const std::string& file;
  bool lenient;
  std::string prog{}, section{};
  std::map<std::string, int> move_of{};  // P[i] -> the move waiting for it
  std::map<int, double> pr{};            // PR[91, k]
  std::string block_id{}, block{};
  int block_line = 0;
};

// A J or L move of /MN: it waits for the /POS block of its P[i].
void readMnMove(LsReader& r, int ln, const std::string& ins, const std::string& u) {
  const std::size_t close = ins.find(']');
  std::string id = upper(ins.substr(2, close - 1));
  const std::size_t label = id.find(':');
  if (label != std::string::npos) id = id.substr(0, label) + "]";
  ReadMove rm;
  rm.linear = u[0] == 'L';
  rm.file = r.file;
  rm.line = ln;
  r.unit.proc(r.prog).push_back({static_cast<int>(r.unit.moves.size()), ""});
  r.move_of[id] = static_cast<int>(r.unit.moves.size());
  r.unit.moves.push_back(rm);
}

// A numbered instruction of /MN (t: the line trimmed): moves, calls, tool switches and the
// frames set through PR[91].
void readMnLine(LsReader& r, int ln, const std::string& line, const std::string& t) {
  const std::size_t colon = t.find(':');
  if (colon == std::string::npos) {
    badLine(r.read, r.lenient, r.file, ln, line, "expected a numbered line");
    return;
  }
  std::string ins = trim(t.substr(colon + 1));
  if (!ins.empty() && ins.back() == ';') ins = trim(ins.substr(0, ins.size() - 1));
  const std::string u = upper(ins);
  if (startsWith(u, "!")) {
    ++r.read.comments;
  } else if ((startsWith(u, "J P[") || startsWith(u, "L P["))) {
    readMnMove(r, ln, ins, u);
  } else if (startsWith(u, "CALL ")) {
    r.unit.proc(r.prog).push_back({-1, upper(trim(ins.substr(5)))});
  } else if (startsWith(u, "DO[")) {
    (u.find("=ON") != std::string::npos ? r.read.tool_on : r.read.tool_off)++;
  } else if (startsWith(u, "PR[91,")) {
    const std::size_t eq = u.find('=');
    if (eq == std::string::npos) {
      badLine(r.read, r.lenient, r.file, ln, line, "expected PR[91,k]=value");
      return;
    }
    r.pr[leadingInt(u.c_str() + 6)] = std::strtod(u.c_str() + eq + 1, nullptr);
  } else if (startsWith(u, "UTOOL[1]=PR[91]") || startsWith(u, "UFRAME[1]=PR[91]")) {
    Iso3 X = Iso3::Identity();
    X.translation() = Vec3(r.pr[1], r.pr[2], r.pr[3]) / 1000.0;
    X.linear() = rotationFromZyx(r.pr[6] * kDeg, r.pr[5] * kDeg, r.pr[4] * kDeg);
    (u[1] == 'T' ? r.read.X_FC : r.read.X_BU) = X;
  } else if (!(startsWith(u, "UTOOL_NUM") || startsWith(u, "UFRAME_NUM") ||
               startsWith(u, "PR[91]=LPOS") || u.empty())) {
    skipLine(r.read, r.file, ln, line);
  }
}

// A closed /POS block into the move that waits for it: CONFIG's flags, then joints or a pose.
void readPosBlock(LsReader& r, ReadMove& rm) {
  std::map<std::string, double> f;
  const std::size_t cfg = r.block.find("CONFIG");
  std::string rest = r.block;
  if (cfg != std::string::npos) {
    const std::size_t q1 = r.block.find('\'', cfg), q2 = r.block.find('\'', q1 + 1);
    const std::string c = upper(r.block.substr(q1 + 1, q2 - q1 - 1));
    std::vector<double> turns;
    const std::size_t comma = c.find(',');
    parseNumbers(c.substr(comma + 1), turns);
    rm.flags = {c.find('F') != std::string::npos ? 1 : 0, c.find('D') != std::string::npos ? 1 : 0,
                c.find('B') != std::string::npos ? 1 : 0};
    for (double v : turns) rm.flags.push_back(wholeNumber(v, 1 << 20));
    rm.has_flags = true;
    rest = r.block.substr(0, cfg) + r.block.substr(q2 + 1);
  }
  posFields(rest, f);
  if (f.count("J1")) {
    rm.joint_target = true;
    int n = 0;
    while (f.count("J" + std::to_string(n + 1))) ++n;
    rm.q.resize(n);
    for (int j = 0; j < n; ++j) rm.q[j] = f["J" + std::to_string(j + 1)] * kDeg;
    rm.has_flags = false;
  } else if (f.count("X") && f.count("W")) {
    rm.X_RC.translation() = Vec3(f["X"], f["Y"], f["Z"]) / 1000.0;
    rm.X_RC.linear() = rotationFromZyx(f["R"] * kDeg, f["P"] * kDeg, f["W"] * kDeg);
  } else {
    badLine(r.read, r.lenient, r.file, r.block_line, r.block, "a position without values");
  }
}

// A line of /POS (t: the line trimmed): a block's head P[n]{, its text, or its end };.
void readPosLine(LsReader& r, int ln, const std::string& line, const std::string& t) {
  if (r.block_id.empty()) {
    const std::size_t brace = t.find('{');
    if (!startsWith(t, "P[") || brace == std::string::npos) {
      badLine(r.read, r.lenient, r.file, ln, line, "expected P[n]{");
      return;
    }
    r.block_id = upper(t.substr(0, t.find(']') + 1));
    const std::size_t label = r.block_id.find(':');
    if (label != std::string::npos) r.block_id = r.block_id.substr(0, label) + "]";
    r.block.clear();
    r.block_line = ln;
  } else if (t == "};") {
    const auto it = r.move_of.find(r.block_id);
    if (it != r.move_of.end()) readPosBlock(r, r.unit.moves[static_cast<std::size_t>(it->second)]);
    r.block_id.clear();
  } else {
    r.block += " " + t;
  }
}

// One line of an LS file: a program's name, a section's head, or a line of /MN or /POS.
void readLsLine(LsReader& r, int ln, const std::string& line) {
  const std::string t = trim(line);
  if (t.empty()) return;
  if (startsWith(t, "/PROG")) {
    r.prog = upper(trim(t.substr(5)));
    r.unit.proc(r.prog);
    return;
  }
  if (t[0] == '/') {
    r.section = upper(t);
    return;
  }
  if (r.section == "/MN") {
    readMnLine(r, ln, line, t);
  } else if (r.section == "/POS") {
    readPosLine(r, ln, line, t);
  }
}

// The procedures without their moves to positions that never came.
ReadUnit knownMoves(const ReadUnit& unit, ReadProgram& read) {
  // A move whose position never came (a register move such as PR[1], or a missing /POS) is
  // not a motion the reader knows.
  ReadUnit known;
  known.procs = unit.procs;
  for (auto& p : known.procs) {
    std::vector<ReadEvent> kept;
    for (const ReadEvent& e : p.second) {
      if (e.move >= 0) {
        const ReadMove& rm = unit.moves[static_cast<std::size_t>(e.move)];
        if (!rm.joint_target && rm.X_RC.isApprox(Iso3::Identity()) && !rm.has_flags) {
          skipLine(read, rm.file, rm.line, "a move to a position the file does not hold");
          continue;
        }
      }
      kept.push_back(e);
    }
    p.second = kept;
  }
  known.moves = unit.moves;
  return known;
}

}  // namespace

ReadProgram readFanuc(const std::vector<ExportFile>& files, bool lenient) {
  ReadProgram read;
  ReadUnit unit;
  for (const ExportFile& file : files) {
    const auto lines = splitLines(file.text);
    LsReader r{read, unit, file.name, lenient};
    for (std::size_t i = 0; i < lines.size(); ++i) readLsLine(r, static_cast<int>(i + 1), lines[i]);
  }
  if (!unit.procs.empty()) read.name = unit.procs.front().first;
  const ReadUnit known = knownMoves(unit, read);
  expandCalls(known, read.name, read);
  return read;
}

namespace {

// CONFIG: flip, up, front, and the turn numbers of axes 1, 4 and 6.
std::vector<int> fanucFlags(const Eigen::VectorXd& q, const ArmConfig& c) {
  return {c.noflip ? 0 : 1,
          c.up ? 0 : 1,
          c.front ? 0 : 1,
          turnNumber(jointOr0(q, 0)),
          turnNumber(jointOr0(q, 3)),
          turnNumber(jointOr0(q, 5))};
}

}  // namespace

// The language's row in the table (languages.cpp). Its limits: what the controller's manual
// states, and where it states none, a bound of ours that the controller loads easily.
// FANUC LS: 9,999 lines, position ids up to 32,766, names of 36 characters.
const LanguageSpec& fanucLanguage() {
  static const LanguageSpec spec = {"fanuc",    {36, 9999, 32766, 4 * kMiB, 0},
                                    writeFanuc, readFanuc,
                                    fanucFlags, flipUpFrontBranch};
  return spec;
}

}  // namespace props::exporting
