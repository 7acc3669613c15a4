#include "twin/core/contact_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace props {
namespace {

constexpr int kSamples = 24;          // per direction, for cold starts
constexpr double kWarmReach = 2e-3;   // a warm start serves queries this near the last one
constexpr double kBoxSlack = 1e-3;    // a face's mesh box grown by this (chordal error, margins)
constexpr double kStepTol = 1e-11;    // Newton converged: 3D step below this
constexpr double kTangentTol = 1e-7;  // a foot: q - p along the normal within this
constexpr double kPi = 3.14159265358979323846;

// The closest point of triangle a b c to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// A point of a face's sample grid: where cold starts begin.
struct FaceSample {
  double u, v;
  Vec3 p;
};

// A face's parameters.
struct UV {
  double u, v;
};

// The closest point of the near faces' mesh triangles (squared distance, its face; -1: none).
struct EdgePoint {
  double d2 = std::numeric_limits<double>::infinity();
  Vec3 p = Vec3::Zero();
  int face = -1;
};

// The face's sample grid, (kSamples + 1)^2 points of its parameter rectangle; the points the
// adapter cannot evaluate are left out.
std::vector<FaceSample> sampleGrid(const SurfacePatch& s) {
  std::vector<FaceSample> samples;
  for (int i = 0; i <= kSamples; ++i) {
    for (int j = 0; j <= kSamples; ++j) {
      const double su = s.u1() + (s.u2() - s.u1()) * i / kSamples;
      const double sv = s.v1() + (s.v2() - s.v1()) * j / kSamples;
      try {
        samples.push_back({su, sv, s.point(su, sv)});
      } catch (const SurfaceError&) {
        // a point the adapter cannot evaluate is no start
      }
    }
  }
  return samples;
}

// The (u, v) of the sample nearest q; `start` when none is nearer than infinity.
UV nearestSample(const std::vector<FaceSample>& samples, const Vec3& q, UV start) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const FaceSample& x : samples) {
    const double d2 = (x.p - q).squaredNorm();
    if (d2 < nearest) {
      nearest = d2;
      start.u = x.u;
      start.v = x.v;
    }
  }
  return start;
}

// The foot moved onto the bump, its normal tilted by the bump's slope.
SurfaceFoot bumped(const SurfaceBump& bump, SurfaceFoot foot) {
  // The raised cosine h(s) = height (1 + cos(pi s / R)) / 2 of the distance s from the centre,
  // along the normal; the normal tilts by the slope.
  const Vec3 w = foot.p_W - bump.centre_W;
  const Vec3 t = w - w.dot(foot.n_W) * foot.n_W;
  const double s = t.norm();
  if (s < bump.radius_m) {
    const double R = bump.radius_m;
    const double h = 0.5 * bump.height_m * (1.0 + std::cos(kPi * s / R));
    const double slope = -0.5 * bump.height_m * kPi / R * std::sin(kPi * s / R);
    foot.p_W += h * foot.n_W;
    if (s > 0.0) foot.n_W = (foot.n_W - slope * t / s).normalized();
  }
  return foot;
}

}  // namespace

struct ContactSurface::Face {
  std::unique_ptr<SurfacePatch> patch;
  int first_triangle = 0, triangle_count = 0;  // in mesh_D_
  Eigen::AlignedBox3d box_D;
  std::vector<FaceSample> samples;  // filled on the first cold start
  bool warm = false;
  bool broken = false;  // no point of it could be evaluated: left to the mesh
  double u = 0.0, v = 0.0;
  Vec3 last_q_D = Vec3::Zero();

  // Where a cold start of the projection of q begins: the nearest sample (the grid made on the
  // first one); none when the face has no point to start from (it is broken from then on).
  std::optional<UV> coldStart(const Vec3& q, UV start);
  // The closest point to q, within search, of the triangles in mesh_D of the faces whose box
  // comes that near.
  static EdgePoint nearestEdgePoint(const std::vector<Face>& faces, const TriangleMesh& mesh_D,
                                    const Vec3& q, double search);
};

std::optional<UV> ContactSurface::Face::coldStart(const Vec3& q, UV start) {
  if (samples.empty()) {
    samples = sampleGrid(*patch);
    if (samples.empty()) {
      broken = true;
      return std::nullopt;
    }
  }
  return nearestSample(samples, q, start);
}

EdgePoint ContactSurface::Face::nearestEdgePoint(const std::vector<Face>& faces,
                                                 const TriangleMesh& mesh_D, const Vec3& q,
                                                 double search) {
  const double search2 = search * search;
  EdgePoint best;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const Face& face = faces[f];
    if (face.box_D.isEmpty() || face.box_D.exteriorDistance(q) > search + kBoxSlack) continue;
    for (int t = face.first_triangle; t < face.first_triangle + face.triangle_count; ++t) {
      if (t < 0 || t >= static_cast<int>(mesh_D.triangles.size())) break;
      const auto& tri = mesh_D.triangles[static_cast<std::size_t>(t)];
      const Vec3 p = closestOnTriangle(q, mesh_D.vertices[tri[0]], mesh_D.vertices[tri[1]],
                                       mesh_D.vertices[tri[2]]);
      const double d2 = (q - p).squaredNorm();
      if (d2 < best.d2 && d2 <= search2) {
        best.d2 = d2;
        best.p = p;
        best.face = static_cast<int>(f);
      }
    }
  }
  return best;
}

ContactSurface::ContactSurface(std::vector<std::unique_ptr<SurfacePatch>> faces,
                               const TriangleMesh& mesh_D, const std::vector<DieFace>& die_faces,
                               const Iso3& X_WD)
    : mesh_D_(mesh_D), X_WD_(X_WD), X_DW_(X_WD.inverse()) {
  faces_.resize(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    faces_[f].patch = std::move(faces[f]);
    if (f >= die_faces.size()) continue;
    const DieFace& df = die_faces[f];
    faces_[f].first_triangle = df.first_triangle;
    faces_[f].triangle_count = df.triangle_count;
    for (int t = df.first_triangle; t < df.first_triangle + df.triangle_count; ++t) {
      if (t < 0 || t >= static_cast<int>(mesh_D.triangles.size())) break;
      for (int k = 0; k < 3; ++k)
        faces_[f].box_D.extend(mesh_D.vertices[static_cast<std::size_t>(mesh_D.triangles[t][k])]);
    }
  }
}

ContactSurface::~ContactSurface() = default;

// Newton's method on |S(u, v) - q|^2 / 2 with the surface's second derivatives (Gauss-Newton
// where the Hessian is not positive definite), steps clamped to the parameter rectangle and
// halved until the distance falls. True when it converged.
bool ContactSurface::project(Face& face, const Vec3& q, double& u, double& v) {
  const SurfacePatch& s = *face.patch;
  const double u1 = s.u1(), u2 = s.u2(), v1 = s.v1(), v2 = s.v2();
  SurfaceDerivatives d;
  s.derivatives(u, v, d);
  for (int it = 0; it < 40; ++it) {
    ++stats_.newton_steps;
    const Vec3 r = d.p - q;
    const double gu = d.du.dot(r), gv = d.dv.dot(r);
    double huu = d.du.dot(d.du) + d.duu.dot(r);
    double huv = d.du.dot(d.dv) + d.duv.dot(r);
    double hvv = d.dv.dot(d.dv) + d.dvv.dot(r);
    if (!(huu > 0.0) || !(huu * hvv - huv * huv > 0.0)) {
      huu = d.du.dot(d.du);
      huv = d.du.dot(d.dv);
      hvv = d.dv.dot(d.dv);
    }
    const double det = huu * hvv - huv * huv;
    if (!(det > 0.0)) return false;
    double su = -(hvv * gu - huv * gv) / det;
    double sv = -(huu * gv - huv * gu) / det;
    const double f0 = r.squaredNorm();
    SurfaceDerivatives dn;
    double un = u, vn = v;
    bool better = false;
    for (int half = 0; half < 12; ++half) {
      un = std::clamp(u + su, u1, u2);
      vn = std::clamp(v + sv, v1, v2);
      s.derivatives(un, vn, dn);
      if ((dn.p - q).squaredNorm() <= f0) {
        better = true;
        break;
      }
      su *= 0.5;
      sv *= 0.5;
    }
    if (!better) return true;  // no step lowers the distance: a minimum (or the rectangle's edge)
    const double step = (dn.p - d.p).norm();
    u = un;
    v = vn;
    d = dn;
    if (step < kStepTol) return true;
  }
  return false;
}

bool ContactSurface::closest(const Vec3& q_W, double reach_m, SurfaceFoot& foot) {
  ++stats_.queries;
  const Vec3 q = X_DW_ * q_W;
  double best = std::numeric_limits<double>::infinity();
  // A bump raises the surface: the smooth faces are searched that much farther.
  const double search = reach_m + (bump_.radius_m > 0.0 ? std::max(0.0, bump_.height_m) : 0.0);
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    Face& face = faces_[f];
    if (!face.patch || face.broken || face.box_D.isEmpty()) continue;
    if (face.box_D.exteriorDistance(q) > search + kBoxSlack) {
      face.warm = false;
      continue;
    }
    ++stats_.near_faces;
    const SurfacePatch& s = *face.patch;
    double u = face.u, v = face.v;
    if (!face.warm || (q - face.last_q_D).norm() > kWarmReach) {
      ++stats_.cold_starts;
      const std::optional<UV> start = face.coldStart(q, UV{u, v});
      if (!start) continue;
      u = start->u;
      v = start->v;
    }
    // A face the surface adapter cannot evaluate here is no foot (the mesh takes over).
    bool converged = false;
    Vec3 p, n;
    try {
      converged = project(face, q, u, v) && s.insideFast(u, v);
      if (converged) s.pointNormal(u, v, p, n);
    } catch (const SurfaceError&) {
      converged = false;
    }
    face.warm = converged;
    face.u = u;
    face.v = v;
    face.last_q_D = q;
    if (!converged) continue;
    const Vec3 r = q - p;
    // The normal towards the query point: the ball's centre is always outside the die, so the
    // side it is on is the outside, whatever the face's orientation says (a shell of faces read
    // from IGES need not be oriented consistently).
    if (r.dot(n) < 0.0) n = -n;
    const double along = r.dot(n);
    if ((r - along * n).norm() > kTangentTol + 1e-9 * r.norm()) continue;  // clamped: no foot
    if (along > search) continue;
    if (r.norm() >= best) continue;
    best = r.norm();
    foot.face = static_cast<int>(f);
    foot.u = u;
    foot.v = v;
    foot.p_W = X_WD_ * p;
    foot.n_W = X_WD_.linear() * n;
  }
  if (!std::isfinite(best)) {
    // No face has a foot inside its trim: the closest point of the near faces' triangles.
    const EdgePoint edge = Face::nearestEdgePoint(faces_, mesh_D_, q, search);
    const double nearest = edge.d2;
    const Vec3& p_best = edge.p;
    if (edge.face < 0 || !(nearest > 0.0)) return false;
    ++stats_.on_edges;
    foot.face = edge.face;
    foot.u = foot.v = std::numeric_limits<double>::quiet_NaN();
    foot.p_W = X_WD_ * p_best;
    foot.n_W = X_WD_.linear() * ((q - p_best) / std::sqrt(nearest));
    best = std::sqrt(nearest);
  }
  ++stats_.found;
  if (bump_.radius_m > 0.0 && bump_.height_m != 0.0) foot = bumped(bump_, foot);
  foot.distance_m = (q_W - foot.p_W).dot(foot.n_W);
  return foot.distance_m <= reach_m;
}

}  // namespace props
