#include "twin/export/export.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "twin/core/error.h"
#include "twin/core/ik.h"
#include "twin/export/export_support.h"

namespace props {

using namespace exporting;

const char* toString(Language language) {
  PROPS_DEMAND(language != nullptr);
  return language->name;
}

bool languageFrom(const std::string& name, Language& language) {
  for (const Language l : allLanguages()) {
    if (name == l->name) {
      language = l;
      return true;
    }
  }
  return false;
}

std::string languageNameList(const char* last) {
  const std::vector<Language>& all = allLanguages();
  std::string list;
  for (std::size_t i = 0; i < all.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == all.size() ? last : ", ") + std::string(all[i]->name);
  }
  return list;
}

const LanguageLimits& limitsOf(Language language) {
  PROPS_DEMAND(language != nullptr);
  return language->limits;
}

std::vector<int> configFlags(Language language, const Eigen::VectorXd& q,
                             const std::optional<ArmConfig>& config) {
  return language->flags(q, config.value_or(ArmConfig{}));
}

ExportedProgram writeProgram(Language language, const RobotProgram& program,
                             const ExportSettings& settings) {
  if (program.moves.empty()) throw std::invalid_argument("the program has no moves");
  ExportedProgram out = language->write(program, settings);
  out.language = language;
  finishExport(out, limitsOf(language));
  return out;
}

ReadProgram readProgram(Language language, const std::vector<ExportFile>& files, bool lenient) {
  if (files.empty()) throw InputError("no file to read");
  return language->read(files, lenient);
}

bool ExportCheck::ok(double pos_tol, double rot_tol, double joint_tol) const {
  return count_mismatch == 0 && config_mismatches == 0 && max_pos_err_m <= pos_tol &&
         max_rot_err_rad <= rot_tol && max_joint_err_rad <= std::max(joint_tol, joint_quantum_rad);
}

namespace {

// The flags one a bit (KRL packs the branch into S and the joints' signs into T).
std::vector<int> flagBits(Language language, const std::vector<int>& flags) {
  return language->flag_bits ? language->flag_bits(flags) : flags;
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

// A pose read back against the one written: the largest errors so far, and a note when off.
void notePoseError(ExportCheck& check, const Iso3& a, const Iso3& b, const std::string& what) {
  const double p = (a.translation() - b.translation()).norm();
  const double r = rotationDistance(a.linear(), b.linear());
  check.max_pos_err_m = std::max(check.max_pos_err_m, p);
  check.max_rot_err_rad = std::max(check.max_rot_err_rad, r);
  if (p > 1e-6 || r > 1e-6)
    note(check, what + ": " + std::to_string(p) + " m, " + std::to_string(r) + " rad off");
}

// What decoding a Cartesian move read back needs: the solver and its options (their branch set
// move by move), the frames read back, and the joints of the move before, which a controller
// moves on from.
struct Decoder {
  Language language;
  const KinematicChain& chain;
  const VerifyOptions& options;
  const Iso3& X_FC;
  const Iso3& X_BU;
  IkSolver& solver;
  IkOptions& ik;
  const Eigen::VectorXd& previous;
};

// The joints a Cartesian move read back decodes to, as a controller reaches them; its pose's
// error and its flags' mismatches noted.
Eigen::VectorXd decodeMove(ExportCheck& check, const Decoder& d, const ReadMove& rm,
                           const ProgramMove& pm, const std::string& where) {
  const Iso3 X_BC = rm.in_wobj ? d.X_BU * rm.X_RC : rm.X_RC;
  notePoseError(check, X_BC, pm.X_BC, where);
  const std::optional<ArmConfig> branch =
      pm.config ? d.language->branch(rm.flags) : std::optional<ArmConfig>();
  // As a controller moves on a linear move: on from the joints before (their branch and
  // turns); from the flags alone where that fails, or where asked (flags_only: the
  // flags' branch, from the middle of the joint ranges, into the flags' turn windows).
  const Iso3 X_BF = X_BC * d.X_FC.inverse();
  d.ik.config.reset();
  IkResult r;
  if (!d.options.flags_only) r = d.solver.solveStep(X_BF, d.previous, d.ik);
  if (!r.ok) {
    const Eigen::VectorXd seed = d.options.flags_only ? midRange(d.chain) : d.previous;
    d.ik.config = branch;
    r = d.solver.solve(X_BF, seed, d.ik);
    if (!r.ok) {
      note(check, where + ": no solution on the flags' branch (" + toString(r.status) + ", " +
                      std::to_string(r.position_error_m) + " m, " +
                      std::to_string(r.rotation_error_rad) + " rad)");
    }
    if (rm.has_flags) fitTurnWindows(d.language, r.q, seed, branch, rm.flags, d.chain);
  }
  const Eigen::VectorXd q = r.q;
  // Decoded onto other flags, and so onto other joints (at a branch's border, q5 = 0 say,
  // the same joints may read as either branch: that is no mismatch).
  const std::vector<int> decoded = configFlags(d.language, q, d.solver.configOf(q));
  const bool other_joints = (q - pm.q).cwiseAbs().maxCoeff() > 1e-6;
  if (rm.has_flags && decoded != rm.flags && other_joints) {
    ++check.config_mismatches;
    note(check, where + ": the flags read (" + flagText(rm.flags) +
                    ") decode to joints whose flags are " + flagText(decoded) + ", " +
                    std::to_string((q - pm.q).cwiseAbs().maxCoeff()) + " rad from the good path's");
  } else if (!rm.has_flags && pm.config && d.solver.configOf(q) != pm.config && other_joints) {
    ++check.config_mismatches;
    note(check, where + ": decoded on another branch");
  }
  return q;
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
  if (read.X_FC) notePoseError(check, *read.X_FC, program.X_FC, "the tool");
  if (read.X_BU) notePoseError(check, *read.X_BU, program.X_BU, "the work object");
  if (language->joint_quantum_rad) {
    check.joint_quantum_rad = language->joint_quantum_rad(settings, program.dof());
  }
  IkSolver solver(chain);
  IkOptions ik;
  ik.tolerance = 1e-11;
  Eigen::VectorXd previous = program.moves.front().q;
  const Decoder decoder{language, chain, options, X_FC, X_BU, solver, ik, previous};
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
      q = decodeMove(check, decoder, rm, pm, where);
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
