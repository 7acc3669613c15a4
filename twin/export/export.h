#pragma once
// Robot programs in six controller languages, and readers that prove them (issue 17). Only this
// layer knows the languages. A writer turns a RobotProgram (twin/core/robot_program.h) into its
// files, split into numbered parts that a main program calls in order whenever one file would
// pass a limit of its controller (lines, positions, bytes); a reader reads those files back
// (declarations, positions, motion instructions, calls) and, given a program written by others,
// parses the motion instructions it knows and counts the rest as skipped.
//
// verifyExport decodes every read-back target as the controller would: a joint target is its
// joints; a Cartesian target of a linear move is its pose (in its work object) solved on from the
// joints before it (a controller moves continuously), its flags checked against the decoded
// joints; with VerifyOptions::flags_only, from the pose and the flags alone (the branch they
// name, inside the turn windows they name). Each language's flags are computed from our joints
// by configFlags, so decoding gives back the good path's joints.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "twin/core/robot_program.h"

namespace props {

// A controller language: its row in the table of languages (languages.cpp), each row a
// LanguageSpec defined in the language's own file. Compared by identity.
struct LanguageSpec;
using Language = const LanguageSpec*;
// The table, in its order: nachi, krl, rapid, fanuc, inform, urscript. The scenario loader, the
// command line and the fuzzers take the names from it.
const std::vector<Language>& allLanguages();
const char* toString(Language language);
// The language of that name; false (and `language` untouched) for any other name.
bool languageFrom(const std::string& name, Language& language);
// The names in the table's order, joined by ", " and the last by `last`.
std::string languageNameList(const char* last = ", ");

// What one controller holds, as each writer states it (docs/manual.md, "Robot programs").
struct LanguageLimits {
  std::size_t max_name_chars = 0;   // program and part names
  std::size_t max_lines = 0;        // per file
  std::size_t max_positions = 0;    // position records per part
  std::size_t max_file_bytes = 0;   // per file
  std::size_t max_total_bytes = 0;  // the whole program (0: none stated): a warning, not a split
};
const LanguageLimits& limitsOf(Language language);

struct ExportSettings {
  // INFORM: pulses per degree of each axis (the robot's export settings, robot.export); empty:
  // 1000 for every axis, said in the file's header.
  std::vector<double> inform_pulses_per_deg;
  // Moves per part (0: as many as the limits allow): tests use small parts.
  std::size_t max_moves_per_part = 0;
};

struct ExportFile {
  std::string name;  // a safe file name, no folder
  std::string text;
};

struct ExportedProgram {
  Language language = nullptr;
  std::string program_name;  // as the language has it
  std::vector<ExportFile> files;
  std::size_t parts = 0;  // numbered parts the main program calls (0: all in one)
  std::size_t lines = 0;  // over every file
  std::vector<std::string> warnings;
};

ExportedProgram writeProgram(Language language, const RobotProgram& program,
                             const ExportSettings& settings = {});

// A motion instruction read back.
struct ReadMove {
  bool joint_target = false;  // the target is joints (q), else a pose (X_RC in frame `in_wobj`)
  bool linear = false;        // linear interpolation (else joint interpolation)
  Eigen::VectorXd q;          // joint target, radians
  Iso3 X_RC = Iso3::Identity();
  bool in_wobj = true;     // X_RC in the work object; false: in the robot's base frame
  std::vector<int> flags;  // the configuration flags as written
  bool has_flags = false;
  std::string file;
  int line = 0;
};

struct ReadProgram {
  std::string name;
  std::vector<std::string> calls;  // the parts the main program calls, in order
  std::vector<ReadMove> moves;     // in the order they run (the parts' expanded)
  std::optional<Iso3> X_FC;        // the tool's TCP on the flange, when declared
  std::optional<Iso3> X_BU;        // the work object, when declared
  std::optional<double> tool_mass_kg;
  int tool_on = 0, tool_off = 0;  // outputs switched on and off
  int comments = 0;
  int skipped = 0;                            // lines the reader does not know
  std::vector<std::string> skipped_examples;  // the first few, "file:line: text"
};

// One controller language, as its file defines it: the name, the limits its writer keeps, its
// writer and reader, its configuration flags and the branch they name. Adding a language is a
// file that defines its spec and a line in the table (languages.cpp).
struct LanguageSpec {
  const char* name;  // scenario outputs.export, --lang, the export folder
  LanguageLimits limits;
  ExportedProgram (*write)(const RobotProgram& program, const ExportSettings& settings);
  ReadProgram (*read)(const std::vector<ExportFile>& files, bool lenient);
  // The configuration flags of joints q on branch `config`, and the branch flags name (nullopt:
  // they name none).
  std::vector<int> (*flags)(const Eigen::VectorXd& q, const ArmConfig& config);
  std::optional<ArmConfig> (*branch)(const std::vector<int>& flags);
  // The flags one a bit, where one flag packs several (KRL's S and T); null: one a flag.
  std::vector<int> (*flag_bits)(const std::vector<int>& flags) = nullptr;
  // The coarsest joint step the program can write (INFORM's pulses), half of it; null: none.
  double (*joint_quantum_rad)(const ExportSettings& settings, int dof) = nullptr;
};

// Reads files of `language`: the first is the main program (or the only file). Throws
// InputError naming the file and line where a line the reader claims to know is malformed;
// with `lenient` (programs written by others) such a line is skipped instead.
ReadProgram readProgram(Language language, const std::vector<ExportFile>& files,
                        bool lenient = false);

// The configuration flags of a language for joints q on branch `config` (empty for URScript,
// whose controller chooses the solution nearest the current joints).
std::vector<int> configFlags(Language language, const Eigen::VectorXd& q,
                             const std::optional<ArmConfig>& config);

struct ExportCheck {
  std::size_t points = 0;  // motion instructions read back
  double max_pos_err_m = 0.0;
  double max_rot_err_rad = 0.0;
  double max_joint_err_rad = 0.0;
  double joint_quantum_rad = 0.0;  // INFORM pulses: half a pulse of the coarsest axis
  std::size_t config_mismatches = 0;
  std::size_t count_mismatch = 0;     // moves written minus moves read, when they differ
  std::vector<std::string> problems;  // the first few, for the message
  bool ok(double pos_tol = 1e-6, double rot_tol = 1e-6, double joint_tol = 1e-6) const;
};

struct VerifyOptions {
  // Decode every Cartesian target from its pose and flags alone (the flags' branch, from the
  // middle of the joint ranges, into their turn windows), not on from the joints before.
  bool flags_only = false;
};

// Each read-back move against the program's, in order: poses (X_BU X_RC against X_BC), joints
// (decoded as above) and flags.
ExportCheck verifyExport(Language language, const RobotProgram& program, const ReadProgram& read,
                         const KinematicChain& chain, const ExportSettings& settings = {},
                         const VerifyOptions& options = {});

}  // namespace props
