// props ik --urdf FILE --poses IN.csv [--seed-joints Q.csv] [--path] [--config NAME] [--tol T]
//          --out OUT.csv: joint solutions of tip poses.

#include <chrono>
#include <iostream>
#include <memory>

#include "twin/app/commands.h"
#include "twin/app/robot_options.h"
#include "twin/core/error.h"
#include "twin/core/ik.h"
#include "twin/files/atomic_file.h"
#include "twin/files/csv.h"
#include "twin/pipeline/report.h"

namespace props {
namespace {

struct IkArgs {
  std::string urdf, poses, seeds, config, out;
  bool path = false;
  double tol = 1e-5;
  RobotFlags robot;
};

const std::vector<std::string> kPoseHeader = {"x", "y", "z", "qw", "qx", "qy", "qz"};

Iso3 poseFromRow(const Eigen::VectorXd& row, const std::string& file, int index) {
  Quat q(row[3], row[4], row[5], row[6]);
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > 1e-3) {
    throw InputError(file + ": pose " + std::to_string(index + 1) +
                     ": expected a unit quaternion qw,qx,qy,qz, got one of norm " +
                     std::to_string(norm));
  }
  q.normalize();
  Iso3 X = Iso3::Identity();
  X.linear() = q.toRotationMatrix();
  X.translation() = row.head<3>();
  return X;
}

void runIk(const IkArgs& args) {
  const RobotModel robot = loadUrdfRobot(args.urdf, args.robot.options());
  const KinematicChain& chain = robot.chain;
  const auto rows = readNumericCsv(args.poses, kPoseHeader);
  std::vector<Iso3> targets;
  for (std::size_t i = 0; i < rows.size(); ++i)
    targets.push_back(poseFromRow(rows[i], args.poses, static_cast<int>(i)));

  std::vector<Eigen::VectorXd> seeds;
  if (!args.seeds.empty()) {
    seeds = readNumericCsv(args.seeds, jointHeader(chain.dof()));
    if (seeds.size() != 1 && seeds.size() != targets.size()) {
      throw InputError(args.seeds + ": expected 1 seed row or one per pose (" +
                       std::to_string(targets.size()) + "), got " + std::to_string(seeds.size()));
    }
  }
  if (!(args.tol > 0.0)) throw InputError("--tol: expected a positive tolerance");

  IkSolver solver(chain);
  IkOptions options;
  options.tolerance = args.tol;
  if (!args.config.empty()) {
    options.config = parseArmConfig(args.config);
    if (!options.config) {
      std::string names;
      for (const auto& n : allArmConfigNames()) names += (names.empty() ? "" : ", ") + n;
      throw InputError("--config '" + args.config + "': expected one of " + names);
    }
    if (!solver.hasNearPosition()) {
      throw InputError(args.urdf + ": --config needs a 6-revolute-joint arm (this chain has " +
                       std::to_string(chain.dof()) + " joints)");
    }
  }

  std::vector<std::string> header = {"ok"};
  for (const auto& h : jointHeader(chain.dof())) header.push_back(h);
  header.push_back("iters");
  header.push_back("us");
  std::string text;
  for (std::size_t i = 0; i < header.size(); ++i) text += (i ? "," : "") + header[i];
  text += "\n";

  // Without seeds: the middle of the joint ranges. In path mode only the first pose uses a seed,
  // and a given seed is where the path starts (IkPath).
  const Eigen::VectorXd base_seed = seeds.empty() ? midRange(chain) : seeds.front();
  IkPath path(solver, base_seed, options, !seeds.empty());
  int failures = 0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const auto start = std::chrono::steady_clock::now();
    const IkResult r =
        args.path ? path.next(targets[i])
                  : solver.solve(targets[i], seeds.size() > 1 ? seeds[i] : base_seed, options);
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    text += (r.ok ? "1," : "0,") + csvRow(r.q.data(), chain.dof()) + "," +
            std::to_string(r.iterations) + "," + csvRow(&us, 1) + "\n";
    // Why a pose is not solved, on the terminal (the CSV keeps its columns): the first ten.
    if (!r.ok && ++failures <= 10) {
      std::cerr << "props ik: " << placeIn(args.poses, static_cast<int>(i) + 2) << ": "
                << describeIkFailure(r, chain, options.tolerance) << "\n";
    }
  }
  if (failures > 10) std::cerr << "props ik: " << failures << " poses not solved in all\n";
  writeFileAtomically(args.out, text);
}

}  // namespace

void addIkCommand(CLI::App& app) {
  auto args = std::make_shared<IkArgs>();
  CLI::App* cmd = app.add_subcommand("ik", "Inverse kinematics: joint solutions for tip poses");
  cmd->add_option("--urdf", args->urdf, "The robot's URDF")->required();
  cmd->add_option("--poses", args->poses,
                  "CSV with header x,y,z,qw,qx,qy,qz (m, unit quaternion, base frame)")
      ->required();
  cmd->add_option(
      "--seed-joints", args->seeds,
      "CSV q1,...,qN: one row seeds every pose (the first in path mode), or one per pose");
  cmd->add_flag("--path", args->path,
                "Path mode: each pose seeded by the previous solution, never switching branch");
  cmd->add_option("--config", args->config,
                  "Branch: front|back-up|down-noflip|flip, e.g. front-up-noflip");
  cmd->add_option("--tol", args->tol, "Position (m) and rotation (rad) tolerance for ok")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Output CSV ok,q1,...,qN,iters,us")->required();
  args->robot.addTo(*cmd);
  cmd->callback([args] { runIk(*args); });
}

}  // namespace props
