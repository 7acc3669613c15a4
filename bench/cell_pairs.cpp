#include "bench/cell_pairs.h"

#include <algorithm>

namespace props::bench {
namespace {

// The candidate pairs of a run of configurations, posed, with the exact check's answers.
struct Chunk {
  std::vector<Posed> posed;
  std::vector<BenchPair> pairs;
  std::vector<char> truth;
  std::vector<int> kinds, config_of;
  std::vector<double> dist_of, needed_of;
  std::vector<std::string> classes;
};

void gather(const CellCollision& cell, CellCollisionData& data,
            const std::vector<Eigen::VectorXd>& configs, int from, int to, Chunk& k,
            CellPairScores& s) {
  std::vector<CellCollision::Candidate> cands;
  k.posed.reserve(2 * 64 * (kChunk / 5));
  for (int i = from; i < to; ++i) {
    cell.candidates(configs[i], data, cands);
    for (const auto& c : cands) {
      k.config_of.push_back(i);
      BenchPair p;
      k.posed.push_back(pose(c.view_a, Iso3::Identity()));
      p.a = k.posed.back().view;
      if (c.pair.other_kind == CellBody::kRobot) {
        k.posed.push_back(pose(c.view_b, Iso3::Identity()));
        p.b = k.posed.back().view;
      } else {
        p.b = c.view_b;  // static: stays valid
      }
      p.sa = c.shape_a;
      p.sb = c.shape_b;
      p.X_WA = c.X_WA;
      p.X_WB = c.X_WB;
      p.eps = cell.pierceMargin(c.pair.robot_piece, c.pair.other_kind, c.pair.other);
      k.pairs.push_back(p);
      k.kinds.push_back(static_cast<int>(c.pair.other_kind));
      k.classes.push_back(cell.partPair(c.pair));
      k.truth.push_back(exactWithin(*p.sa, p.X_WA, *p.sb, p.X_WB));
      const double dist = std::max(0.0, bulletDistance(*p.sa, p.X_WA, *p.sb, p.X_WB));
      // A free pair closer than its eps_d: any test with that margin may call it colliding.
      s.free_within_eps += !k.truth.back() && dist <= p.eps;
      k.dist_of.push_back(dist);
      k.needed_of.push_back(pierceNeededMargin(p.a, p.b));
      if (k.truth.back()) {
        s.needed_scored.push_back(pierceNeededMargin(p.a, p.b));
      } else {
        s.free_dist.push_back(dist);
      }
      if (dist <= 0.01)
        s.error_m.push_back(piercePoints(p.a, p.b).gap() - (k.truth.back() ? 0.0 : dist));
    }
  }
}

// Pairs of parts (eq. 2): a robot body and a part, the die or another body collide when any of
// their candidate member pairs does; pierce reports them when it reports any.
void scorePartPairs(const Chunk& c, const std::vector<char>& verdicts, CellPairScores& s) {
  for (std::size_t i = 0; i < c.pairs.size();) {
    struct PartPair {
      bool truth = false, pierce = false;
      double dist = 1e300, needed = 1e300;
      int kind = 0;
    };
    std::map<std::string, PartPair> parts;
    std::size_t k = i;
    for (; k < c.pairs.size() && c.config_of[k] == c.config_of[i]; ++k) {
      PartPair& pp = parts[c.classes[k]];
      pp.truth = pp.truth || c.truth[k];
      pp.pierce = pp.pierce || verdicts[k];
      pp.dist = std::min(pp.dist, c.dist_of[k]);
      pp.needed = std::min(pp.needed, c.needed_of[k]);
      pp.kind = c.kinds[k];
    }
    for (const auto& [name, pp] : parts) {
      s.pierce_parts.add(pp.pierce, pp.truth);
      s.pierce_parts_by_class[name].add(pp.pierce, pp.truth);
      s.part_kind[name] = pp.kind;
      (pp.truth ? s.part_needed[name] : s.part_free_dist[name])
          .push_back(pp.truth ? pp.needed : pp.dist);
    }
    i = k;
  }
}

}  // namespace

CellPairScores scoreCellPairs(const CellCollision& cell, CellCollisionData& data,
                              const std::vector<Eigen::VectorXd>& configs) {
  CellPairScores s;
  const int count = static_cast<int>(configs.size());
  for (int done = 0; done < count; done += kChunk / 5) {
    Chunk c;
    gather(cell, data, configs, done, std::min(count, done + kChunk / 5), c, s);
    std::vector<char> verdicts;
    score(c.pairs, CollisionMethod::kPierce, c.truth, s.pierce, &verdicts);
    for (std::size_t i = 0; i < c.pairs.size(); ++i) {
      s.pierce_by_kind[c.kinds[i]].add(verdicts[i], c.truth[i]);
      s.pierce_by_class[c.classes[i]].add(verdicts[i], c.truth[i]);
    }
    scorePartPairs(c, verdicts, s);
    score(c.pairs, CollisionMethod::kHybrid, c.truth, s.hybrid);
    score(c.pairs, CollisionMethod::kExact, c.truth, s.exact);
  }
  return s;
}

}  // namespace props::bench
