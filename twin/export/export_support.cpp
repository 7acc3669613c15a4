#include "twin/export/export_support.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "twin/core/error.h"

namespace props::exporting {

int quadrant(double q) {
  return static_cast<int>(std::floor(q / (kPi / 2.0) + 1e-12));
}
int turnNumber(double q) {
  return static_cast<int>(std::floor((q + kPi) / (2.0 * kPi) + 1e-12));
}
int beyondHalfTurn(double q) {
  return std::abs(q) > kPi ? 1 : 0;
}

std::optional<ArmConfig> flipUpFrontBranch(const std::vector<int>& f) {
  if (f.size() < 3) return std::nullopt;
  ArmConfig c;
  c.noflip = f[0] == 0, c.up = f[1] == 0, c.front = f[2] == 0;
  return c;
}

std::string fixed(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s = buf;
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

Vec3 zyxFromRotation(const Mat3& R) {
  const double cb = std::hypot(R(0, 0), R(1, 0));
  const double b = std::atan2(-R(2, 0), cb);
  if (cb < 1e-12) return Vec3(std::atan2(-R(0, 1), R(1, 1)), b, 0.0);
  return Vec3(std::atan2(R(1, 0), R(0, 0)), b, std::atan2(R(2, 1), R(2, 2)));
}

Mat3 rotationFromZyx(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Vec3::UnitZ()) * Eigen::AngleAxisd(b, Vec3::UnitY()) *
          Eigen::AngleAxisd(c, Vec3::UnitX()))
      .toRotationMatrix();
}

std::string xyzRxRyRz(const Iso3& X) {
  const Vec3 zyx = zyxFromRotation(X.linear());
  const Vec3 p = X.translation();
  return mm(p.x()) + "," + mm(p.y()) + "," + mm(p.z()) + "," + deg(zyx[2]) + "," + deg(zyx[1]) +
         "," + deg(zyx[0]);
}

Iso3 poseFromXyzRxRyRz(const std::vector<double>& v) {
  PROPS_DEMAND(v.size() >= 6);
  Iso3 X = Iso3::Identity();
  X.translation() = Vec3(v[0], v[1], v[2]) / 1000.0;
  X.linear() = rotationFromZyx(v[5] * kDeg, v[4] * kDeg, v[3] * kDeg);
  return X;
}

std::string safeIdentifier(const std::string& raw, std::size_t max_chars, bool upper_case,
                           const std::string& fallback) {
  std::string s;
  for (unsigned char c : raw) {
    const bool ok = c < 128 && std::isalnum(c);
    if (ok) {
      s += upper_case ? static_cast<char>(std::toupper(c)) : static_cast<char>(c);
    } else if (!s.empty() && s.back() != '_') {
      s += '_';
    }
  }
  while (!s.empty() && s.back() == '_') s.pop_back();
  if (s.empty()) s = fallback;
  if (!std::isalpha(static_cast<unsigned char>(s[0]))) s = fallback.substr(0, 1) + s;
  // A reserved word of one of the languages (RAPID and KRL reserve DEFAULT) gets a suffix.
  static const std::vector<std::string> reserved = {
      "AND",    "CALL",      "CASE",    "CONST",   "DECL",     "DEF",    "DEFAULT", "DEFDAT",
      "DEFFCT", "DO",        "ELSE",    "ELSEIF",  "END",      "ENDDAT", "ENDFOR",  "ENDFUNC",
      "ENDIF",  "ENDMODULE", "ENDPROC", "ENDTRAP", "ENDWHILE", "EXIT",   "FALSE",   "FOR",
      "FROM",   "FUNC",      "GLOBAL",  "GOTO",    "IF",       "JMP",    "LBL",     "LOCAL",
      "LOOP",   "MAIN",      "MOD",     "MODULE",  "NOP",      "NOT",    "OR",      "PERS",
      "PROC",   "REPEAT",    "RETURN",  "RUN",     "SWITCH",   "TEST",   "THEN",    "THREAD",
      "TO",     "TRAP",      "TRUE",    "UNTIL",   "VAR",      "WAIT",   "WHILE",   "XOR"};
  if (s.size() > max_chars) s.resize(max_chars);
  while (s.size() > 1 && s.back() == '_') s.pop_back();
  if (std::find(reserved.begin(), reserved.end(), upper(s)) != reserved.end()) {
    s = s.substr(0, std::min(s.size(), max_chars - 4)) + (upper_case ? "_PRG" : "_prg");
  }
  return s;
}

std::string safeComment(const std::string& raw, std::size_t max_chars) {
  static const std::string allowed = " .,:=+-/()#%_";
  std::string s;
  for (unsigned char c : raw) {
    if (s.size() >= max_chars) break;
    if ((c < 128 && std::isalnum(c)) || allowed.find(static_cast<char>(c)) != std::string::npos) {
      s += static_cast<char>(c);
    } else if (!s.empty() && s.back() != ' ') {
      s += ' ';
    }
  }
  return trim(s);
}

std::vector<std::pair<std::size_t, std::size_t>> splitSteps(const RobotProgram& program,
                                                            const LanguageLimits& limits,
                                                            const ExportSettings& settings,
                                                            const StepCost& cost) {
  PROPS_DEMAND(cost.fixed_lines < limits.max_lines && cost.fixed_bytes < limits.max_file_bytes);
  std::size_t max_moves = limits.max_positions > 0 ? limits.max_positions : SIZE_MAX;
  if (settings.max_moves_per_part > 0) max_moves = std::min(max_moves, settings.max_moves_per_part);
  std::vector<std::pair<std::size_t, std::size_t>> parts;
  std::size_t begin = 0, moves = 0, lines = cost.fixed_lines, bytes = cost.fixed_bytes;
  const auto& steps = program.steps;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    std::size_t l = 1, b = 128;
    if (steps[i].type == ProgramStep::Type::kMove) {
      const bool joint = program.moves[static_cast<std::size_t>(steps[i].move)].joint;
      l = joint ? cost.joint_lines : cost.linear_lines;
      b = joint ? cost.joint_bytes : cost.linear_bytes;
    }
    const bool is_move = steps[i].type == ProgramStep::Type::kMove;
    if (lines + l > limits.max_lines || bytes + b > limits.max_file_bytes ||
        (is_move && moves == max_moves)) {
      // The part ends before the comments and switches that lead into this step.
      std::size_t cut = i;
      while (cut > begin && steps[cut - 1].type != ProgramStep::Type::kMove) --cut;
      PROPS_DEMAND(cut > begin);  // a part holds at least one move
      parts.emplace_back(begin, cut);
      begin = cut, moves = 0, lines = cost.fixed_lines, bytes = cost.fixed_bytes;
      for (std::size_t k = cut; k < i; ++k) lines += 1, bytes += 128;
    }
    lines += l, bytes += b;
    if (is_move) ++moves;
  }
  parts.emplace_back(begin, steps.size());
  return parts;
}

double blendZoneMm(const RobotProgram& program) {
  for (const ProgramMove& m : program.moves) {
    if (m.zone_m > 0.0) return m.zone_m * 1000.0;
  }
  return 0.5;
}

std::vector<std::string> headerLines(const RobotProgram& program) {
  std::vector<std::string> lines;
  lines.push_back(program.validated ? "validated" : "NOT VALIDATED: " + program.validation);
  std::string h = program.header;
  while (!h.empty()) {
    const std::size_t cut = h.find('\n');
    lines.push_back(safeComment(h.substr(0, cut)));
    h = cut == std::string::npos ? "" : h.substr(cut + 1);
  }
  for (auto& l : lines) l = safeComment(l);
  lines.erase(std::remove(lines.begin(), lines.end(), std::string()), lines.end());
  return lines;
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  return lines;
}

std::string trim(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const std::size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

bool parseNumbers(const std::string& s, std::vector<double>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ',' || s[i] == ' ' || s[i] == '\t')) ++i;
    if (i >= s.size()) break;
    const char* begin = s.c_str() + i;
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end == begin || !std::isfinite(v)) return false;
    out.push_back(v);
    i += static_cast<std::size_t>(end - begin);
    if (i < s.size() && s[i] != ',' && s[i] != ' ' && s[i] != '\t') return false;
  }
  return true;
}

int wholeNumber(double v, int fallback) {
  if (!(std::abs(v) <= 1e6) || v != std::floor(v)) return fallback;
  return static_cast<int>(v);
}

int leadingInt(const char* s) {
  const long v = std::strtol(s, nullptr, 10);
  return static_cast<int>(std::clamp<long>(v, -1000000, 1000000));
}

void finishExport(ExportedProgram& out, const LanguageLimits& limits) {
  out.lines = 0;
  std::size_t total = 0;
  for (const ExportFile& f : out.files) {
    const std::size_t lines =
        static_cast<std::size_t>(std::count(f.text.begin(), f.text.end(), '\n'));
    PROPS_DEMAND(lines <= limits.max_lines);
    PROPS_DEMAND(f.text.size() <= limits.max_file_bytes);
    out.lines += lines;
    total += f.text.size();
  }
  if (limits.max_total_bytes > 0 && total > limits.max_total_bytes) {
    out.warnings.push_back("the program is " + std::to_string(total / 1024) +
                           " KiB, more than the controller's " +
                           std::to_string(limits.max_total_bytes / 1024) +
                           " KiB of program memory: load its parts in turn");
  }
}

void skipLine(ReadProgram& read, const std::string& file, int line, const std::string& text) {
  ++read.skipped;
  if (read.skipped_examples.size() < 8) {
    read.skipped_examples.push_back(file + ":" + std::to_string(line) + ": " + trim(text));
  }
}

void badLine(ReadProgram& read, bool lenient, const std::string& file, int line,
             const std::string& text, const std::string& what) {
  if (lenient) {
    skipLine(read, file, line, text);
    return;
  }
  throw InputError(placeIn(file, line) + ": " + what + ": " + trim(text).substr(0, 120));
}

std::vector<ReadEvent>& ReadUnit::proc(const std::string& name) {
  for (auto& p : procs) {
    if (p.first == name) return p.second;
  }
  procs.emplace_back(name, std::vector<ReadEvent>());
  return procs.back().second;
}

namespace {

void expandInto(const ReadUnit& unit, const std::string& name, ReadProgram& read,
                std::vector<std::string>& stack) {
  for (const auto& p : unit.procs) {
    if (p.first != name) continue;
    stack.push_back(name);
    for (const ReadEvent& e : p.second) {
      if (e.move >= 0) {
        read.moves.push_back(unit.moves[static_cast<std::size_t>(e.move)]);
      } else if (std::find(stack.begin(), stack.end(), e.call) != stack.end() ||
                 stack.size() > 16) {
        skipLine(read, name, 0, "a recursive or too deeply nested call of " + e.call);
      } else {
        if (stack.size() == 1) read.calls.push_back(e.call);
        expandInto(unit, e.call, read, stack);
      }
    }
    stack.pop_back();
    return;
  }
}

}  // namespace

void expandCalls(const ReadUnit& unit, const std::string& entry, ReadProgram& read) {
  std::vector<std::string> stack;
  expandInto(unit, entry, read, stack);
}

std::vector<double> informPulsesPerDeg(const ExportSettings& settings, int dof) {
  if (!settings.inform_pulses_per_deg.empty()) {
    PROPS_DEMAND(static_cast<int>(settings.inform_pulses_per_deg.size()) == dof);
    return settings.inform_pulses_per_deg;
  }
  return std::vector<double>(static_cast<std::size_t>(dof), 1000.0);
}

}  // namespace props::exporting
