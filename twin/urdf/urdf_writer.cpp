#include "twin/urdf/urdf_writer.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <tinyxml2.h>

#include "twin/core/error.h"
#include "twin/core/input_file.h"
#include "twin/urdf/package_resolver.h"

namespace props {
namespace {

std::string numbers(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.12g %.12g %.12g", v.x(), v.y(), v.z());
  return buf;
}

std::string canonical(const std::string& path) {
  std::error_code ec;
  const auto c = std::filesystem::weakly_canonical(path, ec);
  return ec ? path : c.string();
}

}  // namespace

UrdfRewrite writeUrdfWithOrigins(const std::string& source, const std::string& out_path,
                                 const std::map<std::string, Iso3>& origins,
                                 const UrdfOptions& options) {
  const std::string text = readInputFile(source, "URDF file");
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw InputError(source + ": not well-formed XML: " + std::string(doc.ErrorStr()));
  }
  tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw InputError(source + ": no <robot> element");
  UrdfRewrite out;
  std::map<std::string, bool> done;
  for (auto* joint = robot->FirstChildElement("joint"); joint;
       joint = joint->NextSiblingElement("joint")) {
    const char* name = joint->Attribute("name");
    if (!name) continue;
    const auto it = origins.find(name);
    if (it == origins.end()) continue;
    tinyxml2::XMLElement* origin = joint->FirstChildElement("origin");
    if (!origin) {
      origin = doc.NewElement("origin");
      joint->InsertFirstChild(origin);
    }
    origin->SetAttribute("xyz", numbers(it->second.translation()).c_str());
    origin->SetAttribute("rpy", numbers(rpyFromRotation(it->second.linear())).c_str());
    done[name] = true;
    ++out.origins;
  }
  for (const auto& [name, X] : origins) {
    if (!done.count(name)) throw InputError(source + ": no joint '" + name + "'");
  }

  // Mesh names: kept where they resolve to the same file from the copy, else made relative.
  const PackageResolver from_source(source, options.package_paths, options.use_ros_package_path);
  const PackageResolver from_copy(out_path, options.package_paths, options.use_ros_package_path);
  const std::filesystem::path copy_dir =
      std::filesystem::absolute(out_path).parent_path().lexically_normal();
  for (auto* link = robot->FirstChildElement("link"); link;
       link = link->NextSiblingElement("link")) {
    for (const char* kind : {"visual", "collision"}) {
      for (auto* e = link->FirstChildElement(kind); e; e = e->NextSiblingElement(kind)) {
        auto* geometry = e->FirstChildElement("geometry");
        auto* mesh = geometry ? geometry->FirstChildElement("mesh") : nullptr;
        const char* file = mesh ? mesh->Attribute("filename") : nullptr;
        if (!file) continue;
        const std::string resolved = from_source.resolve(file);
        if (resolved.empty()) continue;  // the loader reports it; nothing better to write
        if (canonical(from_copy.resolve(file)) == canonical(resolved)) continue;
        const std::string relative =
            std::filesystem::absolute(resolved).lexically_normal().lexically_relative(copy_dir);
        mesh->SetAttribute("filename", relative.c_str());
        ++out.meshes_rewritten;
      }
    }
  }

  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  const std::string tmp = out_path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << printer.CStr();
    if (!f) throw InputError(out_path + ": cannot be written");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, out_path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(out_path + ": cannot be written");
  }
  return out;
}

}  // namespace props
