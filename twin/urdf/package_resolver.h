#pragma once
// Resolves the file names in a URDF: package://PKG/path against search folders (the ROS
// convention: a folder holds packages, a package is a folder named PKG or whose package.xml
// names PKG), file:// URIs, and paths relative to the URDF file.

#include <map>
#include <string>
#include <vector>

namespace props {

class PackageResolver {
 public:
  // Search order: `search_paths`, then ROS_PACKAGE_PATH when `use_ros_package_path`, then the
  // folders above the URDF file (so a URDF inside its own package tree resolves unaided).
  PackageResolver(const std::string& urdf_file, std::vector<std::string> search_paths,
                  bool use_ros_package_path = true);

  // The file's path, or an empty string when it cannot be found.
  std::string resolve(const std::string& uri) const;

  // The folders searched, for error messages.
  std::string describeSearch() const;

 private:
  std::string findPackage(const std::string& package) const;

  std::string urdf_dir_;
  std::vector<std::string> roots_;      // crawled
  std::vector<std::string> ancestors_;  // folders above the URDF, looked at directly
  mutable std::map<std::string, std::string> found_;
};

}  // namespace props
