#include "twin/calibration/die_registration.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

#include "twin/cad/die_model.h"
#include "twin/core/contact_surface.h"
#include "twin/core/error.h"
#include "twin/files/csv.h"

namespace props {

RegistrationResult registerDie(const DieModel& die, const std::vector<Vec3>& p_B,
                               const Iso3& guess_X_BD, const RegistrationOptions& options) {
  std::vector<int> all;
  for (size_t f = 0; f < die.faces.size(); ++f) all.push_back(static_cast<int>(f));
  std::vector<std::unique_ptr<SurfacePatch>> patches = dieFacePatches(die, all);
  std::vector<std::unique_ptr<SurfacePatch>> oriented = dieFacePatches(die, all);
  std::vector<const SurfacePatch*> faces;
  for (const auto& p : oriented) faces.push_back(p.get());
  ContactSurface surface(std::move(patches), die.mesh, die.faces, Iso3::Identity());
  return registerPoints(surface, faces, p_B, guess_X_BD, options);
}

DieRegistrationReport registerDieFromFiles(const DieRegistrationJob& job) {
  std::vector<Vec3> p_B;
  for (const Eigen::VectorXd& row : readNumericCsv(job.points, {"x", "y", "z"})) {
    p_B.push_back(row.head<3>());
  }
  if (p_B.size() > 100000) {
    throw InputError(job.points + ": " + std::to_string(p_B.size()) +
                     " points; at most 100000 are taken");
  }
  if (p_B.size() < 3) {
    throw InputError(job.points + ": " + std::to_string(p_B.size()) +
                     " points; registration needs at least 3 (and 6 or more that face several "
                     "ways to fix the pose)");
  }
  CadImportOptions import;
  if (job.unit) import.unit_if_unstated = import.unit_override = *job.unit;
  const DieModel die = importDie(job.die, import);
  if (!die.shape) {
    throw InputError(job.die + ": registration needs the die's exact faces (IGES or STEP), not " +
                     die.format);
  }
  DieRegistrationReport out;
  out.points = static_cast<int>(p_B.size());
  out.faces = static_cast<int>(die.faces.size());
  out.import_warnings = die.import_warnings;
  const auto start = std::chrono::steady_clock::now();
  out.result = registerDie(die, p_B, job.guess_X_BD, job.options);
  out.ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

void probePlan(const DieModel& die, int n, double edge_margin_m, std::vector<Vec3>& p_D,
               std::vector<Vec3>& n_D) {
  std::vector<int> all;
  for (size_t f = 0; f < die.faces.size(); ++f) all.push_back(static_cast<int>(f));
  const double spacing = std::max(die.bounds.diagonal().maxCoeff() / 40.0, 1e-4);
  const std::vector<SurfaceGridPoint> grid = surfaceGrid(die, spacing, all);
  // Points near a face's boundary are left out: from a guess some millimetres off, a probe there
  // may be matched to the next face (a fillet, the other side of an edge).
  const std::vector<std::unique_ptr<SurfacePatch>> patches = dieFacePatches(die, all);
  std::vector<std::vector<Vec3>> boundary(die.faces.size());
  for (size_t f = 0; f < patches.size(); ++f) {
    if (patches[f]) boundary[f] = patches[f]->boundaryPoints(0.25 * edge_margin_m);
  }
  std::vector<Vec3> p, nn;
  for (const SurfaceGridPoint& g : grid) {
    bool near = false;
    for (const Vec3& b : boundary[static_cast<size_t>(g.face)]) {
      if ((b - g.p).norm() < edge_margin_m) {
        near = true;
        break;
      }
    }
    if (near) continue;
    p.push_back(g.p);
    nn.push_back(g.n);
  }
  p_D.clear();
  n_D.clear();
  for (int i : chooseProbePoints(p, nn, n)) {
    p_D.push_back(p[static_cast<size_t>(i)]);
    n_D.push_back(nn[static_cast<size_t>(i)]);
  }
}

std::vector<Vec3> simulatedProbePoints(const std::vector<Vec3>& p_D, const std::vector<Vec3>& n_D,
                                       const Iso3& X_BD, double probe_radius_m, double noise_m,
                                       std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<Vec3> out;
  for (size_t i = 0; i < p_D.size(); ++i) {
    Vec3 e;
    for (int c = 0; c < 3; ++c) e[c] = noise_m * unit(rng);
    out.push_back(X_BD * (p_D[i] + probe_radius_m * n_D[i]) + e);
  }
  return out;
}

std::string scenarioPoseBlock(const Iso3& X) {
  const Vec3 t = X.translation();
  const Vec3 r = rpyFromRotation(X.linear()) * (180.0 / 3.14159265358979323846);
  char buf[256];
  std::snprintf(buf, sizeof buf, "pose: {xyz_m: [%.9f, %.9f, %.9f], rpy_deg: [%.7f, %.7f, %.7f]}",
                t.x(), t.y(), t.z(), r.x(), r.y(), r.z());
  return buf;
}

}  // namespace props
