#include "identification/excitation.h"

#include <gtest/gtest.h>

#include "models/mechanisms/three_rrr.h"
#include "models/registry.h"

namespace fassmc::identification {
namespace {

using Mech = ThreeRrr<double>;

TEST(ExcitationTest, DesignLowersTheConditionAndKeepsEverySampleInsideTheLimits) {
  const RobotParams<double> robot = Mech::DefaultParams();
  ExcitationOptions opt;
  opt.harmonics = 3;
  opt.duration = 6.0;
  opt.max_evaluations = 150;
  const ExcitationResult r = DesignExcitation(robot, opt);
  EXPECT_LT(r.condition, r.initial_condition);
  EXPECT_EQ(r.identifiability.rank, 6);  // horizontal 3-RRR, all ten parameters
  EXPECT_GE(r.min_inverse, opt.min_inverse);
  EXPECT_GE(r.min_direct, opt.min_direct);
  EXPECT_LE(r.max_joint_speed, opt.max_joint_speed);
  // Check the limits independently, finer than the design sampled them.
  const ActiveJointModel<Mech> model(robot);
  TrajectoryOptions t = r.trajectory;
  for (int k = 0; k <= 600; ++k) {
    const auto ref = EvalTrajectory(t, opt.duration * k / 600);
    Vec<double, 3> th, dth, ddth;
    ASSERT_TRUE(model.InverseKinematics(ref.X.head<3>(), ref.dX.head<3>(), ref.ddX.head<3>(), &th, &dth, &ddth));
    ActiveJointModel<Mech>::Pose q;
    model.CalcPose(th, ref.X.head<3>(), &q);
    const auto s = model.CalcSingularity(q);
    EXPECT_GT(s.inverse, 0.9 * opt.min_inverse);
    EXPECT_GT(s.direct, 0.9 * opt.min_direct);
  }
  // It starts at the home pose, at rest.
  const auto start = EvalTrajectory(t, 0.0);
  EXPECT_LT((start.X.head<3>() - Mech::HomePose()).norm(), 1e-12);
  EXPECT_LT(start.dX.norm(), 1e-12);
}

TEST(ExcitationTest, ImpossibleLimitsAreBadInput) {
  ExcitationOptions opt;
  opt.min_direct = 0.99;  // no pose of the 3-RRR is that well conditioned
  opt.max_evaluations = 10;
  EXPECT_THROW(DesignExcitation(Mech::DefaultParams(), opt), std::invalid_argument);
}

}  // namespace
}  // namespace fassmc::identification
