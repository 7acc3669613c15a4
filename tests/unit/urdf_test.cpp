// Loading robots from URDF (twin/urdf): chains, ZRP tables, link geometry, and the errors a user
// gets for bad files. Messages are pinned: they are part of the interface.

#include "twin/urdf/urdf_loader.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "twin/core/error.h"
#include "twin/core/tool_mount.h"
#include "twin/urdf/package_resolver.h"

namespace props {
namespace {

namespace fs = std::filesystem;
const std::string kSource = PROPS_SOURCE_DIR;
const std::string kData = PROPS_TEST_DATA;
const std::string kNachi = kSource + "/models/robots/nachi7601/urdf/nachi7601.urdf";
const std::string kIrb =
    kSource + "/models/robots/ros-industrial_abb/abb_irb2400_support/urdf/irb2400.urdf";

std::string errorOf(const std::string& path, UrdfOptions options = {}) {
  try {
    loadUrdfRobot(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Urdf, NachiChainAndOffsetWrist) {
  const RobotModel r = loadUrdfRobot(kNachi);
  EXPECT_EQ(r.name, "nachi7601");
  EXPECT_EQ(r.chain.base_link, "base_link");
  EXPECT_EQ(r.chain.tip_link, "tool0");
  ASSERT_EQ(r.chain.dof(), 6);
  EXPECT_LT((r.chain.joints[1].u_B - Vec3::UnitY()).norm(), 1e-15);
  EXPECT_LT((r.chain.joints[1].b_B - Vec3(0.17, 0, 0.55)).norm(), 1e-15);
  const WristAxisDistances w = wristAxisDistances(r.chain);
  EXPECT_NEAR(w.d45, 0.035, 1e-12);
  EXPECT_NEAR(w.d56, 0.020, 1e-12);
  EXPECT_NEAR(w.d46, std::hypot(0.025, 0.055), 1e-12);
  EXPECT_FALSE(w.spherical(1e-3));
  // tool0 is folded in: the tip at zero carries the fixed joint's rotation (z along base x).
  EXPECT_LT((r.chain.X_BT0.linear() * Vec3::UnitZ() - Vec3::UnitX()).norm(), 1e-15);
  EXPECT_NEAR(r.chain.joints[5].limits.upper, 6.2832, 1e-12);
  EXPECT_NEAR(r.chain.joints[0].limits.velocity, 2.8798, 1e-12);
}

TEST(Urdf, NachiLinksAreBoxesAndPyramids) {
  const RobotModel r = loadUrdfRobot(kNachi);
  std::size_t pieces = 0;
  for (const RobotLink& link : r.links) {
    pieces += link.collision_L.pieces.size();
    for (const auto& piece : link.collision_L.pieces) {
      EXPECT_LE(piece.planes().size(), 6u) << link.name;  // a box or a (truncated) pyramid
    }
  }
  EXPECT_EQ(pieces, 11u);
  // Links come in chain order, each moved by the joints before it.
  for (std::size_t i = 1; i < r.links.size(); ++i)
    EXPECT_LE(r.links[i - 1].moved_by, r.links[i].moved_by);
}

TEST(Urdf, InertialsAreReadIntoTheLinkFrame) {
  // Mass, centre of mass and inertia from <inertial>; a rotated inertial origin turns the
  // inertia into the link's axes (here a quarter turn about z swaps ixx and iyy).
  const RobotModel r = loadUrdfRobot(kNachi);
  const RobotLink* link_1 = nullptr;
  for (const RobotLink& l : r.links) link_1 = l.name == "link_1" ? &l : link_1;
  ASSERT_NE(link_1, nullptr);
  EXPECT_DOUBLE_EQ(link_1->mass_kg, 80.0);
  EXPECT_LT((link_1->p_LCm - Vec3(0.05, 0, 0.12)).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(link_1->I_Cm_L(1, 1), 1.8);
  const fs::path path = fs::temp_directory_path() / "props_inertial.urdf";
  std::ofstream(path) << R"(<robot name="r">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>
      <mass value="2.5"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/>
    </inertial>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>)";
  const RobotModel a = loadUrdfRobot(path.string());
  ASSERT_EQ(a.links.size(), 2u);
  EXPECT_EQ(a.links[0].mass_kg, 0.0);  // no <inertial>
  EXPECT_DOUBLE_EQ(a.links[1].mass_kg, 2.5);
  EXPECT_LT((a.links[1].p_LCm - Vec3(0.1, 0.2, 0.3)).norm(), 1e-15);
  EXPECT_NEAR(a.links[1].I_Cm_L(0, 0), 2.0, 1e-12);
  EXPECT_NEAR(a.links[1].I_Cm_L(1, 1), 1.0, 1e-12);
  EXPECT_NEAR(a.links[1].I_Cm_L(2, 2), 3.0, 1e-12);
  EXPECT_NEAR(a.links[1].I_Cm_L(0, 1), 0.0, 1e-12);
}

TEST(Urdf, RealRobotWithMissingVisualMeshesLoads) {
  const RobotModel r = loadUrdfRobot(kIrb);
  EXPECT_EQ(r.chain.dof(), 6);
  EXPECT_TRUE(wristAxisDistances(r.chain).spherical(1e-9));
  std::size_t missing = 0, meshes = 0;
  for (const RobotLink& link : r.links) {
    missing += link.missing_visual_meshes.size();
    for (const auto& s : link.sources) meshes += s.kind == "mesh";
  }
  EXPECT_EQ(missing, 7u);  // the .dae visual meshes are not shipped: tolerated
  EXPECT_EQ(meshes, 7u);
}

TEST(Urdf, TipBaseChoiceAndPrismaticAxes) {
  UrdfOptions o;
  o.tip_link = "right_link";
  const RobotModel r = loadUrdfRobot(kData + "/two_arms.urdf", o);
  ASSERT_EQ(r.chain.dof(), 1);
  EXPECT_EQ(r.chain.joints[0].type, JointType::kPrismatic);
  EXPECT_NEAR(r.chain.joints[0].u_B.norm(), 1.0, 1e-15);  // axis (1 1 0) is normalised
  // The other arm's link moves by its own joint: not part of this robot.
  for (const RobotLink& link : r.links) EXPECT_NE(link.name, "left_link");
  // Cylinder and sphere become polyhedra.
  const RobotLink& right = r.links.back();
  EXPECT_EQ(right.name, "right_link");
  EXPECT_EQ(right.collision_L.pieces.size(), 2u);
}

// A two-link URDF with `link_body` inside link "arm" and `limit` as the joint's <limit>.
std::string urdfWith(const std::string& name, const std::string& link_body,
                     const std::string& limit) {
  const fs::path path = fs::temp_directory_path() / ("props_values_" + name + ".urdf");
  std::ofstream(path) << "<robot name=\"r\">\n  <link name=\"base\"/>\n  <link name=\"arm\">\n"
                      << link_body << "\n  </link>\n"
                      << "  <joint name=\"j\" type=\"revolute\">\n"
                      << "    <parent link=\"base\"/><child link=\"arm\"/><axis xyz=\"0 0 1\"/>\n"
                      << "    " << limit << "\n  </joint>\n</robot>\n";
  return path.string();
}

TEST(Urdf, NumbersThatAreNotPhysicalAreErrorsNamingTheLineAndAttribute) {
  // urdfdom drops a geometry it cannot parse without a word (the link would have no collision
  // geometry, never checked) and keeps a NaN mass or a zero speed limit: each is refused here.
  const std::string limit = R"(<limit lower="-1" upper="1" effort="0" velocity="1"/>)";
  const std::string box =
      R"(<collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>)";
  const std::string ok = urdfWith("ok", box, limit);
  EXPECT_EQ(loadUrdfRobot(ok).links.at(1).collision_L.pieces.size(), 1u);  // effort 0: unknown
  struct Case {
    const char* name;
    std::string body, limit, expected;
  };
  const std::vector<Case> cases = {
      {"nan_box", R"(<collision><geometry><box size="nan 0.1 0.1"/></geometry></collision>)", limit,
       ":4: link 'arm' <box> attribute 'size': expected 3 positive finite numbers, got 'nan 0.1 "
       "0.1'"},
      {"two_box", R"(<collision><geometry><box size="0.1 0.1"/></geometry></collision>)", limit,
       ":4: link 'arm' <box> attribute 'size': expected 3 numbers, got '0.1 0.1'"},
      {"flat_cylinder",
       R"(<collision><geometry><cylinder radius="0" length="0.2"/></geometry></collision>)", limit,
       "<cylinder> attribute 'radius': expected 1 positive finite number, got '0'"},
      {"sphere", R"(<collision><geometry><sphere radius="-0.1"/></geometry></collision>)", limit,
       "<sphere> attribute 'radius'"},
      {"mass",
       R"(<inertial><mass value="0"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>)",
       limit,
       ":4: link 'arm' <mass> attribute 'value': expected 1 positive finite number, got '0'"},
      {"nan_inertia",
       R"(<inertial><mass value="1"/><inertia ixx="nan" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>)",
       limit, "<inertia> attribute 'ixx': expected 1 finite number, got 'nan'"},
      {"indefinite",
       R"(<inertial><mass value="1"/><inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>)",
       limit, "<inertia>: expected a positive definite inertia"},
      {"zero_speed", box, R"(<limit lower="-1" upper="1" effort="1" velocity="0"/>)",
       ":8: joint 'j' <limit> attribute 'velocity': expected 1 positive finite number, got '0'"},
      {"no_speed", box, R"(<limit lower="-1" upper="1" effort="1"/>)",
       "joint 'j' <limit> attribute 'velocity' is missing"},
      {"nan_lower", box, R"(<limit lower="nan" upper="1" effort="1" velocity="1"/>)",
       "joint 'j' <limit> attribute 'lower': expected 1 finite number, got 'nan'"},
      {"effort", box, R"(<limit lower="-1" upper="1" effort="-5" velocity="1"/>)",
       "attribute 'effort': expected a finite number, 0 or more, got '-5'"},
  };
  for (const Case& c : cases) {
    const std::string path = urdfWith(c.name, c.body, c.limit);
    const std::string e = errorOf(path);
    EXPECT_TRUE(has(e, path)) << c.name << ": " << e;
    EXPECT_TRUE(has(e, c.expected)) << c.name << ": " << e;
  }
}

TEST(Urdf, JointsThatDoNotMakeATreeAreRefusedBeforeTheChainIsSearched) {
  // A link with two parents (urdfdom keeps one; the chain search then went round forever) and a
  // cycle beside the tree (urdfdom finds its one root and says nothing).
  const std::string limit =
      R"(<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>)";
  auto joint = [&](const char* name, const char* parent, const char* child) {
    return std::string("  <joint name=\"") + name + "\" type=\"revolute\"><parent link=\"" +
           parent + "\"/><child link=\"" + child + "\"/>" + limit + "</joint>\n";
  };
  const fs::path two = fs::temp_directory_path() / "props_two_parents.urdf";
  std::ofstream(two)
      << "<robot name=\"r\">\n  <link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\n"
      << joint("ab", "a", "b") << joint("bc", "b", "c") << joint("cb", "c", "b") << "</robot>\n";
  UrdfOptions tip_c;
  tip_c.tip_link = "c";
  const std::string e2 = errorOf(two.string(), tip_c);
  EXPECT_TRUE(has(e2,
                  "props_two_parents.urdf:5: link 'b' has two parent joints, 'ab' (line 3) "
                  "and 'cb': a URDF's joints must make a tree"))
      << e2;
  const fs::path cycle = fs::temp_directory_path() / "props_cycle.urdf";
  std::ofstream(cycle)
      << "<robot name=\"r\">\n  <link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>"
      << "<link name=\"d\"/>\n"
      << joint("ab", "a", "b") << joint("cd", "c", "d") << joint("dc", "d", "c") << "</robot>\n";
  UrdfOptions tip_d;
  tip_d.tip_link = "d";
  const std::string ec = errorOf(cycle.string(), tip_d);
  EXPECT_TRUE(has(ec, "the joints make a cycle, not a tree")) << ec;
  EXPECT_TRUE(has(ec, "props_cycle.urdf:")) << ec;
}

TEST(Urdf, MissingCollisionMeshNamesFileLineLinkAndUri) {
  const std::string e = errorOf(kData + "/missing_mesh.urdf");
  EXPECT_TRUE(has(
      e,
      "missing_mesh.urdf:13: link 'link_1' collision mesh 'meshes/does_not_exist.stl' not found"))
      << e;
}

TEST(Urdf, MalformedXmlNamesTheLine) {
  const std::string e = errorOf(kData + "/malformed.urdf");
  EXPECT_TRUE(has(e, "malformed.urdf:")) << e;
  EXPECT_TRUE(has(e, "malformed XML")) << e;
}

TEST(Urdf, NoChainBetweenBaseAndTip) {
  UrdfOptions o;
  o.base_link = "link_3";
  o.tip_link = "link_1";
  EXPECT_TRUE(has(errorOf(kNachi, o), "no chain from base link 'link_3' to tip link 'link_1'"));
  o.base_link = "no_such_link";
  EXPECT_TRUE(has(errorOf(kNachi, o), "base link 'no_such_link' is not in the URDF"));
}

TEST(Urdf, AmbiguousDefaultTipListsCandidates) {
  const std::string e = errorOf(kData + "/two_arms.urdf");
  EXPECT_TRUE(has(e, "the tip link is ambiguous")) << e;
  EXPECT_TRUE(has(e, "(left_link, right_link)")) << e;
}

TEST(Urdf, UnsupportedMeshFormatAndJointType) {
  EXPECT_TRUE(has(errorOf(kData + "/dae_mesh.urdf"),
                  "dae_mesh.urdf:6: link 'base_link' collision mesh "
                  "'meshes/base.dae': unsupported mesh format '.dae'"));
  EXPECT_TRUE(has(errorOf(kData + "/floating.urdf"),
                  "floating.urdf:4: joint 'free' on the chain is of an unsupported type"));
}

TEST(Urdf, MissingFileAndNotARobot) {
  EXPECT_TRUE(has(errorOf(kData + "/no_such.urdf"),
                  "no_such.urdf: cannot open the URDF file: no such file"));
  EXPECT_TRUE(has(errorOf(kData + "/unknown_key.yaml"), "malformed XML"));
}

// A URDF outside its package tree finds its meshes through --package-path or ROS_PACKAGE_PATH.
TEST(Urdf, PackagePathsResolvePackageUris) {
  const fs::path dir = fs::temp_directory_path() / "props_urdf_pkg";
  fs::create_directories(dir);
  const fs::path copy = dir / "irb2400.urdf";
  fs::copy_file(kIrb, copy, fs::copy_options::overwrite_existing);
  UrdfOptions o;
  o.use_ros_package_path = false;
  const std::string e = errorOf(copy.string(), o);
  EXPECT_TRUE(
      has(e, "package://abb_irb2400_support/meshes/irb2400/collision/base_link.stl' not found"))
      << e;
  o.package_paths = {kSource + "/models/robots"};  // crawled: the package sits two levels down
  EXPECT_EQ(loadUrdfRobot(copy.string(), o).chain.dof(), 6);
  ::setenv("ROS_PACKAGE_PATH", (kSource + "/models/robots/ros-industrial_abb").c_str(), 1);
  UrdfOptions env;
  EXPECT_EQ(loadUrdfRobot(copy.string(), env).chain.dof(), 6);
  ::unsetenv("ROS_PACKAGE_PATH");
}

TEST(PackageResolver, RelativeAndFileUris) {
  const PackageResolver r(kNachi, {}, false);
  EXPECT_TRUE(has(r.resolve("../meshes/base_pyramid.stl"), "nachi7601/meshes/base_pyramid.stl"));
  EXPECT_TRUE(has(r.resolve("package://nachi7601/meshes/base_pyramid.stl"),
                  "nachi7601/meshes/base_pyramid.stl"));
  EXPECT_EQ(r.resolve("file://" + kNachi), fs::path(kNachi).lexically_normal().string());
  EXPECT_EQ(r.resolve("package://no_such_package/x.stl"), "");
}

TEST(ToolMount, AToolThatDoesNotLeaveTheFlangeIsNamedWithTheMountToUse) {
  // Every robot here with a tool0, the tool on it unturned, points it out of the flange; on the
  // KR 6's `flange` link (x out, KUKA's convention) and on the MH5's last link (it has no tool0;
  // x out) the same mount stands at 90 degrees, and the mount the warning names turns it out.
  Tool tool;
  tool.name = "spindle";
  for (const char* urdf :
       {"/models/robots/nachi7601/urdf/nachi7601.urdf",
        "/models/robots/ros-industrial_abb/abb_irb2400_support/urdf/irb2400.urdf",
        "/models/robots/ros-industrial_fanuc/fanuc_m10ia_support/urdf/m10ia.urdf",
        "/models/robots/ros-industrial_kuka_experimental/kuka_kr6_support/urdf/kr6r900sixx.urdf",
        "/models/robots/ros-industrial_universal_robot/ur_description/urdf/ur5.urdf"}) {
    const RobotModel r = loadUrdfRobot(kSource + urdf);
    const auto c = checkToolMount(r, tool);
    ASSERT_TRUE(c) << urdf;
    EXPECT_LT(c->angle_rad, 1e-6) << urdf;
    EXPECT_EQ(toolMountWarning(r, tool), "") << urdf;
  }
  UrdfOptions o;
  o.tip_link = "flange";
  const RobotModel kuka =
      loadUrdfRobot(kSource +
                        "/models/robots/ros-industrial_kuka_experimental/kuka_kr6_support/urdf/"
                        "kr6r900sixx.urdf",
                    o);
  const std::string w = toolMountWarning(kuka, tool);
  EXPECT_NE(w.find("tool 'spindle' points 90 degrees away"), std::string::npos) << w;
  EXPECT_NE(w.find("tool.mount.rpy_deg: [0, 90, 0]"), std::string::npos) << w;
  tool.X_FT.linear() = rotationFromRpy(Vec3(0, M_PI / 2, 0));
  EXPECT_EQ(toolMountWarning(kuka, tool), "");
  EXPECT_LT(checkToolMount(kuka, tool)->angle_rad, 1e-9);
  tool.X_FT = Iso3::Identity();
  const RobotModel mh5 = loadUrdfRobot(
      kSource + "/models/robots/ros-industrial_motoman/motoman_mh5_support/urdf/mh5.urdf");
  EXPECT_NE(toolMountWarning(mh5, tool).find("rpy_deg: [0, 90, 0]"), std::string::npos)
      << toolMountWarning(mh5, tool);
  // rpyFromRotation inverts rotationFromRpy.
  for (const Vec3& rpy : {Vec3(0.3, -0.7, 2.9), Vec3(-3.0, 1.2, -0.4), Vec3(0, 0, 0)}) {
    EXPECT_LT((rpyFromRotation(rotationFromRpy(rpy)) - rpy).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace props
