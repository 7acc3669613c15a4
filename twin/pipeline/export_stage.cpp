// The export stage: the run's program in the scenario's outputs.export languages, when the run
// is validated (program_export.h has the gate, the writing and the proof by reading back).
#include "twin/core/error.h"
#include "twin/pipeline/program_export.h"
#include "twin/pipeline/run_context.h"
#include "twin/pipeline/stages.h"

namespace props {

namespace {

class ExportStage final : public Stage {
 public:
  const char* name() const override { return "export"; }
  bool usesTrajectory() const override { return true; }

  StageOutcome run(RunContext& ctx) override {
    const std::vector<std::string>& names = ctx.job.scenario.outputs.export_languages;
    if (names.empty()) return {StageStatus::kSkipped, "outputs.export names no language"};
    if (!ctx.followable())
      return {StageStatus::kSkipped, "no trajectory: the arm can follow no path"};
    const ExportSource src = exportSourceFromRun(ctx);
    if (!src.program.validated) {
      return {StageStatus::kSkipped, "not exported: the run is not validated (" +
                                         src.program.validation +
                                         "); props export --force "
                                         "writes it marked NOT VALIDATED"};
    }
    ExportReport report;
    for (const std::string& n : names) {
      Language lang;
      PROPS_DEMAND(languageFrom(n, lang));  // the scenario loader checked the names
      const LanguageExport e =
          exportLanguage(*ctx.db, src, lang, ctx.staging / "export", false, ctx.dir / "export");
      ExportedLanguage r;
      r.language = n;
      r.program = e.program.program_name;
      r.dir = "export/" + n;
      for (const ExportFile& f : e.program.files) r.files.push_back(r.dir + "/" + f.name);
      r.points = e.check.points;
      r.lines = e.program.lines;
      r.parts = e.program.parts;
      r.config_mismatches = e.check.config_mismatches;
      r.max_pos_err_m = e.check.max_pos_err_m;
      r.max_rot_err_rad = e.check.max_rot_err_rad;
      r.max_joint_err_rad = e.check.max_joint_err_rad;
      r.export_id = e.row.id;
      report.languages.push_back(std::move(r));
    }
    ctx.exports = std::move(report);
    return {};
  }
};

}  // namespace

std::unique_ptr<Stage> makeExportStage() {
  return std::make_unique<ExportStage>();
}

}  // namespace props
