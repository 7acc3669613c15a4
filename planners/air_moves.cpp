#include "planners/air_moves.h"

#include <cmath>
#include <sstream>

namespace props {
namespace {

std::vector<double> key(const Eigen::VectorXd& q) {
  return std::vector<double>(q.data(), q.data() + q.size());
}

}  // namespace

RepairedAirMoves::RepairedAirMoves(JointPlanner& planner, const CellCollision& air,
                                   CellCollisionData& air_data, const Eigen::VectorXd& home)
    : planner_(planner), air_(air), air_data_(air_data), home_(home) {}

bool RepairedAirMoves::airFree(const Eigen::VectorXd& q) {
  return !air_.inCollision(q, air_data_);
}

// An OMPL query counted: its time, whether it was solved and (for a move asked for) the length
// its simplification took off.
void RepairedAirMoves::count(const RepairResult& r, bool lengths) {
  if (!r.planned) return;
  ++stats_.repairs;
  stats_.repair_ms.push_back(r.plan_ms);
  if (!r.solved) return;
  ++stats_.repairs_solved;
  if (lengths) {
    stats_.length_before_rad += r.length_before_rad;
    stats_.length_after_rad += r.length_after_rad;
  }
}

const RepairedAirMoves::JointPath& RepairedAirMoves::pathHome(const Eigen::VectorXd& q) {
  const auto found = to_home_.find(key(q));
  if (found != to_home_.end()) return found->second;
  JointPath p;
  if (q == home_) {
    p = std::vector<Eigen::VectorXd>{home_};
  } else {
    const RepairResult r = planner_.plan(q, home_);
    count(r, false);
    if (r.solved) p = r.path;
  }
  return to_home_.emplace(key(q), std::move(p)).first->second;
}

AirMovePlanner::Move RepairedAirMoves::plan(const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                                            Attempt attempt) {
  Move m;
  const bool direct_only = attempt == Attempt::kStraight || attempt == Attempt::kLiftStraight;
  if (attempt == Attempt::kStraight) ++stats_.links;
  const auto known = to_home_.find(key(from));
  if (!direct_only && known != to_home_.end() && !known->second) {
    m.why = "the arm is trapped where it is: no path from there to home either";
    return m;
  }
  const RepairResult r = planner_.plan(from, to, direct_only);
  if (r.solved && attempt == Attempt::kStraight) ++stats_.direct_links;
  if (r.solved && attempt == Attempt::kLiftStraight) ++stats_.lift_links;
  count(r, true);
  if (r.solved) {
    m.ok = true;
    m.via.assign(r.path.begin() + 1, r.path.end());
    return m;
  }
  if (attempt != Attempt::kPlanned || !r.planned) {
    m.why = r.failure;
    return m;
  }
  return viaHome(from, to, r.failure);
}

AirMovePlanner::Move RepairedAirMoves::viaHome(const Eigen::VectorXd& from,
                                               const Eigen::VectorXd& to, std::string why) {
  Move m;
  const JointPath& out_home = pathHome(from);
  if (!out_home) {
    m.why = why + "; the arm is trapped where it is: no path from there to home either";
    return m;
  }
  const JointPath& in_home = pathHome(to);
  if (!in_home) {
    // Said once per path; when every path says it, the home may be what is boxed in.
    std::ostringstream at;
    at.precision(4);
    for (Eigen::Index j = 0; j < home_.size(); ++j)
      at << (j ? ", " : "") << home_[j] * 180.0 / M_PI;
    m.why = why + "; the goal is cut off: no path from it to home either (home: q = [" + at.str() +
            "] deg; if the arm is boxed in there, under a table or behind a part, give it "
            "another: robot.home_deg)";
    return m;
  }
  m.ok = true;
  m.via.assign(out_home->begin() + 1, out_home->end());
  m.via.insert(m.via.end(), in_home->rbegin() + 1, in_home->rend());
  ++stats_.via_home_links;
  return m;
}

}  // namespace props
