#pragma once
// What the six writers and readers share (internal to twin/export): numbers written to the
// decimals that hold 1e-6 m and 1e-6 rad after reading back, names and comments made safe,
// Euler angles that stay exact at pitch +-90 degrees, the split into parts, and line reading.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "twin/export/export.h"

namespace props::exporting {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr std::size_t kMiB = 1024 * 1024;

// The flags' pieces: floor(q / 90 deg), ABB's quadrant of a joint; FANUC's turn number (0 for
// [-180, 180), 1 for [180, 540), -1 below); 1 beyond half a turn either way, else 0.
int quadrant(double q);
int turnNumber(double q);
int beyondHalfTurn(double q);
// The branch of flags that begin flip, up, front (0 each: no flip, up, front), FANUC's CONFIG
// and INFORM's type word; nullopt with fewer than three.
std::optional<ArmConfig> flipUpFrontBranch(const std::vector<int>& flags);
// q[j], 0 for a joint the arm does not have.
inline double jointOr0(const Eigen::VectorXd& q, int j) {
  return j < q.size() ? q[j] : 0.0;
}

// Fixed decimals, no "-0". Millimetres to 6 decimals (5e-10 m), degrees to 8 (2e-10 rad),
// metres to 9, radians and quaternions to 12.
std::string fixed(double value, int decimals);
inline std::string mm(double metres) {
  return fixed(metres * 1000.0, 6);
}
inline std::string deg(double radians) {
  return fixed(radians / kDeg, 8);
}

// R = Rz(a) Ry(b) Rx(c): KUKA's A, B, C; FANUC's R, P, W and INFORM's Rz, Ry, Rx; Nachi's yaw,
// pitch, roll. b in [-90, 90] degrees; at b = +-90 the c folded into a.
Vec3 zyxFromRotation(const Mat3& R);  // (a, b, c), radians
Mat3 rotationFromZyx(double a, double b, double c);
// "x,y,z,rx,ry,rz": mm and degrees, R = Rz(rz) Ry(ry) Rx(rx) (INFORM's and Nachi's order), and
// back from those six numbers.
std::string xyzRxRyRz(const Iso3& X);
Iso3 poseFromXyzRxRyRz(const std::vector<double>& v);

// `raw` as an identifier: ASCII letters, digits and '_' (every other character, a newline or a
// byte of a non-ASCII letter, becomes '_', runs of '_' one), starting with a letter (`prefix`
// otherwise), upper case when `upper`, at most `max_chars` long; `fallback` when nothing is left;
// a reserved word of any of the languages (DEFAULT, END, MODULE...) with "_PRG" after it.
std::string safeIdentifier(const std::string& raw, std::size_t max_chars, bool upper,
                           const std::string& fallback = "PROPS");
// `raw` as comment text: printable ASCII letters, digits, spaces and ".,:=+-/()#%_" only (no
// quote, semicolon, brace, bracket, exclamation mark or control character of any language),
// at most `max_chars`.
std::string safeComment(const std::string& raw, std::size_t max_chars = 72);

// What each step costs a language's file at most: a joint move, a linear move (lines, bytes),
// any other step one line of at most 128 bytes, and a part's frame (header, declarations).
struct StepCost {
  std::size_t joint_lines = 1, joint_bytes = 256;
  std::size_t linear_lines = 1, linear_bytes = 256;
  std::size_t fixed_lines = 60, fixed_bytes = 8192;
};

// The steps of `program` cut into parts that stay within the language's limits (lines, bytes
// and positions a file, settings.max_moves_per_part) by the costs given; one part when it fits.
// Each part's [begin, end) range of steps; a comment or tool switch stays with the move after it.
std::vector<std::pair<std::size_t, std::size_t>> splitSteps(const RobotProgram& program,
                                                            const LanguageLimits& limits,
                                                            const ExportSettings& settings,
                                                            const StepCost& cost);

// The blending zone the program's polish moves use, mm (the first blending move's; 0.5 when
// none blends): the one zone KRL's $APO.CDIS and RAPID's zPolish declare.
double blendZoneMm(const RobotProgram& program);

// The header text every file starts with (each language wraps it in its comment syntax):
// the program's header and validation, cut into lines of safe comment text.
std::vector<std::string> headerLines(const RobotProgram& program);

// Lines of a file (CR LF or LF), without their ends.
std::vector<std::string> splitLines(const std::string& text);
std::string trim(const std::string& s);
std::string upper(std::string s);
bool startsWith(const std::string& s, const std::string& prefix);

// Numbers separated by commas (and spaces) in `s`; false when one is not a number.
bool parseNumbers(const std::string& s, std::vector<double>& out);

// A number read as a flag or an index: its value when it is a whole number within +-1e6 (a
// double outside int's range converts to nothing defined), else `fallback`.
int wholeNumber(double v, int fallback = 0);
// The leading integer of `s` (strtol, clamped to +-1e6); 0 when there is none.
int leadingInt(const char* s);

// Counts lines, checks every file against the language's limits (a violation is our bug).
void finishExport(ExportedProgram& out, const LanguageLimits& limits);

// The reader's bookkeeping of a line it does not know.
void skipLine(ReadProgram& read, const std::string& file, int line, const std::string& text);
// A malformed line the reader knows: InputError, or skipped when lenient.
void badLine(ReadProgram& read, bool lenient, const std::string& file, int line,
             const std::string& text, const std::string& what);

// A reader's procedures before they are put in running order: each a list of its moves and the
// procedures it calls, in order; expandCalls walks them from `entry` (calls of procedures it
// does not hold, such as a controller's own routines, are skipped).
struct ReadEvent {
  int move = -1;     // index into ReadUnit::moves, or
  std::string call;  // a call
};
struct ReadUnit {
  std::vector<ReadMove> moves;
  std::vector<std::pair<std::string, std::vector<ReadEvent>>> procs;  // in the order read
  std::vector<ReadEvent>& proc(const std::string& name);
};
// The moves in running order into `read.moves`; the entry's calls into `read.calls`. A
// recursive call, or one nested deeper than 16, is skipped.
void expandCalls(const ReadUnit& unit, const std::string& entry, ReadProgram& read);

// Each language's writer and reader (one file each).
ExportedProgram writeNachi(const RobotProgram& program, const ExportSettings& settings);
ReadProgram readNachi(const std::vector<ExportFile>& files, bool lenient);
ExportedProgram writeKrl(const RobotProgram& program, const ExportSettings& settings);
ReadProgram readKrl(const std::vector<ExportFile>& files, bool lenient);
ExportedProgram writeRapid(const RobotProgram& program, const ExportSettings& settings);
ReadProgram readRapid(const std::vector<ExportFile>& files, bool lenient);
ExportedProgram writeFanuc(const RobotProgram& program, const ExportSettings& settings);
ReadProgram readFanuc(const std::vector<ExportFile>& files, bool lenient);
ExportedProgram writeInform(const RobotProgram& program, const ExportSettings& settings);
ReadProgram readInform(const std::vector<ExportFile>& files, bool lenient);
ExportedProgram writeUrscript(const RobotProgram& program, const ExportSettings& settings);
ReadProgram readUrscript(const std::vector<ExportFile>& files, bool lenient);

// INFORM's pulses per degree for a robot of `dof` axes (the settings', else 1000 each).
std::vector<double> informPulsesPerDeg(const ExportSettings& settings, int dof);

}  // namespace props::exporting
