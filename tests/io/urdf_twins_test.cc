// The shipped robots read from their URDF files (experiments/*/..._urdf.json)
// against their hand-written twins (docs/urdf.md): the
// active-joint model M_a, C_a, G_a and the torques on 1,000 random states
// each, to 1e-10 relative; and a URDF with one inertia 10 % off must fail.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "io/files.h"
#include "io/json_archive.h"
#include "io/scenario.h"
#include "models/mechanisms/delta.h"
#include "models/mechanisms/five_bar.h"
#include "models/mechanisms/three_rrr.h"
#include "models/tree/tree_shapes.h"

namespace fassmc {
namespace {

std::string ExperimentPath(const std::string& file) { return std::string(FASSMC_SOURCE_DIR) + "/experiments/" + file; }

RobotParams<double> RobotOf(const std::string& scenario) { return ReadScenario(ExperimentPath(scenario)).robot; }

// The largest differences between the twins over the states, relative to
// the hand-written model's own norm (G: absolute where the twin has no
// gravity, so that its G_a is zero).
struct TwinDifference {
  double M = 0, C = 0, G = 0, tau = 0;
};

// `states` random states: a task pose within `spread` of home in every
// coordinate, joint rates and accelerations within 2 rad/s (rad/s^2).
template <class Hand, class Tree>
TwinDifference CompareTwins(const RobotParams<double>& hand_params, const RobotParams<double>& tree_params,
                            double spread, int states) {
  constexpr int kN = Hand::kNumActive;
  using VecA = Vec<double, kN>;
  using VecX = Vec<double, Hand::kNumTask>;
  const ActiveJointModel<Hand> hand(hand_params);
  const ActiveJointModel<Tree> tree(tree_params);
  std::mt19937 rng(27);
  std::uniform_real_distribution<double> offset(-spread, spread), rate(-2, 2);
  typename ActiveJointModel<Tree>::Pose qt;
  TwinDifference d;
  for (int k = 0; k < states; ++k) {
    VecX X = hand.HomePose();
    for (int j = 0; j < X.size(); ++j) X[j] += offset(rng);
    VecA theta, dtheta, ddtheta;
    for (int j = 0; j < kN; ++j) {
      dtheta[j] = rate(rng);
      ddtheta[j] = rate(rng);
    }
    typename ActiveJointModel<Hand>::Pose qh;
    if (!hand.InverseKinematics(X, &theta)) {
      ADD_FAILURE() << "state " << k << ": the hand-written model cannot reach the pose";
      return d;
    }
    hand.CalcPose(theta, X, &qh);
    if (!tree.PoseAtTask(X, nullptr, &qt)) {
      ADD_FAILURE() << "state " << k << ": the URDF robot cannot reach the pose";
      return d;
    }
    const Mat<double, kN, kN> M = hand.CalcMassMatrix(qh), C = hand.CalcCoriolisMatrix(qh, dtheta);
    const VecA G = hand.CalcGravity(qh), tau = hand.CalcInverseDynamics(qh, dtheta, ddtheta);
    d.M = std::max(d.M, (tree.CalcMassMatrix(qt) - M).norm() / M.norm());
    d.C = std::max(d.C, (tree.CalcCoriolisMatrix(qt, dtheta) - C).norm() / C.norm());
    d.G = std::max(d.G, (tree.CalcGravity(qt) - G).norm() / (G.norm() > 0 ? G.norm() : 1.0));
    d.tau = std::max(d.tau, (tree.CalcInverseDynamics(qt, dtheta, ddtheta) - tau).norm() / tau.norm());
  }
  return d;
}

void ExpectAgree(const TwinDifference& d) {
  std::printf("largest relative differences: M_a %.2g, C_a %.2g, G_a %.2g, torques %.2g\n", d.M, d.C, d.G, d.tau);
  EXPECT_LT(d.M, 1e-10);
  EXPECT_LT(d.C, 1e-10);
  EXPECT_LT(d.G, 1e-10);
  EXPECT_LT(d.tau, 1e-10);
}

TEST(UrdfTwinsTest, The3RrrAgreesWithTheHandWrittenOneOnAThousandStates) {
  ExpectAgree(CompareTwins<ThreeRrr<double>, Urdf3<double>>(RobotOf("paper/paper.json"),
                                                                  RobotOf("paper/3rrr_urdf.json"), 0.03, 1000));
}

TEST(UrdfTwinsTest, TheFiveBarAgreesWithTheHandWrittenOneOnAThousandStates) {
  ExpectAgree(CompareTwins<FiveBar<double>, Urdf2<double>>(RobotOf("five_bar/five_bar.json"),
                                                                 RobotOf("five_bar/five_bar_urdf.json"), 0.05, 1000));
}

TEST(UrdfTwinsTest, TheDeltaAgreesWithTheHandWrittenOneOnAThousandStates) {
  const RobotParams<double> hand = RobotOf("delta/delta.json");
  ASSERT_TRUE(std::any_of(hand.gravity.begin(), hand.gravity.end(), [](double g) { return g != 0; }))
      << "the Delta's twin is compared with gravity";
  ExpectAgree(CompareTwins<Delta<double>, Urdf3<double>>(hand, RobotOf("delta/delta_urdf.json"), 0.05, 1000));
}

// The 3-RRR's URDF with the platform's izz 10 % larger, in a temporary folder.
TEST(UrdfTwinsTest, AUrdfWithOneInertiaTenPercentOffFailsTheAgreement) {
  std::ifstream in(ExperimentPath("paper/3rrr.urdf"));
  std::stringstream text;
  text << in.rdbuf();
  const std::string urdf = text.str();
  const size_t platform = urdf.find("<link name=\"platform\">");
  ASSERT_NE(platform, std::string::npos);
  const size_t izz = urdf.find("izz=\"0.005\"", platform);
  ASSERT_NE(izz, std::string::npos);
  const std::string changed = urdf.substr(0, izz) + "izz=\"0.0055\"" + urdf.substr(izz + 11);
  const std::string dir = ::testing::TempDir() + "/urdf_twins_inertia";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/3rrr.urdf") << changed;
  std::ifstream scenario(ExperimentPath("paper/3rrr_urdf.json"));
  nlohmann::json robot = nlohmann::json::parse(scenario)["robot"];
  robot["urdf"] = dir + "/3rrr.urdf";
  const RobotParams<double> off = ReadRobot(JsonReader(robot, dir + "/robot.json", ""));
  const TwinDifference d =
      CompareTwins<ThreeRrr<double>, Urdf3<double>>(RobotOf("paper/paper.json"), off, 0.03, 100);
  EXPECT_GT(d.M, 1e-3);
  EXPECT_GT(d.tau, 1e-3);
}

}  // namespace
}  // namespace fassmc
