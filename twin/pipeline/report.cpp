#include "twin/pipeline/report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "twin/core/error.h"

namespace props {
namespace {

nlohmann::json vec(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

// JSON has no infinity: an unbounded limit is null.
nlohmann::json limit(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace

nlohmann::json poseJson(const Iso3& X) {
  const Quat q = canonicalQuaternion(X.linear());
  return {{"xyz_m", vec(X.translation())}, {"quat_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

nlohmann::json robotJson(const RobotModel& robot) {
  nlohmann::json j;
  j["name"] = robot.name;
  j["file"] = robot.source_file;
  j["base_link"] = robot.chain.base_link;
  j["tip_link"] = robot.chain.tip_link;
  j["dof"] = robot.chain.dof();
  nlohmann::json joints = nlohmann::json::array();
  for (const ZrpJoint& z : robot.chain.joints) {
    joints.push_back({{"name", z.name},
                      {"type", toString(z.type)},
                      {"bounded", z.limits.bounded},
                      {"lower", limit(z.limits.lower)},
                      {"upper", limit(z.limits.upper)},
                      {"velocity", z.limits.velocity},
                      {"effort", z.limits.effort},
                      {"u", vec(z.u_B)},
                      {"b_m", vec(z.b_B)}});
  }
  j["joints"] = joints;
  j["tip_pose_at_zero"] = poseJson(robot.chain.X_BT0);
  nlohmann::json links = nlohmann::json::array();
  for (const RobotLink& link : robot.links) {
    nlohmann::json sources = nlohmann::json::array();
    for (const CollisionSource& s : link.sources) {
      nlohmann::json js = {{"kind", s.kind}, {"pieces", s.pieces}};
      if (!s.file.empty()) {
        js["file"] = s.file;
        js["closed"] = s.closed;
        js["concavity"] = s.concavity;
      }
      sources.push_back(js);
    }
    double hull_tolerance = 0.0;
    for (const auto& piece : link.collision_L.pieces)
      hull_tolerance = std::max(hull_tolerance, piece.planeShift());
    links.push_back({{"name", link.name},
                     {"hull_tolerance_m", hull_tolerance},
                     {"moved_by_joint",
                      link.moved_by < 0 ? nlohmann::json() : nlohmann::json(link.moved_by + 1)},
                     {"polyhedra", link.collision_L.pieces.size()},
                     {"planes", link.collision_L.planeCount()},
                     {"collision", sources},
                     {"missing_visual_meshes", link.missing_visual_meshes}});
  }
  j["links"] = links;
  const WristAxisDistances w = wristAxisDistances(robot.chain);
  if (robot.chain.dof() >= 3) {
    j["wrist_axis_distances_m"] = {{"d45", w.d45}, {"d56", w.d56}, {"d46", w.d46}};
    j["spherical_wrist"] = w.spherical(1e-9);
  }
  return j;
}

nlohmann::json scenarioJson(const Scenario& s, const RobotModel& robot) {
  nlohmann::json j;
  j["name"] = s.name;
  j["file"] = s.file;
  j["robot"] = robotJson(robot);
  j["robot"]["base_pose_in_world"] = poseJson(s.cell.robot.X_WB);
  if (!s.cell.robot.inform_pulses_per_deg.empty()) {
    j["robot"]["export"] = {{"inform_pulses_per_deg", s.cell.robot.inform_pulses_per_deg}};
  }
  j["die"] = {{"name", s.cell.die.name},
              {"file", s.cell.die.cad_file},
              {"unit", toString(s.cell.die.unit)},
              {"pose_in_world", poseJson(s.cell.die.X_WD)}};
  nlohmann::json parts = nlohmann::json::array();
  for (const CellPart& p : s.cell.parts) {
    parts.push_back({{"name", p.name},
                     {"kind", toString(p.kind)},
                     {"polyhedra", p.shape_P.pieces.size()},
                     {"planes", p.shape_P.planeCount()},
                     {"pose_in_world", poseJson(p.X_WP)}});
  }
  j["parts"] = parts;
  j["outputs"] = {{"export", s.outputs.export_languages}};
  const Tool& t = s.cell.tool;
  j["tool"] = {{"name", t.name},
               {"mount_on_flange", poseJson(t.X_FT)},
               {"tcp_in_tool", poseJson(t.X_TC)},
               {"tip", {{"shape", toString(t.tip_shape)}, {"radius_m", t.tip_radius_m}}},
               {"compliance",
                {{"axis", vec(t.compliance.axis_T)},
                 {"stroke_m", t.compliance.stroke_m},
                 {"stiffness_n_per_m", t.compliance.stiffness_n_per_m},
                 {"preload_n", t.compliance.preload_n},
                 {"damping_n_s_per_m", t.compliance.damping_n_s_per_m}}},
               {"body_polyhedra", t.body_T.pieces.size()}};
  const ProcessParams& p = s.process;
  j["process"] = {{"feed_rate_m_per_s", p.feed_rate_m_per_s},
                  {"approach_height_m", p.approach_height_m},
                  {"pattern", p.pattern},
                  {"step_over_m", p.step_over_m},
                  {"force_target_n", p.force_target_n},
                  {"force_tolerance_n", p.force_tolerance_n}};
  j["outputs"] = {{"images", s.outputs.images}, {"video", s.outputs.video}};
  return j;
}

std::string robotText(const RobotModel& robot) {
  std::ostringstream out;
  char buf[256];
  out << "robot " << robot.name << "  (" << robot.source_file << ")\n";
  out << "chain " << robot.chain.base_link << " -> " << robot.chain.tip_link << ", "
      << robot.chain.dof() << " joints\n\n";
  out << "zero reference position (base frame, q = 0):\n";
  out << "  k  joint              type       lower      upper    vel    u_k                      "
         "b_k (m)\n";
  for (int k = 0; k < robot.chain.dof(); ++k) {
    const ZrpJoint& z = robot.chain.joints[k];
    std::snprintf(
        buf, sizeof buf,
        "  %-2d %-18s %-9s %9.4f %9.4f %6.3f   (%6.3f %6.3f %6.3f)   (%8.4f %8.4f %8.4f)\n", k + 1,
        z.name.c_str(), toString(z.type), z.limits.bounded ? z.limits.lower : -INFINITY,
        z.limits.bounded ? z.limits.upper : INFINITY, z.limits.velocity, z.u_B.x(), z.u_B.y(),
        z.u_B.z(), z.b_B.x(), z.b_B.y(), z.b_B.z());
    out << buf;
  }
  const Vec3 p = robot.chain.X_BT0.translation();
  const Quat q = canonicalQuaternion(robot.chain.X_BT0.linear());
  std::snprintf(buf, sizeof buf,
                "  tip at zero: xyz (%.4f %.4f %.4f) m, quat wxyz (%.4f %.4f %.4f %.4f)\n\n", p.x(),
                p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
  out << buf;
  out << "links (collision geometry as convex polyhedra):\n";
  for (const RobotLink& link : robot.links) {
    std::snprintf(buf, sizeof buf, "  %-22s moved by joint %-3s %3zu polyhedra %5zu planes\n",
                  link.name.c_str(),
                  link.moved_by < 0 ? "-" : std::to_string(link.moved_by + 1).c_str(),
                  link.collision_L.pieces.size(), link.collision_L.planeCount());
    out << buf;
  }
  std::size_t missing = 0;
  for (const RobotLink& link : robot.links) missing += link.missing_visual_meshes.size();
  if (missing)
    out << "  (" << missing << " visual meshes not found: tolerated, collision geometry is used)\n";
  if (robot.chain.dof() >= 3) {
    const WristAxisDistances w = wristAxisDistances(robot.chain);
    std::snprintf(
        buf, sizeof buf,
        "\nwrist axes, shortest distances: d(4,5) = %.6f m, d(5,6) = %.6f m, d(4,6) = %.6f m"
        " -> %s\n",
        w.d45, w.d56, w.d46,
        w.spherical(1e-9) ? "spherical wrist (the last three axes meet)"
                          : "the last three axes do not meet in a point");
    out << buf;
  }
  return out.str();
}

}  // namespace props
