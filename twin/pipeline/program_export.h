#pragma once
// Exporting a run's program (props export, and `props run` for the scenario's outputs.export):
// the run's one trajectory (trajectory.csv, by its SHA-256) as a RobotProgram, gated by the
// run's validation, written in each language into OUT/<language>/, read back from the files as
// written and proved against the good path, and recorded as an `export` row.
//
// The gate (twin/core/export_gate.h) decides from what the task's stages stored; anything not
// validated is refused unless forced; a forced export says NOT VALIDATED in every file's header
// and in its row. `props run`'s export stage and `props export` read the same: the task in the
// database and its trajectory.csv.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/core/export_gate.h"
#include "twin/db/database.h"
#include "twin/export/export.h"

namespace props {

struct ExportSource {
  std::int64_t task = 0;
  std::string scenario, robot;
  KinematicChain chain;
  RobotProgram program;  // validated and validation set from the gate
  ExportSettings settings;
  std::string trajectory_sha256;
  // The task's calibration (CalibrationRow::label), "none" when it was planned without one.
  std::string calibration = "none";
};

// From a task in the database and its trajectory file (its SHA-256 checked against the
// task's trajectory.sha256 metric), validated or not by the gate; INFORM's pulses per degree
// those given, else the task's. Throws InputError naming the task or the file.
ExportSource exportSourceFromTask(Database& db, std::int64_t task,
                                  const std::filesystem::path& trajectory_file,
                                  const std::vector<double>& inform_pulses_per_deg);

// The gate's verdict on a task, from what its stages stored (the same evidence the export
// reads): validated, or every reason it is not.
Verdict taskVerdict(Database& db, std::int64_t task);

struct LanguageExport {
  Language language = nullptr;
  ExportedProgram program;
  ExportCheck check;
  std::filesystem::path dir;  // where its files are
  ExportRow row;
};

// Writes `language` into out_dir/<language>/ (a new folder, filled beside its name and renamed
// when complete), reads the files back from disk, verifies them and stores the export row (in
// its own transaction). Throws InputError when the folder exists and is not empty, or when the
// program read back misses the good path (a bug: nothing is recorded then).
// `recorded_dir`: where the row says the files are (a run's staging folder is renamed later);
// empty: out_dir.
LanguageExport exportLanguage(Database& db, const ExportSource& source, Language language,
                              const std::filesystem::path& out_dir, bool forced,
                              const std::filesystem::path& recorded_dir = {});

// {files, points, lines, parts, max_pos_err_m, max_rot_err_rad, max_joint_err_rad,
//  config_mismatches, validated} and the rest of what a person wants to know.
nlohmann::json exportJson(const LanguageExport& e);

}  // namespace props
