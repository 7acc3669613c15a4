// props fk --urdf FILE --joints IN.csv [--out OUT.csv]: tip poses of many configurations.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "twin/app/commands.h"
#include "twin/app/robot_options.h"
#include "twin/core/error.h"
#include "twin/files/atomic_file.h"
#include "twin/files/csv.h"
#include "twin/pipeline/report.h"

namespace props {
namespace {

struct FkArgs {
  std::string urdf;
  std::string joints;
  std::string out;
  RobotFlags robot;
};

void runFk(const FkArgs& args) {
  const RobotModel robot = loadUrdfRobot(args.urdf, args.robot.options());
  const auto rows = readNumericCsv(args.joints, jointHeader(robot.chain.dof()));
  std::string text = "x,y,z,qw,qx,qy,qz\n";
  for (const Eigen::VectorXd& q : rows) {
    const Iso3 X = forwardKinematics(robot.chain, q);
    const Quat r = canonicalQuaternion(X.linear());
    const Vec3 p = X.translation();
    const double v[7] = {p.x(), p.y(), p.z(), r.w(), r.x(), r.y(), r.z()};
    text += csvRow(v, 7) + "\n";
  }
  if (args.out.empty()) {
    std::cout << text;
  } else {
    writeFileAtomically(args.out, text);
  }
}

}  // namespace

void addFkCommand(CLI::App& app) {
  auto args = std::make_shared<FkArgs>();
  CLI::App* cmd =
      app.add_subcommand("fk", "Forward kinematics: tip poses for joint configurations");
  cmd->add_option("--urdf", args->urdf, "The robot's URDF")->required();
  cmd->add_option("--joints", args->joints, "CSV with header q1,...,qN (radians, metres)")
      ->required();
  cmd->add_option("--out", args->out, "Output CSV x,y,z,qw,qx,qy,qz (default: standard output)");
  args->robot.addTo(*cmd);
  cmd->callback([args] { runFk(*args); });
}

}  // namespace props
