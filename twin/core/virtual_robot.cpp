#include "twin/core/virtual_robot.h"

#include <cmath>
#include <stdexcept>

namespace props {
namespace {

constexpr double kPi = 3.14159265358979323846;

// k0 + kc cos(phi) + ks sin(phi): every coefficient of the position equations has this form.
struct Trig {
  double k0 = 0, kc = 0, ks = 0;
  double at(double c, double s) const { return k0 + kc * c + ks * s; }
};

// The angle that rotates x onto y about the unit axis w (Paden-Kahan subproblem 1).
double subproblem1(const Vec3& w, const Vec3& x, const Vec3& y) {
  const Vec3 xp = x - w * w.dot(x);
  const Vec3 yp = y - w * w.dot(y);
  return std::atan2(w.dot(xp.cross(yp)), xp.dot(yp));
}

// Roots of f on [-pi, pi): sign changes on a grid, refined by bisection.
template <typename F>
int trigRoots(const F& f, std::array<double, 8>& roots) {
  constexpr int kSamples = 96;
  int n = 0;
  double a = -kPi, fa = f(a);
  for (int i = 1; i <= kSamples && n < 8; ++i) {
    const double b = -kPi + 2.0 * kPi * i / kSamples;
    const double fb = f(b);
    if (fa == 0.0) {
      roots[n++] = a;
    } else if ((fa < 0.0) != (fb < 0.0) && fb != 0.0) {
      double lo = a, hi = b, flo = fa;
      for (int it = 0; it < 60 && hi - lo > 1e-15; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double fm = f(mid);
        if ((fm < 0.0) == (flo < 0.0)) {
          lo = mid;
          flo = fm;
        } else {
          hi = mid;
        }
      }
      roots[n++] = 0.5 * (lo + hi);
    }
    a = b;
    fa = fb;
  }
  return n;
}

// A trigonometric polynomial of degree 4, F(phi) = a0 + sum_k a_k cos k phi + b_k sin k phi,
// fitted exactly from 16 samples. Its roots include close pairs and double roots, which a sign
// test on a grid misses: each grid cell is also searched for an extremum that reaches zero.
class TrigPoly4 {
 public:
  static constexpr int kFit = 16;
  static constexpr int kCells = 64;

  template <typename F>
  explicit TrigPoly4(const F& f) {
    const Tables& t = tables();
    double v[kFit];
    for (int j = 0; j < kFit; ++j) v[j] = f(t.fit_c[j], t.fit_s[j]);
    for (int k = 0; k <= 4; ++k) {
      double ca = 0.0, sb = 0.0;
      for (int j = 0; j < kFit; ++j) {
        const int m = (j * k) % kFit;
        ca += v[j] * t.fit_c[m];
        sb += v[j] * t.fit_s[m];
      }
      a_[k] = ca * (k == 0 ? 1.0 : 2.0) / kFit;
      b_[k] = sb * 2.0 / kFit;
    }
    scale_ = 0.0;
    for (int k = 0; k <= 4; ++k) scale_ = std::max({scale_, std::abs(a_[k]), std::abs(b_[k])});
  }

  // F and dF/dphi at phi, with the harmonics by recurrence from one cos and one sin.
  void eval(double phi, double& value, double& slope) const {
    evalCs(std::cos(phi), std::sin(phi), value, slope);
  }

  // The roots, and F's local minima that are not roots: where it comes nearest zero without
  // reaching it (a branch just out of the virtual robot's reach, whose nearest approach is still
  // a start) and its deepest points between roots.
  int roots(std::array<double, 8>& out, std::array<double, 4>& misses, int& miss_count) const {
    const Tables& t = tables();
    int n = 0;
    miss_count = 0;
    double fa, da;
    evalCs(t.cell_c[0], t.cell_s[0], fa, da);
    for (int i = 1; i <= kCells && n < 8; ++i) {
      const double a = -kPi + 2.0 * kPi * (i - 1) / kCells;
      const double b = -kPi + 2.0 * kPi * i / kCells;
      double fb, db;
      evalCs(t.cell_c[i], t.cell_s[i], fb, db);
      if ((fa < 0.0) != (fb < 0.0)) {
        out[n++] = root(a, b, fa, false);
      } else if ((fa > 0.0 && da < 0.0 && db > 0.0) || (fa < 0.0 && da > 0.0 && db < 0.0)) {
        // An extremum inside the cell: if it crosses zero, a root lies on each side of it.
        const double x = root(a, b, da, true);
        double fx, dx;
        eval(x, fx, dx);
        if (std::abs(fx) <= 1e-13 * scale_) {
          out[n++] = x;  // a double root
        } else if ((fx < 0.0) != (fa < 0.0)) {
          out[n++] = root(a, x, fa, false);
          if (n < 8) out[n++] = root(x, b, fx, false);
        } else if (fa > 0.0 && miss_count < 4) {
          misses[miss_count++] = x;
        }
      } else if (da < 0.0 && db > 0.0 && miss_count < 4) {
        // A minimum below zero, between two roots: the branch's deepest point is a start too.
        misses[miss_count++] = root(a, b, da, true);
      }
      fa = fb;
      da = db;
    }
    return n;
  }

 private:
  struct Tables {
    double fit_c[kFit], fit_s[kFit], cell_c[kCells + 1], cell_s[kCells + 1];
    Tables() {
      for (int j = 0; j < kFit; ++j) {
        fit_c[j] = std::cos(2.0 * kPi * j / kFit);
        fit_s[j] = std::sin(2.0 * kPi * j / kFit);
      }
      for (int i = 0; i <= kCells; ++i) {
        cell_c[i] = std::cos(-kPi + 2.0 * kPi * i / kCells);
        cell_s[i] = std::sin(-kPi + 2.0 * kPi * i / kCells);
      }
    }
  };
  static const Tables& tables() {
    static const Tables t;
    return t;
  }

  void evalCs(double c1, double s1, double& value, double& slope) const {
    double curvature;
    evalCs(c1, s1, value, slope, curvature);
  }
  void evalCs(double c1, double s1, double& value, double& slope, double& curvature) const {
    double ck = c1, sk = s1;
    value = a_[0];
    slope = 0.0;
    curvature = 0.0;
    for (int k = 1; k <= 4; ++k) {
      value += a_[k] * ck + b_[k] * sk;
      slope += k * (b_[k] * ck - a_[k] * sk);
      curvature -= k * k * (a_[k] * ck + b_[k] * sk);
      const double c = ck * c1 - sk * s1;
      sk = sk * c1 + ck * s1;
      ck = c;
    }
  }

  // A zero of F (or of F' when `of_slope`) in [lo, hi], bracketed by a sign change: Newton's
  // steps, falling back to bisection whenever a step leaves the bracket.
  double root(double lo, double hi, double glo, bool of_slope) const {
    double x = 0.5 * (lo + hi);
    for (int it = 0; it < 60; ++it) {
      double f, d, dd;
      evalCs(std::cos(x), std::sin(x), f, d, dd);
      const double g = of_slope ? d : f;
      const double dg = of_slope ? dd : d;
      if (g == 0.0) return x;
      if ((g < 0.0) == (glo < 0.0)) {
        lo = x;
      } else {
        hi = x;
      }
      double next = dg != 0.0 ? x - g / dg : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (std::abs(next - x) < 1e-15 || hi - lo < 1e-15) return next;
      x = next;
    }
    return x;
  }

  double a_[5], b_[5];
  double scale_ = 0.0;
};

Vec3 horizontal(const Vec3& v, const Vec3& z) {
  return v - z * z.dot(v);
}

// The position equations at a target, A_i cos q2 + B_i sin q2 = C_i, each coefficient a sinusoid
// of q3.
struct PositionEquations {
  Trig A1, B1, C1, A2, B2, C2;
};

// The equations for the target P (from axis 1's point; z axis 1): the stored coefficients
// (rows A1, B1, C1, A2, B2, C2) with the target's two terms added.
PositionEquations positionEquations(const double (&eq)[6][3], const Vec3& P, const Vec3& z) {
  auto term = [&eq](int i) { return Trig{eq[i][0], eq[i][1], eq[i][2]}; };
  PositionEquations e{term(0), term(1), term(2), term(3), term(4), term(5)};
  e.C1.k0 += P.squaredNorm();  // only these two depend on the target
  e.C2.k0 += z.dot(P);
  return e;
}

// Values of q3 to solve at: the first exact_count roots, then starts near branches out of reach.
struct Q3Roots {
  std::array<double, 8> roots;
  int count = 0;
  int exact_count = 0;
};

// The (q2, q3) pairs to finish, each marked exact or a start for a branch just out of reach.
struct ElbowCandidates {
  ElbowCandidates() { exact.fill(true); }
  int n = 0;
  std::array<bool, 8> exact;
  std::array<Eigen::Vector2d, 8> q23;
};

// The q3 where the equations (independent in q2) have a common q2: the roots of their
// eliminant, and starts about its nearest approaches to zero.
Q3Roots eliminantRoots(const PositionEquations& e) {
  const Trig &A1 = e.A1, &B1 = e.B1, &C1 = e.C1, &A2 = e.A2, &B2 = e.B2, &C2 = e.C2;
  const TrigPoly4 F([&](double cs, double sn) {
    const double a1 = A1.at(cs, sn), b1 = B1.at(cs, sn), c1 = C1.at(cs, sn);
    const double a2 = A2.at(cs, sn), b2 = B2.at(cs, sn), c2 = C2.at(cs, sn);
    const double d = a1 * b2 - a2 * b1, x = c1 * b2 - c2 * b1, y = a1 * c2 - a2 * c1;
    return x * x + y * y - d * d;
  });
  Q3Roots q3;
  std::array<double, 4> misses;
  int near_misses = 0;
  q3.count = F.roots(q3.roots, misses, near_misses);
  // The nearest approaches too: where a branch is just out of the virtual robot's reach, the
  // real arm may still reach it, and they are its start.
  q3.exact_count = q3.count;
  if (q3.count >= 4) near_misses = 0;
  // The nearest approach is a stretched (singular) arm; start a little bent to either side.
  constexpr double kBend = 0.3;
  for (int i = 0; i < near_misses && q3.count < 7; ++i) {
    q3.roots[q3.count++] = misses[i] - kBend;
    q3.roots[q3.count++] = misses[i] + kBend;
  }
  return q3;
}

// The candidates where the two equations are independent in q2: q3 from their eliminant, then
// q2 from both.
ElbowCandidates generalElbows(const PositionEquations& e) {
  const Q3Roots q3 = eliminantRoots(e);
  ElbowCandidates out;
  for (int r = 0; r < q3.count; ++r) {
    const double cs = std::cos(q3.roots[r]), sn = std::sin(q3.roots[r]);
    const double a1 = e.A1.at(cs, sn), b1 = e.B1.at(cs, sn), c1 = e.C1.at(cs, sn);
    const double a2 = e.A2.at(cs, sn), b2 = e.B2.at(cs, sn), c2 = e.C2.at(cs, sn);
    const double d = a1 * b2 - a2 * b1;
    if (std::abs(d) < 1e-14) continue;
    out.exact[out.n] = r < q3.exact_count;
    out.q23[out.n++] =
        Eigen::Vector2d(std::atan2((a1 * c2 - a2 * c1) / d, (c1 * b2 - c2 * b1) / d), q3.roots[r]);
  }
  return out;
}

// Equations proportional in q2: the one (q) that gives q2, and the other (o), whose remainder
// G(q3) once the q2 terms are taken out gives q3 alone.
struct SplitEquations {
  Trig Aq, Bq, Cq, Ao, Bo, Co;
  double operator()(double phi) const {
    const double cs = std::cos(phi), sn = std::sin(phi);
    const double aq = Aq.at(cs, sn), bq = Bq.at(cs, sn);
    const double lambda = (Ao.at(cs, sn) * aq + Bo.at(cs, sn) * bq) / (aq * aq + bq * bq);
    return Co.at(cs, sn) - lambda * Cq.at(cs, sn);
  }
};

// The proportional equations split for solving.
SplitEquations splitEquations(const PositionEquations& e) {
  // Use the equation with the larger q2 coefficients for q2, the other's remainder for q3.
  const bool use2 = std::hypot(e.A2.k0, e.A2.kc) + std::hypot(e.B2.k0, e.B2.kc) >
                    1e-9 * (std::hypot(e.A1.k0, e.A1.kc) + std::hypot(e.B1.k0, e.B1.kc));
  if (use2) return SplitEquations{e.A2, e.B2, e.C2, e.A1, e.B1, e.C1};
  return SplitEquations{e.A1, e.B1, e.C1, e.A2, e.B2, e.C2};
}

// The roots of the remainder G, or where there are fewer than two, starts at its nearest
// approaches to zero.
Q3Roots remainderRoots(const SplitEquations& G) {
  Q3Roots q3;
  q3.count = trigRoots(G, q3.roots);
  q3.exact_count = q3.count;
  if (q3.count < 2) {
    // A branch out of the virtual robot's reach: its nearest approaches, the local minima of
    // |G| that are not roots.
    constexpr int kSamples = 64;
    double g[kSamples];
    for (int i = 0; i < kSamples; ++i) g[i] = std::abs(G(-kPi + 2 * kPi * i / kSamples));
    for (int i = 0; i < kSamples && q3.count < 4; ++i) {
      const double phi = -kPi + 2 * kPi * i / kSamples;
      bool near_root = false;
      for (int r = 0; r < q3.exact_count; ++r) {
        near_root = near_root || std::abs(std::remainder(phi - q3.roots[r], 2 * kPi)) < 0.2;
      }
      if (!near_root && g[i] <= g[(i + kSamples - 1) % kSamples] && g[i] < g[(i + 1) % kSamples]) {
        q3.roots[q3.count++] = phi;
      }
    }
  }
  return q3;
}

// The candidates where the equations are proportional in q2 (as when axis 2 meets axis 1): q3
// from the remainder, then both elbows q2 from the other equation.
ElbowCandidates degenerateElbows(const PositionEquations& e) {
  const SplitEquations G = splitEquations(e);
  const Q3Roots q3 = remainderRoots(G);
  ElbowCandidates out;
  for (int r = 0; r < q3.count && out.n < 7; ++r) {
    const double cs = std::cos(q3.roots[r]), sn = std::sin(q3.roots[r]);
    const double aq = G.Aq.at(cs, sn), bq = G.Bq.at(cs, sn), cq = G.Cq.at(cs, sn);
    const double rr = std::hypot(aq, bq);
    if (rr < 1e-14) continue;
    const double base = std::atan2(bq, aq);
    const bool within = std::abs(cq) <= rr * (1 + 1e-9);
    // Out of reach the nearest approach is the stretched (singular) elbow; start a little
    // bent to either side instead, where Newton's method has a Jacobian to work with.
    constexpr double kBend = 0.3;
    const double spread =
        within ? std::acos(std::clamp(cq / rr, -1.0, 1.0)) : (cq > 0.0 ? kBend : kPi - kBend);
    out.exact[out.n] = out.exact[out.n + 1] = r < q3.exact_count && within;
    out.q23[out.n++] = Eigen::Vector2d(base + spread, q3.roots[r]);
    out.q23[out.n++] = Eigen::Vector2d(base - spread, q3.roots[r]);
  }
  return out;
}

}  // namespace

std::string ArmConfig::name() const {
  return std::string(front ? "front" : "back") + (up ? "-up" : "-down") +
         (noflip ? "-noflip" : "-flip");
}

std::optional<ArmConfig> parseArmConfig(const std::string& name) {
  for (int i = 0; i < 8; ++i) {
    const ArmConfig c{(i & 4) == 0, (i & 2) == 0, (i & 1) == 0};
    if (c.name() == name) return c;
  }
  return std::nullopt;
}

std::vector<std::string> allArmConfigNames() {
  std::vector<std::string> names;
  for (int i = 0; i < 8; ++i)
    names.push_back(ArmConfig{(i & 4) == 0, (i & 2) == 0, (i & 1) == 0}.name());
  return names;
}

bool VirtualRobot::applicable(const KinematicChain& chain) {
  if (chain.dof() != 6) return false;
  for (const ZrpJoint& j : chain.joints) {
    if (j.type != JointType::kRevolute) return false;
  }
  const auto& u = chain.joints;
  return u[3].u_B.cross(u[4].u_B).norm() > 1e-6 && u[4].u_B.cross(u[5].u_B).norm() > 1e-6 &&
         u[0].u_B.cross(u[1].u_B).norm() > 1e-6;
}

VirtualRobot::VirtualRobot(const KinematicChain& chain) : real_(chain), virtual_(chain) {
  if (!applicable(chain)) {
    throw std::invalid_argument(
        "the near-position method needs 6 revolute joints with axes 1-2, "
        "4-5 and 5-6 not parallel");
  }
  const ZrpJoint& j4 = chain.joints[3];
  const ZrpJoint& j5 = chain.joints[4];
  const ZrpJoint& j6 = chain.joints[5];
  // W: the point of axis 4 nearest axis 5 (their common perpendicular's foot on axis 4).
  const Vec3 w0 = j4.b_B - j5.b_B;
  const double b = j4.u_B.dot(j5.u_B);
  const double t = (b * j5.u_B.dot(w0) - j4.u_B.dot(w0)) / (1.0 - b * b);
  W_ = j4.b_B + t * j4.u_B;
  auto offAxis = [&](const ZrpJoint& j) { return (W_ - j.b_B) - j.u_B * j.u_B.dot(W_ - j.b_B); };
  shift5_ = offAxis(j5).norm();
  shift6_ = offAxis(j6).norm();
  virtual_.joints[4].b_B = W_;
  virtual_.joints[5].b_B = W_;
  w_T_ = chain.X_BT0.linear().transpose() * (W_ - chain.X_BT0.translation());
  const Vec3& z = chain.joints[0].u_B;
  reach_dir_ = horizontal(W_ - chain.joints[0].b_B, z);
  if (reach_dir_.norm() < 1e-9)
    reach_dir_ = horizontal(chain.joints[1].b_B - chain.joints[0].b_B, z);
  if (reach_dir_.norm() < 1e-9) reach_dir_ = horizontal(chain.joints[1].u_B.cross(z), z);
  reach_dir_.normalize();
  scale_ = std::max(1e-3, (W_ - chain.joints[0].b_B).norm());

  // The position equations' coefficients (solvePosition), all but the target's two terms.
  const ZrpJoint& j1 = chain.joints[0];
  const ZrpJoint& j2 = chain.joints[1];
  const ZrpJoint& j3 = chain.joints[2];
  const Vec3& u2 = j2.u_B;
  const Vec3& u3 = j3.u_B;
  const Vec3 c = j2.b_B - j1.b_B;
  const Vec3 m = W_ - j3.b_B;
  const Vec3 m_par = u3 * u3.dot(m);
  const Vec3 h0 = m_par + (j3.b_B - j2.b_B);
  const Vec3 h1 = m - m_par;
  const Vec3 h2 = u3.cross(m);
  auto lin = [&](const Vec3& a) { return Trig{a.dot(h0), a.dot(h1), a.dot(h2)}; };
  const double cu2 = c.dot(u2), zu2 = z.dot(u2);
  const Trig hu2 = lin(u2);
  Trig terms[6];
  terms[0] = lin(2.0 * (c - cu2 * u2));  // A1
  terms[1] = lin(2.0 * c.cross(u2));     // B1
  terms[2] = Trig{-c.squaredNorm() - h0.squaredNorm() - h1.squaredNorm() - 2 * cu2 * hu2.k0,
                  -2.0 * h0.dot(h1) - 2 * cu2 * hu2.kc,
                  -2.0 * h0.dot(h2) - 2 * cu2 * hu2.ks};                    // C1 - |P|^2
  terms[3] = lin(z - zu2 * u2);                                             // A2
  terms[4] = lin(z.cross(u2));                                              // B2
  terms[5] = Trig{-z.dot(c) - zu2 * hu2.k0, -zu2 * hu2.kc, -zu2 * hu2.ks};  // C2 - z.P
  for (int i = 0; i < 6; ++i) {
    eq_[i][0] = terms[i].k0;
    eq_[i][1] = terms[i].kc;
    eq_[i][2] = terms[i].ks;
  }
  // Are the two equations proportional in q2 (as when axis 2 meets axis 1)? Then one
  // combination is free of q2 and gives q3 alone.
  double max_d = 0.0, max_norm = 0.0;
  for (int i = 0; i < 16; ++i) {
    const double phi = -kPi + 2 * kPi * i / 16;
    const double cs = std::cos(phi), sn = std::sin(phi);
    const double a1 = terms[0].at(cs, sn), b1 = terms[1].at(cs, sn);
    const double a2 = terms[3].at(cs, sn), b2 = terms[4].at(cs, sn);
    max_d = std::max(max_d, std::abs(a1 * b2 - a2 * b1));
    max_norm = std::max(max_norm, std::hypot(a1, b1) * std::hypot(a2, b2));
  }
  degenerate_ = max_d < 1e-9 * std::max(max_norm, 1e-12);
}

int VirtualRobot::solvePosition(const Vec3& p_w, std::array<Eigen::Vector3d, 8>& q123,
                                std::array<bool, 8>& exact_out) const {
  // S1 S2 S3 W = p_w. Rotation about axis 1 keeps |f|^2 and z.f of f = S2 S3 W - o, which gives
  // two equations A cos(q2) + B sin(q2) = C whose coefficients are sinusoids of q3.
  const ZrpJoint& j1 = real_.joints[0];
  const ZrpJoint& j2 = real_.joints[1];
  const ZrpJoint& j3 = real_.joints[2];
  const Vec3& z = j1.u_B;
  const Vec3 P = p_w - j1.b_B;
  const PositionEquations e = positionEquations(eq_, P, z);
  const ElbowCandidates c = degenerate_ ? degenerateElbows(e) : generalElbows(e);

  // q1 turns f's horizontal part onto P's.
  int out = 0;
  for (int i = 0; i < c.n; ++i) {
    const Vec3 f = jointScrew(j2, c.q23[i][0]) * (jointScrew(j3, c.q23[i][1]) * W_) - j1.b_B;
    const Vec3 fh = horizontal(f, z), ph = horizontal(P, z);
    const double q1 = fh.norm() < 1e-12 ? 0.0 : std::atan2(z.dot(fh.cross(ph)), fh.dot(ph));
    const Vec3 reached = jointScrew(j1, q1) * (f + j1.b_B);
    if (c.exact[i] && (reached - p_w).norm() > 1e-7 * scale_) continue;
    exact_out[out] = c.exact[i];
    q123[out++] = Eigen::Vector3d(q1, c.q23[i][0], c.q23[i][1]);
  }
  return out;
}

int VirtualRobot::solveOrientation(const Mat3& M, std::array<Eigen::Vector3d, 2>& q456) const {
  // R4 R5 R6 = M. R6 keeps u6, so R4 R5 u6 = M u6 (Paden-Kahan subproblem 2), then q6.
  const Vec3& w1 = real_.joints[3].u_B;
  const Vec3& w2 = real_.joints[4].u_B;
  const Vec3& w6 = real_.joints[5].u_B;
  const Vec3 p = w6, q = M * w6;
  const double c12 = w1.dot(w2);
  const double den = c12 * c12 - 1.0;
  const double alpha = (c12 * w2.dot(p) - w1.dot(q)) / den;
  const double beta = (c12 * w1.dot(q) - w2.dot(p)) / den;
  const Vec3 w12 = w1.cross(w2);
  double g2 =
      (p.squaredNorm() - alpha * alpha - beta * beta - 2 * alpha * beta * c12) / w12.squaredNorm();
  if (g2 < -1e-9) return 0;
  g2 = std::max(0.0, g2);
  const int count = g2 > 0.0 ? 2 : 1;
  for (int k = 0; k < count; ++k) {
    const double gamma = (k == 0 ? 1.0 : -1.0) * std::sqrt(g2);
    const Vec3 zz = alpha * w1 + beta * w2 + gamma * w12;
    const double q5 = subproblem1(w2, p, zz);
    const double q4 = -subproblem1(w1, q, zz);
    const Mat3 R6 = (rotationAbout(w1, q4) * rotationAbout(w2, q5)).transpose() * M;
    // Any vector off axis 6 shows R6's angle.
    const Vec3 v = std::abs(w6.x()) < 0.9 ? w6.cross(Vec3::UnitX()) : w6.cross(Vec3::UnitY());
    const double q6 = subproblem1(w6, v, R6 * v);
    q456[k] = Eigen::Vector3d(q4, q5, q6);
  }
  return count;
}

void VirtualRobot::solve(const Iso3& X_BT, const Vec3& position_shift,
                         std::vector<VirtualSolution>& out, bool with_config) const {
  out.clear();
  const Mat3& R_t = X_BT.linear();
  const Vec3 p_t = X_BT.translation() + position_shift;
  const Vec3 p_w = p_t + R_t * w_T_;
  std::array<Eigen::Vector3d, 8> q123;
  std::array<bool, 8> exact;
  const int n = solvePosition(p_w, q123, exact);
  const Mat3 R0t = real_.X_BT0.linear().transpose();
  for (int i = 0; i < n; ++i) {
    const Mat3 R123 = rotationAbout(real_.joints[0].u_B, q123[i][0]) *
                      rotationAbout(real_.joints[1].u_B, q123[i][1]) *
                      rotationAbout(real_.joints[2].u_B, q123[i][2]);
    std::array<Eigen::Vector3d, 2> q456;
    const int m = solveOrientation(R123.transpose() * R_t * R0t, q456);
    for (int k = 0; k < m; ++k) {
      VirtualSolution s;
      s.q << q123[i], q456[k];
      if (with_config) s.config = configOf(s.q);
      s.exact = exact[i];
      out.push_back(s);
    }
  }
}

ArmConfig VirtualRobot::configOf(const Eigen::VectorXd& q) const {
  const ZrpJoint& j1 = real_.joints[0];
  const Vec3& z = j1.u_B;
  const Iso3 S1 = jointScrew(j1, q[0]);
  const Iso3 S12 = S1 * jointScrew(real_.joints[1], q[1]);
  const Iso3 S123 = S12 * jointScrew(real_.joints[2], q[2]);
  const Vec3 wrist = S123 * W_;
  ArmConfig c;
  // Shoulder: is the wrist in front of axis 1, in the arm's own horizontal direction?
  c.front = horizontal(wrist - j1.b_B, z).dot(S1.linear() * reach_dir_) >= 0.0;
  // Elbow: is the elbow on the upper side of the shoulder-wrist line, in the arm's plane?
  const Vec3 shoulder = S1 * real_.joints[1].b_B;
  const Vec3 elbow = S12 * real_.joints[2].b_B;
  Vec3 up = (wrist - shoulder).cross(S1.linear() * real_.joints[1].u_B);
  if (up.dot(z) < 0.0) up = -up;
  c.up = (elbow - shoulder).dot(up) >= 0.0;
  // Wrist: the sense of the angle from axis 4 to axis 6 about axis 5.
  const Mat3 R4 = S123.linear() * rotationAbout(real_.joints[3].u_B, q[3]);
  const Vec3 a4 = S123.linear() * real_.joints[3].u_B;
  const Vec3 a5 = R4 * real_.joints[4].u_B;
  const Vec3 a6 = R4 * rotationAbout(real_.joints[4].u_B, q[4]) * real_.joints[5].u_B;
  c.noflip = a4.cross(a6).dot(a5) >= 0.0;
  return c;
}

}  // namespace props
