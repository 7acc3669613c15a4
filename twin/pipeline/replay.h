#pragma once
// What a run is replayed from (props replay): the scenario file as it was, the program's
// version and every input file's sha256, kept in the run folder (scenario.yaml, inputs.json)
// and in the database (task.scenario_text, task_input). One schema, written and read here:
//   inputs.json: {"props_version": V, "scenario_file": PATH,
//                 "files": [{"role": "scenario"|"urdf"|"mesh"|"die", "file": PATH,
//                            "sha256": HEX}, ...]}

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/db/database.h"
#include "twin/pipeline/run_context.h"

namespace props {

// The job's input files, absolute paths, each once: the scenario, the URDF, the mesh files its
// links' collision geometry came from, the die's CAD file (those that are files: a job made in
// code may name none).
std::vector<InputFileRow> jobInputs(const RunJob& job);

nlohmann::json inputsJson(const std::string& scenario_file, const std::vector<InputFileRow>& files);

struct RecordedInputs {
  std::string props_version;
  std::string scenario_file;
  std::vector<InputFileRow> files;
};

// Reads a run folder's inputs.json; throws InputError naming the file and the entry.
RecordedInputs readInputsFile(const std::string& path);

// The recorded files that are not as they were, one line each ("FILE (role): changed, sha256
// was X, is Y" or ": missing").
std::vector<std::string> changedInputs(const std::vector<InputFileRow>& recorded);

}  // namespace props
