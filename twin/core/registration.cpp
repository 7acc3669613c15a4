#include "twin/core/registration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace props {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// The row of d(distance)/d(twist) for a point on the surface at p (from the points' centre)
// with normal n, the twist [w; v] about that centre moving the die (base frame), the rotation
// as w = angle x length (so that all six columns are of the same size).
Vec6 row(const Vec3& p, const Vec3& n, double length) {
  Vec6 r;
  r << -p.cross(n) / length, -n;
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

// "(x, y, z)" rounded to `digits` decimals, with no "-0.000".
std::string vecText(const Vec3& v, int digits) {
  const double k = std::pow(10.0, digits);
  auto r = [&](double x) { return std::round(x * k) / k + 0.0; };
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.*f, %.*f, %.*f)", digits, r(v.x()), digits, r(v.y()), digits,
                r(v.z()));
  return buf;
}

// A direction with its largest component positive: one name for u and -u.
Vec3 canonicalDirection(const Vec3& u) {
  int i = 0;
  u.cwiseAbs().maxCoeff(&i);
  return u[i] < 0.0 ? Vec3(-u) : u;
}

// The free directions in words: the null space N (scaled twists about `centre` as columns)
// split into the
// translations it holds (combinations with no rotation) and the rotations left, each a rotation
// about an axis through a point.
std::vector<std::string> describe(const Eigen::Matrix<double, 6, Eigen::Dynamic>& N, double length,
                                  const Vec3& centre) {
  std::vector<std::string> out;
  const int k = static_cast<int>(N.cols());
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(N.topRows<3>()), Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  for (int j = 0; j < k; ++j) {
    const Vec6 e = N * svd.matrixV().col(j);
    const double sj = j < s.size() ? s[j] : 0.0;
    if (sj < 1e-6) {
      out.push_back("translation along " +
                    vecText(canonicalDirection(e.tail<3>().normalized()), 3));
      continue;
    }
    const Vec3 omega = e.head<3>() / length;
    const Vec3 v = e.tail<3>();
    const Vec3 through = centre + omega.cross(v) / omega.squaredNorm();
    out.push_back("rotation about " + vecText(canonicalDirection(omega.normalized()), 3) +
                  " through " + vecText(through, 4) + " m");
  }
  return out;
}

}  // namespace

namespace {

// A fit in progress: its inputs, the pose and residuals so far (in `out`), and each point's foot,
// normal and weight at that pose.
struct Fit {
  Fit(ContactSurface& surface_in, const std::vector<const SurfacePatch*>& faces_in,
      const std::vector<Vec3>& p_B_in, const Iso3& guess_X_BD,
      const RegistrationOptions& options_in);

  ContactSurface& surface;
  const std::vector<const SurfacePatch*>& faces;
  const std::vector<Vec3>& p_B;
  const RegistrationOptions& options;
  int N = 0;
  Vec3 centre = Vec3::Zero();
  double spread = 0.0;
  RegistrationResult out;
  std::vector<Vec3> foot_B, n_B;
  std::vector<char> found;
  std::vector<double> weight, frozen;
};

Fit::Fit(ContactSurface& surface_in, const std::vector<const SurfacePatch*>& faces_in,
         const std::vector<Vec3>& p_B_in, const Iso3& guess_X_BD,
         const RegistrationOptions& options_in)
    : surface(surface_in), faces(faces_in), p_B(p_B_in), options(options_in) {
  N = static_cast<int>(p_B.size());
  if (N < 3) {
    throw std::invalid_argument("registration: expected at least 3 points, got " +
                                std::to_string(N));
  }
  // The points' spread: rotations are scaled by it, so that both halves of a twist are metres.
  for (const Vec3& p : p_B) centre += p;
  centre /= N;
  for (const Vec3& p : p_B) spread += (p - centre).squaredNorm();
  spread = std::max(std::sqrt(spread / N), 1e-6);

  out.X_BD = guess_X_BD;
  out.residuals_m.assign(static_cast<size_t>(N), std::numeric_limits<double>::quiet_NaN());
  foot_B.resize(static_cast<size_t>(N));
  n_B.resize(static_cast<size_t>(N));
  found.assign(static_cast<size_t>(N), 0);
  weight.assign(static_cast<size_t>(N), 1.0);
}

// The residuals and feet at the current pose.
void evaluate(Fit& f) {
  RegistrationResult& out = f.out;
  const RegistrationOptions& options = f.options;
  const Iso3 X_DB = out.X_BD.inverse();
  for (int i = 0; i < f.N; ++i) {
    const Vec3 q_D = X_DB * f.p_B[static_cast<size_t>(i)];
    SurfaceFoot foot;
    f.found[static_cast<size_t>(i)] = 0;
    if (!f.surface.closest(q_D, options.reach_m, foot)) continue;
    Vec3 n = foot.n_W;
    if (options.probe_radius_m > 0.0 && foot.face >= 0 && std::isfinite(foot.u) &&
        static_cast<size_t>(foot.face) < f.faces.size() &&
        f.faces[static_cast<size_t>(foot.face)]) {
      // The face's own outward side: the ball's centre is outside by its radius.
      Vec3 p, n_out;
      f.faces[static_cast<size_t>(foot.face)]->pointNormal(foot.u, foot.v, p, n_out);
      if (n_out.dot(n) < 0.0) n = -n;
    }
    const double d = (q_D - foot.p_W).dot(n);
    out.residuals_m[static_cast<size_t>(i)] = d - options.probe_radius_m;
    f.foot_B[static_cast<size_t>(i)] = out.X_BD * foot.p_W;
    f.n_B[static_cast<size_t>(i)] = out.X_BD.linear() * n;
    f.found[static_cast<size_t>(i)] = 1;
  }
}

// Tukey's biweight cut-off, from a robust scale of the residuals; none with fewer than 3 feet.
std::optional<double> biweightCutoff(const Fit& f) {
  // Tukey's biweight on a robust scale of the residuals (the median absolute deviation).
  std::vector<double> abs_r;
  for (int i = 0; i < f.N; ++i) {
    if (f.found[static_cast<size_t>(i)])
      abs_r.push_back(std::abs(f.out.residuals_m[static_cast<size_t>(i)]));
  }
  if (static_cast<int>(abs_r.size()) < 3) return std::nullopt;
  // The fit absorbs six degrees of freedom of the residuals: the scale is corrected for them.
  const double n_found = static_cast<double>(abs_r.size());
  const double dof = n_found > 7.0 ? std::sqrt(n_found / (n_found - 6.0)) : 2.0;
  const double scale = std::max(1.4826 * dof * median(abs_r), f.options.noise_floor_m);
  const double c = 4.685 * scale;
  return c;
}

// The Gauss-Newton normal equations of the weighted points, H step = -g.
struct NormalEquations {
  Mat6 H = Mat6::Zero();
  Vec6 g = Vec6::Zero();
};

// Reweights the points for the cut-off c and sums their normal equations.
NormalEquations weightedNormalEquations(Fit& f, double c) {
  NormalEquations ne;
  for (int i = 0; i < f.N; ++i) {
    const size_t k = static_cast<size_t>(i);
    f.weight[k] = 0.0;
    if (!f.found[k]) continue;
    const double r = f.out.residuals_m[k];
    const double t = r / c;
    // The weights settle after 10 iterations, so that reweighting cannot cycle.
    if (f.out.iterations < 10)
      f.weight[k] = std::abs(t) < 1.0 ? (1.0 - t * t) * (1.0 - t * t) : 0.0;
    else
      f.weight[k] = f.frozen[k];
    const Vec6 J = row(f.foot_B[k] - f.centre, f.n_B[k], f.spread);
    ne.H += f.weight[k] * J * J.transpose();
    ne.g += f.weight[k] * J * r;
  }
  return ne;
}

// The step in the directions the points fix; none along the free ones.
Vec6 fixedStep(const NormalEquations& ne, double degenerate_ratio) {
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(ne.H);
  const double top = std::max(eig.eigenvalues()[5], 1e-300);
  Vec6 step = Vec6::Zero();
  for (int j = 0; j < 6; ++j) {
    const double l = eig.eigenvalues()[j];
    if (l <= degenerate_ratio * top) continue;
    const Vec6 e = eig.eigenvectors().col(j);
    step -= e * (e.dot(ne.g) / l);
  }
  return step;
}

// A twist about the points' centre: the rotation vector w (radians) and the translation v.
struct Twist {
  Vec3 w = Vec3::Zero();
  Vec3 v = Vec3::Zero();
};

// The scaled step as a twist, shortened where it would go too far.
Twist limitedTwist(const Vec6& step, double spread, double reach_m) {
  Vec3 w = step.head<3>() / spread;
  Vec3 v = step.tail<3>();
  // A step is at most half the reach and 0.1 rad: along a weakly fixed direction a full
  // Gauss-Newton step can leave the faces altogether.
  const double limit = std::max(std::max(v.norm() / (0.5 * reach_m), w.norm() / 0.1), 1.0);
  v /= limit;
  w /= limit;
  return {w, v};
}

// The pose X_BD moved by the twist, its rotation kept orthonormal.
Iso3 movedBy(const Iso3& X_BD, const Twist& twist, const Vec3& centre) {
  const Vec3& w = twist.w;
  const Vec3& v = twist.v;
  // The twist is about the points' centre: rotate about it, then translate.
  Iso3 T = Iso3::Identity();
  if (w.norm() > 0.0) T.linear() = rotationAbout(w.normalized(), w.norm());
  T.translation() = v + centre - T.linear() * centre;
  Iso3 X = T * X_BD;
  X.linear() = Eigen::Quaterniond(X.linear()).normalized().toRotationMatrix();
  return X;
}

// Reweighted Gauss-Newton steps from the guess until a step is negligible or the iterations run
// out.
void iterate(Fit& f) {
  RegistrationResult& out = f.out;
  evaluate(f);
  for (out.iterations = 0; out.iterations < f.options.max_iterations; ++out.iterations) {
    const std::optional<double> c = biweightCutoff(f);
    if (!c) break;
    const NormalEquations ne = weightedNormalEquations(f, *c);
    if (out.iterations == 9) f.frozen = f.weight;
    const Vec6 step = fixedStep(ne, f.options.degenerate_ratio);
    const Twist twist = limitedTwist(step, f.spread, f.options.reach_m);
    out.X_BD = movedBy(out.X_BD, twist, f.centre);
    evaluate(f);
    if (twist.v.norm() < 1e-9 && twist.w.norm() < 1e-9) {  // a nanometre, a nanoradian
      out.converged = true;
      ++out.iterations;
      break;
    }
  }
}

// The points' information at the solution: unweighted (what they can fix) and weighted, with the
// weighted sum of squared residuals and the sum of the weights.
struct Information {
  Mat6 H = Mat6::Zero();
  Mat6 H_weighted = Mat6::Zero();
  double wsq = 0.0, wsum = 0.0;
};

// Sums the information at the solution and sorts the points into outliers and kept ones, the
// kept ones giving the rms and largest residual.
Information tallyPoints(Fit& f) {
  RegistrationResult& out = f.out;
  // The information of the points at the solution, all weights 1: what they can fix.
  Information info;
  double sq = 0.0;
  int kept = 0;
  for (int i = 0; i < f.N; ++i) {
    const size_t k = static_cast<size_t>(i);
    if (!f.found[k]) {
      out.outliers.push_back(i);
      continue;
    }
    const Vec6 J = row(f.foot_B[k] - f.centre, f.n_B[k], f.spread);
    info.H += J * J.transpose();
    info.H_weighted += f.weight[k] * J * J.transpose();
    info.wsq += f.weight[k] * out.residuals_m[k] * out.residuals_m[k];
    info.wsum += f.weight[k];
    if (f.weight[k] < 1e-3) {
      out.outliers.push_back(i);
      continue;
    }
    sq += out.residuals_m[k] * out.residuals_m[k];
    out.max_m = std::max(out.max_m, std::abs(out.residuals_m[k]));
    ++kept;
  }
  out.rms_m = kept > 0 ? std::sqrt(sq / kept) : 0.0;
  return info;
}

// How well the solution is known: its standard deviations, and the directions left free.
void assessSolution(Fit& f, const Information& info) {
  RegistrationResult& out = f.out;
  // The estimate's standard deviations, sigma^2 H^-1 with sigma from the weighted residuals.
  if (info.wsum > 6.5) {
    const double sigma2 = info.wsq / (info.wsum - 6.0);
    const Mat6 cov = sigma2 * info.H_weighted.ldlt().solve(Mat6::Identity());
    out.std_translation_m = std::sqrt(std::max(cov.bottomRightCorner<3, 3>().trace(), 0.0));
    out.std_rotation_rad = std::sqrt(std::max(cov.topLeftCorner<3, 3>().trace(), 0.0)) / f.spread;
  }
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(info.H);
  const double top = std::max(eig.eigenvalues()[5], 1e-300);
  out.min_information_ratio = std::max(eig.eigenvalues()[0], 0.0) / top;
  int free = 0;
  while (free < 6 && eig.eigenvalues()[free] <= f.options.degenerate_ratio * top) ++free;
  if (free > 0) out.degenerate = describe(eig.eigenvectors().leftCols(free), f.spread, f.centre);
}

RegistrationResult registerFrom(ContactSurface& surface,
                                const std::vector<const SurfacePatch*>& faces,
                                const std::vector<Vec3>& p_B, const Iso3& guess_X_BD,
                                const RegistrationOptions& options) {
  Fit f(surface, faces, p_B, guess_X_BD, options);
  iterate(f);
  const Information info = tallyPoints(f);
  assessSolution(f, info);
  return f.out;
}

// The fit's robust cost: squared residuals, each at most (1 mm)^2, a missing foot as 1 mm.
double robustCost(const RegistrationResult& r) {
  double cost = 0.0;
  for (double e : r.residuals_m) cost += std::isfinite(e) ? std::min(e * e, 1e-6) : 1e-6;
  return cost;
}

}  // namespace

RegistrationResult registerPoints(ContactSurface& surface,
                                  const std::vector<const SurfacePatch*>& faces,
                                  const std::vector<Vec3>& p_B, const Iso3& guess_X_BD,
                                  const RegistrationOptions& options) {
  RegistrationResult best = registerFrom(surface, faces, p_B, guess_X_BD, options);
  // A fit with outliers, or whose residuals are all large, may have matched points to the wrong
  // faces (a guess degrees off moves the far ends of a die by centimetres): it is tried again from
  // the guess turned 5 degrees about each axis through the points' centre and moved 5 mm along
  // each, and the fit with the lowest robust cost is kept. The first start without outliers ends
  // the search.
  auto good = [&](const RegistrationResult& r) {
    return r.outliers.empty() && r.converged && r.rms_m <= options.suspect_rms_m;
  };
  if (good(best) || !best.degenerate.empty()) return best;
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : p_B) centre += p;
  centre /= static_cast<double>(p_B.size());
  double best_cost = robustCost(best);
  int total = best.iterations;
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      for (int kind = 0; kind < 2; ++kind) {
        Iso3 T = Iso3::Identity();
        if (kind == 0) {
          T.linear() = rotationAbout(Vec3::Unit(axis), sign * 5.0 * 3.14159265358979323846 / 180.0);
          T.translation() = centre - T.linear() * centre;
        } else {
          T.translation() = sign * 0.005 * Vec3::Unit(axis);
        }
        RegistrationResult r = registerFrom(surface, faces, p_B, T * guess_X_BD, options);
        total += r.iterations;
        const double cost = robustCost(r);
        if (cost < best_cost) {
          best_cost = cost;
          best = std::move(r);
        }
        if (good(best)) {
          best.restarts_iterations = total - best.iterations;
          return best;
        }
      }
    }
  }
  best.restarts_iterations = total - best.iterations;
  return best;
}

std::vector<int> chooseProbePoints(const std::vector<Vec3>& p_D, const std::vector<Vec3>& n_D,
                                   int n) {
  const int C = static_cast<int>(std::min(p_D.size(), n_D.size()));
  Vec3 centre = Vec3::Zero();
  for (int i = 0; i < C; ++i) centre += p_D[static_cast<size_t>(i)];
  if (C > 0) centre /= C;
  // Rotations weigh by the candidates' rms distance from their centre. (Weighing them by the
  // farthest candidate's distance chose points nearer the ends, which from a guess 5 degrees off
  // were matched to the wrong faces more often, and fixed the angle no better: measured.)
  double spread = 0.0;
  for (int i = 0; i < C; ++i) spread += (p_D[static_cast<size_t>(i)] - centre).squaredNorm();
  spread = std::max(std::sqrt(spread / std::max(C, 1)), 1e-6);
  std::vector<int> chosen;
  std::vector<char> taken(static_cast<size_t>(C), 0);
  Mat6 H = Mat6::Zero();
  for (int k = 0; k < n && k < C; ++k) {
    int best = -1;
    double best_value = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < C; ++i) {
      if (taken[static_cast<size_t>(i)]) continue;
      const Vec6 J = row(p_D[static_cast<size_t>(i)] - centre, n_D[static_cast<size_t>(i)], spread);
      const Mat6 Hi = H + J * J.transpose();
      // Until six points: log det with a small ridge; then the smallest eigenvalue.
      const Eigen::SelfAdjointEigenSolver<Mat6> eig(Hi, Eigen::EigenvaluesOnly);
      double value = 0.0;
      if (k < 6) {
        for (int j = 0; j < 6; ++j) value += std::log(std::max(eig.eigenvalues()[j], 0.0) + 1e-9);
      } else {
        value = eig.eigenvalues()[0];
      }
      if (value > best_value) {
        best_value = value;
        best = i;
      }
    }
    taken[static_cast<size_t>(best)] = 1;
    const Vec6 J =
        row(p_D[static_cast<size_t>(best)] - centre, n_D[static_cast<size_t>(best)], spread);
    H += J * J.transpose();
    chosen.push_back(best);
  }
  return chosen;
}

}  // namespace props
