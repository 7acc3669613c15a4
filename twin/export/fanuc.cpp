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
          const std::vector<int> f = configFlags(Language::kFanuc, m.q, m.config);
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
  const LanguageLimits& limits = limitsOf(Language::kFanuc);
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

}  // namespace

ReadProgram readFanuc(const std::vector<ExportFile>& files, bool lenient) {
  ReadProgram read;
  ReadUnit unit;
  for (const ExportFile& file : files) {
    const auto lines = splitLines(file.text);
    std::string prog, section;
    std::vector<std::pair<std::string, int>> pending;  // moves waiting for their /POS: id, index
    std::map<std::string, int> move_of;                // P[i] -> the move waiting for it
    std::map<int, double> pr;                          // PR[91, k]
    std::string block_id, block;
    int block_line = 0;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const int ln = static_cast<int>(i + 1);
      const std::string t = trim(lines[i]);
      if (t.empty()) continue;
      if (startsWith(t, "/PROG")) {
        prog = upper(trim(t.substr(5)));
        unit.proc(prog);
        continue;
      }
      if (t[0] == '/') {
        section = upper(t);
        continue;
      }
      if (section == "/MN") {
        const std::size_t colon = t.find(':');
        if (colon == std::string::npos) {
          badLine(read, lenient, file.name, ln, lines[i], "expected a numbered line");
          continue;
        }
        std::string ins = trim(t.substr(colon + 1));
        if (!ins.empty() && ins.back() == ';') ins = trim(ins.substr(0, ins.size() - 1));
        const std::string u = upper(ins);
        if (startsWith(u, "!")) {
          ++read.comments;
        } else if ((startsWith(u, "J P[") || startsWith(u, "L P["))) {
          const std::size_t close = ins.find(']');
          std::string id = upper(ins.substr(2, close - 1));
          const std::size_t label = id.find(':');
          if (label != std::string::npos) id = id.substr(0, label) + "]";
          ReadMove rm;
          rm.linear = u[0] == 'L';
          rm.file = file.name;
          rm.line = ln;
          unit.proc(prog).push_back({static_cast<int>(unit.moves.size()), ""});
          move_of[id] = static_cast<int>(unit.moves.size());
          unit.moves.push_back(rm);
        } else if (startsWith(u, "CALL ")) {
          unit.proc(prog).push_back({-1, upper(trim(ins.substr(5)))});
        } else if (startsWith(u, "DO[")) {
          (u.find("=ON") != std::string::npos ? read.tool_on : read.tool_off)++;
        } else if (startsWith(u, "PR[91,")) {
          const std::size_t eq = u.find('=');
          if (eq == std::string::npos) {
            badLine(read, lenient, file.name, ln, lines[i], "expected PR[91,k]=value");
            continue;
          }
          pr[leadingInt(u.c_str() + 6)] = std::strtod(u.c_str() + eq + 1, nullptr);
        } else if (startsWith(u, "UTOOL[1]=PR[91]") || startsWith(u, "UFRAME[1]=PR[91]")) {
          Iso3 X = Iso3::Identity();
          X.translation() = Vec3(pr[1], pr[2], pr[3]) / 1000.0;
          X.linear() = rotationFromZyx(pr[6] * kDeg, pr[5] * kDeg, pr[4] * kDeg);
          (u[1] == 'T' ? read.X_FC : read.X_BU) = X;
        } else if (!(startsWith(u, "UTOOL_NUM") || startsWith(u, "UFRAME_NUM") ||
                     startsWith(u, "PR[91]=LPOS") || u.empty())) {
          skipLine(read, file.name, ln, lines[i]);
        }
      } else if (section == "/POS") {
        if (block_id.empty()) {
          const std::size_t brace = t.find('{');
          if (!startsWith(t, "P[") || brace == std::string::npos) {
            badLine(read, lenient, file.name, ln, lines[i], "expected P[n]{");
            continue;
          }
          block_id = upper(t.substr(0, t.find(']') + 1));
          const std::size_t label = block_id.find(':');
          if (label != std::string::npos) block_id = block_id.substr(0, label) + "]";
          block.clear();
          block_line = ln;
        } else if (t == "};") {
          const auto it = move_of.find(block_id);
          if (it != move_of.end()) {
            ReadMove& rm = unit.moves[static_cast<std::size_t>(it->second)];
            std::map<std::string, double> f;
            const std::size_t cfg = block.find("CONFIG");
            std::string rest = block;
            if (cfg != std::string::npos) {
              const std::size_t q1 = block.find('\'', cfg), q2 = block.find('\'', q1 + 1);
              const std::string c = upper(block.substr(q1 + 1, q2 - q1 - 1));
              std::vector<double> turns;
              const std::size_t comma = c.find(',');
              parseNumbers(c.substr(comma + 1), turns);
              rm.flags = {c.find('F') != std::string::npos ? 1 : 0,
                          c.find('D') != std::string::npos ? 1 : 0,
                          c.find('B') != std::string::npos ? 1 : 0};
              for (double v : turns) rm.flags.push_back(wholeNumber(v, 1 << 20));
              rm.has_flags = true;
              rest = block.substr(0, cfg) + block.substr(q2 + 1);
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
              badLine(read, lenient, file.name, block_line, block, "a position without values");
            }
          }
          block_id.clear();
        } else {
          block += " " + t;
        }
      }
    }
  }
  if (!unit.procs.empty()) read.name = unit.procs.front().first;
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
  expandCalls(known, read.name, read);
  return read;
}

}  // namespace props::exporting
