#pragma once
// The subcommands of `props`. Each adds itself to the app; its callback throws InputError for bad
// input, which main() reports with a non-zero exit.

#include <CLI/CLI.hpp>

namespace props {

void addInfoCommand(CLI::App& app);
void addFkCommand(CLI::App& app);
void addRunCommand(CLI::App& app);
void addIkCommand(CLI::App& app);
void addIkBenchCommand(CLI::App& app);
void addIkConvergenceCommand(CLI::App& app);
void addDbCommand(CLI::App& app);
void addSimulateCommand(CLI::App& app);

// Thrown by a subcommand that finished but must exit with `code` (e.g. 3: a run that fails
// validation); its report is already printed.
struct ExitStatus {
  int code = 0;
};
void addImportCommand(CLI::App& app);
void addToolpathCommand(CLI::App& app);
void addCollideCommand(CLI::App& app);
void addCollideBenchCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addVideoCommand(CLI::App& app);
void addPlanCommand(CLI::App& app);
void addCheckCommand(CLI::App& app);
void addReplayCommand(CLI::App& app);
void addPlotCommand(CLI::App& app);
void addExportCommand(CLI::App& app);
void addLayoutCommand(CLI::App& app);
void addCalibrateCommand(CLI::App& app);

// Builds the whole `props` program: its flags and every subcommand.
void buildApp(CLI::App& app);

// Runs `props` on argv and returns the exit status: 0 done, 1 bad input, 2 bad usage.
int runMain(int argc, char** argv);

}  // namespace props
