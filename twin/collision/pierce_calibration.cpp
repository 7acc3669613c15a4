#include "twin/collision/pierce_calibration.h"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace props {
namespace {

// Options that cannot work together, or a safety factor below 1, are the caller's error.
void checkOptions(const PierceCalibrationOptions& options) {
  if (options.miss_parts && !options.per_part_pair) {
    throw std::invalid_argument(
        "pierce calibration: misses counted per pair of parts need eps_d per pair of parts");
  }
  if (!(options.safety >= 1.0)) {
    throw std::invalid_argument("pierce calibration: the safety factor must be at least 1");
  }
}

// A calibration as it runs: the margin each key needed so far, and the result it fills.
struct Calibration {
  struct Need {
    double needed = 0.0;
    long colliding = 0;
  };
  // Per configuration, per pair of parts: whether it collides, and the least margin at which any
  // of its candidate member pairs is reported.
  struct Group {
    bool collide = false;
    double least = 0.0;
    CellBody kind = CellBody::kPart;
  };

  CellCollision& cell;
  const PierceCalibrationOptions& options;
  std::map<std::string, Need> needs;
  PierceCalibration out;
  double of_kind[3] = {0.0, 0.0, 0.0};
  std::map<std::string, Group> groups;

  Calibration(CellCollision& c, const PierceCalibrationOptions& o) : cell(c), options(o) {}

  // The key eps_d is set by: a pair of parts, or a pair of members (the die is one member).
  std::string key(const CellContact& c) const {
    if (options.per_part_pair) return cell.partPair(c);
    return cell.describe(
        {c.robot_piece, c.other_kind, c.other_kind == CellBody::kDie ? 0 : c.other});
  }

  // A colliding pair under key k, against a body of `kind`, that needed margin m.
  void record(const std::string& k, CellBody kind, double m) {
    Need& n = needs[k];
    n.needed = std::max(n.needed, m);
    ++n.colliding;
    ++out.colliding_pairs;
    out.largest_needed_m = std::max(out.largest_needed_m, m);
    double& kind_max = of_kind[static_cast<int>(kind)];
    kind_max = std::max(kind_max, m);
  }

  // One configuration's candidate pairs: what each colliding one (or pair of parts) needed.
  void measure(const std::vector<CellCollision::Candidate>& candidates) {
    groups.clear();
    for (const CellCollision::Candidate& c : candidates) {
      const bool collide = exactWithin(*c.shape_a, c.X_WA, *c.shape_b, c.X_WB);
      const double m = pierceNeededMargin(c.view_a, c.view_b);
      if (!options.miss_parts) {
        if (collide) record(key(c.pair), c.pair.other_kind, m);
        continue;
      }
      const auto [it, fresh] =
          groups.try_emplace(key(c.pair), Group{collide, m, c.pair.other_kind});
      if (!fresh) {
        it->second.collide = it->second.collide || collide;
        it->second.least = std::min(it->second.least, m);
      }
    }
    for (const auto& [k, g] : groups) {
      if (g.collide) record(k, g.kind, g.least);
    }
  }

  // The result's margins: per key seen colliding, and per kind of body for the rest.
  void finish(long configurations) {
    out.configurations = configurations;
    for (int kind = 0; kind < 3; ++kind) {
      out.unseen_eps_d_m[kind] =
          options.safety * (of_kind[kind] > 0.0 ? of_kind[kind] : out.largest_needed_m);
    }
    for (const auto& [k, n] : needs) {
      out.entries.push_back({k, n.needed, options.safety * n.needed, n.colliding});
    }
  }

  // The margin of robot piece r against `other` of `kind`: its entry, or the kind's unseen one.
  void setMargin(int r, CellBody kind, int other) {
    const auto it = needs.find(key({r, kind, other}));
    cell.setPierceMargin(r, kind, other,
                         it != needs.end() ? options.safety * it->second.needed
                                           : out.unseen_eps_d_m[static_cast<int>(kind)]);
  }

  // Every pair the query may check: its entry, or the largest against the same kind of body.
  void setMargins() {
    const int pieces = static_cast<int>(cell.robotPieces().size());
    for (int r = 0; r < pieces; ++r) {
      for (int s = 0; s < cell.staticPieceCount(); ++s) setMargin(r, CellBody::kPart, s);
      setMargin(r, CellBody::kDie, 0);
      for (int o = r + 1; o < pieces; ++o) setMargin(r, CellBody::kRobot, o);
    }
  }
};

}  // namespace

PierceCalibration calibratePierce(CellCollision& cell, const std::vector<Eigen::VectorXd>& configs,
                                  const PierceCalibrationOptions& options) {
  checkOptions(options);
  Calibration calibration(cell, options);
  std::vector<CellCollision::Candidate> candidates;
  auto data = cell.makeData();
  for (const Eigen::VectorXd& q : configs) {
    cell.candidates(q, *data, candidates);
    calibration.measure(candidates);
  }
  calibration.finish(static_cast<long>(configs.size()));
  calibration.setMargins();
  return std::move(calibration.out);
}

}  // namespace props
