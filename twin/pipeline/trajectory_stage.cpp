// The trajectory stage: the run's one trajectory, built once from the tool paths (world frame)
// and written as trajectory.csv; every later stage follows it and names it by the file's SHA-256.

#include <algorithm>
#include <map>
#include <regex>

#include "twin/cad/die_model.h"
#include "twin/collision/cell_collision.h"
#include "twin/core/error.h"
#include "twin/core/kinematics.h"
#include "twin/core/mesh.h"
#include "twin/core/sha256.h"
#include "twin/db/database.h"
#include "twin/files/atomic_file.h"
#include "twin/pipeline/report.h"
#include "twin/pipeline/run_context.h"
#include "twin/pipeline/run_report.h"
#include "twin/pipeline/stages.h"
#include "twin/pipeline/summary.h"
#include "twin/pipeline/trajectory_file.h"

namespace props {

TrajectoryOptions trajectoryOptions(const Scenario& s) {
  TrajectoryOptions o;
  o.default_feed_m_per_s = s.process.feed_rate_m_per_s;
  o.press_depth_m = s.cell.tool.compliance.pressDepthFor(s.process.force_target_n);
  return o;
}

GoodPathOptions goodPathOptions(const Scenario& s) {
  GoodPathOptions o;
  o.trajectory = trajectoryOptions(s);
  o.repair.planner = s.planning.planner;
  o.repair.time_limit_s = s.planning.time_limit_s;
  o.repair.seed = s.planning.seed;
  if (s.process.max_tool_tilt_rad > 0.0) o.max_tilt_rad = s.process.max_tool_tilt_rad;
  o.approach_height_m = s.process.approach_height_m;
  return o;
}

Eigen::VectorXd jobHome(const RunJob& job) {
  return armHome(job.robot.chain, job.scenario.cell.robot.home);  // checked by loadRunJob
}

GoodPath jobGoodPath(const RunJob& job, const CellModel& cell, bool baseline) {
  GoodPathOptions options = goodPathOptions(job.scenario);
  options.baseline = baseline;
  return planGoodPath(job.robot, job.scenario.cell, cell.polish(), cell.air(), job.paths_W,
                      jobHome(job), options);
}

std::vector<PointRecord> jobGridMarks(const RunJob& job, const CellModel& cell, double spacing) {
  std::vector<SurfaceGridPoint> grid = surfaceGrid(job.die, spacing, job.polished);
  const Scenario& s = job.scenario;
  const Iso3& X_WD = s.cell.die.X_WD;
  for (SurfaceGridPoint& g : grid) {
    g.p = X_WD * g.p;
    g.n = X_WD.linear() * g.n;
  }
  return markGrid(job.robot, s.cell, cell.polish(), grid, jobHome(job), goodPathOptions(s));
}

Trajectory jobTrajectory(const RunJob& job, const CellModel& cell) {
  if (job.scenario.planning.good_path) return jobGoodPath(job, cell).trajectory;
  return buildTrajectory(job.robot, job.scenario.cell, job.paths_W, jobHome(job),
                         trajectoryOptions(job.scenario));
}

nlohmann::json TrajectoryReport::json() const {
  nlohmann::json skipped_json = nlohmann::json::array();
  for (const SkippedPath& p : skipped) {
    skipped_json.push_back({{"path", p.path}, {"point", p.global_point}, {"reason", p.reason}});
  }
  nlohmann::json j = {{"knots", knots},
                      {"duration_s", duration_s},
                      {"press_depth_m", press_depth_m},
                      {"skipped_paths", skipped_json}};
  if (written) j["file"] = file;
  if (plan) {
    j["good_path"] = planJson(*plan, failed_repairs);
    j["marks_file"] = marks_file;
    nlohmann::json faces_json = nlohmann::json::array(), left_json = nlohmann::json::array();
    for (const FacePoints& f : faces) {
      faces_json.push_back(
          {{"face", f.face}, {"requested", f.requested}, {"polished", f.polished}});
    }
    for (const LeftOutReason& w : left_out) {
      left_json.push_back({{"reason", w.reason},
                           {"mark", static_cast<int>(w.mark)},
                           {"points", w.points},
                           {"example", w.example},
                           {"advice", w.advice}});
    }
    j["points_by_face"] = faces_json;
    j["left_out"] = left_json;
  }
  return j;
}

std::vector<Metric> TrajectoryReport::metrics() const {
  std::vector<Metric> m = {exactMetric("trajectory.sha256", sha256),
                           exactMetric("trajectory.knots", knots),
                           exactMetric("trajectory.duration_s", duration_s),
                           exactMetric("path.unreachable_paths", skipped.size())};
  if (plan) {
    const GoodPathStats& g = *plan;
    m.push_back(exactMetric("good_path.free_points", g.free));
    m.push_back(exactMetric("good_path.colliding_points", g.colliding));
    m.push_back(exactMetric("good_path.unreachable_points", g.unreachable));
    m.push_back(exactMetric("good_path.polished_points", g.polished));
    m.push_back(exactMetric("good_path.runs", g.runs));
    m.push_back(exactMetric("good_path.failed_repairs", failed_repairs.size()));
    m.push_back(exactMetric("path.air_time_s", g.air_time_s));
    m.push_back(exactMetric("path.cycle_time_s", g.cycle_time_s));
  }
  m.push_back(exactMetric("ik.largest_path_step_rad", largest_path_step_rad));
  return m;
}

void TrajectoryReport::addToPage(ReportPage& page) const {
  // The polish points marked.
  if (!plan) return;
  const std::string f =
      page.png("marks.png", marksPlot(readMarksCsv((page.dir / marks_file).string())));
  page.body << "<h2>Polish points</h2>\n<img src=\"" << f << "\" alt=\"polish points marked\">\n";
}

namespace {

// The good path's marks and runs, in one transaction.
void storeGoodPath(const RunContext& ctx, const GoodPath& g) {
  std::vector<CollisionMarkRow> marks;
  for (const PointRecord& p : g.points) {
    marks.push_back(
        {p.face, p.pass, p.global_point, p.p_W, static_cast<int>(p.mark), p.reason, p.tilt_rad});
  }
  const Tool& tool = ctx.job.scenario.cell.tool;
  const Vec3 axis_C = tool.complianceAxis_C();
  Database::Transaction t(*ctx.db);
  ctx.db->storeCollisionMarks(ctx.task, marks);
  ctx.db->storeGoodPath(ctx.task, g.runs_W, g.run_source, g.trajectory, axis_C);
  t.commit();
}

// "none of the 1711 polish points can be worked: 1711 unreachable (first: face 6 pass 0 point 0,
// out of reach by 2.07 m ...), 0 colliding".
std::string noPointMessage(const std::vector<PointRecord>& points) {
  long unreachable = 0, colliding = 0;
  const PointRecord *first_u = nullptr, *first_c = nullptr;
  for (const PointRecord& p : points) {
    if (p.mark == PointMark::kUnreachable) {
      ++unreachable;
      if (!first_u) first_u = &p;
    } else if (p.mark == PointMark::kColliding) {
      ++colliding;
      if (!first_c) first_c = &p;
    }
  }
  const auto where = [](const PointRecord& p) {
    return "face " + std::to_string(p.face) + " pass " + std::to_string(p.pass) + " point " +
           std::to_string(p.global_point) + ", " + p.reason;
  };
  std::string m = "none of the " + std::to_string(points.size()) +
                  " polish points can be worked: " + std::to_string(unreachable) + " unreachable";
  if (first_u) m += " (first: " + where(*first_u) + ")";
  m += ", " + std::to_string(colliding) + " colliding";
  if (first_c) m += " (first: " + where(*first_c) + ")";
  return m;
}

// What a user can change for points left out with `mark` and `reason`.
std::string adviceFor(PointMark mark, const std::string& reason) {
  if (mark == PointMark::kFree) {
    return "the move to its run was not found (the trajectory stage's failed_repairs in "
           "summary.json)";
  }
  if (mark == PointMark::kUnreachable) {
    return "move the die or the robot (die.pose, robot.pose; props layout finds a placement)";
  }
  if (reason.find("in the air") != std::string::npos) {
    return "a lower or higher approach (process.approach_height_m), or room around the run's "
           "ends";
  }
  return "let the tool lean away (process.max_tool_tilt_deg) or leave the face out "
         "(process.faces)";
}

// A reason without its details, so that points left out for one cause count together: the first
// pair of parts that collide ("tool_tip vs working_table"), else the words before ": " or " ("
// with a closing measure ("out of reach by 2.15 m") left as "out of reach by ...".
std::string reasonKey(const std::string& reason) {
  if (reason.find(" vs ") != std::string::npos && reason.find(": ") == std::string::npos) {
    return reason.substr(0, reason.find(';'));
  }
  std::string key = reason.substr(0, std::min(reason.find(": "), reason.find(" (")));
  while (!key.empty() && key.back() == ' ') key.pop_back();
  static const std::regex measure(R"(^(.*\S)\s+[-+]?[0-9][0-9.e+-]*( [a-z]+)?$)");
  std::smatch m;
  if (std::regex_match(key, m, measure)) key = m[1].str() + " ...";
  return key;
}

// The points per face, and the reasons for those left out grouped by reasonKey, most points
// first.
void tallyPoints(const std::vector<PointRecord>& points, TrajectoryReport& r) {
  std::map<int, FacePoints> faces;
  std::map<std::string, LeftOutReason> reasons;
  for (const PointRecord& p : points) {
    FacePoints& f = faces[p.face];
    f.face = p.face;
    ++f.requested;
    f.polished += p.polished;
    if (p.polished) continue;
    const std::string key = reasonKey(p.reason);
    LeftOutReason& why = reasons[key];
    if (why.points++ == 0) {
      why.reason = !key.empty()                 ? key
                   : p.mark == PointMark::kFree ? "free, but its run was not followed"
                                                : "not polished";
      why.mark = p.mark;
      why.example = "face " + std::to_string(p.face) + " point " + std::to_string(p.global_point) +
                    ": " + p.reason;
      why.advice = adviceFor(p.mark, p.reason);
    }
  }
  for (const auto& [face, f] : faces) r.faces.push_back(f);
  for (const auto& [key, why] : reasons) r.left_out.push_back(why);
  std::stable_sort(
      r.left_out.begin(), r.left_out.end(),
      [](const LeftOutReason& a, const LeftOutReason& b) { return a.points > b.points; });
}

// The largest joint step (infinity norm) between consecutive knots along the paths (approach,
// polish, retract): where the IK follows the surface.
double largestPathStep(const Trajectory& t) {
  double worst = 0.0;
  for (std::size_t k = 1; k < t.knots.size(); ++k) {
    if (t.knots[k].kind == MoveKind::kLink) continue;
    worst = std::max(worst, (t.knots[k].q - t.knots[k - 1].q).cwiseAbs().maxCoeff());
  }
  return worst;
}

class TrajectoryStage final : public Stage {
 public:
  const char* name() const override { return "trajectory"; }
  std::vector<Port> needs() const override { return {Port::kToolPaths}; }
  std::vector<Port> gives() const override { return {Port::kTrajectory}; }
  bool usesTrajectory() const override { return true; }

  StageResult run(const RunContext& ctx) override {
    const RunJob& job = ctx.job;
    if (ctx.progress) ctx.progress->update("trajectory", 0.0);
    auto r = std::make_shared<TrajectoryReport>();
    StageResult result;
    if (job.scenario.planning.good_path) {
      GoodPath g = jobGoodPath(job, *ctx.cell);
      writeFileAtomically((ctx.staging / r->marks_file).string(), marksCsv(g.points));
      storeGoodPath(ctx, g);
      r->plan = g.stats;
      tallyPoints(g.points, *r);
      r->failed_repairs = g.failed_repairs;
      // No run at all: say why from the marks (out of reach, at a limit, colliding), first
      // point first, instead of "no tool path points".
      if (!g.trajectory.ok && g.stats.free == 0 && !g.points.empty()) {
        g.trajectory.failure = noPointMessage(g.points);
      }
      result.trajectory = std::move(g.trajectory);
    } else {
      result.trajectory = jobTrajectory(job, *ctx.cell);
    }
    const Trajectory& t = *result.trajectory;
    r->knots = t.knots.size();
    r->duration_s = t.duration_s();
    r->press_depth_m = trajectoryOptions(job.scenario).press_depth_m;
    r->skipped = t.skipped;
    r->failure = t.failure;
    r->largest_path_step_rad = largestPathStep(t);
    result.report = r;
    if (!t.ok) {
      result.outcome = {StageStatus::kFailed, t.failure};
      return result;
    }
    const std::string csv = trajectoryCsv(t, job.robot.chain.dof());
    r->sha256 = result.trajectory_sha256 = sha256Hex(csv);
    writeFileAtomically((ctx.staging / r->file).string(), csv);
    r->written = true;
    if (!t.skipped.empty()) {
      result.outcome.note = std::to_string(t.skipped.size()) + " of " +
                            std::to_string(job.paths_W.size()) +
                            " paths cannot be followed and are left out";
    }
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> makeTrajectoryStage() {
  return std::make_unique<TrajectoryStage>();
}

}  // namespace props
