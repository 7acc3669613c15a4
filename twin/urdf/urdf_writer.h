#pragma once
// Writes a copy of a URDF file with some joints' <origin> replaced: calibration's true and
// calibrated robots. Everything else (links, names, limits, meshes, comments, other elements)
// is kept; a mesh file name that would no longer resolve from the copy's folder is rewritten as
// a path relative to it.

#include <map>
#include <string>

#include "twin/core/geometry.h"
#include "twin/urdf/urdf_loader.h"

namespace props {

struct UrdfRewrite {
  int origins = 0;           // joint origins replaced
  int meshes_rewritten = 0;  // mesh file names rewritten relative to the copy
};

// Reads `source` (resolving its meshes with `options`' package paths), replaces the origin of
// each joint named in `origins` (parent link to joint frame) and writes `out_path` through a
// temporary file. Throws InputError naming the file for an unreadable source or a joint it does
// not have.
UrdfRewrite writeUrdfWithOrigins(const std::string& source, const std::string& out_path,
                                 const std::map<std::string, Iso3>& origins,
                                 const UrdfOptions& options);

}  // namespace props
