#include "twin/urdf/package_resolver.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace props {
namespace fs = std::filesystem;
namespace {

// The <name> in a package.xml, or empty.
std::string packageXmlName(const fs::path& dir) {
  std::ifstream in(dir / "package.xml");
  if (!in) return {};
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string xml = ss.str();
  const auto open = xml.find("<name>");
  const auto close = xml.find("</name>", open);
  if (open == std::string::npos || close == std::string::npos) return {};
  std::string name = xml.substr(open + 6, close - open - 6);
  const auto first = name.find_first_not_of(" \t\r\n");
  const auto last = name.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? std::string() : name.substr(first, last - first + 1);
}

bool isPackage(const fs::path& dir, const std::string& package) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  const std::string declared = packageXmlName(dir);
  return declared.empty() ? dir.filename() == package : declared == package;
}

// Depth-limited crawl of a search folder, as rospack does (without following loops).
std::string crawl(const fs::path& root, const std::string& package, int depth) {
  if (isPackage(root, package)) return root.string();
  if (depth == 0) return {};
  std::error_code ec;
  if (fs::exists(root / "package.xml", ec)) return {};  // packages do not nest
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_directory(ec) || it->is_symlink(ec)) continue;
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::string hit = crawl(it->path(), package, depth - 1);
    if (!hit.empty()) return hit;
  }
  return {};
}

}  // namespace

PackageResolver::PackageResolver(const std::string& urdf_file,
                                 std::vector<std::string> search_paths, bool use_ros_package_path)
    : roots_(std::move(search_paths)) {
  const fs::path urdf = fs::absolute(fs::path(urdf_file)).lexically_normal();
  urdf_dir_ = urdf.parent_path().string();
  if (use_ros_package_path) {
    if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
      std::stringstream ss(env);
      std::string entry;
      while (std::getline(ss, entry, ':')) {
        if (!entry.empty()) roots_.push_back(entry);
      }
    }
  }
  fs::path dir = urdf.parent_path();
  for (int up = 0; up < 6 && !dir.empty() && dir != dir.root_path(); ++up) {
    ancestors_.push_back(dir.string());
    dir = dir.parent_path();
  }
}

std::string PackageResolver::findPackage(const std::string& package) const {
  if (auto it = found_.find(package); it != found_.end()) return it->second;
  std::string hit;
  for (const std::string& root : roots_) {
    hit = crawl(root, package, 3);
    if (!hit.empty()) break;
  }
  // Above the URDF only the folder itself and its children are looked at, not crawled.
  for (std::size_t i = 0; hit.empty() && i < ancestors_.size(); ++i) {
    const fs::path dir(ancestors_[i]);
    if (isPackage(dir, package))
      hit = dir.string();
    else if (isPackage(dir / package, package))
      hit = (dir / package).string();
  }
  found_[package] = hit;
  return hit;
}

std::string PackageResolver::resolve(const std::string& uri) const {
  std::error_code ec;
  fs::path path;
  const std::string kPackage = "package://";
  const std::string kFile = "file://";
  if (uri.rfind(kPackage, 0) == 0) {
    const std::string rest = uri.substr(kPackage.size());
    const auto slash = rest.find('/');
    if (slash == std::string::npos) return {};
    const std::string dir = findPackage(rest.substr(0, slash));
    if (dir.empty()) return {};
    path = fs::path(dir) / rest.substr(slash + 1);
  } else if (uri.rfind(kFile, 0) == 0) {
    path = uri.substr(kFile.size());
  } else {
    path = fs::path(uri).is_absolute() ? fs::path(uri) : fs::path(urdf_dir_) / uri;
  }
  return fs::is_regular_file(path, ec) ? path.lexically_normal().string() : std::string();
}

std::string PackageResolver::describeSearch() const {
  std::string s;
  for (const std::string& root : roots_) s += (s.empty() ? "" : ", ") + root;
  for (const std::string& dir : ancestors_) s += (s.empty() ? "" : ", ") + dir;
  return s.empty() ? "no search folders" : s;
}

}  // namespace props
