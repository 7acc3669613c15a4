// Stores 1,000,000 tool-path points in one task (one stage, one transaction) and loads them back,
// printing the seconds of each. Usage: props_db_bench [FILE] (default: a temporary file).

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>

#include "twin/db/database.h"

int main(int argc, char** argv) {
  using namespace props;
  namespace fs = std::filesystem;
  const std::string path =
      argc > 1 ? argv[1] : (fs::temp_directory_path() / "props_db_bench.db").string();
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix);
  constexpr int kPaths = 100, kPoints = 10000;  // 1,000,000 points
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<ToolPath> paths(kPaths);
  for (int k = 0; k < kPaths; ++k) {
    paths[k].face_index = k;
    paths[k].pattern = "zigzag";
    paths[k].points.resize(kPoints);
    for (auto& p : paths[k].points) {
      p.p_P = Vec3(u(rng), u(rng), u(rng));
      p.axis_P = Vec3(u(rng), u(rng), u(rng)).normalized();
      p.feed_m_per_s = 0.03;
    }
  }
  Database db(path);
  Scenario s;
  s.name = "bench";
  s.file = "bench.yaml";
  auto t0 = std::chrono::steady_clock::now();
  std::int64_t task = 0;
  {
    Database::Transaction t(db);
    task = db.createTask(s, "bench");
    db.storeToolPaths(task, paths);
    t.commit();
  }
  auto t1 = std::chrono::steady_clock::now();
  const auto loaded = db.loadToolPaths(task);
  auto t2 = std::chrono::steady_clock::now();
  std::size_t n = 0;
  for (const auto& p : loaded) n += p.points.size();
  std::printf("stored %d points in %.3f s, loaded %zu points in %.3f s (%s)\n", kPaths * kPoints,
              std::chrono::duration<double>(t1 - t0).count(), n,
              std::chrono::duration<double>(t2 - t1).count(), path.c_str());
  return n == static_cast<std::size_t>(kPaths * kPoints) ? 0 : 1;
}
