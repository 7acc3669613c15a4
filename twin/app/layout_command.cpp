// props layout SCENARIO [--vary die|robot|both] [--yaw-step-deg 15] [--grid-mm 25] [--out DIR]
// [--json] [--apply] [--threads N] [--coarse-points N] [--no-collision]: where the die should
// stand on its table (or the robot on the floor) so that every planned polish point can be
// worked (planners/layout.h). Writes layout.yaml (the best placement's pose block), layout.json,
// reach_map.png, faces.png and faces_given.png into DIR; with --apply also DIR/<scenario
// name>.yaml, the scenario with the best placement. Nothing is stored in the database. Exit 0 when
// the best placement works every planned face, 3 when no placement found does.

#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "planners/layout.h"
#include "twin/app/commands.h"
#include "twin/core/error.h"
#include "twin/files/atomic_file.h"
#include "twin/pipeline/layout_pictures.h"
#include "twin/pipeline/pipeline.h"
#include "twin/pipeline/report.h"
#include "twin/pipeline/stages.h"
#include "twin/png/png_writer.h"
#include "twin/scenario/scenario_loader.h"

namespace props {
namespace {

namespace fs = std::filesystem;

struct LayoutArgs {
  std::string scenario, vary = "die", out;
  double yaw_step_deg = 15.0;
  double grid_mm = 25.0;
  int threads = 0;
  int coarse_points = 240;
  bool no_collision = false;
  bool json = false;
  bool apply = false;
};

nlohmann::json poseJson(const Iso3& X) {
  const Vec3 t = X.translation();
  const Vec3 r = rpyFromRotation(X.linear()) * (180.0 / M_PI);
  return {{"xyz_m", {t.x(), t.y(), t.z()}}, {"rpy_deg", {r.x(), r.y(), r.z()}}};
}

nlohmann::json faceJson(const FaceShare& f, LayoutVary vary) {
  nlohmann::json j = {{"face", f.face},
                      {"points", f.points},
                      {"free", f.free},
                      {"colliding", f.colliding},
                      {"unreachable", f.unreachable},
                      {"joint_limits", f.joint_limits},
                      {"share", f.share()},
                      {"why", f.why}};
  if (f.nearest) {
    j["nearest"] = poseJson(vary == LayoutVary::kRobot ? f.nearest->X_WB : f.nearest->X_WD);
  } else {
    j["nearest"] = nullptr;
  }
  return j;
}

// The placement's figures; `pose` the varied body's (the die's, or with vary robot the robot's).
nlohmann::json scoreJson(const PlacementScore& s, const Placement& p, LayoutVary vary) {
  nlohmann::json j = poseJson(vary == LayoutVary::kRobot ? p.X_WB : p.X_WD);
  if (vary == LayoutVary::kBoth) {
    j["die"] = poseJson(p.X_WD);
    j["robot"] = poseJson(p.X_WB);
  }
  j["feasible"] = s.feasible;
  if (!s.feasible) j["infeasible"] = s.infeasible;
  j["score"] = s.score;
  j["reachable_fraction"] = s.reachable_fraction;
  j["points"] = s.points;
  j["free"] = s.free;
  j["colliding"] = s.colliding;
  j["unreachable"] = s.unreachable;
  j["joint_limits"] = s.joint_limits;
  j["joint_margin"] = s.margin;
  j["dexterity"] = s.dexterity;
  j["cycle_time_s"] = s.cycle_time_s;
  j["collision_checked"] = s.collision;
  j["eval_ms"] = s.eval_ms;
  j["collision_model_ms"] = s.model_ms;
  return j;
}

std::string poseLine(const Iso3& X) {
  const Vec3 t = X.translation();
  const Vec3 r = rpyFromRotation(X.linear()) * (180.0 / M_PI);
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(4);
  s << "{xyz_m: [" << t.x() << ", " << t.y() << ", " << t.z() << "], ";
  s.precision(3);
  s << "rpy_deg: [" << r.x() << ", " << r.y() << ", " << r.z() << "]}";
  return s.str();
}

// The search's folder and the files written into it so far, in the order written (layout.json
// and the terminal list them).
struct LayoutFolder {
  fs::path dir;
  std::vector<std::string> files{};
  // `text` as the folder's file `name` (whole or not at all), listed.
  void put(const std::string& name, const std::string& text) {
    writeFileAtomically((dir / name).string(), text);
    files.push_back((dir / name).string());
  }
};

// reach_map.png, faces.png and faces_given.png into the folder: the note of the pictures a
// machine that cannot render did not write, empty when all were written.
std::string writePictures(LayoutFolder& folder, const LayoutResult& r, const Scenario& s,
                          const DieModel& die, double grid_m) {
  const fs::path& dir = folder.dir;
  writePng((dir / "reach_map.png").string(), reachMap(r, s, die, grid_m));
  folder.files.push_back((dir / "reach_map.png").string());
  std::string render_note;
  try {
    writePng((dir / "faces.png").string(), facesPicture(r, s, die, true));
    folder.files.push_back((dir / "faces.png").string());
    writePng((dir / "faces_given.png").string(), facesPicture(r, s, die, false));
    folder.files.push_back((dir / "faces_given.png").string());
  } catch (const InputError& e) {
    render_note = std::string("faces.png not written: ") + e.what();
  }
  return render_note;
}

// layout.yaml: the best placement's pose blocks, to paste into the scenario.
std::string layoutYaml(const LayoutArgs& args, LayoutVary vary, const LayoutResult& r) {
  std::ostringstream yaml;
  yaml << "# props layout " << args.scenario << " --vary " << toString(vary) << ": " << r.verdict
       << "\n";
  if (vary != LayoutVary::kRobot) {
    yaml << "die:\n  pose: " << poseLine(r.best_placement.X_WD) << "\n";
  }
  if (vary != LayoutVary::kDie) {
    yaml << "robot:\n  pose: " << poseLine(r.best_placement.X_WB) << "\n";
  }
  return yaml.str();
}

// The search's figures for layout.json and --json (the files and the folder added last).
nlohmann::json layoutJson(const LayoutArgs& args, const LayoutOptions& o, const LayoutResult& r,
                          const Scenario& s) {
  nlohmann::json j;
  j["scenario"] = s.name;
  j["vary"] = toString(o.vary);
  j["placements_evaluated"] = r.placements_evaluated;
  j["grid_placements"] = r.grid.size();
  j["eval_ms_mean"] = r.eval_ms_mean;
  j["grid_s"] = r.grid_s;
  j["grid_placements_per_s"] = r.grid_s > 0.0 ? static_cast<double>(r.grid.size()) / r.grid_s : 0.0;
  j["search_s"] = r.search_s;
  j["threads"] = r.threads;
  j["grid_mm"] = args.grid_mm;
  j["yaw_step_deg"] = args.yaw_step_deg;
  j["coarse_points"] = o.coarse_points;
  if (!r.support.empty()) j["table"] = r.support;
  j["given"] = scoreJson(r.given, r.given_placement, o.vary);
  j["best"] = scoreJson(r.best, r.best_placement, o.vary);
  nlohmann::json faces = nlohmann::json::array();
  for (const FaceShare& g : r.given.faces) {
    nlohmann::json f = faceJson(g, o.vary);
    for (const FaceShare& b : r.best.faces) {
      if (b.face == g.face) f["best"] = faceJson(b, o.vary);
    }
    faces.push_back(f);
  }
  j["faces"] = faces;
  j["works"] = r.works;
  j["verdict"] = r.verdict;
  return j;
}

// --apply: the scenario with the best placement written into the folder and loaded back; its
// path.
std::string applyPlacement(LayoutFolder& folder, const LayoutArgs& args, LayoutVary vary,
                           const LayoutResult& r, const Scenario& s) {
  std::vector<std::pair<std::string, Iso3>> poses;
  if (vary != LayoutVary::kRobot) poses.emplace_back("die", r.best_placement.X_WD);
  if (vary != LayoutVary::kDie) poses.emplace_back("robot", r.best_placement.X_WB);
  const std::string header = "# " + s.name + " with the placement props layout found (" +
                             r.verdict + "); written from " + args.scenario + "\n";
  const fs::path applied = folder.dir / (s.name + ".yaml");
  folder.put(applied.filename().string(),
             placedScenarioText(s.file, poses, folder.dir.string(), header));
  loadScenario(applied.string());  // it must load as the scenario it is a copy of
  return applied.string();
}

// The search's outcome on the terminal: the figures, the faces the given placement fails, the
// files written.
void printLayout(const LayoutOptions& o, const LayoutResult& r, const Scenario& s,
                 const std::vector<std::string>& files, const std::string& render_note) {
  std::cout.setf(std::ios::fixed);
  std::cout.precision(2);
  std::cout << "props layout: " << s.name << ", " << toString(o.vary)
            << " varied: " << r.placements_evaluated << " placements evaluated (" << r.grid.size()
            << " on the grid, " << r.eval_ms_mean << " ms each on " << r.threads << " threads), "
            << r.search_s << " s\n"
            << "given: " << 100.0 * r.given.reachable_fraction << " % of " << r.given.points
            << " polish points free (" << r.given.unreachable << " unreachable, "
            << r.given.colliding << " colliding)"
            << (r.given.feasible ? "" : " - not allowed: " + r.given.infeasible) << "\n"
            << "best:  " << 100.0 * r.best.reachable_fraction << " % free at "
            << poseLine(o.vary == LayoutVary::kRobot ? r.best_placement.X_WB
                                                     : r.best_placement.X_WD)
            << "\n";
  for (const FaceShare& f : r.given.faces) {
    if (f.share() >= o.face_ok_share) continue;
    std::cout << "  face " << f.face << " at the given placement: " << f.free << " of " << f.points
              << " free (" << f.unreachable << " unreachable, of them " << f.joint_limits
              << " at joint limits; " << f.colliding << " colliding; first: " << f.why << ")";
    if (f.nearest) {
      std::cout << "; nearest placement that works it: "
                << poseLine(o.vary == LayoutVary::kRobot ? f.nearest->X_WB : f.nearest->X_WD);
    } else {
      std::cout << "; none of the nearest grid placements tried works it";
    }
    std::cout << "\n";
  }
  std::cout << r.verdict << "\n";
  for (const std::string& f : files) std::cout << "wrote " << f << "\n";
  if (!render_note.empty()) std::cerr << "props layout: " << render_note << "\n";
}

void runLayout(const LayoutArgs& args) {
  LayoutOptions o;
  if (!enumFrom(args.vary, o.vary)) {
    throw InputError("--vary: expected " + enumNameList<LayoutVary>(" or ") + ", got '" +
                     args.vary + "'");
  }
  RunJob job = loadRunJob(args.scenario);
  const Scenario& s = job.scenario;
  o.grid_m = args.grid_mm * 1e-3;
  o.yaw_step_rad = args.yaw_step_deg * M_PI / 180.0;
  o.threads = args.threads;
  o.coarse_points = args.coarse_points;
  o.collision = !args.no_collision;
  o.marking = goodPathOptions(s);
  RunOptions ro;
  ro.out = args.out;
  ro.folder_tag = "layout";
  Scenario named = s;
  named.outputs.dir.clear();  // the scenario's run folder is a run's, not this search's
  const fs::path dir = runFolder(named, ro);
  if (fs::exists(dir) && !fs::is_empty(dir)) {
    throw InputError("--out " + dir.string() + ": the folder exists and is not empty");
  }
  // The planned paths in the die frame: the search places them itself.
  const LayoutResult r = planLayout(job.robot, s, job.die, job.paths_D, jobHome(job), o);

  // Everything is written once the search is done: the pictures first (a machine that cannot
  // render says so, and the rest is still written).
  fs::create_directories(dir);
  LayoutFolder folder{dir};
  const std::string render_note = writePictures(folder, r, s, job.die, o.grid_m);
  folder.put("layout.yaml", layoutYaml(args, o.vary, r));

  nlohmann::json j = layoutJson(args, o, r, s);
  if (args.apply) j["applied"] = applyPlacement(folder, args, o.vary, r, s);
  if (!render_note.empty()) j["render_note"] = render_note;
  folder.files.push_back((dir / "layout.json").string());
  j["files"] = folder.files;
  j["dir"] = dir.string();
  writeFileAtomically((dir / "layout.json").string(), j.dump(2) + "\n");

  if (args.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    printLayout(o, r, s, folder.files, render_note);
  }
  if (!r.works) {
    if (!args.json) std::cerr << "props layout: " << r.verdict << "\n";
    throw ExitStatus{3};
  }
}

}  // namespace

void addLayoutCommand(CLI::App& app) {
  auto args = std::make_shared<LayoutArgs>();
  CLI::App* cmd = app.add_subcommand(
      "layout", "Where to put the die (or the robot) so that every face can be polished");
  cmd->add_option("SCENARIO", args->scenario, "The scenario file (.yaml)")->required();
  cmd->add_option("--vary", args->vary, "die (on its table), robot (on the floor) or both")
      ->capture_default_str();
  cmd->add_option("--yaw-step-deg", args->yaw_step_deg, "The grid's step in yaw, degrees")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 360.0));
  cmd->add_option("--grid-mm", args->grid_mm, "The grid's step in position, millimetres")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--threads", args->threads, "Threads for the search (default: one per core)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--coarse-points", args->coarse_points,
                  "Polish points marked per grid placement (an even subsample; 0: all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000000));
  cmd->add_flag("--no-collision", args->no_collision,
                "Reach only: no collision check, even for the final placements");
  cmd->add_option("--out", args->out,
                  "Folder for layout.yaml, layout.json and the pictures (default: "
                  "results/runs/<scenario>-layout-<UTC time>/)");
  cmd->add_flag("--json", args->json, "Print the figures as one JSON object");
  cmd->add_flag("--apply", args->apply,
                "Also write DIR/<scenario name>.yaml: the scenario with the best placement");
  cmd->callback([args] { runLayout(*args); });
}

}  // namespace props
