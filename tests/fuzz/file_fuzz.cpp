// props_file_fuzz: the readers of `props` against mutated copies of the repository's own input
// files (STEP, IGES, STL, URDF, scenario YAML), each run as a user runs it, under a time and
// memory limit. Seeded: the same seed makes the same files.
//
//   props_file_fuzz --props build/props [--cases 200] [--seed 1] [--time-limit-s 60]
//                   [--keep DIR] [--verbose]
//
// A run passes when no mutated file crashes `props` (a signal), hangs it (the time limit), or
// makes it exit with a status above 5, and when every mutated CAD file it accepts has the faces
// and the area of the original, comes with a warning, or differs from the original only in the
// values of its numbers (a valid file of another part: nothing can tell it from one made so).
// Prints one line a file kind and exits 1 on any failure, naming the files (kept under --keep, else
// in the temporary folder).

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PROPS_ASAN 1
#endif
#endif

namespace {

namespace fs = std::filesystem;
const std::string kSource = PROPS_SOURCE_DIR;

struct Seed {
  std::string kind;      // step, iges, stl, urdf, yaml
  std::string relative;  // from the source root
  int share;             // cases out of every 100
};

// The repository's own inputs. CAD files go through `props import`, robots and scenarios
// through `props info` (which reads the scenario, the URDF and its meshes).
const std::vector<Seed> kSeeds = {
    {"step", "models/dies/phone_cover/phone_cover.step", 20},
    {"iges", "models/dies/phone_cover/phone_cover.iges", 15},
    {"iges", "models/dies/rounded_cube/single_rounded_cube.iges", 10},
    {"iges", "tests/data/cad/128-000.igs", 5},
    {"stl", "models/robots/nachi7601/meshes/wrist_pyramid.stl", 5},
    {"stl",
     "models/robots/ros-industrial_universal_robot/ur_description/meshes/ur5/collision/"
     "base.stl",
     5},
    {"urdf", "models/robots/nachi7601/urdf/nachi7601.urdf", 10},
    {"urdf", "models/robots/ros-industrial_abb/abb_irb2400_support/urdf/irb2400.urdf", 10},
    {"yaml", "scenarios/default.yaml", 20},
};

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A copy of the source tree's path to `relative` under `root`: real folders along the way, every
// other entry a link to the source's, so that relative paths and package:// look-ups inside the
// mutated file find what the original finds, and nothing is written into the source.
fs::path shadow(const fs::path& root, const std::string& relative) {
  fs::path src = kSource, dst = root;
  const fs::path rel(relative);
  std::vector<fs::path> parts(rel.begin(), rel.end());
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    for (const auto& e : fs::directory_iterator(src)) {
      const fs::path name = e.path().filename();
      if (name == parts[i]) continue;
      std::error_code ec;
      fs::create_directories(dst, ec);
      if (!fs::exists(dst / name, ec)) fs::create_symlink(e.path(), dst / name, ec);
    }
    src /= parts[i];
    dst /= parts[i];
    fs::create_directories(dst);
  }
  for (const auto& e : fs::directory_iterator(src)) {
    const fs::path name = e.path().filename();
    std::error_code ec;
    if (name != parts.back() && !fs::exists(dst / name, ec))
      fs::create_symlink(e.path(), dst / name, ec);
  }
  return dst;
}

bool isDigit(char c) {
  return c >= '0' && c <= '9';
}

// The file's tokens: numbers ([+-]digits[.digits][E|D[+-]digits]), words, single other
// characters; spaces and line breaks dropped.
std::vector<std::string> tokens(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  auto alpha = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; };
  while (i < s.size()) {
    const char c = s[i];
    if (c == ' ' || c == '\n' || c == '\r' || c == '\t') {
      ++i;
      continue;
    }
    std::size_t j = i;
    if ((c == '+' || c == '-') && j + 1 < s.size() && (isDigit(s[j + 1]) || s[j + 1] == '.')) ++j;
    const std::size_t digits_at = j;
    while (j < s.size() && isDigit(s[j])) ++j;
    if (j < s.size() && s[j] == '.') ++j;
    while (j < s.size() && isDigit(s[j])) ++j;
    if (j > digits_at && !(j == digits_at + 1 && s[digits_at] == '.')) {
      if (j < s.size() && std::strchr("EeDd", s[j]) && j + 1 < s.size() &&
          (isDigit(s[j + 1]) ||
           ((s[j + 1] == '+' || s[j + 1] == '-') && j + 2 < s.size() && isDigit(s[j + 2])))) {
        j += 2;
        while (j < s.size() && isDigit(s[j])) ++j;
      }
      out.push_back("#" + s.substr(i, j - i));  // '#': a number
      i = j;
      continue;
    }
    j = i;
    if (alpha(c)) {
      while (j < s.size() && (alpha(s[j]) || isDigit(s[j]))) ++j;
      out.push_back(s.substr(i, j - i));
      i = j;
      continue;
    }
    out.push_back(std::string(1, c));
    ++i;
  }
  return out;
}

// Whether `mutated` differs from `original` only in the values of numbers (and in spaces): a
// valid file of another part, which nothing can tell from one made so.
bool numbersOnly(const std::string& original, const std::string& mutated) {
  const std::vector<std::string> a = tokens(original), b = tokens(mutated);
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i] && !(a[i][0] == '#' && b[i][0] == '#')) return false;
  }
  return true;
}

// One to four edits: a bit flipped, a byte replaced, a digit changed (numbers are where text
// formats keep their meaning), a run deleted or repeated, bytes inserted, the end cut off.
std::string mutate(std::string s, std::mt19937& rng) {
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  const int edits = 1 + static_cast<int>(pick(4));
  for (int k = 0; k < edits && !s.empty(); ++k) {
    const std::size_t at = pick(s.size());
    switch (pick(7)) {
      case 0:
        s[at] = static_cast<char>(s[at] ^ (1 << pick(8)));
        break;
      case 1:
        s[at] = static_cast<char>(pick(256));
        break;
      case 2: {
        std::vector<std::size_t> digits;
        for (std::size_t i = 0; i < s.size(); i += 1 + pick(64)) {
          if (std::isdigit(static_cast<unsigned char>(s[i]))) digits.push_back(i);
        }
        if (!digits.empty()) s[digits[pick(digits.size())]] = static_cast<char>('0' + pick(10));
        break;
      }
      case 3:
        s.erase(at, 1 + pick(16));
        break;
      case 4:
        s.insert(at, s.substr(at, 1 + pick(64)));
        break;
      case 5: {
        const char* junk[] = {"-", "1e308", "nan", "#", "'", ",", ";", "(", ")", "\n", "99999999"};
        s.insert(at, junk[pick(sizeof junk / sizeof *junk)]);
        break;
      }
      default:
        if (pick(4) == 0) {
          s.resize(at);  // rarely: most cuts are caught at once
        } else {
          s.insert(at, " ");
        }
        break;
    }
  }
  return s;
}

struct Outcome {
  int status = -1;  // exit status, or -1
  int signal = 0;
  bool hung = false;
  std::string out;  // stdout
  std::string err;  // stderr
};

Outcome runProps(const std::string& exe, const std::vector<std::string>& args, double limit_s,
                 const fs::path& out_file) {
  const fs::path err_file = out_file.string() + ".err";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const rlimit core{0, 0};
    ::setrlimit(RLIMIT_CORE, &core);
#if !defined(__SANITIZE_ADDRESS__) && !defined(PROPS_ASAN)  // ASan reserves terabytes of shadow
    const rlim_t mem = rlim_t{16} << 30;  // the importer's child has its own, lower limit
    const rlimit as{mem, mem};
    ::setrlimit(RLIMIT_AS, &as);
#endif
    std::FILE* o = std::fopen(out_file.c_str(), "w");
    if (o) ::dup2(::fileno(o), 1);
    std::FILE* e = std::fopen(err_file.c_str(), "w");
    if (e) ::dup2(::fileno(e), 2);
    std::vector<char*> argv{const_cast<char*>(exe.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    _exit(127);
  }
  Outcome r;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  int status = 0;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (std::chrono::steady_clock::now() > end) {
      r.hung = true;
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!r.hung) {
    if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    if (WIFEXITED(status)) r.status = WEXITSTATUS(status);
  }
  r.out = readAll(out_file);
  r.err = readAll(err_file);
  return r;
}

std::vector<std::string> commandFor(const Seed& seed, const std::string& file) {
  if (seed.kind == "step" || seed.kind == "iges" || seed.kind == "stl") {
    return {"import", file, "--json", "--time-limit-s", "30", "--memory-limit-mib", "4096"};
  }
  return {"info", file, "--json"};
}

struct Tally {
  int cases = 0, rejected = 0, accepted_same = 0, accepted_reported = 0, accepted_changed = 0;
  int accepted_other_part = 0;  // numbers changed, nothing else: a valid file of another part
  int accepted = 0, crashed = 0, hung = 0, bad_status = 0;
  int reader_crashed = 0, reader_limit = 0;  // rejected because the importer's child crashed
};

}  // namespace

int main(int argc, char** argv) {
  std::string exe, keep;
  int cases = 200;
  unsigned seed_value = 1;
  double limit_s = 60.0;
  bool verbose = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "props_file_fuzz: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--props")
      exe = next();
    else if (a == "--cases")
      cases = std::stoi(next());
    else if (a == "--seed")
      seed_value = static_cast<unsigned>(std::stoul(next()));
    else if (a == "--time-limit-s")
      limit_s = std::stod(next());
    else if (a == "--keep")
      keep = next();
    else if (a == "--verbose")
      verbose = true;
    else {
      std::cerr << "props_file_fuzz: unknown argument " << a << "\n";
      return 2;
    }
  }
  if (exe.empty()) {
    std::cerr << "props_file_fuzz: --props EXE is required\n";
    return 2;
  }
  exe = fs::absolute(exe).string();
  const fs::path root =
      keep.empty() ? fs::temp_directory_path() / ("props_file_fuzz_" + std::to_string(::getpid()))
                   : fs::path(keep);
  fs::remove_all(root);
  fs::create_directories(root);

  // The originals' faces and areas, for the CAD files accepted after mutation.
  std::map<std::string, std::pair<long, double>> original;
  std::mt19937 rng(seed_value);
  std::map<std::string, Tally> tally;
  std::vector<std::string> failures;
  const auto start = std::chrono::steady_clock::now();
  int total_share = 0;
  for (const Seed& s : kSeeds) total_share += s.share;
  for (int c = 0; c < cases; ++c) {
    // Seeds in proportion to their shares.
    int r = static_cast<int>(std::uniform_int_distribution<int>(0, total_share - 1)(rng));
    std::size_t which = 0;
    while (r >= kSeeds[which].share) r -= kSeeds[which++].share;
    const Seed& seed = kSeeds[which];
    const fs::path dir = shadow(root / ("case" + std::to_string(c)), seed.relative);
    const fs::path file =
        dir / ("fuzz" + std::to_string(c) + fs::path(seed.relative).extension().string());
    const std::string source = readAll(kSource + "/" + seed.relative);
    const std::string mutated = mutate(source, rng);
    {
      std::ofstream out(file, std::ios::binary);
      out << mutated;
    }
    const bool cad = seed.kind == "step" || seed.kind == "iges";
    if (cad && !original.count(seed.relative)) {
      const Outcome o = runProps(exe, commandFor(seed, kSource + "/" + seed.relative), limit_s,
                                 root / "original.json");
      const auto j = nlohmann::json::parse(o.out);
      original[seed.relative] = {j.at("faces").get<long>(), j.at("area_m2").get<double>()};
    }
    const Outcome o = runProps(exe, commandFor(seed, file.string()), limit_s, dir / "out.json");
    Tally& t = tally[seed.kind];
    ++t.cases;
    std::string verdict;
    if (o.hung) {
      ++t.hung;
      verdict = "hung";
    } else if (o.signal) {
      ++t.crashed;
      verdict = "crashed with signal " + std::to_string(o.signal);
    } else if (o.status > 5 || o.status < 0) {
      ++t.bad_status;
      verdict = "exit status " + std::to_string(o.status);
    } else if (o.status != 0) {
      ++t.rejected;
      if (o.err.find("(OpenCASCADE) crashed") != std::string::npos) ++t.reader_crashed;
      if (o.err.find("limit: the file is damaged") != std::string::npos) ++t.reader_limit;
    } else {
      ++t.accepted;
      if (cad) {
        const auto j = nlohmann::json::parse(o.out, nullptr, false);
        const auto& [faces, area] = original[seed.relative];
        if (j.is_discarded() || !j.contains("faces")) {
          ++t.bad_status;
          verdict = "exit 0 without its JSON";
        } else if (j["faces"].get<long>() == faces &&
                   std::abs(j["area_m2"].get<double>() - area) <= 1e-9 * area) {
          ++t.accepted_same;
        } else if (!j["warnings"].empty()) {
          ++t.accepted_reported;
        } else if (numbersOnly(source, mutated)) {
          ++t.accepted_other_part;
        } else {
          ++t.accepted_changed;
          std::ostringstream v;
          v.precision(10);
          v << "accepted with " << j["faces"].get<long>() << " faces and "
            << j["area_m2"].get<double>() << " m^2 (the original: " << faces << ", " << area
            << ") and no warning";
          verdict = v.str();
        }
      }
    }
    if (!verdict.empty()) failures.push_back(file.string() + ": " + verdict);
    if (verbose) {
      std::cout << file.string() << ": "
                << (verdict.empty() ? (o.status == 0 ? "accepted"
                                                     : "rejected, exit " + std::to_string(o.status))
                                    : verdict)
                << "\n";
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // rejected: exit 1-5 (of them, the CAD reader crashed or ran past its limits in its child
  // process); accepted: exit 0, and for CAD files, with the original's faces and area, with a
  // warning, or changed in its numbers alone (another valid part).
  std::printf("%-5s %6s %9s %8s %8s %9s %5s %9s %7s %8s %5s %7s\n", "kind", "cases", "rejected",
              "(crash", "limit)", "accepted", "same", "reported", "numbers", "crashed", "hung",
              "exit>5");
  Tally all;
  for (const auto& [kind, t] : tally) {
    std::printf("%-5s %6d %9d %8d %8d %9d %5d %9d %7d %8d %5d %7d\n", kind.c_str(), t.cases,
                t.rejected, t.reader_crashed, t.reader_limit, t.accepted, t.accepted_same,
                t.accepted_reported, t.accepted_other_part, t.crashed, t.hung, t.bad_status);
    all.cases += t.cases;
    all.crashed += t.crashed;
    all.hung += t.hung;
    all.bad_status += t.bad_status;
    all.accepted_changed += t.accepted_changed;
  }
  std::printf(
      "%d mutated files (seed %u) in %.1f s; %d crashed, %d hung, %d exit > 5, %d CAD "
      "files accepted changed without a warning\n",
      all.cases, seed_value, seconds, all.crashed, all.hung, all.bad_status, all.accepted_changed);
  for (const std::string& f : failures) std::printf("FAIL %s\n", f.c_str());
  if (keep.empty() && failures.empty()) fs::remove_all(root);
  return failures.empty() ? 0 : 1;
}
