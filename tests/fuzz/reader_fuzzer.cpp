// libFuzzer harnesses for the readers of input files, one binary a reader (PROPS_FUZZ_READER:
// 1 scenario, 2 URDF, 3 STL, 4 CSV, 5 the collide pair file, 6 the six robot-program readers,
// strict and lenient). Each input is written to a file in
// the harness's own temporary folder and read as `props` reads it. An InputError is the reader's
// right answer to bad input; anything else (a crash, another exception, a sanitizer report, a
// hang, runaway memory) is a finding. Built by scripts/fuzz.sh (clang, -DPROPS_FUZZERS=ON).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "twin/app/pair_file.h"
#include "twin/core/error.h"
#include "twin/core/mesh.h"
#if PROPS_FUZZ_READER == 6
#include "twin/export/export.h"
#endif
#include "twin/files/csv.h"
#include "twin/scenario/scenario_loader.h"
#include "twin/urdf/urdf_loader.h"

namespace {

namespace fs = std::filesystem;
const std::string kSource = PROPS_SOURCE_DIR;

// The harness's folder: scenarios/ beside a link to the repository's models/, so that a
// scenario's "../models/..." and a URDF's package:// URIs find what they find in the repository.
const fs::path& scratch() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("props_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d / "scenarios");
    std::error_code ec;
    fs::create_directory_symlink(kSource + "/models", d / "models", ec);
    return d;
  }();
  return dir;
}

void read(const fs::path& file) {
#if PROPS_FUZZ_READER == 1
  (void)props::loadScenario(file.string());
#elif PROPS_FUZZ_READER == 2
  props::UrdfOptions options;
  options.package_paths = {kSource + "/models/robots"};
  options.use_ros_package_path = false;
  (void)props::loadUrdfRobot(file.string(), options);
#elif PROPS_FUZZ_READER == 3
  (void)props::readStl(file.string());
#elif PROPS_FUZZ_READER == 4
  (void)props::readNumericCsv(file.string(), props::jointHeader(6));
#elif PROPS_FUZZ_READER == 5
  (void)props::readPairFile(file.string());
#elif PROPS_FUZZ_READER == 6
  std::ifstream in(file, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (props::Language lang : props::allLanguages()) {
    (void)props::readProgram(lang, {{"fuzz.txt", text}}, true);
    try {
      (void)props::readProgram(lang, {{"fuzz.txt", text}}, false);
    } catch (const props::InputError&) {
    }
  }
#else
#error "PROPS_FUZZ_READER must be 1 to 6"
#endif
}

const char* fileName() {
  switch (PROPS_FUZZ_READER) {
    case 1:
      return "scenarios/fuzz.yaml";
    case 2:
      return "fuzz.urdf";
    case 3:
      return "fuzz.stl";
    case 4:
      return "fuzz.csv";
    case 6:
      return "fuzz.txt";
    default:
      return "fuzz.json";
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path file = scratch() / fileName();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    read(file);
  } catch (const props::InputError&) {
  }
  return 0;
}
