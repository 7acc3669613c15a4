#include "twin/collision/cell_collision.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include <BulletCollision/BroadphaseCollision/btDbvt.h>

#include "twin/collision/die_solid.h"
#include "twin/core/pierce_point.h"
#include "twin/core/primitives.h"

namespace props {
namespace {

enum class VisitNext { kNext, kStop, kSkip };

// A piece is split into at most this many members: enough for a table board 18 times longer
// than thick at aspect 1.5 (12 x 11 = 132), and a bound on what a stray thin shape costs.
constexpr int kSplitMaxPieces = 256;

// Float boxes are padded by this much so that rounding never drops a candidate.
constexpr double kBoxPadM = 1e-5;

btDbvtVolume boxVolume(const Vec3& low, const Vec3& high, double grow) {
  const Vec3 pad =
      Vec3::Constant(grow + kBoxPadM) + 1e-7 * low.cwiseAbs().cwiseMax(high.cwiseAbs());
  const Vec3 lo = low - pad, hi = high + pad;
  return btDbvtVolume::FromMM(
      btVector3(static_cast<btScalar>(lo.x()), static_cast<btScalar>(lo.y()),
                static_cast<btScalar>(lo.z())),
      btVector3(static_cast<btScalar>(hi.x()), static_cast<btScalar>(hi.y()),
                static_cast<btScalar>(hi.z())));
}

// The world box of a local box (centre c, half sizes h) posed at X.
void posedBox(const Iso3& X, const Vec3& c, const Vec3& h, Vec3& low, Vec3& high) {
  const Vec3 centre = X * c;
  const Vec3 half = X.linear().cwiseAbs() * h;
  low = centre - half;
  high = centre + half;
}

// A piece as the pierce points get it: split into members of bounded aspect (0: as given).
ConvexUnion splitPiece(const ConvexPolyhedron& O, double split_aspect) {
  return split_aspect > 0.0 ? splitToAspect(O, split_aspect, kSplitMaxPieces) : ConvexUnion{{O}};
}

// The robot's pieces as they are gathered, with their shapes in their link frames.
struct RobotShapes {
  std::vector<RobotPiece> pieces;
  std::vector<ConvexPolyhedron> shapes;
  std::map<std::string, int> counts;  // members so far per body, for their index

  // The members of O_L, a piece of `body` fixed in `link`'s frame.
  void add(const RobotModel& robot, double split_aspect, const std::string& body, int link,
           ConvexPolyhedron O_L, bool tip) {
    for (ConvexPolyhedron& member : splitPiece(O_L, split_aspect).pieces) {
      RobotPiece p;
      p.body = body;
      p.index = counts[body]++;
      p.link = link;
      p.group = robot.links[link].moved_by;
      p.tool_tip = tip;
      pieces.push_back(p);
      shapes.push_back(std::move(member));
    }
  }
};

// Every robot piece, in the order the queries number them.
RobotShapes robotShapes(const RobotModel& robot, const Tool& tool,
                        const CellCollisionOptions& options) {
  const int dof = robot.chain.dof();
  const double aspect = options.split_aspect;
  // Robot pieces: each link's, then the tool's on the flange's link, then the tool tip.
  RobotShapes out;
  for (int l = 0; l < static_cast<int>(robot.links.size()); ++l) {
    const auto& pieces = robot.links[l].collision_L.pieces;
    for (int k = 0; k < static_cast<int>(pieces.size()); ++k) {
      out.add(robot, aspect, robot.links[l].name, l, pieces[k], false);
    }
  }
  int flange = -1;
  for (int l = 0; l < static_cast<int>(robot.links.size()); ++l) {
    if (robot.links[l].moved_by == dof - 1) flange = l;
  }
  if (flange >= 0) {
    const Iso3 X_LT = robot.links[flange].X_BL0.inverse() * robot.chain.X_BT0 * tool.X_FT;
    const auto& body = tool.body_T.pieces;
    for (int k = 0; k < static_cast<int>(body.size()); ++k) {
      out.add(robot, aspect, "tool:" + tool.name, flange, body[k].transformed(X_LT), false);
    }
    if (tool.tip_radius_m > 0.0) {
      out.add(robot, aspect, "tool_tip", flange,
              makeSphere(tool.tip_radius_m, options.tip_sphere_tolerance_m, X_LT * tool.X_TC),
              true);
    }
  }
  return out;
}

// Per joint j <= g (the piece's group): a bound on |p - b_j| over the piece's points at any q,
// from the points at q = 0, the distances between the axis points and the prismatic travel.
std::vector<double> pieceReach(const ConvexPolyhedron& shape_L, int g, const Iso3& X_BL0,
                               const std::vector<Vec3>& b, const KinematicChain& chain) {
  std::vector<double> reach;
  reach.assign(std::max(g + 1, 0), 0.0);
  if (g >= 0) {
    double far = 0.0;
    for (const Vec3& v : shape_L.vertices()) far = std::max(far, (X_BL0 * v - b[g]).norm());
    for (int j = g; j >= 0; --j) {
      if (j < g) far += (b[j + 1] - b[j]).norm();
      reach[j] = far;
      if (chain.joints[j].type == JointType::kPrismatic) {
        const JointLimits& lim = chain.joints[j].limits;
        far += lim.bounded ? std::max(std::abs(lim.lower), std::abs(lim.upper)) : 1e3;
      }
    }
  }
  return reach;
}

// Self pairs: pieces on links far enough apart in the chain.
std::vector<std::pair<int, int>> selfPairsOf(const std::vector<RobotPiece>& pieces,
                                             int adjacent_gap) {
  std::vector<std::pair<int, int>> pairs;
  const int n = static_cast<int>(pieces.size());
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (std::abs(pieces[i].group - pieces[j].group) > adjacent_gap) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

}  // namespace

struct CellCollision::Impl {
  struct Piece {
    ConvexPolyhedron shape_L;
    ExactShape exact;
    Vec3 box_c = Vec3::Zero(), box_h = Vec3::Zero();
    int plane_offset = 0, vertex_offset = 0;
    double radius = 0.0;
    std::vector<double> reach;  // per joint j <= group: bound on |p - b_j| over the piece
  };
  struct Static {
    ConvexPolyhedron shape_W;
    ConvexView view;
    ExactShape exact;
  };
  std::vector<Piece> pieces;
  std::vector<Static> statics;
  std::unique_ptr<DieSolid> die;
  btDbvt parts_tree;  // the static pieces
  std::vector<double> eps_static, eps_die, eps_self;
  int plane_total = 0, vertex_total = 0;

  ~Impl() { parts_tree.clear(); }

  void addPiece(ConvexPolyhedron& shape_L, int group, const Iso3& X_BL0, const std::vector<Vec3>& b,
                const KinematicChain& chain);
  std::vector<std::string> addStatics(const std::vector<CellPart>& parts, double split_aspect);
  void buildPartsTree();
};

// A robot piece with what the queries need of it: its box, its radius, where its posed planes
// and vertices go, and its reach from each joint that moves it.
void CellCollision::Impl::addPiece(ConvexPolyhedron& shape_L, int group, const Iso3& X_BL0,
                                   const std::vector<Vec3>& b, const KinematicChain& chain) {
  ExactShape exact(shape_L);
  Piece piece{std::move(shape_L), std::move(exact), Vec3::Zero(), Vec3::Zero(),
              plane_total,        vertex_total,     0.0,          {}};
  const Eigen::AlignedBox3d box = piece.shape_L.bounds();
  piece.box_c = box.center();
  piece.box_h = box.sizes() / 2.0;
  for (const Vec3& v : piece.shape_L.vertices()) {
    piece.radius = std::max(piece.radius, (v - piece.shape_L.centroid()).norm());
  }
  plane_total += static_cast<int>(piece.shape_L.planes().size());
  vertex_total += static_cast<int>(piece.shape_L.vertices().size());
  piece.reach = pieceReach(piece.shape_L, group, X_BL0, b, chain);
  pieces.push_back(std::move(piece));
}

// The cell parts' members in the world (views still to be taken); returns their names.
std::vector<std::string> CellCollision::Impl::addStatics(const std::vector<CellPart>& parts,
                                                         double split_aspect) {
  std::vector<std::string> names;
  for (const CellPart& part : parts) {
    int k = 0;
    for (const ConvexPolyhedron& piece : part.shape_P.pieces) {
      for (const ConvexPolyhedron& member : splitPiece(piece, split_aspect).pieces) {
        ConvexPolyhedron O_W = member.transformed(part.X_WP);
        ExactShape exact(O_W);
        statics.push_back({std::move(O_W), ConvexView{}, std::move(exact)});
        names.push_back(part.name + "#" + std::to_string(k++));
      }
    }
  }
  return names;
}

// The broad phase over the static pieces.
void CellCollision::Impl::buildPartsTree() {
  const int count = static_cast<int>(statics.size());
  for (int s = 0; s < count; ++s) {
    const Eigen::AlignedBox3d box = statics[s].shape_W.bounds();
    parts_tree.insert(boxVolume(box.min(), box.max(), 0.0),
                      reinterpret_cast<void*>(static_cast<std::intptr_t>(s)));
  }
  parts_tree.optimizeTopDown();
}

CellCollision::CellCollision(const RobotModel& robot, const Workcell& cell,
                             const TriangleMesh& die_W, CellCollisionOptions options)
    : robot_(robot), options_(options), X_WB_(cell.robot.X_WB), impl_(std::make_unique<Impl>()) {
  const int dof = robot.chain.dof();
  // Robot pieces: each link's, then the tool's on the flange's link, then the tool tip.
  RobotShapes robot_shapes = robotShapes(robot, cell.tool, options_);
  robot_pieces_ = std::move(robot_shapes.pieces);
  std::vector<ConvexPolyhedron>& shapes = robot_shapes.shapes;
  // Joint axis points at q = 0 and the distances between consecutive ones (invariant under q).
  std::vector<Vec3> b(dof);
  for (int j = 0; j < dof; ++j) b[j] = robot.chain.joints[j].b_B;
  for (std::size_t r = 0; r < shapes.size(); ++r) {
    impl_->addPiece(shapes[r], robot_pieces_[r].group, robot.links[robot_pieces_[r].link].X_BL0, b,
                    robot.chain);
  }
  // Static pieces in a tree (the die holds its own).
  static_names_ = impl_->addStatics(cell.parts, options_.split_aspect);
  for (Impl::Static& s : impl_->statics) s.view = viewOf(s.shape_W);
  impl_->die = std::make_unique<DieSolid>(
      die_W, DieSolidOptions{options_.die_max_edge_m, options_.die_shell_depth_m});
  const int statics = static_cast<int>(impl_->statics.size());
  impl_->buildPartsTree();
  // Self pairs: pieces on links far enough apart in the chain.
  const int n = static_cast<int>(robot_pieces_.size());
  if (options_.self) self_pairs_ = selfPairsOf(robot_pieces_, options_.adjacent_gap);
  impl_->eps_static.assign(static_cast<std::size_t>(n) * statics, 0.0);
  impl_->eps_die.assign(n, 0.0);
  impl_->eps_self.assign(static_cast<std::size_t>(n) * n, 0.0);
  ignoreAlwaysColliding();
}

void CellCollision::ignoreAlwaysColliding() {
  if (self_pairs_.empty() || options_.self_samples <= 0) return;
  const int n = static_cast<int>(robot_pieces_.size());
  std::vector<int> hits(static_cast<std::size_t>(n) * n, 0);
  auto data = makeData();
  std::vector<CellContact> contacts;
  const CollisionMethod method = options_.method;
  options_.method = CollisionMethod::kExact;  // the model's own geometry, exactly
  std::mt19937_64 rng(20261213);
  const KinematicChain& chain = robot_.chain;
  for (int s = 0; s < options_.self_samples; ++s) {
    collides(randomConfiguration(chain, rng), *data, contacts);
    for (const CellContact& c : contacts) {
      if (c.other_kind == CellBody::kRobot)
        ++hits[static_cast<std::size_t>(c.robot_piece) * n + c.other];
    }
  }
  options_.method = method;
  std::vector<std::pair<int, int>> kept;
  for (const auto& [i, j] : self_pairs_) {
    const double share = static_cast<double>(hits[static_cast<std::size_t>(i) * n + j] +
                                             hits[static_cast<std::size_t>(j) * n + i]) /
                         options_.self_samples;
    if (share >= options_.always_colliding_share) {
      ignored_self_.push_back({i, j, share});
    } else {
      kept.emplace_back(i, j);
    }
  }
  self_pairs_ = std::move(kept);
}

CellCollision::~CellCollision() = default;

std::unique_ptr<CellCollisionData> CellCollision::makeData() const {
  auto d = std::make_unique<CellCollisionData>();
  const std::size_t n = robot_pieces_.size();
  d->X_BL.resize(robot_.links.size());
  d->X_W.resize(n);
  d->low.resize(n);
  d->high.resize(n);
  d->posed.assign(n, 0);
  d->views.resize(n);
  d->planes.resize(impl_->plane_total);
  d->vertices.resize(impl_->vertex_total);
  d->stack.reserve(256);
  d->q.resize(robot_.chain.dof());
  return d;
}

int CellCollision::dieTriangleCount() const {
  return impl_->die->memberCount();
}

bool CellCollision::dieIsSolid() const {
  return impl_->die->solid();
}

bool CellCollision::insideDie(const Vec3& p_W, CellCollisionData& data) const {
  return impl_->die->contains(p_W, data.stack);
}

std::string CellCollision::describe(const CellContact& c) const {
  const RobotPiece& a = robot_pieces_[c.robot_piece];
  std::string s = a.body + "#" + std::to_string(a.index) + " vs ";
  switch (c.other_kind) {
    case CellBody::kPart:
      return s + static_names_[c.other];
    case CellBody::kDie:
      return s + (c.other == kInsideDie ? std::string("die (inside its solid)")
                                        : "die member " + std::to_string(c.other));
    case CellBody::kRobot: {
      const RobotPiece& b = robot_pieces_[c.other];
      return s + b.body + "#" + std::to_string(b.index);
    }
  }
  return s;
}

std::string CellCollision::partPair(const CellContact& c) const {
  std::string other;
  switch (c.other_kind) {
    case CellBody::kPart:
      other = static_names_[c.other].substr(0, static_names_[c.other].rfind('#'));
      break;
    case CellBody::kDie:
      other = "die";
      break;
    case CellBody::kRobot:
      other = robot_pieces_[c.other].body;
      break;
  }
  return robot_pieces_[c.robot_piece].body + " vs " + other;
}

void CellCollision::setPierceMargin(int robot_piece, CellBody other_kind, int other, double eps_d) {
  const std::size_t n = robot_pieces_.size();
  switch (other_kind) {
    case CellBody::kPart:
      impl_->eps_static[robot_piece * impl_->statics.size() + other] = eps_d;
      break;
    case CellBody::kDie:
      impl_->eps_die[robot_piece] = eps_d;
      break;
    case CellBody::kRobot:
      impl_->eps_self[robot_piece * n + other] = eps_d;
      impl_->eps_self[other * n + robot_piece] = eps_d;
      break;
  }
}

double CellCollision::pierceMargin(int robot_piece, CellBody other_kind, int other) const {
  switch (other_kind) {
    case CellBody::kPart:
      return impl_->eps_static[robot_piece * impl_->statics.size() + other];
    case CellBody::kDie:
      return impl_->eps_die[robot_piece];
    case CellBody::kRobot:
      return impl_->eps_self[robot_piece * robot_pieces_.size() + other];
  }
  return 0.0;
}

template <class Visit>
void CellCollision::visitCandidates(const Eigen::VectorXd& q, double clearance,
                                    CellCollisionData& data, Visit&& visit) const {
  robot_.linkPoses(q, data.X_BL);
  const int n = static_cast<int>(robot_pieces_.size());
  for (int r = 0; r < n; ++r) {
    data.X_W[r] = X_WB_ * data.X_BL[robot_pieces_[r].link];
    posedBox(data.X_W[r], impl_->pieces[r].box_c, impl_->pieces[r].box_h, data.low[r],
             data.high[r]);
    data.posed[r] = 0;
  }
  // Robot pieces against the trees: a stack walk of Bullet's btDbvt that may stop early. The
  // visitor answers kNext to go on, kStop to end the query, kSkip to leave this tree for this
  // piece (once a piece is known to hit the die, its other members change nothing).
  std::size_t skipped = 0;
  auto walk = [&](const btDbvt& tree, const btDbvtVolume& box, int r, CellBody kind) {
    data.stack.clear();
    if (tree.m_root) data.stack.push_back(tree.m_root);
    while (!data.stack.empty()) {
      const btDbvtNode* node = data.stack.back();
      data.stack.pop_back();
      if (!Intersect(node->volume, box)) continue;
      if (node->isinternal()) {
        data.stack.push_back(node->childs[0]);
        data.stack.push_back(node->childs[1]);
        continue;
      }
      const int id = static_cast<int>(reinterpret_cast<std::intptr_t>(node->data));
      const VisitNext next = visit(CellContact{r, kind, id});
      if (next == VisitNext::kStop) return false;
      if (next == VisitNext::kSkip) {
        ++skipped;
        return true;
      }
    }
    return true;
  };
  for (int r = 0; r < n; ++r) {
    const btDbvtVolume box = boxVolume(data.low[r], data.high[r], clearance);
    if (!walk(impl_->parts_tree, box, r, CellBody::kPart)) return;
    // The tip's intended contact with the die is no collision.
    if (robot_pieces_[r].tool_tip && !options_.tip_against_die) continue;
    const std::size_t before = skipped;
    if (!walk(impl_->die->members(), box, r, CellBody::kDie)) return;
    // A piece that crossed no member may still lie wholly inside a solid die: only one within
    // the die's box can.
    if (skipped == before && impl_->die->solid() &&
        impl_->die->bounds().contains(Eigen::AlignedBox3d(data.low[r], data.high[r])) &&
        visit(CellContact{r, CellBody::kDie, kInsideDie}) == VisitNext::kStop) {
      return;
    }
  }
  // Non-adjacent robot pieces against each other: both move, so twice the clearance.
  for (const auto& [i, j] : self_pairs_) {
    const double grow = 2.0 * clearance + kBoxPadM;
    if ((data.low[i].array() - grow > data.high[j].array()).any() ||
        (data.low[j].array() - grow > data.high[i].array()).any()) {
      continue;
    }
    if (visit(CellContact{i, CellBody::kRobot, j}) == VisitNext::kStop) return;
  }
}

namespace {

// The robot piece r posed in the world, transformed once per query into the data's arrays.
const ConvexView& posedView(const ConvexPolyhedron& O_L, int plane_offset, int vertex_offset,
                            double radius, int r, CellCollisionData& d) {
  if (d.posed[r]) return d.views[r];
  const Iso3& X = d.X_W[r];
  Plane* planes = &d.planes[plane_offset];
  Vec3* vertices = &d.vertices[vertex_offset];
  const auto& pl = O_L.planes();
  for (std::size_t j = 0; j < pl.size(); ++j) {
    planes[j].n = X.linear() * pl[j].n;
    planes[j].d = pl[j].d + planes[j].n.dot(X.translation());
  }
  const auto& vl = O_L.vertices();
  for (std::size_t i = 0; i < vl.size(); ++i) vertices[i] = X * vl[i];
  ConvexView& v = d.views[r];
  v.planes = planes;
  v.plane_count = static_cast<int>(pl.size());
  v.vertices = vertices;
  v.vertex_count = static_cast<int>(vl.size());
  v.centroid = X * O_L.centroid();
  v.radius = radius;
  d.posed[r] = 1;
  return v;
}

}  // namespace

void CellCollision::candidates(const Eigen::VectorXd& q, CellCollisionData& data,
                               std::vector<Candidate>& out) const {
  out.clear();
  visitCandidates(q, 0.0, data, [&](const CellContact& c) {
    if (c.other == kInsideDie && c.other_kind == CellBody::kDie)
      return VisitNext::kNext;  // no pair
    const Impl::Piece& pa = impl_->pieces[c.robot_piece];
    Candidate k;
    k.pair = c;
    k.view_a =
        posedView(pa.shape_L, pa.plane_offset, pa.vertex_offset, pa.radius, c.robot_piece, data);
    k.shape_a = &pa.exact;
    k.X_WA = data.X_W[c.robot_piece];
    switch (c.other_kind) {
      case CellBody::kPart:
        k.view_b = impl_->statics[c.other].view;
        k.shape_b = &impl_->statics[c.other].exact;
        break;
      case CellBody::kDie:
        k.view_b = impl_->die->view(c.other);
        k.shape_b = &impl_->die->shape(c.other);
        break;
      case CellBody::kRobot: {
        const Impl::Piece& pb = impl_->pieces[c.other];
        k.view_b =
            posedView(pb.shape_L, pb.plane_offset, pb.vertex_offset, pb.radius, c.other, data);
        k.shape_b = &pb.exact;
        k.X_WB = data.X_W[c.other];
        break;
      }
    }
    out.push_back(k);
    return VisitNext::kNext;
  });
}

bool CellCollision::query(const Eigen::VectorXd& q, double clearance, CellCollisionData& data,
                          std::vector<CellContact>* contacts) const {
  bool any = false;
  const Iso3 I = Iso3::Identity();
  const CollisionMethod method = clearance > 0.0 ? CollisionMethod::kHybrid : options_.method;
  const double tol = std::max(clearance, kContactTolM);
  // A contact found: report it, or stop at the first when no list is asked for. One contact per
  // robot piece and die: the die is one part, its members only its shell.
  auto found = [&](const CellContact& c) {
    any = true;
    if (!contacts) return VisitNext::kStop;
    contacts->push_back(c);
    return c.other_kind == CellBody::kDie ? VisitNext::kSkip : VisitNext::kNext;
  };
  visitCandidates(q, clearance, data, [&](const CellContact& c) {
    const Impl::Piece& pa = impl_->pieces[c.robot_piece];
    if (c.other_kind == CellBody::kDie && c.other == kInsideDie) {
      // Every method alike: the piece crossed no member, so it is inside the solid when its
      // centroid is.
      ++data.inside_tests;
      return impl_->die->contains(data.X_W[c.robot_piece] * pa.shape_L.centroid(), data.stack)
                 ? found(c)
                 : VisitNext::kNext;
    }
    const ConvexView& va =
        posedView(pa.shape_L, pa.plane_offset, pa.vertex_offset, pa.radius, c.robot_piece, data);
    const ConvexView* vb = nullptr;
    const ExactShape* sb = nullptr;
    const Iso3* X_WB = &I;
    double self_tol = tol;
    switch (c.other_kind) {
      case CellBody::kPart:
        vb = &impl_->statics[c.other].view;
        sb = &impl_->statics[c.other].exact;
        break;
      case CellBody::kDie:
        vb = &impl_->die->view(c.other);
        sb = &impl_->die->shape(c.other);
        break;
      case CellBody::kRobot: {
        const Impl::Piece& pb = impl_->pieces[c.other];
        vb = &posedView(pb.shape_L, pb.plane_offset, pb.vertex_offset, pb.radius, c.other, data);
        sb = &pb.exact;
        X_WB = &data.X_W[c.other];
        self_tol = std::max(2.0 * clearance, kContactTolM);
        break;
      }
    }
    bool hit;
    if (method == CollisionMethod::kPierce) {
      hit = pierceCollide(va, *vb, pierceMargin(c.robot_piece, c.other_kind, c.other));
    } else if (method == CollisionMethod::kExact) {
      hit = exactWithin(pa.exact, data.X_W[c.robot_piece], *sb, *X_WB, self_tol);
    } else {
      const PierceVerdict v = pierceScreen(va, *vb, self_tol);
      hit = v == PierceVerdict::kCollide ||
            (v == PierceVerdict::kUnsure &&
             exactWithin(pa.exact, data.X_W[c.robot_piece], *sb, *X_WB, self_tol));
    }
    return hit ? found(c) : VisitNext::kNext;
  });
  return any;
}

bool CellCollision::collides(const Eigen::VectorXd& q, CellCollisionData& data,
                             std::vector<CellContact>& contacts) const {
  contacts.clear();
  return query(q, 0.0, data, &contacts);
}

bool CellCollision::inCollision(const Eigen::VectorXd& q, CellCollisionData& data) const {
  return query(q, 0.0, data, nullptr);
}

bool CellCollision::withinClearance(const Eigen::VectorXd& q, double clearance,
                                    CellCollisionData& data,
                                    std::vector<CellContact>* contacts) const {
  if (contacts) contacts->clear();
  return query(q, clearance, data, contacts);
}

double CellCollision::motionBound(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b) const {
  const int dof = robot_.chain.dof();
  if (q_a.size() != dof || q_b.size() != dof) {
    throw std::invalid_argument("expected " + std::to_string(dof) + " joint values, got " +
                                std::to_string(q_a.size()) + " and " + std::to_string(q_b.size()));
  }
  double bound = 0.0;
  for (const Impl::Piece& p : impl_->pieces) {
    double move = 0.0;
    for (std::size_t j = 0; j < p.reach.size(); ++j) {
      const double dq = std::abs(q_b[j] - q_a[j]);
      move += robot_.chain.joints[j].type == JointType::kPrismatic ? dq : dq * p.reach[j];
    }
    bound = std::max(bound, move);
  }
  return bound;
}

MotionResult CellCollision::checkMotion(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b,
                                        CellCollisionData& data,
                                        const MotionOptions& options) const {
  MotionResult result;
  const double total = motionBound(q_a, q_b);
  ++result.queries;
  if (query(q_a, 0.0, data, nullptr)) {
    result.collides = true;
    result.s = 0.0;
    return result;
  }
  // Depth-first bisection, left half first, so the first colliding stretch is found first. A
  // stretch [s0, s1] is free when its middle is clear by the most any point moves in half of it.
  struct Stretch {
    double s0, s1;
  };
  std::vector<Stretch> todo = {{0.0, 1.0}};
  while (!todo.empty()) {
    const Stretch st = todo.back();
    todo.pop_back();
    const double sm = 0.5 * (st.s0 + st.s1);
    const double reach = 0.5 * (st.s1 - st.s0) * total;
    data.q = q_a + sm * (q_b - q_a);
    ++result.queries;
    if (!query(data.q, reach, data, nullptr)) continue;  // clear: the stretch is free
    ++result.queries;
    if (query(data.q, 0.0, data, nullptr) || reach < options.resolution_m) {
      result.collides = true;
      result.s = sm;
      return result;
    }
    todo.push_back({sm, st.s1});
    todo.push_back({st.s0, sm});
  }
  ++result.queries;
  if (query(q_b, 0.0, data, nullptr)) {
    result.collides = true;
    result.s = 1.0;
  }
  return result;
}

}  // namespace props
