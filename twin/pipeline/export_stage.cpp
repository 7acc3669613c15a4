// The export stage: the run's program in the scenario's outputs.export languages, when the run
// is validated. It reads what the stages before it committed (the task in the database and
// trajectory.csv), as `props export` does, so both decide by the same gate on the same data
// (program_export.h has the gate, the writing and the proof by reading back).
#include "twin/core/error.h"
#include "twin/pipeline/program_export.h"
#include "twin/pipeline/reports.h"
#include "twin/pipeline/run_context.h"
#include "twin/pipeline/stages.h"

namespace props {

nlohmann::json ExportReport::json() const {
  nlohmann::json langs = nlohmann::json::array();
  for (const ExportedLanguage& e : languages) {
    langs.push_back({{"language", e.language},
                     {"program", e.program},
                     {"dir", e.dir},
                     {"files", e.files},
                     {"points", e.points},
                     {"lines", e.lines},
                     {"parts", e.parts},
                     {"max_pos_err_m", e.max_pos_err_m},
                     {"max_rot_err_rad", e.max_rot_err_rad},
                     {"max_joint_err_rad", e.max_joint_err_rad},
                     {"config_mismatches", e.config_mismatches},
                     {"export_id", e.export_id}});
  }
  return {{"languages", langs}};
}

namespace {

ExportedLanguage exported(const std::string& name, const LanguageExport& e) {
  ExportedLanguage r;
  r.language = name;
  r.program = e.program.program_name;
  r.dir = "export/" + name;
  for (const ExportFile& f : e.program.files) r.files.push_back(r.dir + "/" + f.name);
  r.points = e.check.points;
  r.lines = e.program.lines;
  r.parts = e.program.parts;
  r.config_mismatches = e.check.config_mismatches;
  r.max_pos_err_m = e.check.max_pos_err_m;
  r.max_rot_err_rad = e.check.max_rot_err_rad;
  r.max_joint_err_rad = e.check.max_joint_err_rad;
  r.export_id = e.row.id;
  return r;
}

class ExportStage final : public Stage {
 public:
  const char* name() const override { return "export"; }
  std::vector<Port> needs() const override {
    return {Port::kDevices,    Port::kCell,           Port::kToolPaths,
            Port::kTrajectory, Port::kCollisionCheck, Port::kPhysicsRun};
  }
  bool usesTrajectory() const override { return true; }

  StageResult run(const RunContext& ctx) override {
    const std::vector<std::string>& names = ctx.job.scenario.outputs.export_languages;
    if (names.empty()) return {StageStatus::kSkipped, "outputs.export names no language", false};
    const TrajectoryReport* trajectory = ctx.report<TrajectoryReport>();
    if (!ctx.followable() || !trajectory || !trajectory->written)
      return {StageStatus::kSkipped, "no trajectory: the arm can follow no path"};
    const ExportSource src =
        exportSourceFromTask(*ctx.db, ctx.task, ctx.staging / trajectory->file, {});
    if (!src.program.validated) {
      return {StageStatus::kSkipped, "not exported: the run is not validated (" +
                                         src.program.validation +
                                         "); props export --force "
                                         "writes it marked NOT VALIDATED"};
    }
    auto report = std::make_shared<ExportReport>();
    for (const std::string& n : names) {
      Language lang;
      PROPS_DEMAND(languageFrom(n, lang));  // the scenario loader checked the names
      report->languages.push_back(exported(
          n,
          exportLanguage(*ctx.db, src, lang, ctx.staging / "export", false, ctx.dir / "export")));
    }
    StageResult result;
    result.report = std::move(report);
    return result;
  }
};

}  // namespace

std::unique_ptr<Stage> makeExportStage() {
  return std::make_unique<ExportStage>();
}

}  // namespace props
