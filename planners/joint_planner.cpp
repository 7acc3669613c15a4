#include "planners/joint_planner.h"

#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "twin/core/kinematics.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace props {

double jointPathLength(const std::vector<Eigen::VectorXd>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

namespace {

// One CellCollisionData per thread: OMPL may check states from several.
class DataPool {
 public:
  explicit DataPool(const CellCollision& c) : collision_(c) {}
  CellCollisionData& get() {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::unique_ptr<CellCollisionData>& d = data_[std::this_thread::get_id()];
    if (!d) d = collision_.makeData();
    return *d;
  }

 private:
  const CellCollision& collision_;
  std::mutex mutex_;
  std::map<std::thread::id, std::unique_ptr<CellCollisionData>> data_;
};

Eigen::VectorXd toVector(const ob::State* s, int n) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = r->values[i];
  return q;
}

class Validity final : public ob::StateValidityChecker {
 public:
  Validity(const ob::SpaceInformationPtr& si, const CellCollision& c, DataPool& pool, int n)
      : ob::StateValidityChecker(si), collision_(c), pool_(pool), n_(n) {}
  bool isValid(const ob::State* s) const override {
    return si_->satisfiesBounds(s) && !collision_.inCollision(toVector(s, n_), pool_.get());
  }

 private:
  const CellCollision& collision_;
  DataPool& pool_;
  int n_;
};

class Motion final : public ob::MotionValidator {
 public:
  Motion(const ob::SpaceInformationPtr& si, const CellCollision& c, DataPool& pool, int n,
         const MotionOptions& o)
      : ob::MotionValidator(si), collision_(c), pool_(pool), n_(n), options_(o) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const bool ok =
        !collision_.checkMotion(toVector(a, n_), toVector(b, n_), pool_.get(), options_).collides;
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b,
                   std::pair<ob::State*, double>& last_valid) const override {
    const MotionResult m =
        collision_.checkMotion(toVector(a, n_), toVector(b, n_), pool_.get(), options_);
    if (!m.collides) {
      ++valid_;
      return true;
    }
    // The colliding fraction found is an upper bound on the free stretch: step back from it.
    last_valid.second = std::max(0.0, m.s - 0.05);
    if (last_valid.first)
      si_->getStateSpace()->interpolate(a, b, last_valid.second, last_valid.first);
    ++invalid_;
    return false;
  }

 private:
  const CellCollision& collision_;
  DataPool& pool_;
  int n_;
  MotionOptions options_;
};

// OMPL's samplers and simplifier draw from their own generators, seeded here so that a query
// repeats exactly whatever ran before it in the process.
class SeededSampler final : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed)
      : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class SeededSimplifier final : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

class SeededRrtConnect final : public og::RRTConnect {
 public:
  SeededRrtConnect(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};

std::uint32_t mixSeed(std::uint32_t a, std::uint32_t b) {
  std::uint64_t x = (std::uint64_t(a) << 32) ^ b ^ 0x9e3779b97f4a7c15ULL;
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  return static_cast<std::uint32_t>(x) | 1u;
}

// Milliseconds since `started`, for RepairResult::plan_ms.
double msSince(std::chrono::steady_clock::time_point started) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
      .count();
}

// The path's states as joint vectors, its ends exactly those asked for.
std::vector<Eigen::VectorXd> jointPath(const og::PathGeometric& p, int n,
                                       const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_to) {
  std::vector<Eigen::VectorXd> out;
  for (std::size_t i = 0; i < p.getStateCount(); ++i)
    out.push_back(toVector(p.getState(static_cast<unsigned>(i)), n));
  out.front() = q_from;  // exactly the ends asked for
  out.back() = q_to;
  return out;
}

}  // namespace

struct JointPlanner::Impl {
  const RobotModel& robot;
  const CellCollision& collision;
  DataPool pool;
  int n;
  std::shared_ptr<ob::RealVectorStateSpace> space;
  ob::SpaceInformationPtr si;
  std::uint32_t query = 0, draws = 0, seed = 1;

  Impl(const RobotModel& r, const CellCollision& c, const RepairOptions& o)
      : robot(r), collision(c), pool(c), n(r.chain.dof()), seed(o.seed) {
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    space = std::make_shared<ob::RealVectorStateSpace>(n);
    ob::RealVectorBounds bounds(n);
    for (int i = 0; i < n; ++i) {
      const JointLimits& lim = r.chain.joints[i].limits;
      bounds.setLow(i, lim.bounded ? lim.lower : -2.0 * M_PI);
      bounds.setHigh(i, lim.bounded ? lim.upper : 2.0 * M_PI);
    }
    space->setBounds(bounds);
    space->setStateSamplerAllocator([this](const ob::StateSpace* s) -> ob::StateSamplerPtr {
      return std::make_shared<SeededSampler>(s, mixSeed(mixSeed(seed, query), ++draws));
    });
    si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(std::make_shared<Validity>(si, c, pool, n));
    si->setMotionValidator(std::make_shared<Motion>(si, c, pool, n, o.motion));
    si->setup();
  }

  ob::PlannerPtr makePlanner(const RepairOptions& o, std::uint32_t s) const {
    switch (o.planner) {
      case PlannerKind::kBiTrrt: {
        auto p = std::make_shared<og::BiTRRT>(si);
        p->setRange(o.range_rad);
        return p;
      }
      case PlannerKind::kLazyPrm:
        return std::make_shared<og::LazyPRM>(si);
      case PlannerKind::kPrm:
        return std::make_shared<og::PRM>(si);
      case PlannerKind::kRrtConnect:
        break;
    }
    auto p = std::make_shared<SeededRrtConnect>(si, s);
    p->setRange(o.range_rad);
    return p;
  }

  std::string collidingPairs(const Eigen::VectorXd& q) {
    std::vector<CellContact> contacts;
    if (!collision.collides(q, pool.get(), contacts)) return {};
    std::string out;
    for (std::size_t i = 0; i < contacts.size() && i < 3; ++i) {
      out += (i ? ", " : "") + collision.describe(contacts[i]);
    }
    if (contacts.size() > 3) out += " and " + std::to_string(contacts.size() - 3) + " more";
    return out;
  }

  // Why a query between the ends cannot be planned (empty: it can): an end outside the joint
  // limits or in collision.
  std::string endsProblem(const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_to) {
    for (const auto& [q, what] : {std::pair(&q_from, "start"), std::pair(&q_to, "goal")}) {
      if (!withinLimits(robot.chain, *q)) {
        return std::string("the ") + what + " is outside the joint limits";
      }
      const std::string pairs = collidingPairs(*q);
      if (!pairs.empty()) {
        return std::string("the ") + what + " collides: " + pairs;
      }
    }
    return {};
  }

  // The planned path simplified by OMPL's simplifier (seeded by the query), kept only when
  // every segment passes the motion check once more; nullopt when one does not.
  std::optional<std::vector<Eigen::VectorXd>> simplified(
      og::PathGeometric& path, const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_to,
      CellCollisionData& data, const RepairOptions& o, std::uint32_t this_query) const {
    SeededSimplifier simplifier(si, mixSeed(o.seed ^ 0x5eedu, this_query));
    simplifier.reduceVertices(path);
    simplifier.shortcutPath(path);
    simplifier.smoothBSpline(path, 3);
    simplifier.reduceVertices(path);
    std::vector<Eigen::VectorXd> simple = jointPath(path, n, q_from, q_to);
    // Kept only when every segment passes the motion check once more.
    bool free = true;
    for (std::size_t i = 1; i < simple.size() && free; ++i) {
      free = !collision.checkMotion(simple[i - 1], simple[i], data, o.motion).collides;
    }
    if (!free) return std::nullopt;
    return simple;
  }

  // The query asked of OMPL (the ends free, the straight move between them not): the planner's
  // path, simplified where the options say so.
  RepairResult search(RepairResult r, const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_to,
                      CellCollisionData& data, const RepairOptions& o) {
    // Counted only for the queries OMPL is asked: the straight moves do not shift the seeds.
    const std::uint32_t this_query = query++;
    r.planned = true;
    const auto started = std::chrono::steady_clock::now();
    draws = 0;
    ob::ScopedState<> start(space), goal(space);
    for (int i = 0; i < n; ++i) {
      start[i] = q_from[i];
      goal[i] = q_to[i];
    }
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(start, goal);
    ob::PlannerPtr planner = makePlanner(o, mixSeed(o.seed, this_query));
    planner->setProblemDefinition(pdef);
    planner->setup();
    const ob::PlannerStatus status =
        planner->solve(ob::timedPlannerTerminationCondition(o.time_limit_s));
    if (status != ob::PlannerStatus::EXACT_SOLUTION) {
      r.plan_ms = msSince(started);
      r.failure = std::string(toString(o.planner)) + " found no path within " +
                  std::to_string(o.time_limit_s) + " s (" + status.asString() + ")";
      return r;
    }
    auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    const std::vector<Eigen::VectorXd> planned = jointPath(*path, n, q_from, q_to);
    r.length_before_rad = jointPathLength(planned);
    r.path = planned;
    if (o.simplify) {
      if (auto simple = simplified(*path, q_from, q_to, data, o, this_query)) {
        r.path = std::move(*simple);
      }
    }
    r.length_after_rad = jointPathLength(r.path);
    r.plan_ms = msSince(started);
    r.solved = true;
    return r;
  }
};

JointPlanner::JointPlanner(const RobotModel& robot, const CellCollision& collision,
                           RepairOptions options)
    : impl_(std::make_unique<Impl>(robot, collision, options)), options_(std::move(options)) {}

JointPlanner::~JointPlanner() = default;

RepairResult JointPlanner::plan(const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_to,
                                bool direct_only) {
  Impl& m = *impl_;
  RepairResult r;
  // The straight joint move first: kept when it is free.
  if (std::string why = m.endsProblem(q_from, q_to); !why.empty()) {
    r.failure = std::move(why);
    return r;
  }
  CellCollisionData& data = m.pool.get();
  if (!m.collision.checkMotion(q_from, q_to, data, options_.motion).collides) {
    r.solved = r.direct = true;
    r.path = {q_from, q_to};
    r.length_before_rad = r.length_after_rad = jointPathLength(r.path);
    return r;
  }
  if (direct_only) {
    r.failure = "the straight joint move collides";
    return r;
  }
  return m.search(std::move(r), q_from, q_to, data, options_);
}

}  // namespace props
