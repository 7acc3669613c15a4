#include "twin/pipeline/trajectory_file.h"

#include <cmath>
#include <sstream>

#include "twin/core/error.h"
#include "twin/files/csv.h"

namespace props {

std::vector<std::string> trajectoryHeader(int dof) {
  std::vector<std::string> h = {"t_s", "path", "point", "global_point", "pass", "kind", "eased"};
  for (const std::string& q : jointHeader(dof)) h.push_back(q);
  for (const char* c : {"x_m", "y_m", "z_m", "qw", "qx", "qy", "qz"}) h.push_back(c);
  return h;
}

std::string trajectoryCsv(const Trajectory& trajectory, int dof) {
  std::ostringstream out;
  const std::vector<std::string> header = trajectoryHeader(dof);
  for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << header[i];
  out << '\n';
  std::vector<double> row(header.size());
  for (const TrajectoryKnot& k : trajectory.knots) {
    const Quat r(k.X_WC.linear());
    const Vec3& p = k.X_WC.translation();
    std::size_t c = 0;
    for (double v : {k.t_s, double(k.path), double(k.point), double(k.global_point), double(k.pass),
                     double(static_cast<int>(k.kind)), k.eased ? 1.0 : 0.0}) {
      row[c++] = v;
    }
    for (int j = 0; j < dof; ++j) row[c++] = k.q[j];
    for (double v : {p.x(), p.y(), p.z(), r.w(), r.x(), r.y(), r.z()}) row[c++] = v;
    out << csvRow(row.data(), static_cast<int>(row.size())) << '\n';
  }
  return out.str();
}

Trajectory readTrajectoryCsv(const std::string& path, int dof) {
  const std::vector<Eigen::VectorXd> rows = readNumericCsv(path, trajectoryHeader(dof));
  Trajectory t;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Eigen::VectorXd& r = rows[i];
    const std::string where = path + ":" + std::to_string(i + 2) + ": ";
    if (r[5] < 0 || r[5] > 3 || r[5] != std::floor(r[5])) {
      throw InputError(where + "kind: expected 0 (approach), 1 (polish), 2 (link) or 3 (retract)");
    }
    if (i > 0 && !(r[0] >= rows[i - 1][0])) throw InputError(where + "t_s must not decrease");
    TrajectoryKnot k;
    k.t_s = r[0];
    k.path = static_cast<int>(r[1]);
    k.point = static_cast<int>(r[2]);
    k.global_point = static_cast<int>(r[3]);
    k.pass = static_cast<int>(r[4]);
    k.kind = static_cast<MoveKind>(static_cast<int>(r[5]));
    k.eased = r[6] != 0.0;
    k.q = r.segment(7, dof);
    const int p = 7 + dof;
    k.X_WC.translation() = Vec3(r[p], r[p + 1], r[p + 2]);
    k.X_WC.linear() = Quat(r[p + 3], r[p + 4], r[p + 5], r[p + 6]).normalized().toRotationMatrix();
    t.knots.push_back(std::move(k));
  }
  if (t.knots.empty()) throw InputError(path + ": no knots");
  t.ok = true;
  return t;
}

}  // namespace props
