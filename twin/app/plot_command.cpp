// props plot RUN_DIR --what force|tracking|marks --out FILE.png [--path N]: one plot of a run
// folder, drawn by the same code as its report.html (twin/pipeline/run_report.h).

#include <filesystem>
#include <iostream>
#include <memory>

#include "twin/app/commands.h"
#include "twin/core/error.h"
#include "twin/db/sample_codec.h"
#include "twin/pipeline/run_report.h"
#include "twin/pipeline/summary.h"

namespace props {
namespace {

namespace fs = std::filesystem;

struct PlotArgs {
  std::string run_dir, what, out;
  int path = -1;
};

void runPlot(const PlotArgs& args) {
  const fs::path dir(args.run_dir);
  if (!fs::is_directory(dir)) throw InputError(args.run_dir + ": not a run folder");
  if (fs::path(args.out).extension() != ".png") {
    throw InputError("--out " + args.out + ": expected a .png file (the plots are raster)");
  }
  RgbImage image;
  if (args.what == "marks") {
    image = marksPlot(readMarksCsv((dir / "marks.csv").string()));
  } else if (args.what == "force" || args.what == "tracking") {
    const std::vector<RunSample> samples = readSampleFile((dir / "run.samples").string());
    if (args.what == "tracking") {
      image = trackingPlot(samples);
    } else {
      const RunValidation v = readRunJson((dir / "run.json").string());
      image = forcePlot(samples, v.band, v.failed, args.path);
    }
  } else {
    throw InputError("--what '" + args.what + "': expected force, tracking or marks");
  }
  writePng(args.out, image);
  std::cout << "props plot: wrote " << args.out << " (" << image.width << " x " << image.height
            << ")\n";
}

}  // namespace

void addPlotCommand(CLI::App& app) {
  auto args = std::make_shared<PlotArgs>();
  CLI::App* cmd = app.add_subcommand("plot", "One plot of a run folder: force, tracking or marks");
  cmd->add_option("RUN_DIR", args->run_dir, "The run folder")->required();
  cmd->add_option("--what", args->what, "force, tracking or marks")->required();
  cmd->add_option("--out", args->out, "The PNG file to write")->required();
  cmd->add_option("--path", args->path, "force: only this tool path (default: every path)");
  cmd->callback([args] { runPlot(*args); });
}

}  // namespace props
