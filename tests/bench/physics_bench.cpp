// The physics benchmark: prints numbers, asserts nothing. Runs raster passes over a synthetic die
// (a flat plate, or with --crown a plate with a 20 mm cylindrical crown) in the default cell and
// prints, for each substep rate and feed rate, the force error against the target, the spring
// model's error, contact loss, in-band fraction and the real-time factor (one thread).
//
//   props_physics_bench [--hz 100,240,500,1000,2000] [--feed 10,30,50,100] [--passes 5]
//                       [--crown] [--disc] [--csv FILE]   (--csv: the samples of the last run)
//   props_physics_bench --die      (raster passes over the default scenario's CAD die, found by
//                                   casting down onto its mesh, normals from vertex normals)
//   props_physics_bench --static   (pressing still on the plate at 2, 5 and 8 mm compression)
//   props_physics_bench --table [--hz 1000,4000] [--feed 10,30,100] [--tess 0.5,1,2,5]
//                   (a 100 mm plate with a 2 mm crown meshed at each cell size, three passes;
//                    the ball against the mesh with Bullet's internal-edge thresholds, with
//                    thresholds scaled to the triangles, and against the exact surface: force
//                    RMS error, peak, spring-model error, contact-normal error against the
//                    crown's exact normal, p99 and max, contact loss, real-time factor)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/unit/physics_fixtures.h"
#include "twin/cad/die_model.h"
#include "twin/physics/simulate.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace {

// The topmost hit of the vertical line through (x, y) on the mesh, with the normal interpolated
// from area-weighted vertex normals; false when the line misses.
bool castDown(const props::TriangleMesh& m, const std::vector<props::Vec3>& vertex_normals,
              double x, double y, props::Vec3& p, props::Vec3& n) {
  using props::Vec3;
  bool hit = false;
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    const double d = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(d) < 1e-14) continue;
    const double u = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / d;
    const double v = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / d;
    if (u < 0 || v < 0 || u + v > 1) continue;
    const Vec3 q = a + u * (b - a) + v * (c - a);
    if (hit && q.z() <= p.z()) continue;
    hit = true;
    p = q;
    n = ((1 - u - v) * vertex_normals[t[0]] + u * vertex_normals[t[1]] + v * vertex_normals[t[2]])
            .normalized();
  }
  return hit;
}

// Raster passes along x over the die's top, 5 mm apart, 2 mm spacing, with approach and
// retract 20 mm along the normal; points where the surface is steeper than 45 degrees are left
// out.
props::ToolPath dieRaster(const props::TriangleMesh& m, const props::Vec3& centre, int passes) {
  using namespace props;
  std::vector<Vec3> vn(m.vertices.size(), Vec3::Zero());
  for (const auto& t : m.triangles) {
    const Vec3 f = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    for (int k = 0; k < 3; ++k) vn[t[k]] += f;
  }
  for (Vec3& v : vn) v.normalize();
  ToolPath path;
  path.pattern = "oneway";
  for (int k = 0; k < passes; ++k) {
    const double y = centre.y() + (k - 0.5 * (passes - 1)) * 0.005 + 0.0013;
    std::vector<ToolPathPoint> pass;
    for (double x = centre.x() - 0.05; x <= centre.x() + 0.05 + 1e-9; x += 0.002) {
      Vec3 p, n;
      if (!castDown(m, vn, x, y, p, n) || n.z() < 0.97) continue;
      ToolPathPoint pt;
      pt.p_P = p;
      pt.axis_P = -n;
      pt.kind = MoveKind::kPolish;
      pt.pass = k;
      pass.push_back(pt);
    }
    if (pass.empty()) continue;
    ToolPathPoint in = pass.front(), out = pass.back();
    in.p_P -= 0.02 * in.axis_P;
    in.kind = MoveKind::kApproach;
    out.p_P -= 0.02 * out.axis_P;
    out.kind = MoveKind::kRetract;
    path.points.push_back(in);
    path.points.insert(path.points.end(), pass.begin(), pass.end());
    path.points.push_back(out);
  }
  return path;
}

void writeCsv(const std::string& csv, const props::RunRecord& last);

// The p-th quantile (0-1) of values (sorted in place).
double quantile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double last = static_cast<double>(v.size() - 1);
  return v[static_cast<std::size_t>(std::min(last, p * last + 0.5))];
}

// The --table mode: see the header.
int contactTable(const props::RobotModel& robot, const props::Scenario& s,
                 const std::vector<double>& rates, const std::vector<double>& feeds,
                 const std::vector<double>& cells_mm, props::RunRecord& last) {
  using namespace props;
  const double size = 0.1, h = size / 2, b = 0.002;
  const Vec3 centre(1.2, 0.0, 0.80);
  std::printf(
      "crowned plate %.0f mm, crown %.0f mm (radius %.2f m); ball r = %.0f mm; 3 passes "
      "of 60 mm; target %.0f N\n",
      size * 1e3, b * 1e3, h * h / (2 * b), s.cell.tool.tip_radius_m * 1e3,
      s.process.force_target_n);
  std::printf("%6s %5s %6s %-14s %9s %9s %8s %9s %10s %10s %6s %6s\n", "hz", "feed", "tess",
              "contact", "rms_err", "peak_n", "peak_%", "spring", "normal_p99", "normal_max",
              "loss", "rtf");
  for (const double hz : rates) {
    for (const double feed : feeds) {
      for (const double cell : cells_mm) {
        const int n = std::max(2, static_cast<int>(std::lround(size / (cell * 1e-3))));
        const Plate plate = flatPlate(centre, size, n, b);
        ToolPath path = raster(plate, 3, {0, 0, 0}, feed * 1e-3);
        for (ToolPathPoint& p : path.points) {
          const double y = p.p_P.y() - centre.y();
          const double up = p.kind == MoveKind::kPolish ? 0.0 : 0.02;
          p.p_P.z() = centre.z() + b * (1 - (y / h) * (y / h)) + up;
          p.axis_P = -Vec3(0, 2 * b * y / (h * h), 1).normalized();
        }
        for (int mode = 0; mode < 3; ++mode) {
          SimulationOptions o;
          o.physics.substep_hz = hz;
          o.physics.bullet_edge_thresholds = mode == 0;
          o.band = {
              s.process.force_target_n, s.process.force_tolerance_n,
              s.cell.tool.compliance.damping_n_s_per_m / s.cell.tool.compliance.stiffness_n_per_m};
          auto exact = plateSurface(plate, size, b);
          if (mode == 2) o.exact_surface = exact.get();
          const RunRecord r = simulateRun(robot, s.cell, plate.mesh_W, {path}, o);
          last = r;
          const char* name = mode == 0 ? "mesh, bullet" : mode == 1 ? "mesh, scaled" : "exact";
          if (!r.ok) {
            std::printf("%6.0f %5.0f %6.1f %-14s failed: %s\n", hz, feed, cell, name,
                        r.failure.c_str());
            continue;
          }
          std::vector<double> err_deg;
          double peak = -1e9;
          for (const RunSample& x : r.samples) {
            if (x.kind != MoveKind::kPolish || x.contacts == 0) continue;
            peak = std::max(peak, x.force_n - s.process.force_target_n);
            const double y = x.p_W_contact.y() - centre.y();
            const Vec3 n_exact = Vec3(0, 2 * b * y / (h * h), 1).normalized();
            const double c = std::clamp(n_exact.dot(x.n_W_contact), -1.0, 1.0);
            err_deg.push_back(std::acos(c) * 180.0 / M_PI);
          }
          const double p99 = quantile(err_deg, 0.99);
          const double worst = err_deg.empty() ? 0.0 : err_deg.back();
          const RunValidation& v = r.validation;
          std::printf("%6.0f %5.0f %6.1f %-14s %9.4f %9.3f %8.2f %9.4f %10.4f %10.4f %6d %6.1f\n",
                      hz, feed, cell, name, v.stats.rms_err_n, peak,
                      100.0 * peak / s.process.force_target_n, v.stats.spring_rms_err_n, p99, worst,
                      v.stats.contact_loss, r.real_time_factor);
          std::fflush(stdout);
        }
      }
    }
  }
  return 0;
}

std::vector<double> numbers(const std::string& list) {
  std::vector<double> out;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(std::stod(item));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace props;
  std::vector<double> rates = {100, 240, 500, 1000, 2000}, feeds = {10, 30, 50, 100};
  int passes = 5;
  bool crown = false, disc = false, still = false, cad_die = false;
  std::string csv;
  double friction = -1;
  bool raw_edges = false, table = false;
  std::vector<double> cells = {0.5, 1, 2, 5};
  int iterations = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--hz")
      rates = numbers(next());
    else if (a == "--feed")
      feeds = numbers(next());
    else if (a == "--passes")
      passes = std::atoi(next().c_str());
    else if (a == "--crown")
      crown = true;
    else if (a == "--disc")
      disc = true;
    else if (a == "--static")
      still = true;
    else if (a == "--die")
      cad_die = true;
    else if (a == "--csv")
      csv = next();
    else if (a == "--friction")
      friction = std::atof(next().c_str());
    else if (a == "--raw-edges")
      raw_edges = true;
    else if (a == "--table")
      table = true;
    else if (a == "--tess")
      cells = numbers(next());
    else if (a == "--iterations")
      iterations = std::atoi(next().c_str());
    else {
      std::cerr << "usage: props_physics_bench [--hz LIST] [--feed LIST] [--passes N] [--crown] "
                   "[--disc] [--csv FILE]\n";
      return 2;
    }
  }
  Scenario s = loadScenario(std::string(PROPS_SOURCE_DIR) + "/scenarios/default.yaml");
  if (disc) s.cell.tool.tip_shape = TipShape::kDisc;
  UrdfOptions uo;
  uo.base_link = s.cell.robot.base_link;
  uo.tip_link = s.cell.robot.tip_link;
  const RobotModel robot = loadUrdfRobot(s.cell.robot.urdf_file, uo);
  if (table) {
    bool rates_given = false, feeds_given = false;
    for (int i = 1; i < argc; ++i) {
      rates_given |= std::string(argv[i]) == "--hz";
      feeds_given |= std::string(argv[i]) == "--feed";
    }
    RunRecord last;
    contactTable(robot, s, rates_given ? rates : std::vector<double>{1000, 4000},
                 feeds_given ? feeds : std::vector<double>{10, 30, 100}, cells, last);
    if (!csv.empty() && last.ok) writeCsv(csv, last);
    return 0;
  }
  Plate plate = flatPlate(Vec3(1.2, 0.0, 0.80), 0.3, crown ? 60 : 12, crown ? 0.02 : 0.0);
  ToolPath die_path;
  if (cad_die) {
    CadImportOptions co;
    co.unit_if_unstated = s.cell.die.unit;
    const DieModel die = importDie(s.cell.die.cad_file, co);
    plate.mesh_W = die.mesh;
    for (Vec3& v : plate.mesh_W.vertices) v = s.cell.die.X_WD * v;
    die_path = dieRaster(plate.mesh_W, s.cell.die.X_WD.translation(), passes);
  }

  if (still) {
    // The static press: from touching, down to the depth in 0.5 s, held 1 s (1 kHz).
    const Compliance& k = s.cell.tool.compliance;
    std::printf("%12s %12s %14s %14s %12s\n", "depth_mm", "force_n", "model_n", "rel_err",
                "compr_err_um");
    for (const double depth : {0.002, 0.005, 0.008}) {
      PhysicsCell world(robot, s.cell, plate.mesh_W);
      const Eigen::VectorXd q0 = pressPose(robot, s.cell, plate.centre_W);
      const Eigen::VectorXd q = pressPose(robot, s.cell, plate.centre_W - depth * Vec3::UnitZ());
      world.reset(q0);
      PhysicsState st;
      const Eigen::VectorXd rate = (q - q0) / 0.5;
      for (int i = 1; i <= 500; ++i) world.step(q0 + (i - 1) / 500.0 * (q - q0), rate);
      for (int i = 0; i < 1000; ++i) world.step(q, Eigen::VectorXd::Zero(q.size()));
      world.read(st);
      const double f = st.f_W_die.dot(st.axis_W);
      const double model = k.stiffness_n_per_m * st.compression_m + k.preload_n;
      std::printf("%12.1f %12.6f %14.6f %14.3e %12.3f\n", depth * 1e3, f, model,
                  (f - model) / model, (st.compression_m - depth) * 1e6);
    }
    return 0;
  }
  std::printf(
      "die: %s, %zu triangles; tip: %s r = %.0f mm; %d passes (60 mm; 100 mm on the CAD die); "
      "target %.1f N +- %.1f N\n",
      cad_die ? "the default scenario's CAD die (cavity floor)"
      : crown ? "crowned plate"
              : "flat plate",
      plate.mesh_W.triangles.size(), toString(s.cell.tool.tip_shape),
      s.cell.tool.tip_radius_m * 1e3, passes, s.process.force_target_n,
      s.process.force_tolerance_n);
  std::printf("%8s %9s %8s %10s %10s %10s %10s %8s %8s %9s %8s\n", "hz", "feed_mm_s", "samples",
              "mean_n", "rms_err_n", "max_err_n", "spring_rms", "loss", "in_band", "overshoot",
              "rtf");
  RunRecord last;
  for (const double hz : rates) {
    for (const double feed : feeds) {
      SimulationOptions o;
      o.physics.substep_hz = hz;
      if (friction >= 0) o.physics.friction = friction;
      o.physics.smooth_internal_edges = !raw_edges;
      if (iterations > 0) o.physics.solver_iterations = iterations;
      o.band = {s.process.force_target_n, s.process.force_tolerance_n};
      std::vector<double> offsets(passes, 0.0);
      ToolPath path = cad_die ? die_path : raster(plate, passes, offsets, feed * 1e-3);
      for (ToolPathPoint& p : path.points) p.feed_m_per_s = feed * 1e-3;
      if (crown) {
        // Onto the crown: each point's height and normal from the cylinder's surface.
        const double h = 0.15, b = 0.02;
        for (ToolPathPoint& p : path.points) {
          const double y = p.p_P.y() - plate.centre_W.y();
          const double up = p.kind == MoveKind::kPolish ? 0.0 : 0.02;
          p.p_P.z() = plate.centre_W.z() - b + b * (1 - (y / h) * (y / h)) + up;
          p.axis_P = -Vec3(0, -2 * b * y / (h * h), 1).normalized();
        }
      }
      last = simulateRun(robot, s.cell, plate.mesh_W, {path}, o);
      if (!last.ok) {
        std::printf("%8.0f %9.0f failed: %s\n", hz, feed, last.failure.c_str());
        continue;
      }
      const RunValidation& v = last.validation;
      double overshoot = 0;
      for (const auto& p : v.passes) overshoot = std::max(overshoot, p.overshoot_n);
      std::printf("%8.0f %9.0f %8zu %10.4f %10.4f %10.4f %10.4f %8d %8.4f %9.2f %8.1f\n", hz, feed,
                  last.samples.size(), v.stats.mean_n, v.stats.rms_err_n, v.stats.max_err_n,
                  v.stats.spring_rms_err_n, v.stats.contact_loss, v.stats.in_band_fraction(),
                  overshoot, last.real_time_factor);
      std::fflush(stdout);
    }
  }
  if (!csv.empty() && last.ok) writeCsv(csv, last);
  return 0;
}

namespace {

void writeCsv(const std::string& csv, const props::RunRecord& last) {
  using namespace props;
  {
    std::ofstream out(csv);
    out << "t_s,path,point,pass,kind,force_n,spring_n,lateral_n,compression_m,contacts,x_cmd,y_cmd,"
           "z_cmd,x,y,z,joint_err\n";
    for (const RunSample& x : last.samples) {
      out << x.t_s << ',' << x.path << ',' << x.point << ',' << x.pass << ',' << toString(x.kind)
          << ',' << x.force_n << ',' << x.spring_force_n << ',' << x.lateral_force_n << ','
          << x.compression_m << ',' << x.contacts << ',' << x.p_WC_cmd.x() << ',' << x.p_WC_cmd.y()
          << ',' << x.p_WC_cmd.z() << ',' << x.p_WC.x() << ',' << x.p_WC.y() << ',' << x.p_WC.z()
          << ',' << x.joint_error_rad << '\n';
    }
  }
}

}  // namespace
