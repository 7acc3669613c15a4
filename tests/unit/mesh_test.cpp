// The STL reader (binary and ASCII) and mesh welding (twin/core/mesh.h).

#include "twin/core/mesh.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "twin/core/error.h"

namespace props {
namespace {

namespace fs = std::filesystem;

// The 12 triangles of a unit cube, outward winding.
std::vector<std::array<Vec3, 3>> cubeTriangles() {
  const Vec3 v[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                     {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::vector<std::array<Vec3, 3>> out;
  for (const auto& t : f) out.push_back({v[t[0]], v[t[1]], v[t[2]]});
  return out;
}

fs::path tempFile(const std::string& name) {
  return fs::temp_directory_path() / ("props_mesh_" + name);
}

void writeBinary(const fs::path& path, const std::vector<std::array<Vec3, 3>>& tris) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = "solid but binary";  // a binary STL may start with 'solid' too
  out.write(header, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(tris.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    float f[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) f[3 + 3 * k + c] = static_cast<float>(t[k][c]);
    }
    out.write(reinterpret_cast<const char*>(f), sizeof f);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

void writeAscii(const fs::path& path, const std::vector<std::array<Vec3, 3>>& tris) {
  std::ofstream out(path);
  out << "solid cube\n";
  for (const auto& t : tris) {
    out << "  facet normal 0 0 0\n    outer loop\n";
    for (const Vec3& p : t) out << "      vertex " << p.x() << " " << p.y() << " " << p.z() << "\n";
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid cube\n";
}

TEST(Mesh, BinaryAndAsciiCubesReadAlike) {
  const auto tris = cubeTriangles();
  writeBinary(tempFile("bin.stl"), tris);
  writeAscii(tempFile("ascii.stl"), tris);
  for (const char* name : {"bin.stl", "ascii.stl"}) {
    TriangleMesh m = readStl(tempFile(name).string());
    EXPECT_EQ(m.triangles.size(), 12u) << name;
    EXPECT_EQ(m.vertices.size(), 36u) << name;
    EXPECT_FALSE(m.closed()) << "unwelded soup has no shared edges";
    m.weld();
    EXPECT_EQ(m.vertices.size(), 8u) << name;
    EXPECT_TRUE(m.closed()) << name;
    EXPECT_NEAR(m.volume(), 1.0, 1e-12) << name;
  }
}

TEST(Mesh, OpenMeshIsNotClosed) {
  auto tris = cubeTriangles();
  tris.pop_back();
  writeAscii(tempFile("open.stl"), tris);
  TriangleMesh m = readStl(tempFile("open.stl").string());
  m.weld();
  EXPECT_FALSE(m.closed());
}

TEST(Mesh, BadAsciiNamesFileAndLine) {
  {
    std::ofstream out(tempFile("bad.stl"));
    out << "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 zero\n";
  }
  try {
    readStl(tempFile("bad.stl").string());
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("props_mesh_bad.stl:4: expected 'vertex x y z'"),
              std::string::npos)
        << e.what();
  }
}

TEST(Mesh, NotAnStlAndMissingFile) {
  {
    std::ofstream out(tempFile("text.stl"));
    out << "hello world\n";
  }
  EXPECT_THROW(readStl(tempFile("text.stl").string()), InputError);
  EXPECT_THROW(readStl(tempFile("no_such.stl").string()), InputError);
}

}  // namespace
}  // namespace props

namespace props {
namespace {

// A link to /dev/zero, a FIFO or a folder is refused before a byte is read: /dev/zero would be
// read forever.
TEST(Mesh, OnlyRegularFilesAreRead) {
  const auto link = std::filesystem::temp_directory_path() / "props_zero.stl";
  std::filesystem::remove(link);
  std::filesystem::create_symlink("/dev/zero", link);
  try {
    readStl(link.string());
    ADD_FAILURE() << "read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("props_zero.stl: cannot read the mesh file: it is a "
                                         "character device, not a regular file"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(readStl(std::filesystem::temp_directory_path().string()), InputError);
}

}  // namespace
}  // namespace props
