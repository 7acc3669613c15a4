// props import FILE [--mesh-tol M] [--angle-tol-deg A] [--unit U] [--json]: what a die's CAD
// file holds, as OpenCASCADE reads and meshes it.

#include <iomanip>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "twin/app/commands.h"
#include "twin/cad/die_model.h"
#include "twin/core/error.h"

namespace props {
namespace {

struct ImportArgs {
  std::string file;
  double mesh_tol_m = 1e-4;
  double angle_tol_deg = 11.5;
  std::string unit;
  bool json = false;
  bool faces = false;
  bool lenient = false;
  double scale = 1.0;
  double time_limit_s = CadImportOptions{}.time_limit_s;
  double memory_limit_mib = CadImportOptions{}.memory_limit_mib;
};

LengthUnit parseUnit(const std::string& name) {
  LengthUnit unit;
  if (!lengthUnitFrom(name, unit)) {
    throw InputError("--unit: expected m, mm or in, got '" + name + "'");
  }
  return unit;
}

void runImport(const ImportArgs& args) {
  CadImportOptions options;
  options.chordal_tol_m = args.mesh_tol_m;
  options.angular_tol_rad = args.angle_tol_deg * M_PI / 180.0;
  if (!args.unit.empty()) options.unit_if_unstated = options.unit_override = parseUnit(args.unit);
  options.scale = args.scale;
  options.lenient = args.lenient;
  options.time_limit_s = args.time_limit_s;
  options.memory_limit_mib = args.memory_limit_mib;
  const DieModel die = importDie(args.file, options);
  for (const std::string& w : die.import_warnings) {
    std::cerr << "props: warning: " << die.file << ": " << w << "\n";
  }

  int bspline = 0, trimmed = 0;
  for (const DieFace& f : die.faces) {
    if (f.surface_type == "bspline") ++bspline;
    if (f.trimmed) ++trimmed;
  }
  if (args.json) {
    nlohmann::json j;
    j["file"] = die.file;
    j["format"] = die.format;
    j["file_unit"] = die.file_unit;
    j["unit"] = die.unit;
    j["scale"] = die.scale;
    j["faces"] = die.faces.size();
    j["bspline_faces"] = bspline;
    j["trimmed_faces"] = trimmed;
    j["area_m2"] = die.area_m2;
    j["bbox_m"] = {die.bounds.min().x(), die.bounds.min().y(), die.bounds.min().z(),
                   die.bounds.max().x(), die.bounds.max().y(), die.bounds.max().z()};
    j["triangles"] = die.mesh.triangles.size();
    j["mesh_max_dev_m"] = die.mesh_max_dev_m;
    j["mesh_chordal_tol_m"] = die.chordal_tol_m;
    j["mesh_angular_tol_rad"] = die.angular_tol_rad;
    j["warnings"] = die.import_warnings;
    if (args.faces) {
      nlohmann::json faces = nlohmann::json::array();
      for (const DieFace& f : die.faces) {
        faces.push_back({{"index", f.index},
                         {"surface_type", f.surface_type},
                         {"u_degree", f.u_degree},
                         {"v_degree", f.v_degree},
                         {"trimmed", f.trimmed},
                         {"area_m2", f.area_m2},
                         {"triangles", f.triangle_count},
                         {"mesh_max_dev_m", f.mesh_max_dev_m},
                         {"mesh_refinements", f.mesh_refinements}});
      }
      j["face_list"] = faces;
    }
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::cout << die.file << " (" << die.format << ", unit " << die.file_unit << ")\n"
            << die.faces.size() << " faces: " << bspline << " B-spline, " << trimmed
            << " trimmed; area " << die.area_m2 << " m^2\n"
            << "bbox [" << die.bounds.min().transpose() << "] .. [" << die.bounds.max().transpose()
            << "] m\n"
            << die.mesh.triangles.size() << " triangles, largest deviation " << die.mesh_max_dev_m
            << " m (chordal tolerance " << die.chordal_tol_m << " m)\n";
  if (args.faces) {
    for (const DieFace& f : die.faces) {
      std::cout << "  face " << std::setw(3) << f.index << "  " << std::setw(10) << f.surface_type
                << (f.trimmed ? "  trimmed  " : "           ") << "area " << f.area_m2 << " m^2, "
                << f.triangle_count << " triangles, dev " << f.mesh_max_dev_m << " m\n";
    }
  }
}

}  // namespace

void addImportCommand(CLI::App& app) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "import", "Read a die's CAD file (IGES, STEP, STL): faces, area, bounds, mesh");
  cmd->add_option("FILE", args->file, "The CAD file (.iges/.igs, .step/.stp, .stl)")->required();
  cmd->add_option("--mesh-tol", args->mesh_tol_m, "Chordal tolerance of the mesh, metres")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--angle-tol-deg", args->angle_tol_deg, "Angular tolerance of the mesh, degrees")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--unit", args->unit,
                  "Unit the coordinates are in (m, mm, in): an STL file's (default mm), or over "
                  "an IGES/STEP file's own, with a warning");
  cmd->add_option("--scale", args->scale, "Make the part this many times larger")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--faces", args->faces, "List every face");
  cmd->add_flag("--lenient", args->lenient,
                "Accept a STEP/IGES file whose entities do not all come through, listing what "
                "was lost");
  cmd->add_option("--time-limit-s", args->time_limit_s,
                  "Time limit of reading, healing and meshing (a child process), seconds")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--memory-limit-mib", args->memory_limit_mib,
                  "Memory limit of reading, healing and meshing, MiB")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "Print JSON");
  cmd->callback([args] { runImport(*args); });
}

}  // namespace props
