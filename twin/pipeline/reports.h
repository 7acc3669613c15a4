#pragma once
// The report each stage owns (StageReport): its typed result, which later stages and the
// commands read (RunContext::report<R>()), and its summary.json fields, metrics and section of
// report.html, defined beside the stage that makes it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "planners/good_path.h"
#include "twin/core/tool_path.h"
#include "twin/physics/simulate.h"
#include "twin/pipeline/stage.h"

namespace props {

// The tool paths the job planned (the toolpaths stage): the path metrics.
struct ToolPathsReport final : StageReport {
  ToolPathStats stats;
  double coverage_min_face = 1.0;
  std::vector<Metric> metrics() const override;
};

// The polish points of one face: asked for, and polished by the good path.
struct FacePoints {
  int face = -1;
  long requested = 0, polished = 0;
};

// Points left out for one reason: how many, the mark, one example in full, and the key a user
// can change.
struct LeftOutReason {
  std::string reason;  // the reason's words before its details (the pairs, the distances)
  PointMark mark = PointMark::kColliding;
  long points = 0;
  std::string example;
  std::string advice;
};

struct TrajectoryReport final : StageReport {
  std::string file = "trajectory.csv";
  bool written = false;                // trajectory.csv written (the trajectory can be followed)
  std::string sha256;                  // of trajectory.csv; empty when it was not written
  double largest_path_step_rad = 0.0;  // ik.largest_path_step_rad
  std::size_t knots = 0;
  double duration_s = 0.0;
  double press_depth_m = 0.0;
  std::vector<SkippedPath> skipped;  // paths the arm cannot follow
  std::string failure;               // why no path can be followed (the stage failed)
  // The good path (planning.good_path): its figures, the moves no planner found, marks.csv.
  std::optional<GoodPathStats> plan;
  std::vector<FacePoints> faces;        // with the good path: per polished face, in face order
  std::vector<LeftOutReason> left_out;  // with the good path: the reasons, most points first
  std::vector<std::string> failed_repairs;
  std::string marks_file = "marks.csv";

  nlohmann::json json() const override;
  std::vector<Metric> metrics() const override;
  void addToPage(ReportPage& page) const override;
};

struct CollidingKnot {
  std::size_t knot = 0;
  double t_s = 0.0;
  int path = -1, point = -1;
  MoveKind kind = MoveKind::kLink;
  Eigen::VectorXd q;
  std::vector<std::string> pairs;  // as CellCollision::describe names them
};

struct CollidingMove {
  std::size_t from_knot = 0, to_knot = 0;
  int to_path = -1;
  double first_colliding_fraction = 0.0;
};

struct CollisionReport final : StageReport {
  std::string file = "collisions.json";
  std::string method;
  long configurations = 0, colliding_configurations = 0;
  long moves = 0, colliding_moves = 0;
  std::vector<CollidingKnot> listed;  // the first kListed colliding configurations
  std::vector<std::pair<std::string, long>> pair_counts;
  std::vector<CollidingMove> colliding_move_list;
  std::size_t skipped_paths = 0;
  bool die_solid = false;
  std::vector<std::pair<std::string, double>> self_pairs_always_colliding;  // pair, share
  // The smallest clearance over the trajectory's knots, found to kClearanceResolutionM by exact
  // within-tests: every knot is clear by at least this much, and at `clearance_knot` the pair
  // `clearance_pair` comes nearer than this plus the resolution. 0 when something collides;
  // kClearanceCeilingM (and knot -1) when everything is clear by more.
  double smallest_clearance_m = 0.0;
  long clearance_knot = -1;
  std::string clearance_pair;
  double wall_s = 0.0;

  bool collides() const { return colliding_configurations + colliding_moves > 0; }
  nlohmann::json json() const override;
  std::vector<Metric> metrics() const override;
};

constexpr double kClearanceCeilingM = 0.05, kClearanceResolutionM = 1e-4;

struct PhysicsReport final : StageReport {
  RunRecord record;
  std::int64_t run_id = 0;
  std::string samples_file = "run.samples";
  bool wrote_csv = false;  // run.csv too (--csv)

  // The files it wrote into the run folder.
  std::vector<std::string> files() const;
  nlohmann::json json() const override;
  void addToSummary(nlohmann::json& summary) const override;
  std::vector<Metric> metrics() const override;
  void addToPage(ReportPage& page) const override;
};

// One image of the run: a view at a moment of the trajectory (or at home).
struct ImageShot {
  std::string view, file;
  bool home = true;  // at the arm's home (armHome); else at t_s of the trajectory
  double t_s = 0.0;
  int path = -1, pass = 0;
  std::string note;  // what the moment is ("start of face 22, pass 1")
};

struct ImagesReport final : StageReport {
  std::vector<ImageShot> shots;
  double ms_per_frame = 0.0;
  std::string note;

  nlohmann::json json() const override;
  void addToPage(ReportPage& page) const override;
};

// One language the export stage wrote (outputs.export), as read back.
struct ExportedLanguage {
  std::string language, program, dir;  // dir: relative to the run folder
  std::vector<std::string> files;
  std::size_t points = 0, lines = 0, parts = 0, config_mismatches = 0;
  double max_pos_err_m = 0.0, max_rot_err_rad = 0.0, max_joint_err_rad = 0.0;
  std::int64_t export_id = 0;
};

struct ExportReport final : StageReport {
  std::vector<ExportedLanguage> languages;

  nlohmann::json json() const override;
};

struct VideoReport final : StageReport {
  std::string file = "video.mp4";
  int frames = 0;
  double duration_s = 0.0, wall_s = 0.0;

  nlohmann::json json() const override;
};

}  // namespace props
