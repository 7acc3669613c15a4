#include "twin/core/mesh.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>
#include <unordered_map>

#include "twin/core/error.h"
#include "twin/core/input_file.h"

namespace props {
namespace {

// Binary STL: 80-byte header, uint32 count, then 50 bytes a triangle. Its size must match.
bool looksBinary(const std::string& data) {
  if (data.size() < 84) return false;
  std::uint32_t count = 0;
  std::memcpy(&count, data.data() + 80, 4);
  return data.size() == 84 + 50ull * count;
}

TriangleMesh parseBinary(const std::string& data) {
  std::uint32_t count = 0;
  std::memcpy(&count, data.data() + 80, 4);
  TriangleMesh mesh;
  mesh.vertices.reserve(3ull * count);
  mesh.triangles.reserve(count);
  const char* p = data.data() + 84;
  for (std::uint32_t t = 0; t < count; ++t, p += 50) {
    float f[12];
    std::memcpy(f, p, sizeof f);
    const int base = static_cast<int>(mesh.vertices.size());
    for (int k = 0; k < 3; ++k)
      mesh.vertices.emplace_back(f[3 + 3 * k], f[4 + 3 * k], f[5 + 3 * k]);
    mesh.triangles.emplace_back(base, base + 1, base + 2);
  }
  return mesh;
}

TriangleMesh parseAscii(const std::string& path, const std::string& data) {
  std::istringstream in(data);
  std::string line;
  int line_no = 0;
  TriangleMesh mesh;
  int in_loop = 0;
  bool started = false;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word)) continue;
    if (!started) {
      if (word != "solid") {
        throw InputError(placeIn(path, line_no) +
                         ": not an STL file: expected 'solid' (ASCII) or a binary STL whose size "
                         "matches its triangle count");
      }
      started = true;
      continue;
    }
    if (word == "vertex") {
      Vec3 v;
      if (!(ls >> v.x() >> v.y() >> v.z()) || !v.allFinite()) {
        throw InputError(placeIn(path, line_no) + ": expected 'vertex x y z' with three numbers");
      }
      mesh.vertices.push_back(v);
      ++in_loop;
    } else if (word == "endloop") {
      if (in_loop != 3) {
        throw InputError(placeIn(path, line_no) + ": expected 3 vertices in a facet, got " +
                         std::to_string(in_loop));
      }
      const int base = static_cast<int>(mesh.vertices.size()) - 3;
      mesh.triangles.emplace_back(base, base + 1, base + 2);
      in_loop = 0;
    } else if (word == "outer") {
      in_loop = 0;
    } else if (word != "facet" && word != "endfacet" && word != "endsolid" && word != "solid") {
      throw InputError(placeIn(path, line_no) + ": unexpected '" + word + "' in ASCII STL");
    }
  }
  if (!started) throw InputError(path + ": empty STL file");
  return mesh;
}

}  // namespace

TriangleMesh readStl(const std::string& path) {
  const std::string data = readInputFile(path, "mesh file");
  TriangleMesh mesh = looksBinary(data) ? parseBinary(data) : parseAscii(path, data);
  if (mesh.triangles.empty()) throw InputError(path + ": the STL file has no triangles");
  for (const Vec3& v : mesh.vertices) {
    if (!v.allFinite()) throw InputError(path + ": the STL file has a non-finite vertex");
  }
  return mesh;
}

void TriangleMesh::weld(double tolerance) {
  if (vertices.empty()) return;
  if (tolerance < 0.0) {
    Eigen::AlignedBox3d box;
    for (const Vec3& v : vertices) box.extend(v);
    tolerance = -tolerance * std::max(box.diagonal().norm(), 1e-12);
  }
  // Snap to a grid of the tolerance; coincident vertices land in the same cell.
  std::map<std::tuple<long long, long long, long long>, int> cells;
  std::vector<Vec3> kept;
  std::vector<int> remap(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Vec3 c = vertices[i] / tolerance;
    const auto key = std::make_tuple(std::llround(c.x()), std::llround(c.y()), std::llround(c.z()));
    auto [it, inserted] = cells.emplace(key, static_cast<int>(kept.size()));
    if (inserted) kept.push_back(vertices[i]);
    remap[i] = it->second;
  }
  std::vector<Eigen::Vector3i> tris;
  tris.reserve(triangles.size());
  for (const auto& t : triangles) {
    const Eigen::Vector3i r(remap[t[0]], remap[t[1]], remap[t[2]]);
    if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) tris.push_back(r);
  }
  vertices = std::move(kept);
  triangles = std::move(tris);
}

bool TriangleMesh::closed() const {
  std::unordered_map<long long, int> edges;
  const long long n = static_cast<long long>(vertices.size());
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      long long a = t[k], b = t[(k + 1) % 3];
      if (a > b) std::swap(a, b);
      ++edges[a * n + b];
    }
  }
  for (const auto& [edge, count] : edges) {
    if (count != 2) return false;
  }
  return !edges.empty();
}

double TriangleMesh::volume() const {
  double v6 = 0.0;
  for (const auto& t : triangles) {
    v6 += vertices[t[0]].dot(vertices[t[1]].cross(vertices[t[2]]));
  }
  return v6 / 6.0;
}

}  // namespace props

namespace props {

TriangleMesh transformedMesh(const TriangleMesh& mesh, const Iso3& X) {
  TriangleMesh out = mesh;
  for (Vec3& v : out.vertices) v = X * v;
  return out;
}

}  // namespace props
