#include "twin/urdf/urdf_loader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>

#include "twin/core/error.h"
#include "twin/core/input_file.h"
#include "twin/core/mesh.h"
#include "twin/core/primitives.h"
#include "twin/urdf/package_resolver.h"

namespace props {
namespace {

// Line numbers of the elements, which urdfdom does not keep, for messages that point at them.
struct XmlLines {
  std::map<std::string, int> links;
  std::map<std::string, int> joints;
  std::map<std::string, std::vector<int>> collision_meshes;  // per link, in order
};

// The numbers of attribute `attr` of e (`count` of them, space separated), each finite and, with
// `positive`, above 0: anything else is an InputError naming the file, line, element and
// attribute. urdfdom drops a geometry it cannot parse without a word, which would leave a link
// with no collision geometry, never checked; a NaN mass or a zero speed limit it keeps.
std::vector<double> checkedNumbers(const std::string& path, const tinyxml2::XMLElement* e,
                                   const char* attr, int count, bool positive,
                                   const std::string& owner) {
  const char* text = e->Attribute(attr);
  const std::string where = placeIn(path, e->GetLineNum()) + ": " + owner + " <" + e->Name() +
                            "> attribute '" + attr + "'";
  if (!text) throw InputError(where + " is missing");
  std::vector<double> out;
  std::istringstream in(text);
  std::string word;
  while (in >> word) {
    char* end = nullptr;
    const double v = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0' || !std::isfinite(v) || (positive && !(v > 0.0))) {
      throw InputError(where + ": expected " + std::to_string(count) +
                       (positive ? " positive" : "") + " finite number" + (count > 1 ? "s" : "") +
                       ", got '" + text + "'");
    }
    out.push_back(v);
  }
  if (static_cast<int>(out.size()) != count) {
    throw InputError(where + ": expected " + std::to_string(count) + " number" +
                     (count > 1 ? "s" : "") + ", got '" + text + "'");
  }
  return out;
}

// The physical numbers of a link: collision primitive sizes, mesh scales, mass and inertia.
void checkLinkNumbers(const std::string& path, const tinyxml2::XMLElement* link,
                      const std::string& name) {
  const std::string owner = "link '" + name + "'";
  for (auto* c = link->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision")) {
    const auto* g = c->FirstChildElement("geometry");
    if (!g) continue;
    if (const auto* e = g->FirstChildElement("box"))
      checkedNumbers(path, e, "size", 3, true, owner);
    if (const auto* e = g->FirstChildElement("cylinder")) {
      checkedNumbers(path, e, "radius", 1, true, owner);
      checkedNumbers(path, e, "length", 1, true, owner);
    }
    if (const auto* e = g->FirstChildElement("sphere")) {
      checkedNumbers(path, e, "radius", 1, true, owner);
    }
    if (const auto* e = g->FirstChildElement("mesh"); e && e->Attribute("scale")) {
      checkedNumbers(path, e, "scale", 3, true, owner);
    }
  }
  const auto* inertial = link->FirstChildElement("inertial");
  if (!inertial) return;
  if (const auto* m = inertial->FirstChildElement("mass")) {
    checkedNumbers(path, m, "value", 1, true, owner);
  }
  if (const auto* i = inertial->FirstChildElement("inertia")) {
    double v[6];
    const char* names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
    for (int k = 0; k < 6; ++k) v[k] = checkedNumbers(path, i, names[k], 1, false, owner)[0];
    Mat3 I;
    I << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
    const Vec3 eig = Eigen::SelfAdjointEigenSolver<Mat3>(I).eigenvalues();
    if (!(eig.minCoeff() > 0.0)) {
      throw InputError(placeIn(path, i->GetLineNum()) + ": " + owner +
                       " <inertia>: expected a positive definite inertia, its smallest principal "
                       "moment is " +
                       std::to_string(eig.minCoeff()));
    }
  }
}

// A joint's <limit>: finite bounds, a positive, finite speed, an effort of 0 or more.
void checkJointNumbers(const std::string& path, const tinyxml2::XMLElement* joint,
                       const std::string& name) {
  const auto* limit = joint->FirstChildElement("limit");
  if (!limit) return;
  const std::string owner = "joint '" + name + "'";
  for (const char* attr : {"lower", "upper"}) {
    if (limit->Attribute(attr)) checkedNumbers(path, limit, attr, 1, false, owner);
  }
  const char* type = joint->Attribute("type");
  if (type && std::string(type) != "fixed" && std::string(type) != "floating" &&
      std::string(type) != "planar") {
    checkedNumbers(path, limit, "velocity", 1, true, owner);
    // ROS-Industrial's URDFs write effort="0" where the maker states none: 0 is "unknown".
    if (limit->Attribute("effort") &&
        checkedNumbers(path, limit, "effort", 1, false, owner)[0] < 0.0) {
      throw InputError(placeIn(path, limit->GetLineNum()) + ": " + owner +
                       " <limit> attribute 'effort': expected a finite number, 0 or more, got '" +
                       limit->Attribute("effort") + "'");
    }
  }
}

// The joints must make a tree: one parent joint per link and no cycle (urdfdom keeps the last
// of two parents, and a cycle would send the chain search round it forever).
void checkTree(const std::string& path, const tinyxml2::XMLElement* robot) {
  struct Parent {
    std::string link, joint;
    int line = 0;
  };
  std::map<std::string, Parent> parent_of;
  for (auto* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    const auto* parent = e->FirstChildElement("parent");
    const auto* child = e->FirstChildElement("child");
    const char* name = e->Attribute("name");
    if (!parent || !child || !name || !parent->Attribute("link") || !child->Attribute("link")) {
      continue;  // urdfdom names what is missing
    }
    const std::string c = child->Attribute("link");
    const auto [it, added] =
        parent_of.emplace(c, Parent{parent->Attribute("link"), name, e->GetLineNum()});
    if (!added) {
      throw InputError(placeIn(path, e->GetLineNum()) + ": link '" + c +
                       "' has two parent joints, '" + it->second.joint + "' (line " +
                       std::to_string(it->second.line) + ") and '" + name +
                       "': a URDF's joints must make a tree");
    }
  }
  for (const auto& [start, first] : parent_of) {
    std::string at = start;
    for (std::size_t steps = 0; parent_of.count(at); ++steps) {
      if (steps > parent_of.size()) {
        const Parent& p = parent_of.at(start);
        throw InputError(placeIn(path, p.line) + ": joint '" + p.joint + "': link '" + start +
                         "' is its own ancestor: the joints make a cycle, not a tree");
      }
      at = parent_of.at(at).link;
    }
  }
}

XmlLines parseXml(const std::string& path, const std::string& text) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw InputError(placeIn(path, doc.ErrorLineNum()) + ": malformed XML: " + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw InputError(path + ": not a URDF: expected a <robot> root element");
  XmlLines lines;
  checkTree(path, robot);
  for (auto* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const char* name = e->Attribute("name");
    if (!name) continue;
    if (std::string(e->Name()) == "joint") {
      lines.joints[name] = e->GetLineNum();
      checkJointNumbers(path, e, name);
    }
    if (std::string(e->Name()) != "link") continue;
    lines.links[name] = e->GetLineNum();
    checkLinkNumbers(path, e, name);
    for (auto* c = e->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision")) {
      const auto* geometry = c->FirstChildElement("geometry");
      const auto* mesh = geometry ? geometry->FirstChildElement("mesh") : nullptr;
      lines.collision_meshes[name].push_back(mesh ? mesh->GetLineNum() : c->GetLineNum());
    }
  }
  return lines;
}

// urdfdom reports through console_bridge; keep its messages for our own error.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  CapturedLog() { console_bridge::useOutputHandler(this); }
  ~CapturedLog() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      text_ += (text_.empty() ? "" : "; ") + text;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

Iso3 toIso3(const urdf::Pose& pose) {
  Iso3 X = Iso3::Identity();
  const auto& r = pose.rotation;
  X.linear() = Quat(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
  X.translation() = Vec3(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

std::string lowerExtension(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

struct Loader {
  std::string path;
  const UrdfOptions& options;
  XmlLines lines;
  urdf::ModelInterfaceSharedPtr model;
  PackageResolver resolver;

  std::string at(int line) const { return placeIn(path, line); }
  std::string atLink(const std::string& link) const {
    auto it = lines.links.find(link);
    return at(it == lines.links.end() ? 0 : it->second);
  }
  std::string atJoint(const std::string& joint) const {
    auto it = lines.joints.find(joint);
    return at(it == lines.joints.end() ? 0 : it->second);
  }

  urdf::LinkConstSharedPtr requireLink(const std::string& name, const char* role) const {
    auto link = model->getLink(name);
    if (!link) throw InputError(path + ": " + role + " link '" + name + "' is not in the URDF");
    return link;
  }

  // tool0 if it hangs below the base, else the one leaf with the most joints above it.
  std::string defaultTip(const urdf::LinkConstSharedPtr& base) const {
    std::vector<std::pair<std::string, int>> leaves;
    bool has_tool0 = false;
    std::vector<std::pair<urdf::LinkConstSharedPtr, int>> stack = {{base, 0}};
    while (!stack.empty()) {
      auto [link, depth] = stack.back();
      stack.pop_back();
      if (link->name == "tool0") has_tool0 = true;
      if (link->child_links.empty()) leaves.emplace_back(link->name, depth);
      for (const auto& child : link->child_links) stack.emplace_back(child, depth + 1);
    }
    if (has_tool0) return "tool0";
    int deepest = 0;
    for (const auto& leaf : leaves) deepest = std::max(deepest, leaf.second);
    std::vector<std::string> candidates;
    for (const auto& leaf : leaves) {
      if (leaf.second == deepest) candidates.push_back(leaf.first);
    }
    if (candidates.size() != 1) {
      std::sort(candidates.begin(), candidates.end());
      std::string list;
      for (const auto& c : candidates) list += (list.empty() ? "" : ", ") + c;
      throw InputError(path + ": the tip link is ambiguous: no 'tool0' and " +
                       std::to_string(candidates.size()) + " deepest leaves below '" + base->name +
                       "' (" + list + "); name one with --tip");
    }
    return candidates.front();
  }

  // The joints from base to tip, in order. Throws when the tip does not hang below the base.
  std::vector<urdf::JointConstSharedPtr> chainJoints(const std::string& base,
                                                     const std::string& tip) const {
    std::vector<urdf::JointConstSharedPtr> joints;
    for (auto link = model->getLink(tip); link->name != base; link = link->getParent()) {
      if (!link->getParent()) {
        throw InputError(path + ": no chain from base link '" + base + "' to tip link '" + tip +
                         "': '" + tip + "' does not hang below '" + base + "'");
      }
      joints.push_back(link->parent_joint);
    }
    std::reverse(joints.begin(), joints.end());
    return joints;
  }

  JointLimits limitsOf(const urdf::Joint& joint) const {
    JointLimits lim;
    if (joint.limits) {
      lim.velocity = joint.limits->velocity;
      lim.effort = joint.limits->effort;
      lim.lower = joint.limits->lower;
      lim.upper = joint.limits->upper;
    }
    if (joint.type == urdf::Joint::CONTINUOUS) {
      lim.bounded = false;
      lim.lower = -std::numeric_limits<double>::infinity();
      lim.upper = std::numeric_limits<double>::infinity();
    } else if (!joint.limits) {
      throw InputError(atJoint(joint.name) + ": joint '" + joint.name +
                       "' has no <limit>: revolute and prismatic joints need lower and upper");
    } else if (lim.lower > lim.upper) {
      throw InputError(atJoint(joint.name) + ": joint '" + joint.name + "' has lower limit " +
                       std::to_string(lim.lower) + " above upper limit " +
                       std::to_string(lim.upper));
    }
    return lim;
  }

  ConvexUnion collisionOf(const urdf::Link& link, std::vector<CollisionSource>& sources) const {
    ConvexUnion out;
    const auto& mesh_lines = lines.collision_meshes.count(link.name)
                                 ? lines.collision_meshes.at(link.name)
                                 : std::vector<int>{};
    for (std::size_t i = 0; i < link.collision_array.size(); ++i) {
      const auto& collision = link.collision_array[i];
      if (!collision || !collision->geometry) continue;
      const int line = i < mesh_lines.size() ? mesh_lines[i] : lines.links.at(link.name);
      const Iso3 X_LC = toIso3(collision->origin);
      const double tol = options.primitive_tolerance_m;
      CollisionSource source;
      const urdf::Geometry& g = *collision->geometry;
      try {
        switch (g.type) {
          case urdf::Geometry::BOX: {
            const auto& box = static_cast<const urdf::Box&>(g);
            source.kind = "box";
            out.pieces.push_back(makeBox(Vec3(box.dim.x, box.dim.y, box.dim.z), X_LC));
            break;
          }
          case urdf::Geometry::CYLINDER: {
            const auto& cyl = static_cast<const urdf::Cylinder&>(g);
            source.kind = "cylinder";
            out.pieces.push_back(makeCylinder(cyl.radius, cyl.length, tol, X_LC));
            break;
          }
          case urdf::Geometry::SPHERE: {
            source.kind = "sphere";
            out.pieces.push_back(makeSphere(static_cast<const urdf::Sphere&>(g).radius, tol, X_LC));
            break;
          }
          case urdf::Geometry::MESH: {
            const auto& mesh = static_cast<const urdf::Mesh&>(g);
            source.kind = "mesh";
            source.file = meshFile(link.name, mesh.filename, line);
            TriangleMesh tri = readStl(source.file);
            const Vec3 scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
            for (Vec3& v : tri.vertices) v = v.cwiseProduct(scale);
            tri.weld();
            ConvexPiecesReport report;
            ConvexUnion pieces = convexPieces(tri, options.decomposition, &report);
            source.concavity = report.concavity;
            source.closed = report.closed;
            for (auto& piece : pieces.pieces) out.pieces.push_back(piece.transformed(X_LC));
            source.pieces = static_cast<int>(pieces.pieces.size());
            break;
          }
        }
      } catch (const std::invalid_argument& e) {
        throw InputError(at(line) + ": link '" + link.name + "' collision " + source.kind + ": " +
                         e.what());
      }
      if (source.pieces == 0) source.pieces = 1;
      sources.push_back(source);
    }
    return out;
  }

  std::string meshFile(const std::string& link, const std::string& uri, int line) const {
    const std::string ext = lowerExtension(uri);
    if (ext != ".stl") {
      throw InputError(at(line) + ": link '" + link + "' collision mesh '" + uri +
                       "': unsupported mesh format '" + ext + "' (expected STL, binary or ASCII)");
    }
    const std::string file = resolver.resolve(uri);
    if (file.empty()) {
      throw InputError(at(line) + ": link '" + link + "' collision mesh '" + uri +
                       "' not found (searched " + resolver.describeSearch() + ")");
    }
    return file;
  }

  std::vector<std::string> missingVisuals(const urdf::Link& link) const {
    std::vector<std::string> missing;
    for (const auto& visual : link.visual_array) {
      if (!visual || !visual->geometry || visual->geometry->type != urdf::Geometry::MESH) continue;
      const auto& mesh = static_cast<const urdf::Mesh&>(*visual->geometry);
      if (resolver.resolve(mesh.filename).empty()) missing.push_back(mesh.filename);
    }
    return missing;
  }
};

std::string readText(const std::string& path) {
  return readInputFile(path, "URDF file");
}

// urdfdom's model of the text, or an InputError with what urdfdom said against it.
urdf::ModelInterfaceSharedPtr parseModel(const std::string& path, const std::string& text) {
  CapturedLog log;
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  if (!model) {
    throw InputError(path + ": not a valid URDF: " +
                     (log.text().empty() ? std::string("urdfdom rejected it") : log.text()));
  }
  return model;
}

// The chain's movable joints, in ZRP form, appended to `chain`; fixed joints fold into the home
// poses. Returns each movable joint's index in the chain, by name.
std::map<std::string, int> addChainJoints(const Loader& L, const std::string& base,
                                          const std::string& tip, KinematicChain& chain) {
  std::map<std::string, int> chain_index;  // joint name -> index in the chain
  for (const auto& joint : L.chainJoints(base, tip)) {
    if (joint->type == urdf::Joint::FIXED) continue;
    if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS &&
        joint->type != urdf::Joint::PRISMATIC) {
      throw InputError(L.atJoint(joint->name) + ": joint '" + joint->name +
                       "' on the chain is of an unsupported type (expected revolute, continuous, "
                       "prismatic or fixed)");
    }
    chain_index[joint->name] = chain.dof();
    ZrpJoint z;
    z.name = joint->name;
    z.type = joint->type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
    z.limits = L.limitsOf(*joint);
    chain.joints.push_back(z);
  }
  return chain_index;
}

// A link as the walk reaches it: its collision pieces, mass properties and missing visuals.
RobotLink makeLink(const Loader& L, const urdf::Link& urdf_link, int moved_by, const Iso3& X_BL0) {
  RobotLink link;
  link.name = urdf_link.name;
  link.moved_by = moved_by;
  link.X_BL0 = X_BL0;
  link.collision_L = L.collisionOf(urdf_link, link.sources);
  if (const auto& inertial = urdf_link.inertial) {
    // URDF gives the inertia in the <inertial> origin's frame; turn it into the link's axes.
    const Iso3 X_LI = toIso3(inertial->origin);
    Mat3 I_I;
    I_I << inertial->ixx, inertial->ixy, inertial->ixz, inertial->ixy, inertial->iyy, inertial->iyz,
        inertial->ixz, inertial->iyz, inertial->izz;
    link.mass_kg = inertial->mass;
    link.p_LCm = X_LI.translation();
    link.I_Cm_L = X_LI.linear() * I_I * X_LI.linear().transpose();
  }
  link.missing_visual_meshes = L.missingVisuals(urdf_link);
  return link;
}

// The links of the robot, from the base through chain and fixed joints, each with the chain
// joint that moves it; sets the chain joints' axes and frames and the tip's home pose.
void walkTree(const Loader& L, const urdf::LinkConstSharedPtr& base, const std::string& tip_name,
              const std::map<std::string, int>& chain_index, RobotModel& robot) {
  // Walk the tree from the base through chain and fixed joints: every link reached moves with
  // the last chain joint above it. Home poses X_BL0 compose URDF joint origins at q = 0.
  struct Item {
    urdf::LinkConstSharedPtr link;
    int moved_by;
    Iso3 X_BL0;
  };
  std::vector<Item> stack = {{base, -1, Iso3::Identity()}};
  while (!stack.empty()) {
    Item item = stack.back();
    stack.pop_back();
    robot.links.push_back(makeLink(L, *item.link, item.moved_by, item.X_BL0));
    for (const auto& joint : item.link->child_joints) {
      const Iso3 X_BJ = item.X_BL0 * toIso3(joint->parent_to_joint_origin_transform);
      int moved_by = item.moved_by;
      if (auto it = chain_index.find(joint->name); it != chain_index.end()) {
        ZrpJoint& z = robot.chain.joints[it->second];
        const Vec3 axis(joint->axis.x, joint->axis.y, joint->axis.z);
        if (axis.norm() < 1e-12) {
          throw InputError(L.atJoint(joint->name) + ": joint '" + joint->name +
                           "' has a zero axis");
        }
        z.u_B = X_BJ.linear() * axis.normalized();
        z.b_B = X_BJ.translation();
        robot.joint_frames[it->second] = {item.link->name, joint->child_link_name, item.X_BL0, X_BJ,
                                          axis.normalized()};
        moved_by = it->second;
      } else if (joint->type != urdf::Joint::FIXED) {
        continue;  // a branch off the chain that moves on its own is not part of this robot
      }
      stack.push_back({L.model->getLink(joint->child_link_name), moved_by, X_BJ});
      if (joint->child_link_name == tip_name) robot.chain.X_BT0 = X_BJ;
    }
  }
}

}  // namespace

RobotModel loadUrdfRobot(const std::string& path, const UrdfOptions& options) {
  const std::string text = readText(path);
  Loader L{path, options, parseXml(path, text), nullptr,
           PackageResolver(path, options.package_paths, options.use_ros_package_path)};
  L.model = parseModel(path, text);
  const auto root = L.model->getRoot();
  const auto base = options.base_link.empty() ? root : L.requireLink(options.base_link, "base");
  const std::string tip_name = options.tip_link.empty() ? L.defaultTip(base) : options.tip_link;
  L.requireLink(tip_name, "tip");

  RobotModel robot;
  robot.name = L.model->getName();
  robot.source_file = path;
  robot.chain.base_link = base->name;
  robot.chain.tip_link = tip_name;

  // The chain's movable joints, in ZRP form; fixed joints fold into the home poses.
  const std::map<std::string, int> chain_index =
      addChainJoints(L, base->name, tip_name, robot.chain);
  robot.joint_frames.resize(robot.chain.joints.size());
  walkTree(L, base, tip_name, chain_index, robot);
  if (tip_name == base->name) robot.chain.X_BT0 = Iso3::Identity();
  std::stable_sort(robot.links.begin(), robot.links.end(),
                   [](const RobotLink& a, const RobotLink& b) { return a.moved_by < b.moved_by; });
  return robot;
}

}  // namespace props
