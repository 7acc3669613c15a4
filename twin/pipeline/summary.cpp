#include "twin/pipeline/summary.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "twin/core/error.h"
#include "twin/core/input_file.h"
#include "twin/core/kinematics.h"
#include "twin/files/atomic_file.h"
#include "twin/files/csv.h"
#include "twin/pipeline/report.h"

namespace props {
namespace fs = std::filesystem;
namespace {

nlohmann::json segmentJson(const FailedSegment& f, const ForceBand& band) {
  return {{"path", f.path},
          {"pass", f.pass},
          {"first_point", f.first_point},
          {"last_point", f.last_point},
          {"t_begin_s", f.t_begin_s},
          {"t_end_s", f.t_end_s},
          {"samples", f.samples},
          {"reason", f.reason},
          {"worst_force_n", f.worst_force_n},
          {"detail", f.detail},
          {"why", explain(f, band)}};
}

nlohmann::json passJson(const PassResult& p) {
  return {{"path", p.path},
          {"pass", p.pass},
          {"ok", p.ok},
          {"samples", p.stats.samples},
          {"force_mean_n", p.stats.mean_n},
          {"force_rms_err_n", p.stats.rms_err_n},
          {"force_max_err_n", p.stats.max_err_n},
          {"in_band_fraction", p.stats.in_band_fraction()},
          {"contact_loss_samples", p.stats.contact_loss},
          {"spring_model_rms_err_n", p.stats.spring_rms_err_n},
          {"overshoot_n", p.overshoot_n},
          {"settling_s", p.settling_s},
          {"stroke_hit", p.stroke_hit}};
}

nlohmann::json bbox(const Eigen::AlignedBox3d& b) {
  return {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()};
}

// The cell in the world frame with the arm at its home (armHome): where everything stands.
nlohmann::json cellJson(const Scenario& s, const RobotModel& robot) {
  Eigen::AlignedBox3d all;
  std::vector<Iso3> X_BL;
  const Eigen::VectorXd home = armHome(robot.chain, s.cell.robot.home);
  robot.linkPoses(home, X_BL);
  Eigen::AlignedBox3d robot_box;
  for (std::size_t i = 0; i < robot.links.size(); ++i) {
    for (const auto& piece : robot.links[i].collision_L.pieces) {
      robot_box.extend(piece.transformed(s.cell.robot.X_WB * X_BL[i]).bounds());
    }
  }
  all.extend(robot_box);
  nlohmann::json parts = nlohmann::json::array();
  for (const CellPart& p : s.cell.parts) {
    Eigen::AlignedBox3d box;
    for (const auto& piece : p.shape_P.pieces) box.extend(piece.transformed(p.X_WP).bounds());
    all.extend(box);
    parts.push_back({{"name", p.name}, {"bbox_m", bbox(box)}});
  }
  const Iso3 X_WF = s.cell.robot.X_WB * forwardKinematics(robot.chain, home);
  return {{"robot_bbox_at_home_m", bbox(robot_box)},
          {"parts", parts},
          {"cell_bbox_m", bbox(all)},
          {"tcp_at_home_in_world", poseJson(X_WF * s.cell.tool.X_FT * s.cell.tool.X_TC)}};
}

}  // namespace

nlohmann::json planJson(const GoodPathStats& st, const std::vector<std::string>& failed_repairs) {
  const auto share = [](long part, long whole) {
    return whole > 0 ? double(part) / double(whole) : 1.0;
  };
  nlohmann::json j = {
      {"points", st.points},
      {"free", st.free},
      {"colliding", st.colliding},
      {"unreachable", st.unreachable},
      {"tilted", st.tilted},
      {"polished", st.polished},
      // Of the points asked for, and of the free ones, the share the good path polishes.
      {"coverage_requested", share(st.polished, st.points)},
      {"coverage_free", share(st.polished, st.free)},
      {"runs", st.runs},
      {"cuts_joint_jump", st.cuts_jump},
      {"cuts_colliding_step", st.cuts_motion},
      {"links", st.links},
      {"direct_links", st.direct_links},
      {"lift_links", st.lift_links},
      {"via_home_links", st.via_home_links},
      {"repairs", st.repairs},
      {"repairs_solved", st.repairs_solved},
      {"repair_ms_p50", percentile(st.repair_ms, 50)},
      {"repair_ms_p95", percentile(st.repair_ms, 95)},
      {"repair_ms_max", percentile(st.repair_ms, 100)},
      {"repair_length_before_rad", st.length_before_rad},
      {"repair_length_after_rad", st.length_after_rad},
      {"failed_repairs", failed_repairs},
      {"final_colliding_configurations", st.final_colliding_configurations},
      {"final_checked_configurations", st.final_checked_configurations},
      {"air_time_s", st.air_time_s},
      {"cycle_time_s", st.cycle_time_s},
      {"plan_time_s", st.plan_time_s},
      {"rounds", st.rounds}};
  if (st.baseline_planned) {
    j.update({{"baseline_air_time_s", st.baseline_air_time_s},
              {"baseline_cycle_time_s", st.baseline_cycle_time_s},
              {"baseline_checked_configurations", st.baseline_checked_configurations},
              {"baseline_colliding_configurations", st.baseline_colliding_configurations}});
  }
  return j;
}

const PassResult* largestPassShift(const RunValidation& v) {
  const PassResult* worst = nullptr;
  for (const PassResult& p : v.passes) {
    if (!p.stats.samples) continue;
    if (!worst || std::abs(p.stats.mean_n - v.band.target_n) >
                      std::abs(worst->stats.mean_n - v.band.target_n))
      worst = &p;
  }
  return worst;
}

nlohmann::json runMetricsJson(const RunRecord& rec) {
  const RunValidation& v = rec.validation;
  nlohmann::json failed = nlohmann::json::array();
  for (const FailedSegment& f : v.failed) failed.push_back(segmentJson(f, v.band));
  // Blips: the worst few, and how many.
  std::vector<FailedSegment> blips = v.blips;
  std::sort(blips.begin(), blips.end(), [&](const FailedSegment& a, const FailedSegment& b) {
    return std::abs(a.worst_force_n - v.band.target_n) >
           std::abs(b.worst_force_n - v.band.target_n);
  });
  if (blips.size() > 20) blips.resize(20);
  nlohmann::json worst_blips = nlohmann::json::array();
  for (const FailedSegment& f : blips) worst_blips.push_back(segmentJson(f, v.band));
  nlohmann::json passes = nlohmann::json::array();
  for (const PassResult& p : v.passes) passes.push_back(passJson(p));
  return {{"samples", rec.samples.size()},
          {"substep_s", rec.substep_s},
          {"sim_time_s", rec.sim_time_s},
          {"wall_time_s", rec.wall_time_s},
          {"real_time_factor", rec.real_time_factor},
          {"press_depth_m", rec.press_depth_m},
          {"force_target_n", v.band.target_n},
          {"force_band_n", {v.band.low(), v.band.high()}},
          {"polish_samples", v.stats.samples},
          {"force_mean_n", v.stats.mean_n},
          {"force_rms_err_n", v.stats.rms_err_n},
          {"force_max_err_n", v.stats.max_err_n},
          {"in_band_fraction", v.stats.in_band_fraction()},
          {"contact_loss_samples", v.stats.contact_loss},
          {"spring_model_rms_err_n", v.stats.spring_rms_err_n},
          {"max_joint_tracking_err_rad", v.max_joint_error_rad},
          {"max_tcp_tracking_err_m", v.max_tcp_error_m},
          {"unreachable_paths", rec.skipped_paths},
          {"min_excursion_s", v.band.min_excursion_s},
          {"largest_pass_mean_err_n",
           largestPassShift(v) ? largestPassShift(v)->stats.mean_n - v.band.target_n : 0.0},
          {"force_hard_limits_n", {v.band.hardLow(), v.band.hardHigh()}},
          {"blips", v.blips.size()},
          {"worst_blips", worst_blips},
          {"joint_tracking_max_rad", rec.joint_tracking_max_rad},
          {"joint_tracking_max_t_s", rec.joint_tracking_max_t_s},
          {"contact_model", rec.contact_model},
          {"exact_contact_substeps", rec.exact_contact_substeps},
          {"mesh_contact_substeps", rec.mesh_contact_substeps},
          {"edge_contact_queries", rec.edge_contact_queries},
          {"validated", v.validated},
          {"exportable", v.validated},
          {"failed_segments", failed},
          {"passes", passes}};
}

RunValidation readRunJson(const std::string& path) {
  RunValidation v;
  try {
    const nlohmann::json j = nlohmann::json::parse(readInputFile(path, "run file"));
    v.band.target_n = j.at("force_target_n").get<double>();
    v.band.tolerance_n = j.at("force_band_n").at(1).get<double>() - v.band.target_n;
    for (const auto& f : j.at("failed_segments")) {
      FailedSegment s;
      s.path = f.at("path").get<int>();
      s.pass = f.at("pass").get<int>();
      s.t_begin_s = f.at("t_begin_s").get<double>();
      s.t_end_s = f.at("t_end_s").get<double>();
      s.samples = f.at("samples").get<int>();
      s.reason = f.at("reason").get<std::string>();
      v.failed.push_back(s);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": expected a run's run.json: " + e.what());
  }
  return v;
}

std::string samplesCsv(const std::vector<RunSample>& samples) {
  std::ostringstream out;
  out << "t_s,path,point,path_index,pass,kind,force_n,spring_force_n,lateral_force_n,"
         "compression_m,contacts,contact_x_m,contact_y_m,contact_z_m,cmd_x_m,cmd_y_m,cmd_z_m,"
         "tcp_x_m,tcp_y_m,tcp_z_m,joint_error_rad\n";
  for (const RunSample& x : samples) {
    const double head[] = {x.t_s};
    out << csvRow(head, 1) << ',' << x.path << ',' << x.point << ',' << x.global_point << ','
        << x.pass << ',' << toString(x.kind) << ',';
    const double v[] = {x.force_n,          x.spring_force_n,  x.lateral_force_n, x.compression_m,
                        double(x.contacts), x.p_W_contact.x(), x.p_W_contact.y(), x.p_W_contact.z(),
                        x.p_WC_cmd.x(),     x.p_WC_cmd.y(),    x.p_WC_cmd.z(),    x.p_WC.x(),
                        x.p_WC.y(),         x.p_WC.z(),        x.joint_error_rad};
    out << csvRow(v, 15) << '\n';
  }
  return out.str();
}

nlohmann::json collisionsJson(const CollisionReport& r) {
  nlohmann::json listed = nlohmann::json::array();
  for (const CollidingKnot& c : r.listed) {
    listed.push_back({{"knot", c.knot},
                      {"t_s", c.t_s},
                      {"path", c.path},
                      {"point", c.point},
                      {"kind", toString(c.kind)},
                      {"q", std::vector<double>(c.q.data(), c.q.data() + c.q.size())},
                      {"pairs", c.pairs}});
  }
  nlohmann::json pairs = nlohmann::json::object();
  for (const auto& [name, count] : r.pair_counts) pairs[name] = count;
  nlohmann::json moves = nlohmann::json::array();
  for (const CollidingMove& m : r.colliding_move_list) {
    moves.push_back({{"from_knot", m.from_knot},
                     {"to_knot", m.to_knot},
                     {"to_path", m.to_path},
                     {"first_colliding_fraction", m.first_colliding_fraction}});
  }
  nlohmann::json ignored = nlohmann::json::array();
  for (const auto& [pair, share] : r.self_pairs_always_colliding) {
    ignored.push_back({{"pair", pair}, {"share", share}});
  }
  const bool collides = r.colliding_configurations + r.colliding_moves > 0;
  return {{"status", collides ? "failed" : "ok"},
          {"method", r.method},
          {"configurations_checked", r.configurations},
          {"configurations_colliding", r.colliding_configurations},
          {"colliding_configurations", listed},
          {"colliding_configurations_listed", listed.size()},
          {"pairs", pairs},
          {"moves_checked", r.moves},
          {"moves_colliding", r.colliding_moves},
          {"colliding_moves", moves},
          {"skipped_paths", r.skipped_paths},
          {"die_solid", r.die_solid},
          {"self_pairs_always_colliding", ignored},
          {"smallest_clearance_m", r.smallest_clearance_m},
          {"smallest_clearance_knot", r.clearance_knot},
          {"smallest_clearance_pair", r.clearance_pair},
          {"wall_s", r.wall_s}};
}

nlohmann::json stageJson(const StageRecord& rec) {
  nlohmann::json j = {{"name", rec.name}, {"status", toString(rec.outcome.status)}};
  if (!rec.trajectory_sha256.empty()) j["trajectory_sha256"] = rec.trajectory_sha256;
  if (!rec.outcome.note.empty()) j["note"] = rec.outcome.note;
  j["wall_s"] = rec.wall_s;
  if (rec.report) j.update(rec.report->json());
  return j;
}

nlohmann::json summaryJson(const RunContext& ctx, double elapsed_s) {
  const RunJob& job = ctx.job;
  const Scenario& s = job.scenario;
  nlohmann::json j;
  j["props_version"] = PROPS_VERSION;
  j["task_id"] = ctx.task;
  j["database"] = fs::absolute(ctx.options.db).lexically_normal().string();
  j["scenario"] = scenarioJson(s, job.robot);
  j["cell"] = cellJson(s, job.robot);
  nlohmann::json stages = nlohmann::json::array();
  for (const StageRecord& r : ctx.records) stages.push_back(stageJson(r));
  j["stages"] = stages;
  j["trajectory_sha256"] = ctx.trajectory_sha256;
  double min_cov = 1.0;
  for (double c : job.coverage) min_cov = std::min(min_cov, c);
  j["die"] = {{"file", job.die.file},
              {"format", job.die.format},
              {"file_unit", job.die.file_unit},
              {"unit", job.die.unit},
              {"scale", job.die.scale},
              {"faces", job.die.faces.size()},
              {"area_m2", job.die.area_m2},
              {"triangles", job.die.mesh.triangles.size()},
              {"mesh_max_dev_m", job.die.mesh_max_dev_m},
              {"import_warnings", job.die.import_warnings}};
  const ToolPathStats& st = job.path_stats;
  j["toolpaths"] = {{"file", "toolpath.csv"},
                    {"pattern", s.process.pattern},
                    {"faces", job.polished},
                    {"points", st.points},
                    {"polish_points", st.polish_points},
                    {"passes", st.passes},
                    {"path_length_m", st.length_m},
                    {"air_move_length_m", st.air_length_m},
                    {"coverage_min_face", min_cov}};
  if (job.max_tilt_rad > 0.0) {
    j["toolpaths"]["tilt_cone"] = {
        {"max_tilt_deg", job.max_tilt_rad * 180.0 / M_PI},
        {"axis_die", {job.tilt_axis_D.x(), job.tilt_axis_D.y(), job.tilt_axis_D.z()}},
        {"from", job.tilt_axis_from}};
  }
  for (const StageRecord& r : ctx.records) {
    if (r.report) r.report->addToSummary(j);
  }
  j["utc"] = utcStamp();
  j["elapsed_s"] = elapsed_s;
  return j;
}

std::string physicsText(const PhysicsReport& physics, std::int64_t task,
                        const std::filesystem::path& dir) {
  std::ostringstream out;
  const RunRecord& rec = physics.record;
  const RunValidation& v = rec.validation;
  out << "props simulate: " << rec.samples.size() << " samples at " << 1.0 / rec.substep_s
      << " Hz, " << rec.sim_time_s << " s simulated in " << rec.wall_time_s << " s (x"
      << rec.real_time_factor << ")\n"
      << "force " << v.stats.mean_n << " N mean, " << v.stats.rms_err_n << " N RMS error, "
      << v.stats.max_err_n << " N max error; " << 100.0 * v.stats.in_band_fraction()
      << " % in band [" << v.band.low() << ", " << v.band.high() << "] N; " << v.stats.contact_loss
      << " contact-loss samples; spring model " << v.stats.spring_rms_err_n << " N RMS\n";
  const PassResult* worst = largestPassShift(v);
  if (worst) {
    out << "the force moved by up to " << worst->stats.mean_n - v.band.target_n
        << " N from its target over a pass (path " << worst->path << " pass " << worst->pass
        << " mean " << worst->stats.mean_n << " N); " << v.blips.size()
        << " blips shorter than the tool's " << 1e3 * v.band.min_excursion_s
        << " ms time constant\n";
  }
  // The first few failures in words, and how many there are.
  const std::size_t shown = std::min<std::size_t>(v.failed.size(), 10);
  for (std::size_t i = 0; i < shown; ++i) out << "  " << explain(v.failed[i], v.band) << "\n";
  if (v.failed.size() > shown)
    out << "  ... and " << v.failed.size() - shown << " more (run.json: failed_segments)\n";
  out << (v.validated ? "validated: exportable" : "NOT validated: not exportable") << "; task "
      << task << ", run " << physics.run_id << "; wrote " << dir.string() << "\n";
  return out.str();
}

}  // namespace props
