// The URDF reader (io/urdf_robot.h): links, joints and inertias as the tree
// has them, fixed joints merged, planar and floating joints expanded, and
// one line naming the file and the element for what it cannot read.
#include "io/urdf_robot.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <random>
#include <string>

#include "io/config_error.h"
#include "io/json_archive.h"
#include "io/scenario.h"
#include "models/mechanisms/five_bar.h"
#include "models/tree/tree_shapes.h"

namespace fassmc {
namespace {

// A base, an arm on a revolute joint with a tool fixed to it, and a slider.
const char* const kArm = R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper">
    <inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  </link>
  <link name="tool">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <link name="slider"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/><axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="upper"/><child link="tool"/><origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="tool"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" effort="10" velocity="1"/>
  </joint>
</robot>)";

std::string UrdfErrorOf(const std::string& xml) {
  try {
    ParseUrdfTree(xml, "arm.urdf");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(UrdfRobotTest, ABodyPerMovingJointWithTheFixedLinksMergedIntoIt) {
  const UrdfTree u = ParseUrdfTree(kArm, "arm.urdf");
  EXPECT_EQ(u.name, "arm");
  EXPECT_EQ(u.root, "base");
  ASSERT_EQ(u.tree.num_q(), 2);
  const TreeBody<double>& upper = u.tree.bodies[0];
  EXPECT_EQ(upper.name, "upper");
  EXPECT_EQ(upper.joint, "shoulder");
  EXPECT_EQ(upper.parent, -1);
  EXPECT_EQ(upper.type, TreeJointType::kRevolute);
  EXPECT_NEAR((upper.axis - Vec3<double>::UnitZ()).norm(), 0, 1e-15) << "the axis is normalized";
  EXPECT_TRUE(upper.limited);
  EXPECT_EQ(upper.lower, -1);
  EXPECT_NEAR((upper.X_tree.Origin() - Vec3<double>(0, 0, 0.1)).norm(), 0, 1e-15);
  EXPECT_NEAR(upper.X_tree.Rotation()(1, 0), 1.0, 1e-15) << "rotated by yaw pi/2: x turns into y";
  // The tool's 1 kg at x = 0.4 joins the upper link's 2 kg at x = 0.2.
  EXPECT_DOUBLE_EQ(upper.inertia.m, 3.0);
  EXPECT_NEAR((upper.inertia.h - Vec3<double>(0.8, 0, 0)).norm(), 0, 1e-15);
  // About the body's origin: izz = 0.03 + 2 * 0.2^2 + 1 * 0.4^2.
  EXPECT_NEAR(upper.inertia.I(2, 2), 0.03 + 0.08 + 0.16, 1e-15);
  EXPECT_NEAR(upper.inertia.I(0, 0), 0.01, 1e-15);
  // The slider hangs on the upper link's body, from the tool's frame.
  const TreeBody<double>& slider = u.tree.bodies[1];
  EXPECT_EQ(slider.parent, 0);
  EXPECT_EQ(slider.type, TreeJointType::kPrismatic);
  EXPECT_NEAR((slider.X_tree.Origin() - Vec3<double>(0.4, 0, 0)).norm(), 0, 1e-15);
  EXPECT_EQ(u.links.at("tool").body, 0);
  EXPECT_NEAR((u.links.at("tool").X.Origin() - Vec3<double>(0.4, 0, 0)).norm(), 0, 1e-15);
  EXPECT_EQ(u.links.at("base").body, -1);
  EXPECT_EQ(u.joints.at("slide"), 1);
  EXPECT_EQ(u.joints.count("tool_mount"), 0u) << "a fixed joint moves nothing";
}

// A platform on a planar joint (normal z) and a payload on a floating one.
const char* const kPlanarFloating = R"(<?xml version="1.0"?>
<robot name="pf">
  <link name="ground"/>
  <link name="platform">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="payload"><inertial><mass value="0.1"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="plane" type="planar">
    <parent link="ground"/><child link="platform"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="free" type="floating">
    <parent link="platform"/><child link="payload"/><origin xyz="0 0 0.2"/>
  </joint>
</robot>)";

TEST(UrdfRobotTest, PlanarAndFloatingJointsBecomeChainsOfMasslessBodies) {
  const UrdfTree u = ParseUrdfTree(kPlanarFloating, "pf.urdf");
  ASSERT_EQ(u.tree.num_q(), 3 + 6);
  const auto& b = u.tree.bodies;
  // The plane: two translations normal to z, then the rotation about z, which carries the platform.
  EXPECT_EQ(b[0].type, TreeJointType::kPrismatic);
  EXPECT_EQ(b[1].type, TreeJointType::kPrismatic);
  EXPECT_NEAR(b[0].axis.dot(Vec3<double>::UnitZ()), 0, 1e-15);
  EXPECT_NEAR(b[0].axis.dot(b[1].axis), 0, 1e-15);
  EXPECT_EQ(b[2].type, TreeJointType::kRevolute);
  EXPECT_EQ(b[2].name, "platform");
  EXPECT_EQ(b[0].inertia.m, 0.0) << "the bodies between carry no mass";
  EXPECT_EQ(b[2].inertia.m, 0.5);
  EXPECT_EQ(u.joints.at("plane"), 0);
  // The floating joint: x, y, z, then about z, y, x; the payload on the last.
  for (int k = 3; k < 6; ++k) EXPECT_EQ(b[k].type, TreeJointType::kPrismatic) << k;
  for (int k = 6; k < 9; ++k) EXPECT_EQ(b[k].type, TreeJointType::kRevolute) << k;
  EXPECT_EQ(b[6].axis, Vec3<double>::UnitZ());
  EXPECT_EQ(b[8].axis, Vec3<double>::UnitX());
  EXPECT_EQ(b[8].name, "payload");
  EXPECT_EQ(b[3].parent, 2);
  EXPECT_NEAR((b[3].X_tree.Origin() - Vec3<double>(0, 0, 0.2)).norm(), 0, 1e-15);
  EXPECT_EQ(u.joints.at("free"), 3);
}

// Every complaint is one line that names the file and what is wrong.
TEST(UrdfRobotTest, WhatItCannotReadIsOneLineNamingTheFileAndTheElement) {
  EXPECT_EQ(UrdfErrorOf("<robot"), "arm.urdf: cannot read the URDF: Failed to read Element name") << UrdfErrorOf("<robot");
  std::string zero_axis = kArm;
  zero_axis.replace(zero_axis.find("0 0 2"), 5, "0 0 0");
  EXPECT_EQ(UrdfErrorOf(zero_axis), "arm.urdf: joint \"shoulder\": expected a non-zero axis");
  std::string negative = kArm;
  negative.replace(negative.find("mass value=\"2\""), 14, "mass value=\"-2\"");
  EXPECT_EQ(UrdfErrorOf(negative), "arm.urdf: link \"upper\": expected a mass >= 0 [kg], got -2");
  std::string inertia = kArm;
  inertia.replace(inertia.find("ixx=\"0.01\""), 10, "ixx=\"-0.5\"");
  EXPECT_NE(UrdfErrorOf(inertia).find("arm.urdf: link \"upper\": the inertia"), std::string::npos) << UrdfErrorOf(inertia);
  // A loop written into the URDF (a closure given as a joint).
  std::string cycle = kArm;
  cycle.replace(cycle.find("</robot>"), 8,
                "<joint name=\"loop\" type=\"revolute\"><parent link=\"slider\"/><child link=\"upper\"/>"
                "<limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>");
  EXPECT_EQ(UrdfErrorOf(cycle), "arm.urdf: link \"upper\": reached twice from the root: the joints form a loop "
                                "(give loops as closures in the robot file, docs/urdf.md)");
  // A link no joint joins to the others.
  std::string loose = kArm;
  loose.replace(loose.find("</robot>"), 8, "<link name=\"spare\"/></robot>");
  const std::string e = UrdfErrorOf(loose);
  EXPECT_EQ(e.rfind("arm.urdf: ", 0), 0u) << e;
  EXPECT_NE(e.find("spare"), std::string::npos) << e;
}

TEST(UrdfRobotTest, AFileThatIsNotThereIsNamed) {
  try {
    ReadUrdfTree("/nonexistent/robot.urdf");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent/robot.urdf: ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace fassmc

namespace fassmc {
namespace {

const std::string kFiveBarUrdf = std::string(FASSMC_SOURCE_DIR) + "/experiments/five_bar/five_bar.urdf";

// A robot object of type urdf on the shipped five-bar, with `change` merged in.
nlohmann::json FiveBarRobot(const nlohmann::json& change = nlohmann::json::object()) {
  nlohmann::json r = {{"type", "urdf"},
                      {"urdf", kFiveBarUrdf},
                      {"actuated", {"a1", "a2"}},
                      {"closures", {{{"frames", {"platform", "end_2"}}}}},
                      {"task", {{"link", "platform"}, {"coordinates", {"x", "y"}}}},
                      {"home", {0.0, 0.35}},
                      {"start", {{"a1", 0.87}, {"b1", 1.8}, {"a2", 2.27}, {"b2", -1.8}}},
                      {"gravity", {0, 0, 0}}};
  r.merge_patch(change);
  return r;
}

std::string RobotErrorOf(const nlohmann::json& robot) {
  try {
    ReadRobot(JsonReader(robot, "robot.json", ""));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(UrdfRobotFileTest, TheShippedFiveBarIsTheHandWrittenOne) {
  const RobotParams<double> u = ReadRobot(JsonReader(FiveBarRobot(), "robot.json", ""));
  ASSERT_TRUE(u.tree);
  EXPECT_EQ(u.num_chains(), 2);
  EXPECT_EQ(u.tree->num_q(), 4);
  EXPECT_EQ(u.tree->rows.size(), 2u) << "the planar loop's z row is left out";
  const RobotParams<double> hand = FiveBarPlatform::DefaultParams();
  const ActiveJointModel<FiveBar<double>> h(hand);
  const ActiveJointModel<Urdf2<double>> g(u);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> d(-0.05, 0.05), w(-2, 2);
  Urdf2<double>::Pose qg;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2<double> X = FiveBarPlatform::HomePose() + Vec2<double>(d(rng), d(rng));
    Vec2<double> theta;
    ASSERT_TRUE(h.InverseKinematics(X, &theta));
    FiveBar<double>::Pose qh;
    h.CalcPose(theta, X, &qh);
    ASSERT_TRUE(g.PoseAtTask(X, nullptr, &qg));
    const Vec2<double> dtheta(w(rng), w(rng)), ddtheta(w(rng), w(rng));
    const Vec2<double> tau = h.CalcInverseDynamics(qh, dtheta, ddtheta);
    EXPECT_LT((g.CalcInverseDynamics(qg, dtheta, ddtheta) - tau).norm(), 1e-10 * tau.norm()) << trial;
    EXPECT_LT((g.CalcMassMatrix(qg) - h.CalcMassMatrix(qh)).norm(), 1e-10 * h.CalcMassMatrix(qh).norm()) << trial;
  }
}

// Each thing the robot file names that the URDF does not have, or that
// cannot make a parallel robot, is one line naming the file and the field.
TEST(UrdfRobotFileTest, WhatTheRobotFileGetsWrongIsOneLineNamingTheField) {
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"urdf", "/nonexistent/robot.urdf"}})).rfind("/nonexistent/robot.urdf: ", 0), 0u);
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"actuated", {"a1", "elbow"}}})),
            "robot.json: actuated[1]: no joint \"elbow\" in " + kFiveBarUrdf);
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"actuated", {"a1", "p"}}})),
            "robot.json: actuated[1]: joint \"p\" is fixed: it cannot move, nor be actuated");
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"task", {{"link", "tool"}}}})),
            "robot.json: task.link: no link \"tool\" in " + kFiveBarUrdf);
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"closures", {{{"frames", {"platform", "distal_1"}}}}}})),
            "robot.json: closures[0].frames: links \"platform\" and \"distal_1\" are on the same rigid body: no loop "
            "to close");
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"actuated", {"a1"}}})),
            "robot.json: actuated: the mechanism's mobility is 2 (4 joint coordinates, closures of rank 2), but 1 "
            "joints are actuated");
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"task", {{"coordinates", {"x", "y", "yaw"}}}}, {"home", {0, 0.35, 0}}})),
            "robot.json: task: the mechanism's mobility is 2 (4 joint coordinates, closures of rank 2), but the task "
            "has 3 coordinates");
  const std::string far = RobotErrorOf(FiveBarRobot({{"home", {0.0, 0.9}}}));
  EXPECT_EQ(far.rfind("robot.json: home: the loops cannot be closed at the home pose", 0), 0u) << far;
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"gravity", {0, -9.81}}})),
            "robot.json: gravity: expected 3 numbers (the URDF's base frame) for a urdf robot, got 2");
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"home", {0.0}}})),
            "robot.json: home: expected 2 numbers (one per task coordinate), got 1");
}

// `inertials` replaces a body's inertia from the URDF by the robot file's
// (what identify writes): the tree's body carries it, and the names of the
// robot's dynamic parameters are those of its bodies with mass.
TEST(UrdfRobotFileTest, InertialsReplaceTheUrdfsOnTheLinkTheyName) {
  const RobotParams<double> plain = ReadRobot(JsonReader(FiveBarRobot(), "robot.json", ""));
  const nlohmann::json given = {{"m", 2.5}, {"h", {0.1, -0.2, 0.0}}, {"I", {0.01, 0.001, 0.0, 0.02, 0.0, 0.03}}};
  const RobotParams<double> u = ReadRobot(JsonReader(FiveBarRobot({{"inertials", {{"distal_1", given}}}}), "robot.json", ""));
  int changed = -1;
  for (int i = 0; i < u.tree_values->num_q(); ++i) {
    const SpatialInertia<double>& a = plain.tree_values->tree.bodies[i].inertia;
    const SpatialInertia<double>& b = u.tree_values->tree.bodies[i].inertia;
    if (a.m == b.m && a.h == b.h && a.I == b.I) continue;
    EXPECT_EQ(changed, -1) << "only one body changes";
    changed = i;
    EXPECT_EQ(b.m, 2.5);
    EXPECT_EQ(b.h, Vec3<double>(0.1, -0.2, 0.0));
    EXPECT_EQ(b.I(0, 1), 0.001);
    EXPECT_EQ(b.I(1, 0), 0.001);
    EXPECT_EQ(b.I(2, 2), 0.03);
  }
  ASSERT_GE(changed, 0);
  EXPECT_EQ(u.tree_values->tree.bodies[changed].name, "distal_1");
  const std::vector<std::string> names = DynamicParamNames(u);
  EXPECT_EQ(names.size(), 10 * InertialBodies(*u.tree_values).size() + 2);
  EXPECT_EQ(names.back(), "f_c");
  EXPECT_NE(std::find(names.begin(), names.end(), "distal_1.ixy"), names.end());
  // What the file gets wrong about them.
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"inertials", {{"elbow", given}}}})),
            "robot.json: inertials.elbow: no moving link \"elbow\" in " + kFiveBarUrdf +
                " (a link a joint moves; the links fixed to it are part of it)");
  nlohmann::json short_h = given;
  short_h["h"] = {0.1, 0.2};
  EXPECT_EQ(RobotErrorOf(FiveBarRobot({{"inertials", {{"distal_1", short_h}}}})),
            "robot.json: inertials.distal_1.h: expected 3 numbers, got 2");
}

}  // namespace
}  // namespace fassmc
