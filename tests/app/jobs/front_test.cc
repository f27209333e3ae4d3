// The arithmetic of the trade-off study: dominance, hypervolume, who leads
// where, and the scheduler's simulation.
#include "app/jobs/front.h"

#include <gtest/gtest.h>

#include <cmath>

namespace fassmc {
namespace {

TEST(FrontTest, NonDominatedKeepsExactlyThePointsNothingBeats) {
  // (x, y): (1, 5) (2, 3) (3, 4) is beaten by (2, 3); (4, 1); (4, 1) twice: both kept.
  const std::vector<FrontPoint> p{{1, 5}, {2, 3}, {3, 4}, {4, 1}, {4, 1}, {5, 1}};
  const std::vector<bool> nd = NonDominated(p);
  EXPECT_EQ(nd, (std::vector<bool>{true, true, false, true, true, false}));
}

TEST(FrontTest, LogHypervolumeIsTheAreaOfTheStaircaseInDecades) {
  // Reference (100, 100); points (1, 10) and (10, 1): in log10, (0, 1) and (1, 0)
  // under (2, 2): the staircase covers 1 x 1 + 1 x 2 = ... computed by strips:
  // x in [0, 1): y from 1 to 2 -> 1; x in [1, 2): y from 0 to 2 -> 2.
  EXPECT_NEAR(LogHypervolume({{1, 10}, {10, 1}}, {100, 100}), 3.0, 1e-12);
  // A dominated point adds nothing; one beyond the reference neither.
  EXPECT_NEAR(LogHypervolume({{1, 10}, {10, 1}, {20, 20}, {1000, 0.1}}, {100, 100}), 3.0, 1e-12);
  EXPECT_EQ(LogHypervolume({}, {100, 100}), 0.0);
  EXPECT_THROW(LogHypervolume({{0, 1}}, {100, 100}), std::invalid_argument);
}

TEST(FrontTest, LeadersSplitTheLevelsByWhoTracksBest) {
  // Front 0 tracks best at low x, front 1 once x reaches 10.
  const std::vector<std::vector<FrontPoint>> fronts{{{1, 5}, {20, 4}}, {{10, 2}, {30, 1}}};
  const std::vector<Leadership> runs = Leaders(fronts);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].leader, 0);
  EXPECT_EQ(runs[0].from, 1);
  EXPECT_EQ(runs[0].to, 10);
  EXPECT_EQ(runs[0].y, 5);
  EXPECT_EQ(runs[1].leader, 1);
  EXPECT_EQ(runs[1].from, 10);
  EXPECT_TRUE(std::isinf(runs[1].to));
  EXPECT_EQ(runs[1].y, 2);  // its best at the run's first level, 10
}

TEST(FrontTest, TheScheduleSimulationIsListScheduling) {
  // Four independent jobs of 3, 1, 1, 1 s on two workers: 3 s; on one: 6 s.
  const std::vector<double> d{3, 1, 1, 1};
  const std::vector<std::vector<int>> none(4);
  const std::vector<int> prio(4, 0);
  EXPECT_DOUBLE_EQ(SimulateSchedule(d, none, prio, 1), 6.0);
  EXPECT_DOUBLE_EQ(SimulateSchedule(d, none, prio, 2), 3.0);
  EXPECT_DOUBLE_EQ(SimulateSchedule(d, none, prio, 64), 3.0);
  // A job after two others waits for the later one: 1 s, 2 s, then 4 s more.
  EXPECT_DOUBLE_EQ(SimulateSchedule({1, 2, 4}, {{}, {}, {0, 1}}, {1, 1, 0}, 8), 6.0);
  EXPECT_THROW(SimulateSchedule({1, 1}, {{1}, {0}}, {0, 0}, 2), std::invalid_argument);
}

}  // namespace
}  // namespace fassmc
