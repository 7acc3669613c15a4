#include "twin/pipeline/replay.h"

#include <filesystem>
#include <set>

#include "twin/core/error.h"
#include "twin/core/input_file.h"
#include "twin/core/sha256.h"

namespace props {
namespace fs = std::filesystem;
namespace {

std::string absolute(const std::string& path) {
  return fs::absolute(path).lexically_normal().string();
}

std::string fileSha256(const std::string& path) {
  return sha256Hex(readInputFile(path, "input file"));
}

}  // namespace

std::vector<InputFileRow> jobInputs(const RunJob& job) {
  std::vector<InputFileRow> rows;
  std::set<std::string> seen;
  auto add = [&](const char* role, const std::string& file) {
    std::error_code ec;
    if (file.empty() || !fs::is_regular_file(file, ec)) return;  // a job made in code
    const std::string abs = absolute(file);
    if (!seen.insert(abs).second) return;
    rows.push_back({role, abs, fileSha256(abs)});
  };
  add("scenario", job.scenario.file);
  add("urdf", job.robot.source_file);
  for (const RobotLink& link : job.robot.links) {
    for (const CollisionSource& s : link.sources) add("mesh", s.file);
  }
  add("die", job.scenario.cell.die.cad_file);
  return rows;
}

nlohmann::json inputsJson(const std::string& scenario_file,
                          const std::vector<InputFileRow>& files) {
  nlohmann::json list = nlohmann::json::array();
  for (const InputFileRow& f : files) {
    list.push_back({{"role", f.role}, {"file", f.file}, {"sha256", f.sha256}});
  }
  return {{"props_version", PROPS_VERSION},
          {"scenario_file", absolute(scenario_file)},
          {"files", list}};
}

RecordedInputs readInputsFile(const std::string& path) {
  const std::string text = readInputFile(path, "inputs file", std::uintmax_t{16} << 20);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  RecordedInputs r;
  try {
    r.props_version = doc.at("props_version").get<std::string>();
    r.scenario_file = doc.at("scenario_file").get<std::string>();
    const nlohmann::json& files = doc.at("files");
    for (std::size_t i = 0; i < files.size(); ++i) {
      const nlohmann::json& f = files.at(i);
      r.files.push_back({f.at("role").get<std::string>(), f.at("file").get<std::string>(),
                         f.at("sha256").get<std::string>()});
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path +
                     ": expected {\"props_version\", \"scenario_file\", \"files\": "
                     "[{\"role\", \"file\", \"sha256\"}, ...]}: " +
                     e.what());
  }
  return r;
}

std::vector<std::string> changedInputs(const std::vector<InputFileRow>& recorded) {
  std::vector<std::string> changed;
  for (const InputFileRow& f : recorded) {
    std::string now;
    try {
      now = fileSha256(f.file);
    } catch (const InputError&) {
      changed.push_back(f.file + " (" + f.role + "): missing or unreadable");
      continue;
    }
    if (now != f.sha256) {
      changed.push_back(f.file + " (" + f.role + "): changed, sha256 was " + f.sha256 + ", is " +
                        now);
    }
  }
  return changed;
}

}  // namespace props
