// Die registration: accuracy, iterations and time of props calibrate die's fit on dies. For each
// file and each number of probe points, trials of a random true pose, a guess 5 mm and 5 degrees
// off it (random directions) and probe noise of 0.01 mm per coordinate. Usage:
//   props_registration_bench [--trials N] [--points a,b,...] [--margin-mm 6] [FILE...]
// (default: the phone cover, the rounded cube and two parts of ../shared/data/cad, 12, 24, 48
// points, 50 trials).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "twin/cad/die_model.h"
#include "twin/calibration/die_registration.h"
#include "twin/core/error.h"

namespace {

using namespace props;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  const std::string src = PROPS_SOURCE_DIR;
  std::vector<std::string> files;
  std::vector<int> counts = {12, 24, 48};
  int trials = 50;
  double margin_m = 0.006;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--verbose")) {
      verbose = true;
    } else if (!std::strcmp(argv[i], "--margin-mm") && i + 1 < argc) {
      margin_m = 1e-3 * std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--trials") && i + 1 < argc) {
      trials = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--points") && i + 1 < argc) {
      counts.clear();
      std::stringstream in(argv[++i]);
      std::string c;
      while (std::getline(in, c, ',')) counts.push_back(std::atoi(c.c_str()));
    } else {
      files.push_back(argv[i]);
    }
  }
  if (files.empty()) {
    files = {src + "/models/dies/phone_cover/phone_cover.step",
             src + "/models/dies/rounded_cube/single_rounded_cube.iges",
             src + "/../shared/data/cad/Open-Cascade-SAS_OCCT/hammer.iges",
             src + "/../shared/data/cad/Rod-Persky_pyIGES/surf128.igs"};
  }
  const double deg = 3.14159265358979323846 / 180.0;
  std::printf("%-26s %6s %7s %9s %9s %9s %9s %8s %8s %6s %6s %7s %7s %6s\n", "die", "points",
              "trials", "t_p50_mm", "t_max_mm", "a_p50_deg", "a_max_deg", "in_spec", "degen",
              "it_p50", "it_max", "ms_p50", "ms_max", "conv");
  for (const std::string& file : files) {
    DieModel die;
    try {
      // The hammer is modelled 38 m long in "mm": it is registered at a hundredth of that.
      CadImportOptions o;
      if (file.find("hammer") != std::string::npos) o.scale = 0.01;
      die = importDie(file, o);
    } catch (const InputError& e) {
      std::printf("%s: %s\n", file.c_str(), e.what());
      continue;
    }
    std::string name = file.substr(file.find_last_of('/') + 1);
    for (int n : counts) {
      std::vector<Vec3> p_D, n_D;
      probePlan(die, n, margin_m, p_D, n_D);
      std::vector<double> t_err, a_err, its, ms;
      int in_spec = 0, degenerate = 0, converged = 0;
      std::mt19937_64 rng(42);
      std::normal_distribution<double> g(0.0, 1.0);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      for (int t = 0; t < trials; ++t) {
        const Iso3 truth =
            poseFromXyzRpy(Vec3(1.0 + 0.3 * u(rng), 0.3 * u(rng), 0.7 + 0.1 * u(rng)),
                           Vec3(0.2 * u(rng), 0.2 * u(rng), 3.0 * u(rng)));
        Iso3 guess = truth;
        const Vec3 axis = Vec3(g(rng), g(rng), g(rng)).normalized();
        guess.linear() = rotationAbout(axis, 5.0 * deg) * truth.linear();
        guess.translation() += Vec3(g(rng), g(rng), g(rng)).normalized() * 0.005;
        const auto points = simulatedProbePoints(p_D, n_D, truth, 0.0, 1e-5, rng());
        const auto start = std::chrono::steady_clock::now();
        const RegistrationResult r = registerDie(die, points, guess, {});
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count());
        const double te = (r.X_BD.translation() - truth.translation()).norm();
        const double ae = Eigen::AngleAxisd(r.X_BD.linear().transpose() * truth.linear()).angle();
        t_err.push_back(te * 1e3);
        a_err.push_back(ae / deg);
        its.push_back(r.iterations + r.restarts_iterations);
        if (te <= 0.02e-3 && ae <= 0.005 * deg) ++in_spec;
        if (verbose && te > 1e-4) {
          std::printf("  trial %d: %.3f mm %.3f deg, %zu outliers, rms %.4f mm, it %d+%d:", t,
                      te * 1e3, ae / deg, r.outliers.size(), r.rms_m * 1e3, r.iterations,
                      r.restarts_iterations);
          for (double e : r.residuals_m) std::printf(" %.3f", e * 1e3);
          std::printf("\n");
        }
        if (!r.degenerate.empty()) ++degenerate;
        if (r.converged) ++converged;
      }
      std::printf("%-26s %6d %7d %9.4f %9.4f %9.5f %9.5f %7.0f%% %8d %6.0f %6.0f %7.1f %7.1f %6d\n",
                  name.c_str(), n, trials, percentile(t_err, 0.5), percentile(t_err, 1.0),
                  percentile(a_err, 0.5), percentile(a_err, 1.0), 100.0 * in_spec / trials,
                  degenerate, percentile(its, 0.5), percentile(its, 1.0), percentile(ms, 0.5),
                  percentile(ms, 1.0), converged);
      std::fflush(stdout);
    }
  }
  return 0;
}
