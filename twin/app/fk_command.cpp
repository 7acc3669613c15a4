// props fk --urdf FILE --joints IN.csv [--out OUT.csv]: tip poses of many configurations.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "twin/app/commands.h"
#include "twin/app/report.h"
#include "twin/app/robot_options.h"
#include "twin/core/error.h"

namespace props {
namespace {

struct FkArgs {
  std::string urdf;
  std::string joints;
  std::string out;
  RobotFlags robot;
};

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    const auto first = cell.find_first_not_of(" \t\r");
    const auto last = cell.find_last_not_of(" \t\r");
    cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
  }
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

// IN.csv: header q1,...,qN, then one configuration a row. All rows are read before any output.
std::vector<Eigen::VectorXd> readJoints(const std::string& path, int dof) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the joints file");
  std::string line;
  int line_no = 0;
  std::vector<Eigen::VectorXd> rows;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cells = splitCsv(line);
    if (!header) {
      std::string expected;
      for (int k = 1; k <= dof; ++k) expected += (k > 1 ? "," : "") + ("q" + std::to_string(k));
      bool ok = static_cast<int>(cells.size()) == dof;
      for (int k = 0; ok && k < dof; ++k) ok = cells[k] == "q" + std::to_string(k + 1);
      if (!ok) {
        throw InputError(placeIn(path, line_no) + ": expected the header '" + expected +
                         "' for a robot of " + std::to_string(dof) + " joints");
      }
      header = true;
      continue;
    }
    if (static_cast<int>(cells.size()) != dof) {
      throw InputError(placeIn(path, line_no) + ": expected " + std::to_string(dof) +
                       " joint values, got " + std::to_string(cells.size()));
    }
    Eigen::VectorXd q(dof);
    for (int k = 0; k < dof; ++k) {
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(cells[k], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != cells[k].size() || cells[k].empty() || !std::isfinite(v)) {
        throw InputError(placeIn(path, line_no) + ": column q" + std::to_string(k + 1) +
                         ": expected a number, got '" + cells[k] + "'");
      }
      q[k] = v;
    }
    rows.push_back(q);
  }
  if (!header) throw InputError(path + ": empty joints file: expected a header line q1,...,qN");
  return rows;
}

void runFk(const FkArgs& args) {
  const RobotModel robot = loadUrdfRobot(args.urdf, args.robot.options());
  const auto rows = readJoints(args.joints, robot.chain.dof());
  std::string text = "x,y,z,qw,qx,qy,qz\n";
  char buf[512];
  for (const Eigen::VectorXd& q : rows) {
    const Iso3 X = forwardKinematics(robot.chain, q);
    const Quat r = canonicalQuaternion(X.linear());
    const Vec3 p = X.translation();
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", p.x(), p.y(),
                  p.z(), r.w(), r.x(), r.y(), r.z());
    text += buf;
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
