// The stages that show the run: the scenario's views at home and at moments of the trajectory
// (images), and the trajectory as a video. Both draw the run's one trajectory, never a motion of
// their own.

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "twin/pipeline/render_support.h"
#include "twin/pipeline/reports.h"
#include "twin/pipeline/run_context.h"
#include "twin/pipeline/run_report.h"
#include "twin/pipeline/stages.h"
#include "twin/png/bitmap_font.h"

namespace props {
namespace fs = std::filesystem;

nlohmann::json ImagesReport::json() const {
  nlohmann::json views = nlohmann::json::array(), images = nlohmann::json::array();
  for (const ImageShot& s : shots) {
    if (s.home) views.push_back(s.view);
    nlohmann::json shot = {{"view", s.view}, {"file", s.file}, {"at", s.home ? "home" : "t"}};
    if (!s.home) {
      shot.update({{"t_s", s.t_s}, {"path", s.path}, {"pass", s.pass}, {"moment", s.note}});
    }
    images.push_back(shot);
  }
  return {{"views", views}, {"images", images}, {"ms_per_frame", ms_per_frame}};
}

// The cell's images with their captions.
void ImagesReport::addToPage(ReportPage& page) const {
  if (shots.empty()) return;
  page.body << "<h2>The cell</h2>\n<div class=\"images\">\n";
  for (const ImageShot& s : shots) {
    const std::string caption = s.home ? s.view + " at home" : s.view + ", " + s.note;
    page.body << "<figure><img src=\"" << html(s.file) << "\" alt=\"" << html(caption)
              << "\"><figcaption>" << html(caption) << "</figcaption></figure>\n";
  }
  page.body << "</div>\n";
}

nlohmann::json VideoReport::json() const {
  return {{"file", file},     {"frames", frames}, {"duration_s", duration_s},
          {"wall_s", wall_s}, {"ik_failures", 0}, {"branch_changes", 0}};
}

namespace {

// The moments the images show: the start of each path's first polish pass (the first polish knot
// of each path, in the order the paths are run).
std::vector<ImageShot> momentsOf(const Trajectory& t, const RunJob& job) {
  std::vector<ImageShot> out;
  int last_path = -1;
  for (const TrajectoryKnot& k : t.knots) {
    if (k.kind != MoveKind::kPolish || k.path == last_path) continue;
    last_path = k.path;
    ImageShot s;
    s.home = false;
    s.t_s = k.t_s;
    s.path = k.path;
    s.pass = k.pass;
    const int face = k.path >= 0 && k.path < static_cast<int>(job.paths_W.size())
                         ? job.paths_W[k.path].face_index
                         : -1;
    s.note = "start of face " + std::to_string(face) + ", pass " + std::to_string(k.pass);
    out.push_back(s);
  }
  return out;
}

// The knot the moment is at: the joints the arm has there.
Eigen::VectorXd jointsAt(const Trajectory& t, double t_s) {
  Eigen::VectorXd q, qd;
  sampleTrajectory(t, t_s, 1, q, qd);
  return q;
}

// The moment written on its image, bottom left: "t 56.918 s: start of face 18, pass 1".
void labelMoment(RgbImage& img, const ImageShot& s) {
  char text[128];
  std::snprintf(text, sizeof(text), "t %.3f s: %s", s.t_s, s.note.c_str());
  const int scale = std::max(1, img.height / 480);
  drawText(img, 6 * scale, img.height - 14 * scale, text, scale, Rgb8{60, 60, 60});
}

std::string momentFile(const ImageShot& s, const std::string& view) {
  char name[64];
  std::snprintf(name, sizeof(name), "t%09.3fs_%s.png", s.t_s, view.c_str());
  return (fs::path("moments") / name).string();
}

class ImagesStage final : public Stage {
 public:
  const char* name() const override { return "images"; }
  std::vector<Port> needs() const override { return {Port::kTrajectory}; }
  bool usesTrajectory() const override { return true; }

  StageResult run(const RunContext& ctx) override {
    const Scenario& s = ctx.job.scenario;
    if (!s.outputs.images) return {StageStatus::kSkipped, "outputs.images is false", false};
    const CellForRender drawn =
        prepareCellForRender(s, ctx.job.robot, ctx.job.die.mesh, ctx.job.paths_W);
    auto renderer = makeRenderer(1280, 720);
    CellScene cell = makeCellScene(drawn, ColorBy::kKind);
    const PathColoring coloring = pathColoring(s, ColorBy::kKind);
    std::vector<std::string> names = presetViews();
    for (const CameraEntry& c : s.outputs.cameras) names.push_back(c.name);

    auto report = std::make_shared<ImagesReport>();
    ImagesReport& r = *report;
    r.note = drawn.die_note;
    const RenderedViews home = renderViews(*renderer, cell, names, coloring, s.outputs.cameras);
    r.ms_per_frame = home.ms_per_frame;
    writeViews(home, ctx.staging);
    for (const std::string& v : home.views) {
      ImageShot shot;
      shot.view = v;
      shot.file = v + ".png";
      r.shots.push_back(shot);
    }
    if (const Trajectory* t = ctx.followable()) {
      fs::create_directories(ctx.staging / "moments");
      const std::vector<ImageShot> moments = momentsOf(*t, ctx.job);
      for (std::size_t m = 0; m < moments.size(); ++m) {
        if (ctx.progress) ctx.progress->update("images", double(m) / double(moments.size()));
        cell.setJoints(jointsAt(*t, moments[m].t_s));
        const RenderedViews at =
            renderViews(*renderer, cell, names, coloring, s.outputs.cameras, 1);
        for (std::size_t i = 0; i < at.views.size(); ++i) {
          ImageShot shot = moments[m];
          shot.view = at.views[i];
          shot.file = momentFile(shot, shot.view);
          RgbImage image = at.images[i];
          labelMoment(image, shot);
          writePng((ctx.staging / shot.file).string(), image);
          r.shots.push_back(shot);
        }
      }
    }
    StageResult result;
    result.report = std::move(report);
    return result;
  }
};

class VideoStage final : public Stage {
 public:
  const char* name() const override { return "video"; }
  std::vector<Port> needs() const override { return {Port::kTrajectory}; }
  bool usesTrajectory() const override { return true; }

  StageResult run(const RunContext& ctx) override {
    const Scenario& s = ctx.job.scenario;
    if (!s.outputs.video) return {StageStatus::kSkipped, "outputs.video is false", false};
    const Trajectory* t = ctx.followable();
    if (!t) return {StageStatus::kSkipped, "no trajectory: the arm can follow no path"};
    constexpr double kFps = 30.0;
    const CellForRender drawn =
        prepareCellForRender(s, ctx.job.robot, ctx.job.die.mesh, ctx.job.paths_W);
    auto renderer = makeRenderer(1280, 720);
    CellScene cell = makeCellScene(drawn, ColorBy::kKind);
    // Coloured by the recorded force where the physics stage ran before.
    const PhysicsReport* physics = ctx.report<PhysicsReport>();
    const Motion motion =
        trajectoryMotion(*t, static_cast<int>(ctx.job.path_stats.points), kFps,
                         physics ? physics->record.samples : std::vector<RunSample>{});
    auto report = std::make_shared<VideoReport>();
    VideoReport& r = *report;
    const VideoStats v = writeVideo(*renderer, cell, motion, "iso", pathColoring(s, ColorBy::kKind),
                                    kFps, (ctx.staging / r.file).string());
    r.frames = v.frames;
    r.duration_s = v.duration_s;
    r.wall_s = v.wall_s;
    StageResult result;
    result.report = std::move(report);
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> makeImagesStage() {
  return std::make_unique<ImagesStage>();
}
std::unique_ptr<Stage> makeVideoStage() {
  return std::make_unique<VideoStage>();
}

}  // namespace props
