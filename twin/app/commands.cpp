#include "twin/app/commands.h"

#include <iostream>

#include "twin/core/error.h"

namespace props {

void buildApp(CLI::App& app) {
  app.description(
      "PROPS twin: off-line programming of die-polishing robots, a physics-backed digital twin.");
  app.set_version_flag("--version", std::string("props ") + PROPS_VERSION);
  app.require_subcommand(1);
  addInfoCommand(app);
  addFkCommand(app);
  addRunCommand(app);
  addIkCommand(app);
  addIkBenchCommand(app);
  addIkConvergenceCommand(app);
  addDbCommand(app);
  addImportCommand(app);
  addSimulateCommand(app);
  addToolpathCommand(app);
  addCollideCommand(app);
  addCollideBenchCommand(app);
  addRenderCommand(app);
  addVideoCommand(app);
  addPlanCommand(app);
  addCheckCommand(app);
  addReplayCommand(app);
  addPlotCommand(app);
  addExportCommand(app);
  addLayoutCommand(app);
  addCalibrateCommand(app);
}

int runMain(int argc, char** argv) {
  CLI::App app{"props"};
  buildApp(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const ExitStatus& e) {
    return e.code;
  } catch (const InputError& e) {
    std::cerr << "props: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    // Not the input's fault: a bug or a broken machine (5; 3 is "not validated").
    std::cerr << "props: internal error: " << e.what() << "\n";
    return 5;
  }
  return 0;
}

}  // namespace props
