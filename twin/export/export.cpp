#include "twin/export/export.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "twin/core/error.h"
#include "twin/core/ik.h"
#include "twin/export/export_support.h"

namespace props {

using namespace exporting;

namespace {

struct LanguageEntry {
  Language language;
  const char* name;
  LanguageLimits limits;
};

constexpr std::size_t kMiB = 1024 * 1024;

// The limits each writer keeps (docs/manual.md, "Robot programs"): what the controllers'
// manuals and the issue state, and where they state none, a bound of ours that a controller
// loads easily.
const std::vector<LanguageEntry>& entries() {
  static const std::vector<LanguageEntry> e = {
      // Nachi AX/FD: program numbers 1-9999 (file ROBOT-A.NNN), at most 9,999 steps a program.
      {Language::kNachi, "nachi", {8, 9999, 9999, 1 * kMiB, 0}},
      // KUKA KRL: names of 24 characters; a KRC4 holds about 4 MB of modules; 2,000 points a
      // module pair (.src + .dat) keeps each well under 1 MiB.
      {Language::kKrl, "krl", {24, 20000, 2000, 1 * kMiB, 4 * kMiB}},
      // ABB RAPID: identifiers of 32 characters; 5,000 robtargets a module.
      {Language::kRapid, "rapid", {32, 20000, 5000, 2 * kMiB, 0}},
      // FANUC LS: 9,999 lines, position ids up to 32,766, names of 36 characters.
      {Language::kFanuc, "fanuc", {36, 9999, 32766, 4 * kMiB, 0}},
      // Yaskawa INFORM: job names of 8 characters, C00000-C09998, 9,999 lines a job.
      {Language::kInform, "inform", {8, 9999, 9999, 2 * kMiB, 0}},
      // URScript: one file; each part a function of at most 5,000 moves.
      {Language::kUrscript, "urscript", {64, 4000000, 5000, 512 * kMiB, 0}},
  };
  return e;
}

const LanguageEntry& entry(Language language) {
  for (const auto& e : entries()) {
    if (e.language == language) return e;
  }
  PROPS_DEMAND(false);
  return entries().front();
}

// floor(q / 90 deg): ABB's quadrant of a joint.
int quadrant(double q) {
  return static_cast<int>(std::floor(q / (kPi / 2.0) + 1e-12));
}
// FANUC's turn number: 0 for [-180, 180), 1 for [180, 540), -1 below.
int turnNumber(double q) {
  return static_cast<int>(std::floor((q + kPi) / (2.0 * kPi) + 1e-12));
}
int beyondHalfTurn(double q) {
  return std::abs(q) > kPi ? 1 : 0;
}

// The branch a language's flags name (nullopt: they name none).
std::optional<ArmConfig> branchOf(Language language, const std::vector<int>& f) {
  ArmConfig c;
  switch (language) {
    case Language::kNachi:
      if (f.size() < 3) return std::nullopt;
      c.front = f[0] == 0, c.up = f[1] == 0, c.noflip = f[2] == 0;
      return c;
    case Language::kKrl:
      if (f.empty()) return std::nullopt;
      c.front = (f[0] & 1) == 0, c.up = (f[0] & 2) == 0, c.noflip = (f[0] & 4) == 0;
      return c;
    case Language::kRapid:
      if (f.size() < 4) return std::nullopt;
      c.front = (f[3] & 4) == 0, c.up = (f[3] & 2) == 0, c.noflip = (f[3] & 1) == 0;
      return c;
    case Language::kFanuc:
    case Language::kInform:
      if (f.size() < 3) return std::nullopt;
      c.noflip = f[0] == 0, c.up = f[1] == 0, c.front = f[2] == 0;
      return c;
    case Language::kUrscript:
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

const std::vector<Language>& allLanguages() {
  static const std::vector<Language> all = {Language::kNachi,  Language::kKrl,
                                            Language::kRapid,  Language::kFanuc,
                                            Language::kInform, Language::kUrscript};
  return all;
}

const char* toString(Language language) {
  const char* name = entry(language).name;
  PROPS_DEMAND(programLanguageNames().at(static_cast<std::size_t>(language)) == name);
  return name;
}

bool languageFrom(const std::string& name, Language& language) {
  for (const auto& e : entries()) {
    if (name == e.name) {
      language = e.language;
      return true;
    }
  }
  return false;
}

const LanguageLimits& limitsOf(Language language) {
  return entry(language).limits;
}

std::vector<int> configFlags(Language language, const Eigen::VectorXd& q,
                             const std::optional<ArmConfig>& config) {
  const ArmConfig c = config.value_or(ArmConfig{});
  const auto at = [&](int j) { return j < q.size() ? q[j] : 0.0; };
  switch (language) {
    case Language::kNachi:
      return {c.front ? 0 : 1, c.up ? 0 : 1, c.noflip ? 0 : 1, beyondHalfTurn(at(5))};
    case Language::kKrl: {
      const int s = (c.front ? 0 : 1) | (c.up ? 0 : 2) | (c.noflip ? 0 : 4);
      int t = 0;
      for (int j = 0; j < q.size() && j < 6; ++j) t |= (q[j] < 0.0 ? 1 : 0) << j;
      return {s, t};
    }
    case Language::kRapid:
      return {quadrant(at(0)), quadrant(at(3)), quadrant(at(5)),
              (c.front ? 0 : 4) + (c.up ? 0 : 2) + (c.noflip ? 0 : 1)};
    case Language::kFanuc:
      return {c.noflip ? 0 : 1,  c.up ? 0 : 1,      c.front ? 0 : 1,
              turnNumber(at(0)), turnNumber(at(3)), turnNumber(at(5))};
    case Language::kInform:
      return {c.noflip ? 0 : 1,
              c.up ? 0 : 1,
              c.front ? 0 : 1,
              beyondHalfTurn(at(3)),
              beyondHalfTurn(at(5)),
              beyondHalfTurn(at(0)),
              0,
              0};
    case Language::kUrscript:
      return {};
  }
  return {};
}

ExportedProgram writeProgram(Language language, const RobotProgram& program,
                             const ExportSettings& settings) {
  if (program.moves.empty()) throw std::invalid_argument("the program has no moves");
  ExportedProgram out;
  switch (language) {
    case Language::kNachi:
      out = writeNachi(program, settings);
      break;
    case Language::kKrl:
      out = writeKrl(program, settings);
      break;
    case Language::kRapid:
      out = writeRapid(program, settings);
      break;
    case Language::kFanuc:
      out = writeFanuc(program, settings);
      break;
    case Language::kInform:
      out = writeInform(program, settings);
      break;
    case Language::kUrscript:
      out = writeUrscript(program, settings);
      break;
  }
  out.language = language;
  finishExport(out, limitsOf(language));
  return out;
}

ReadProgram readProgram(Language language, const std::vector<ExportFile>& files, bool lenient) {
  if (files.empty()) throw InputError("no file to read");
  switch (language) {
    case Language::kNachi:
      return readNachi(files, lenient);
    case Language::kKrl:
      return readKrl(files, lenient);
    case Language::kRapid:
      return readRapid(files, lenient);
    case Language::kFanuc:
      return readFanuc(files, lenient);
    case Language::kInform:
      return readInform(files, lenient);
    case Language::kUrscript:
      return readUrscript(files, lenient);
  }
  return {};
}

bool ExportCheck::ok(double pos_tol, double rot_tol, double joint_tol) const {
  return count_mismatch == 0 && config_mismatches == 0 && max_pos_err_m <= pos_tol &&
         max_rot_err_rad <= rot_tol && max_joint_err_rad <= std::max(joint_tol, joint_quantum_rad);
}

namespace {

// The flags one a bit: KRL packs the branch into S and the joints' signs into T.
std::vector<int> flagBits(Language language, const std::vector<int>& flags) {
  if (language != Language::kKrl) return flags;
  std::vector<int> bits;
  for (int f : flags) {
    for (int b = 0; b < 6; ++b) bits.push_back((f >> b) & 1);
  }
  return bits;
}

std::string flagText(const std::vector<int>& flags) {
  std::string s;
  for (int f : flags) s += (s.empty() ? "" : ",") + std::to_string(f);
  return s;
}

void note(ExportCheck& check, const std::string& what) {
  if (check.problems.size() < 8) check.problems.push_back(what);
}

// Each joint moved by whole turns, within its limits, so that the flags match (they are
// separable: a turn flag depends on its joint alone, the branch on none of the turns), nearest
// the seed among the candidates that match.
void fitTurnWindows(Language language, Eigen::VectorXd& q, const Eigen::VectorXd& seed,
                    const std::optional<ArmConfig>& config, const std::vector<int>& flags,
                    const KinematicChain& chain) {
  for (int j = 0; j < q.size(); ++j) {
    const JointLimits& lim = chain.joints[j].limits;
    double best = q[j];
    int best_miss = 1 << 20;
    double best_dist = 0.0;
    for (int k = -2; k <= 2; ++k) {
      Eigen::VectorXd c = q;
      c[j] = q[j] + 2.0 * kPi * k;
      if (lim.bounded && (c[j] < lim.lower - 1e-9 || c[j] > lim.upper + 1e-9)) continue;
      // A joint within 1e-6 rad of a window's border matches either side of it.
      int miss = 1 << 20;
      for (double nudge : {0.0, -1e-6, 1e-6}) {
        Eigen::VectorXd d = c;
        d[j] += nudge;
        const std::vector<int> f = flagBits(language, configFlags(language, d, config));
        const std::vector<int> want = flagBits(language, flags);
        int m = 0;
        for (std::size_t i = 0; i < f.size() && i < want.size(); ++i) m += f[i] != want[i];
        miss = std::min(miss, m);
      }
      const double dist = std::abs(c[j] - seed[j]);
      if (miss < best_miss || (miss == best_miss && dist < best_dist)) {
        best = c[j], best_miss = miss, best_dist = dist;
      }
    }
    q[j] = best;
  }
}

}  // namespace

ExportCheck verifyExport(Language language, const RobotProgram& program, const ReadProgram& read,
                         const KinematicChain& chain, const ExportSettings& settings,
                         const VerifyOptions& options) {
  ExportCheck check;
  check.points = read.moves.size();
  if (read.moves.size() != program.moves.size()) {
    check.count_mismatch = program.moves.size() > read.moves.size()
                               ? program.moves.size() - read.moves.size()
                               : read.moves.size() - program.moves.size();
    note(check, std::to_string(program.moves.size()) + " moves written, " +
                    std::to_string(read.moves.size()) + " read back");
  }
  const Iso3 X_FC = read.X_FC.value_or(program.X_FC);
  const Iso3 X_BU = read.X_BU.value_or(program.X_BU);
  const auto poseErr = [&](const Iso3& a, const Iso3& b, const std::string& what) {
    const double p = (a.translation() - b.translation()).norm();
    const double r = rotationDistance(a.linear(), b.linear());
    check.max_pos_err_m = std::max(check.max_pos_err_m, p);
    check.max_rot_err_rad = std::max(check.max_rot_err_rad, r);
    if (p > 1e-6 || r > 1e-6)
      note(check, what + ": " + std::to_string(p) + " m, " + std::to_string(r) + " rad off");
  };
  if (read.X_FC) poseErr(*read.X_FC, program.X_FC, "the tool");
  if (read.X_BU) poseErr(*read.X_BU, program.X_BU, "the work object");
  if (language == Language::kInform) {
    double quantum = 0.0;
    for (double ppd : informPulsesPerDeg(settings, program.dof())) {
      quantum = std::max(quantum, 0.5 * kDeg / ppd);
    }
    check.joint_quantum_rad = quantum;
  }
  IkSolver solver(chain);
  IkOptions ik;
  ik.tolerance = 1e-11;
  Eigen::VectorXd previous = program.moves.front().q;
  const std::size_t n = std::min(read.moves.size(), program.moves.size());
  for (std::size_t i = 0; i < n; ++i) {
    const ReadMove& rm = read.moves[i];
    const ProgramMove& pm = program.moves[i];
    const std::string where = rm.file + ":" + std::to_string(rm.line);
    Eigen::VectorXd q;
    if (rm.joint_target) {
      q = rm.q;
      if (q.size() != pm.q.size()) {
        note(check, where + ": " + std::to_string(q.size()) + " joints, expected " +
                        std::to_string(pm.q.size()));
        ++check.config_mismatches;
        continue;
      }
    } else {
      const Iso3 X_BC = rm.in_wobj ? X_BU * rm.X_RC : rm.X_RC;
      poseErr(X_BC, pm.X_BC, where);
      const std::optional<ArmConfig> branch =
          pm.config ? branchOf(language, rm.flags) : std::optional<ArmConfig>();
      // As a controller moves on a linear move: on from the joints before (their branch and
      // turns); from the flags alone where that fails, or where asked (flags_only: the
      // flags' branch, from the middle of the joint ranges, into the flags' turn windows).
      const Iso3 X_BF = X_BC * X_FC.inverse();
      ik.config.reset();
      IkResult r;
      if (!options.flags_only) r = solver.solveStep(X_BF, previous, ik);
      if (!r.ok) {
        const Eigen::VectorXd seed = options.flags_only ? midRange(chain) : previous;
        ik.config = branch;
        r = solver.solve(X_BF, seed, ik);
        if (!r.ok) {
          note(check, where + ": no solution on the flags' branch (" + toString(r.status) + ", " +
                          std::to_string(r.position_error_m) + " m, " +
                          std::to_string(r.rotation_error_rad) + " rad)");
        }
        if (rm.has_flags) fitTurnWindows(language, r.q, seed, branch, rm.flags, chain);
      }
      q = r.q;
      // Decoded onto other flags, and so onto other joints (at a branch's border, q5 = 0 say,
      // the same joints may read as either branch: that is no mismatch).
      const std::vector<int> decoded = configFlags(language, q, solver.configOf(q));
      const bool other_joints = (q - pm.q).cwiseAbs().maxCoeff() > 1e-6;
      if (rm.has_flags && decoded != rm.flags && other_joints) {
        ++check.config_mismatches;
        note(check, where + ": the flags read (" + flagText(rm.flags) +
                        ") decode to joints whose flags are " + flagText(decoded) + ", " +
                        std::to_string((q - pm.q).cwiseAbs().maxCoeff()) +
                        " rad from the good path's");
      } else if (!rm.has_flags && pm.config && solver.configOf(q) != pm.config && other_joints) {
        ++check.config_mismatches;
        note(check, where + ": decoded on another branch");
      }
    }
    if (rm.has_flags && rm.flags != configFlags(language, pm.q, pm.config)) {
      ++check.config_mismatches;
      note(check, where + ": flags differ from the good path's");
    }
    const double e = (q - pm.q).cwiseAbs().maxCoeff();
    check.max_joint_err_rad = std::max(check.max_joint_err_rad, e);
    if (e > std::max(1e-6, check.joint_quantum_rad)) {
      note(check, where + ": joints " + std::to_string(e) + " rad from the good path's");
    }
    previous = q;
  }
  return check;
}

}  // namespace props
