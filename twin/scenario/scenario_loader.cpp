#include "twin/scenario/scenario_loader.h"
#include "twin/core/input_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include <yaml-cpp/yaml.h>

#include "twin/core/error.h"
#include "twin/core/file_name.h"
#include "twin/core/primitives.h"
#include "twin/core/robot_program.h"
#include "twin/export/export.h"
#include "twin/toolpath/patterns.h"

namespace props {
namespace fs = std::filesystem;
namespace {

constexpr std::uintmax_t kMaxScenarioBytes = std::uintmax_t{16} << 20;  // 16 MiB of YAML

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A length or angle key carries its unit as a suffix; exactly one spelling may appear.
struct UnitSuffix {
  const char* suffix;
  double factor;  // to metres, radians, newtons...
};
const std::vector<UnitSuffix> kLength = {{"_m", 1.0}, {"_mm", 1e-3}};
const std::vector<UnitSuffix> kAngle = {{"_rad", 1.0}, {"_deg", kDeg}};
const std::vector<UnitSuffix> kSpeed = {{"_m_s", 1.0}, {"_mm_s", 1e-3}};

// One YAML map being read: it knows its key path for messages and which keys were used.
class MapReader {
 public:
  MapReader(const std::string& file, const YAML::Node& node, std::string path)
      : file_(file), node_(node), path_(std::move(path)) {
    if (!node_.IsMap()) fail(node_, "expected a mapping of keys");
  }

  // Rejects every key not in `allowed`.
  void allow(const std::set<std::string>& allowed) const {
    std::map<std::string, int> seen;  // key -> its line
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) fail(kv.first, "a key must be a name, not a list or a mapping");
      const std::string key = kv.first.as<std::string>();
      // YAML would keep one of the two values without a word: a repeated key is an error.
      const auto [first, fresh] = seen.emplace(key, kv.first.Mark().line + 1);
      if (!fresh) {
        throw InputError(where(kv.first) + ": duplicate key '" + join(key) + "' (first at line " +
                         std::to_string(first->second) + ")");
      }
      if (allowed.count(key)) continue;
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(where(kv.first) + ": unknown key '" + join(key) +
                       "' (expected one of: " + list + ")");
    }
  }

  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  YAML::Node get(const std::string& key) const {
    YAML::Node n = node_[key];
    if (!n) fail(node_, "missing required key '" + join(key) + "'");
    return n;
  }
  MapReader map(const std::string& key) const { return MapReader(file_, get(key), join(key)); }

  std::string string(const std::string& key) const {
    YAML::Node n = get(key);
    if (!n.IsScalar()) fail(n, "key '" + join(key) + "': expected a string");
    return n.as<std::string>();
  }
  std::string string(const std::string& key, const std::string& fallback) const {
    return has(key) ? string(key) : fallback;
  }

  double number(const std::string& key) const { return toNumber(get(key), join(key)); }
  double number(const std::string& key, double fallback) const {
    return has(key) ? number(key) : fallback;
  }
  double positive(const std::string& key, double fallback) const {
    const double v = number(key, fallback);
    if (!(v > 0.0)) fail(get(key), "key '" + join(key) + "': expected a positive number");
    return v;
  }

  bool boolean(const std::string& key, bool fallback) const {
    if (!has(key)) return fallback;
    YAML::Node n = get(key);
    bool value = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, value)) {
      fail(n, "key '" + join(key) + "': expected true or false, got " + describe(n));
    }
    return value;
  }

  // A list of `count` numbers (count 0: any length).
  std::vector<double> numbers(const std::string& key, std::size_t count) const {
    YAML::Node n = get(key);
    if (!n.IsSequence() || (count && n.size() != count)) {
      fail(n, "key '" + join(key) + "': expected a list of " +
                  (count ? std::to_string(count) + " numbers" : std::string("numbers")) + ", got " +
                  describe(n));
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < n.size(); ++i) out.push_back(toNumber(n[i], join(key)));
    return out;
  }
  Vec3 vec3(const std::string& key) const {
    const auto v = numbers(key, 3);
    return {v[0], v[1], v[2]};
  }

  // `stem` with a unit suffix from `units`, scaled to SI. Exactly one spelling may be present.
  const UnitSuffix* unitKey(const std::string& stem, const std::vector<UnitSuffix>& units) const {
    const UnitSuffix* found = nullptr;
    for (const auto& u : units) {
      if (!has(stem + u.suffix)) continue;
      if (found) {
        fail(node_, "keys '" + join(stem + found->suffix) + "' and '" + join(stem + u.suffix) +
                        "' both given; use one");
      }
      found = &u;
    }
    return found;
  }
  std::string unitNames(const std::string& stem, const std::vector<UnitSuffix>& units) const {
    std::string s;
    for (const auto& u : units) s += (s.empty() ? "'" : " or '") + join(stem + u.suffix) + "'";
    return s;
  }
  double quantity(const std::string& stem, const std::vector<UnitSuffix>& units) const {
    const UnitSuffix* u = unitKey(stem, units);
    if (!u) fail(node_, "missing required key " + unitNames(stem, units));
    return number(stem + u->suffix) * u->factor;
  }
  double quantity(const std::string& stem, const std::vector<UnitSuffix>& units,
                  double fallback) const {
    return unitKey(stem, units) ? quantity(stem, units) : fallback;
  }
  Vec3 vectorQuantity(const std::string& stem, const std::vector<UnitSuffix>& units,
                      const Vec3& fallback) const {
    const UnitSuffix* u = unitKey(stem, units);
    return u ? Vec3(vec3(stem + u->suffix) * u->factor) : fallback;
  }
  std::vector<double> listQuantity(const std::string& stem, const std::vector<UnitSuffix>& units,
                                   std::size_t count) const {
    const UnitSuffix* u = unitKey(stem, units);
    if (!u) fail(node_, "missing required key " + unitNames(stem, units));
    auto v = numbers(stem + u->suffix, count);
    for (double& x : v) x *= u->factor;
    return v;
  }

  // The keys a unit-suffixed stem may take, for allow().
  static void addUnitKeys(std::set<std::string>& keys, const std::string& stem,
                          const std::vector<UnitSuffix>& units) {
    for (const auto& u : units) keys.insert(stem + u.suffix);
  }

  // A path relative to the scenario file that must name an existing file.
  std::string existingFile(const std::string& key) const {
    const std::string value = string(key);
    fs::path p(value);
    if (p.is_relative()) p = fs::path(file_).parent_path() / p;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      fail(get(key), "key '" + join(key) + "': file not found: " + p.lexically_normal().string());
    }
    return p.lexically_normal().string();
  }

  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const YAML::Node& n, const std::string& what) const {
    throw InputError(where(n) + ": " + what);
  }

 private:
  std::string where(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return m.is_null() ? file_ : placeIn(file_, m.line + 1, m.column + 1);
  }
  static std::string describe(const YAML::Node& n) {
    if (n.IsScalar()) return "'" + n.as<std::string>() + "'";
    if (n.IsSequence()) return "a list of " + std::to_string(n.size());
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }
  double toNumber(const YAML::Node& n, const std::string& key) const {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      fail(n, "key '" + key + "': expected a number, got " + describe(n));
    }
    return v;
  }

  std::string file_;
  YAML::Node node_;
  std::string path_;
};

// One of the enum's names (its one table, enum_names.h).
// A name for a message: control characters as \\xNN, cut after 60 characters.
std::string printable(const std::string& name) {
  std::string out;
  for (std::size_t i = 0; i < name.size() && i < 60; ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else {
      out += name[i];
    }
  }
  if (name.size() > 60) out += "... (" + std::to_string(name.size()) + " characters)";
  return out;
}

template <typename Enum>
Enum choice(const MapReader& m, const std::string& key, Enum fallback) {
  if (!m.has(key)) return fallback;
  const std::string value = m.string(key);
  Enum e = fallback;
  if (enumFrom(value, e)) return e;
  m.fail(m.get(key), "key '" + m.join(key) + "': expected one of " + enumNameList<Enum>() +
                         ", got '" + value + "'");
}

// The largest coordinate or size a cell can have, and the largest polishing tip, metres.
constexpr double kMaxCellM = 1000.0, kMaxTipRadiusM = 0.5;

// pose: {xyz_m|xyz_mm: [x, y, z], rpy_deg|rpy_rad: [r, p, y]}; absent keys are zero.
Iso3 readPose(const MapReader& parent, const std::string& key) {
  if (!parent.has(key)) return Iso3::Identity();
  const MapReader m = parent.map(key);
  std::set<std::string> keys;
  MapReader::addUnitKeys(keys, "xyz", kLength);
  MapReader::addUnitKeys(keys, "rpy", kAngle);
  m.allow(keys);
  const Vec3 xyz = m.vectorQuantity("xyz", kLength, Vec3::Zero());
  // No cell is a kilometre across: a coordinate beyond that is a typo or a hostile file, and
  // would overflow what is built from it.
  if (const UnitSuffix* u = m.unitKey("xyz", kLength);
      u && !(xyz.cwiseAbs().maxCoeff() <= kMaxCellM)) {
    m.fail(m.get("xyz" + std::string(u->suffix)),
           "key '" + m.join("xyz" + std::string(u->suffix)) +
               "': a position more than 1 km from the cell's origin; no cell is that large");
  }
  return poseFromXyzRpy(xyz, m.vectorQuantity("rpy", kAngle, Vec3::Zero()));
}

// shapes: a list of {box: {...}} or {pyramid: {...}}, each with an optional pose.
ConvexUnion readShapes(const MapReader& parent, const std::string& key) {
  ConvexUnion out;
  if (!parent.has(key)) return out;
  const YAML::Node list = parent.get(key);
  if (!list.IsSequence()) parent.fail(list, "key '" + parent.join(key) + "': expected a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const MapReader item(parent.file(), list[i], parent.join(key) + "[" + std::to_string(i) + "]");
    item.allow({"box", "pyramid", "cylinder"});
    if (item.node().size() != 1)
      item.fail(list[i], "expected exactly one of box, pyramid, cylinder");
    try {
      if (item.has("box")) {
        const MapReader b = item.map("box");
        std::set<std::string> keys = {"pose"};
        MapReader::addUnitKeys(keys, "size", kLength);
        b.allow(keys);
        const Vec3 size = b.vectorQuantity("size", kLength, Vec3::Zero());
        if (const UnitSuffix* u = b.unitKey("size", kLength);
            u && !(size.cwiseAbs().maxCoeff() <= kMaxCellM)) {
          b.fail(b.get("size" + std::string(u->suffix)),
                 "key '" + b.join("size" + std::string(u->suffix)) +
                     "': a box more than 1 km long; no cell is that large");
        }
        out.pieces.push_back(makeBox(size, readPose(b, "pose")));
      } else if (item.has("pyramid")) {
        const MapReader p = item.map("pyramid");
        std::set<std::string> keys = {"pose"};
        MapReader::addUnitKeys(keys, "base", kLength);
        MapReader::addUnitKeys(keys, "top", kLength);
        MapReader::addUnitKeys(keys, "height", kLength);
        p.allow(keys);
        const auto base = p.listQuantity("base", kLength, 2);
        std::vector<double> top = {0.0, 0.0};
        if (p.unitKey("top", kLength)) top = p.listQuantity("top", kLength, 2);
        out.pieces.push_back(makePyramid(base[0], base[1], p.quantity("height", kLength), top[0],
                                         top[1], readPose(p, "pose")));
      } else {
        const MapReader c = item.map("cylinder");
        std::set<std::string> keys = {"pose"};
        MapReader::addUnitKeys(keys, "radius", kLength);
        MapReader::addUnitKeys(keys, "length", kLength);
        MapReader::addUnitKeys(keys, "tolerance", kLength);
        c.allow(keys);
        out.pieces.push_back(
            makeCylinder(c.quantity("radius", kLength), c.quantity("length", kLength),
                         c.quantity("tolerance", kLength, 0.001), readPose(c, "pose")));
      }
    } catch (const std::invalid_argument& e) {
      item.fail(list[i], std::string("shape '") + item.join("") + "': " + e.what());
    }
  }
  return out;
}

// outputs.export: a list of language names, or "all".
std::vector<std::string> readLanguages(const MapReader& o) {
  std::vector<std::string> known;
  for (const Language l : allLanguages()) known.emplace_back(toString(l));
  const std::string names = languageNameList();
  const YAML::Node n = o.get("export");
  if (n.IsScalar() && n.as<std::string>() == "all") return known;
  if (!n.IsSequence()) {
    o.fail(n,
           "key '" + o.join("export") + "': expected a list of languages (" + names + ") or 'all'");
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string name = n[i].IsScalar() ? n[i].as<std::string>() : "";
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      o.fail(n[i], "key '" + o.join("export") + "': unknown language '" + printable(name) +
                       "' (expected " + names + ")");
    }
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  return out;
}

RobotPlacement readRobot(const MapReader& m) {
  std::set<std::string> keys = {"urdf", "package_paths", "base", "tip", "pose", "export"};
  MapReader::addUnitKeys(keys, "home", kAngle);
  m.allow(keys);
  RobotPlacement r;
  r.urdf_file = m.existingFile("urdf");
  if (m.has("package_paths")) {
    const YAML::Node list = m.get("package_paths");
    if (!list.IsSequence()) m.fail(list, "key '" + m.join("package_paths") + "': expected a list");
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (!list[i].IsScalar()) {
        m.fail(list[i], "key '" + m.join("package_paths") + "': expected a list of folders");
      }
      fs::path p(list[i].as<std::string>());
      if (p.is_relative()) p = fs::path(m.file()).parent_path() / p;
      std::error_code ec;
      if (!fs::is_directory(p, ec)) {
        m.fail(list[i], "key '" + m.join("package_paths") + "': not a folder: " + p.string());
      }
      r.package_paths.push_back(p.lexically_normal().string());
    }
  }
  r.base_link = m.string("base", "");
  r.tip_link = m.string("tip", "");
  r.X_WB = readPose(m, "pose");
  if (m.unitKey("home", kAngle)) r.home = m.listQuantity("home", kAngle, 0);
  if (m.has("export")) {
    const MapReader e = m.map("export");
    e.allow({"inform_pulses_per_deg"});
    if (e.has("inform_pulses_per_deg")) {
      r.inform_pulses_per_deg = e.numbers("inform_pulses_per_deg", 0);
      for (double v : r.inform_pulses_per_deg) {
        if (!(v > 0.0 && v < 1e7)) {
          e.fail(e.get("inform_pulses_per_deg"),
                 "key '" + e.join("inform_pulses_per_deg") +
                     "': expected pulses per degree between 0 and 1e7 for each axis");
        }
      }
    }
  }
  return r;
}

DieEntry readDie(const MapReader& m) {
  m.allow({"name", "file", "unit", "scale", "pose", "lenient"});
  DieEntry d;
  d.name = m.string("name", "die");
  d.cad_file = m.existingFile("file");
  std::string ext = fs::path(d.cad_file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".igs" && ext != ".iges" && ext != ".stp" && ext != ".step" && ext != ".stl") {
    m.fail(m.get("file"), "key '" + m.join("file") +
                              "': expected a CAD file (.igs, .iges, .stp, .step, .stl), got '" +
                              ext + "'");
  }
  d.unit = choice(m, "unit", LengthUnit::kMillimetre);
  d.unit_given = m.has("unit");
  if (m.has("scale")) {
    d.scale = m.number("scale");
    if (!(d.scale > 0.0) || d.scale > 1e6) {
      m.fail(m.get("scale"),
             "key '" + m.join("scale") + "': expected a factor above 0 (at most 1e6)");
    }
  }
  d.X_WD = readPose(m, "pose");
  d.lenient = m.boolean("lenient", false);
  return d;
}

Tool readTool(const MapReader& m) {
  m.allow({"name", "mount", "tcp", "tip", "compliance", "shapes"});
  Tool t;
  t.name = m.string("name", "tool");
  t.X_FT = readPose(m, "mount");
  t.X_TC = readPose(m, "tcp");
  if (m.has("tip")) {
    const MapReader tip = m.map("tip");
    std::set<std::string> keys = {"shape"};
    MapReader::addUnitKeys(keys, "radius", kLength);
    tip.allow(keys);
    t.tip_shape = choice(tip, "shape", TipShape::kSphere);
    t.tip_radius_m = tip.quantity("radius", kLength);
    if (!(t.tip_radius_m > 0.0 && t.tip_radius_m <= kMaxTipRadiusM))
      tip.fail(tip.node(), "key '" + tip.join("radius") +
                               "': expected a positive length of at most 0.5 m (a polishing "
                               "tip's radius)");
  }
  if (m.has("compliance")) {
    const MapReader c = m.map("compliance");
    std::set<std::string> keys = {"axis", "stiffness_n_per_m", "preload_n", "damping_n_s_per_m"};
    MapReader::addUnitKeys(keys, "stroke", kLength);
    c.allow(keys);
    Compliance& k = t.compliance;
    if (c.has("axis")) {
      k.axis_T = c.vec3("axis");
      if (k.axis_T.norm() < 1e-12)
        c.fail(c.get("axis"), "key '" + c.join("axis") + "': expected a non-zero vector");
      k.axis_T.normalize();
    }
    k.stroke_m = c.quantity("stroke", kLength, k.stroke_m);
    k.stiffness_n_per_m = c.positive("stiffness_n_per_m", k.stiffness_n_per_m);
    k.preload_n = c.number("preload_n", k.preload_n);
    k.damping_n_s_per_m = c.number("damping_n_s_per_m", k.damping_n_s_per_m);
    if (!(k.stroke_m > 0.0))
      c.fail(c.node(), "key '" + c.join("stroke") + "': expected a positive length");
    if (k.preload_n < 0.0 || k.damping_n_s_per_m < 0.0) {
      c.fail(c.node(), "keys '" + c.join("preload_n") + "' and '" + c.join("damping_n_s_per_m") +
                           "': expected non-negative numbers");
    }
  }
  t.body_T = readShapes(m, "shapes");
  return t;
}

ProcessParams readProcess(const MapReader& m) {
  std::set<std::string> keys = {"pattern", "faces", "force_target_n", "force_tolerance_n",
                                "approach_axis"};
  MapReader::addUnitKeys(keys, "spacing", kLength);
  MapReader::addUnitKeys(keys, "feed_rate", kSpeed);
  MapReader::addUnitKeys(keys, "approach_height", kLength);
  MapReader::addUnitKeys(keys, "step_over", kLength);
  MapReader::addUnitKeys(keys, "max_tool_tilt", kAngle);
  MapReader::addUnitKeys(keys, "tool_lean", kAngle);
  m.allow(keys);
  ProcessParams p;
  p.feed_rate_m_per_s = m.quantity("feed_rate", kSpeed, p.feed_rate_m_per_s);
  p.approach_height_m = m.quantity("approach_height", kLength, p.approach_height_m);
  p.step_over_m = m.quantity("step_over", kLength, p.step_over_m);
  p.spacing_m = m.quantity("spacing", kLength, p.spacing_m);
  p.max_tool_tilt_rad = m.quantity("max_tool_tilt", kAngle, p.max_tool_tilt_rad);
  p.tool_lean_rad = m.quantity("tool_lean", kAngle, p.tool_lean_rad);
  if (!(p.max_tool_tilt_rad >= 0.0) || p.max_tool_tilt_rad >= 0.5 * M_PI ||
      !(std::abs(p.tool_lean_rad) < 0.5 * M_PI)) {
    m.fail(m.node(), "keys '" + m.join("max_tool_tilt") + "_deg' and '" + m.join("tool_lean") +
                         "_deg': expected angles under 90 degrees (the tilt not negative)");
  }
  if (m.has("approach_axis")) {
    // {world: [x, y, z]} or {die: [x, y, z]}: the way the tool points, in that frame.
    const MapReader a = m.map("approach_axis");
    a.allow({"world", "die"});
    if (a.has("world") == a.has("die")) {
      a.fail(a.node(), "key '" + m.join("approach_axis") +
                           "': expected one of 'world' or 'die' with a direction [x, y, z]");
    }
    p.approach_axis_in_world = a.has("world");
    const Vec3 v = a.vec3(p.approach_axis_in_world ? "world" : "die");
    if (!(v.norm() > 1e-9)) {
      a.fail(a.node(), "key '" + m.join("approach_axis") + "': the direction must not be zero");
    }
    p.approach_axis = v.normalized();
    p.approach_axis_given = true;
  }
  if (m.has("faces")) {
    for (double f : m.numbers("faces", 0)) {
      // Bounded before it becomes an int: 1e20 would wrap.
      if (f < 0 || f != std::floor(f) || f >= 1e6) {
        m.fail(m.get("faces"),
               "key '" + m.join("faces") + "': expected face indices (0, 1, ...) below 1,000,000");
      }
      p.faces.push_back(static_cast<int>(f));
    }
  }
  if (m.has("pattern")) {
    p.pattern = m.string("pattern");
    if (!patternNamed(p.pattern)) {
      m.fail(m.get("pattern"), "key '" + m.join("pattern") + "': expected one of " +
                                   patternNameList() + ", got '" + p.pattern + "'");
    }
  }
  p.force_target_n = m.number("force_target_n", p.force_target_n);
  p.force_tolerance_n = m.number("force_tolerance_n", p.force_tolerance_n);
  if (!(p.feed_rate_m_per_s > 0.0) || !(p.step_over_m > 0.0) || !(p.spacing_m > 0.0) ||
      p.approach_height_m < 0.0) {
    m.fail(m.node(),
           "feed rate, step-over and spacing must be positive, the approach height not negative");
  }
  // No robot's tool centre moves 10 m/s: a feed beyond is a unit slip, not a job.
  if (!(p.feed_rate_m_per_s <= 10.0)) {
    m.fail(m.node(), "key '" + m.join("feed_rate") + "_...': expected a feed rate up to 10 m/s (" +
                         "10,000 mm/s), got " + std::to_string(p.feed_rate_m_per_s) + " m/s");
  }
  if (!(p.force_target_n > 0.0) || !(p.force_tolerance_n > 0.0)) {
    m.fail(m.node(), "keys '" + m.join("force_target_n") + "' and '" + m.join("force_tolerance_n") +
                         "': expected positive forces");
  }
  return p;
}

// planning: {good_path: true, planner: rrtconnect, time_limit_s: 1, seed: 1}
PlanningParams readPlanning(const MapReader& m) {
  m.allow({"good_path", "planner", "time_limit_s", "seed"});
  PlanningParams p;
  p.good_path = m.boolean("good_path", p.good_path);
  p.planner = choice(m, "planner", p.planner);
  p.time_limit_s = m.positive("time_limit_s", p.time_limit_s);
  if (p.time_limit_s > 600.0) {
    m.fail(m.get("time_limit_s"),
           "key '" + m.join("time_limit_s") + "': expected at most 600 s per repair query");
  }
  const double seed = m.number("seed", p.seed);
  if (!(seed >= 0.0 && seed <= 4294967295.0 && seed == std::floor(seed))) {
    m.fail(m.get("seed"), "key '" + m.join("seed") + "': expected a whole number 0 to 4294967295");
  }
  p.seed = static_cast<std::uint32_t>(seed);
  return p;
}

// physics: {die_error: {xyz_mm|xyz_m, rpy_deg|rpy_rad}, bump: {at_mm|at_m: [x, y, z] | point: N,
// height_mm|height_m, radius_mm|radius_m}, robot_urdf: FILE}
PhysicsFaults readPhysics(const MapReader& m) {
  m.allow({"die_error", "bump", "robot_urdf"});
  PhysicsFaults f;
  if (m.has("robot_urdf")) f.robot_urdf = m.existingFile("robot_urdf");
  if (m.has("die_error")) {
    f.die_error = true;
    f.X_D_Dsim = readPose(m, "die_error");
    if (f.X_D_Dsim.translation().norm() > 1.0) {
      m.fail(m.get("die_error"),
             "key '" + m.join("die_error") + "': expected an error of at most 1 m");
    }
  }
  if (m.has("bump")) {
    const MapReader b = m.map("bump");
    std::set<std::string> keys = {"point"};
    MapReader::addUnitKeys(keys, "at", kLength);
    MapReader::addUnitKeys(keys, "height", kLength);
    MapReader::addUnitKeys(keys, "radius", kLength);
    b.allow(keys);
    f.bump = true;
    const bool at = b.unitKey("at", kLength) != nullptr;
    if (at == b.has("point")) {
      b.fail(b.node(), "key '" + m.join("bump") + "': expected one of " +
                           b.unitNames("at", kLength) + " (die frame) or '" + b.join("point") +
                           "' (a polish point's seq in toolpath.csv)");
    }
    if (at) f.bump_at_D = b.vectorQuantity("at", kLength, Vec3::Zero());
    if (b.has("point")) {
      const double point = b.number("point");
      if (!(point >= 0.0 && point <= 1e9 && point == std::floor(point)))
        b.fail(b.get("point"), "key '" + b.join("point") + "': expected a whole number >= 0");
      f.bump_point = static_cast<int>(point);
    }
    f.bump_height_m = b.quantity("height", kLength);
    f.bump_radius_m = b.quantity("radius", kLength, f.bump_radius_m);
    if (!(std::abs(f.bump_height_m) <= 0.05) || f.bump_height_m == 0.0)
      b.fail(b.node(),
             "key '" + b.join("height") + "': expected a non-zero height of at most 50 mm");
    if (!(f.bump_radius_m > 0.0 && f.bump_radius_m <= 1.0))
      b.fail(b.node(), "key '" + b.join("radius") + "': expected a radius above 0, at most 1 m");
  }
  return f;
}

// cameras: [{name, eye_m|eye_mm, target_m|target_mm, up: [x, y, z], fov_deg|fov_rad}]
std::vector<CameraEntry> readCameras(const std::string& path, const YAML::Node& list) {
  const std::set<std::string> reserved = {"iso", "top", "front", "side", "grid"};
  std::vector<CameraEntry> cameras;
  std::set<std::string> names;
  if (!list.IsSequence()) {
    throw InputError(placeIn(path, list.Mark().line + 1, list.Mark().column + 1) +
                     ": key 'outputs.cameras': expected a list");
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    const MapReader c(path, list[i], "outputs.cameras[" + std::to_string(i) + "]");
    c.allow({"name", "eye_m", "eye_mm", "target_m", "target_mm", "up", "fov_deg", "fov_rad"});
    CameraEntry cam;
    cam.name = c.string("name");
    // The name goes into its image's file name (<name>.png).
    if (!isSafeFileName(cam.name)) {
      c.fail(c.get("name"), "key '" + c.join("name") + "': " + safeFileNameRule() + ", got '" +
                                printable(cam.name) + "'");
    }
    if (reserved.count(cam.name) || !names.insert(cam.name).second) {
      c.fail(c.get("name"), "camera name '" + cam.name +
                                "' is taken (iso, top, front, side, grid or another camera)");
    }
    if (!c.unitKey("eye", kLength))
      c.fail(list[i], "missing required key " + c.unitNames("eye", kLength));
    if (!c.unitKey("target", kLength)) {
      c.fail(list[i], "missing required key " + c.unitNames("target", kLength));
    }
    cam.eye_W = c.vectorQuantity("eye", kLength, cam.eye_W);
    cam.target_W = c.vectorQuantity("target", kLength, cam.target_W);
    if (c.has("up")) cam.up_W = c.vec3("up");
    cam.fov_y_rad = c.quantity("fov", kAngle, cam.fov_y_rad);
    if ((cam.eye_W - cam.target_W).norm() < 1e-6) c.fail(list[i], "the eye is on the target");
    if (cam.up_W.norm() < 1e-9 || cam.up_W.cross(cam.target_W - cam.eye_W).norm() < 1e-9) {
      c.fail(list[i], "key 'up' must not be zero or along the line of sight");
    }
    if (!(cam.fov_y_rad > 0.0 && cam.fov_y_rad < 3.1)) {
      c.fail(list[i], "the field of view must lie between 0 and 180 degrees");
    }
    cam.up_W.normalize();
    cameras.push_back(cam);
  }
  return cameras;
}

}  // namespace

namespace {

// The YAML of the scenario file, once it is known to be one of a sane size.
YAML::Node loadScenarioYaml(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such scenario file");
  checkInputFile(path, "scenario file", kMaxScenarioBytes);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw InputError(placeIn(path, e.mark.line + 1, e.mark.column + 1) +
                     ": malformed YAML: " + e.msg);
  }
  return root;
}

// parts: [{name, kind, pose, shapes}], the names unique and each part with a shape.
std::vector<CellPart> readParts(const MapReader& m, const std::string& path) {
  std::vector<CellPart> parts;
  const YAML::Node list = m.get("parts");
  if (!list.IsSequence()) m.fail(list, "key 'parts': expected a list");
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const MapReader p(path, list[i], "parts[" + std::to_string(i) + "]");
    p.allow({"name", "kind", "pose", "shapes"});
    CellPart part;
    part.name = p.string("name");
    if (!names.insert(part.name).second)
      p.fail(p.get("name"), "duplicate part name '" + part.name + "'");
    part.kind = choice(p, "kind", PartKind::kTable);
    part.X_WP = readPose(p, "pose");
    part.shape_P = readShapes(p, "shapes");
    if (part.shape_P.empty()) p.fail(list[i], "part '" + part.name + "' needs at least one shape");
    parts.push_back(std::move(part));
  }
  return parts;
}

// calibration: {robot: report.json, die: die.json}
CalibrationFiles readCalibration(const MapReader& c) {
  CalibrationFiles calibration;
  c.allow({"robot", "die"});
  if (c.has("robot")) calibration.robot_report = c.existingFile("robot");
  if (c.has("die")) calibration.die_report = c.existingFile("die");
  return calibration;
}

// outputs.dir, confined so that a scenario cannot write its run anywhere it likes.
std::string readOutputDir(const MapReader& o, const std::string& path) {
  // Confined: a relative path of safe file names, inside the scenario's folder or the one
  // above it (scenarios/ beside results/); a run folder elsewhere is a flag's (--out).
  const std::string text = o.string("dir");
  const fs::path rel = fs::path(text).lexically_normal();
  bool ok = !text.empty() && rel.is_relative();
  int depth = 0, lowest = 0;
  for (const fs::path& part : rel) {
    const std::string name = part.string();
    if (name == "..") {
      lowest = std::min(lowest, --depth);
    } else if (name == "." || name.empty()) {
      continue;
    } else if (isSafeFileName(name)) {
      ++depth;
    } else {
      ok = false;
    }
  }
  if (!ok || lowest < -1 || depth < 1) {
    o.fail(o.get("dir"), "key '" + o.join("dir") +
                             "': expected a relative path of file names "
                             "inside the scenario's folder or the one above it (" +
                             safeFileNameRule() +
                             " each); a run folder elsewhere is given by "
                             "props run --out");
  }
  return (fs::path(path).parent_path() / rel).lexically_normal().string();
}

// outputs: {dir, images, video, cameras, export}; absent keys keep their defaults.
OutputOptions readOutputs(const MapReader& o, const std::string& path) {
  OutputOptions outputs;
  o.allow({"dir", "images", "video", "cameras", "export"});
  if (o.has("dir")) outputs.dir = readOutputDir(o, path);
  outputs.images = o.boolean("images", outputs.images);
  outputs.video = o.boolean("video", outputs.video);
  if (o.has("cameras")) outputs.cameras = readCameras(path, o.get("cameras"));
  if (o.has("export")) outputs.export_languages = readLanguages(o);
  return outputs;
}

Scenario readScenario(const std::string& path) {
  const YAML::Node root = loadScenarioYaml(path);
  const MapReader m(path, root, "");
  m.allow({"name", "robot", "die", "parts", "tool", "process", "planning", "physics", "calibration",
           "outputs"});
  Scenario s;
  s.file = path;
  // The name goes into the run folder's name: one safe file-name component. Given, it must be
  // one; taken from the file's name, it is made one.
  s.name = safeFileNameFrom(fs::path(path).stem().string());
  if (m.has("name")) {
    s.name = m.string("name");
    if (!isSafeFileName(s.name)) {
      m.fail(m.get("name"), std::string("key 'name': ") + safeFileNameRule() + ", got '" +
                                printable(s.name) + "'");
    }
  }
  s.cell.robot = readRobot(m.map("robot"));
  if (m.has("die")) s.cell.die = readDie(m.map("die"));
  if (m.has("parts")) s.cell.parts = readParts(m, path);
  if (m.has("tool")) s.cell.tool = readTool(m.map("tool"));
  if (m.has("process")) s.process = readProcess(m.map("process"));
  if (m.has("planning")) s.planning = readPlanning(m.map("planning"));
  if (m.has("physics")) s.physics = readPhysics(m.map("physics"));
  if (m.has("calibration")) s.calibration = readCalibration(m.map("calibration"));
  if (m.has("outputs")) s.outputs = readOutputs(m.map("outputs"), path);
  return s;
}

}  // namespace

Scenario loadScenario(const std::string& path) {
  // Every node is checked for its kind before it is converted; a conversion yaml-cpp still
  // refuses is bad input all the same, said with its place.
  try {
    return readScenario(path);
  } catch (const YAML::Exception& e) {
    throw InputError(placeIn(path, e.mark.line + 1, e.mark.column + 1) + ": " + e.msg);
  }
}

namespace {

// A number as the scenario files write it (6 decimals, trailing zeros dropped).
YAML::Node plainNumber(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6f", std::abs(v) < 5e-7 ? 0.0 : v);
  std::string s = text;
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return YAML::Node(s);
}

}  // namespace

std::string placedScenarioText(const std::string& path,
                               const std::vector<std::pair<std::string, Iso3>>& poses,
                               const std::string& out_dir, const std::string& header) {
  try {
    YAML::Node root = YAML::Load(readInputFile(path, "scenario file"));
    const fs::path from = fs::absolute(fs::path(path)).parent_path();
    const fs::path to = fs::absolute(fs::path(out_dir)).lexically_normal();
    // A path relative to the scenario's folder, made relative to the copy's.
    auto rebase = [&](YAML::Node n) {
      const fs::path p(n.as<std::string>());
      if (p.is_absolute()) return;
      n = (from / p).lexically_normal().lexically_relative(to).generic_string();
    };
    if (root["robot"] && root["robot"]["urdf"]) rebase(root["robot"]["urdf"]);
    if (root["robot"] && root["robot"]["package_paths"]) {
      for (YAML::Node p : root["robot"]["package_paths"]) rebase(p);
    }
    if (root["die"] && root["die"]["file"]) rebase(root["die"]["file"]);
    if (root["physics"] && root["physics"]["robot_urdf"]) rebase(root["physics"]["robot_urdf"]);
    for (const char* key : {"robot", "die"}) {
      if (root["calibration"] && root["calibration"][key]) rebase(root["calibration"][key]);
    }
    // The run folder is confined to the scenario's own folder: the copy leaves it to --out.
    if (root["outputs"] && root["outputs"]["dir"]) root["outputs"].remove("dir");
    for (const auto& [key, X] : poses) {
      YAML::Node pose(YAML::NodeType::Map);
      YAML::Node xyz(YAML::NodeType::Sequence), rpy(YAML::NodeType::Sequence);
      const Vec3 t = X.translation();
      const Vec3 r = rpyFromRotation(X.linear()) * (180.0 / M_PI);
      for (int k = 0; k < 3; ++k) {
        xyz.push_back(plainNumber(t[k]));
        rpy.push_back(plainNumber(r[k]));
      }
      xyz.SetStyle(YAML::EmitterStyle::Flow);
      rpy.SetStyle(YAML::EmitterStyle::Flow);
      pose["xyz_m"] = xyz;
      pose["rpy_deg"] = rpy;
      pose.SetStyle(YAML::EmitterStyle::Flow);
      root[key]["pose"] = pose;
    }
    YAML::Emitter out;
    out << root;
    return header + out.c_str() + "\n";
  } catch (const YAML::Exception& e) {
    throw InputError(placeIn(path, e.mark.line + 1, e.mark.column + 1) + ": " + e.msg);
  }
}

}  // namespace props
