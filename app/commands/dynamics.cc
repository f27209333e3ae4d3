// fassmc dynamics: batch inverse dynamics of a robot, row by row,
// tau = M_a theta'' + C_a theta' + G_a + F_a (friction of the robot file included).
#include <iostream>

#include "app/commands/commands.h"
#include "io/csv.h"
#include "io/files.h"
#include "io/scenario.h"
#include "models/registry.h"

namespace fassmc {
namespace {

template <class Mech>
int Run(const RobotParams<double>& robot, const DynamicsArgs& args) {
  constexpr int kN = Mech::kNumActive;
  constexpr int kNX = Mech::kNumTask;
  const ActiveJointModel<Mech> model(robot);
  const CsvTable in = ReadCsv(args.in);
  int col[3][kN];
  const char* prefixes[3] = {"theta", "dtheta", "ddtheta"};
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < kN; ++i) col[k][i] = in.Column(prefixes[k] + std::to_string(i + 1));
  if (in.rows.empty()) throw ConfigError(args.in + ": no data rows");

  std::vector<std::vector<double>> out;
  out.reserve(in.rows.size());
  Vec<double, kNX> X = model.HomePose();
  for (size_t r = 0; r < in.rows.size(); ++r) {
    Vec<double, kN> th, dth, ddth;
    for (int i = 0; i < kN; ++i) {
      th[i] = in.rows[r][col[0][i]];
      dth[i] = in.rows[r][col[1][i]];
      ddth[i] = in.rows[r][col[2][i]];
    }
    // The pose by forward kinematics, warm-started from the previous row (the
    // first from the home pose, or from IK of it when that fails).
    Vec<double, kNX> guess = X;
    FkStatus fk = model.ForwardKinematics(th, &guess);
    if (fk != FkStatus::kOk && r > 0) {
      guess = model.HomePose();
      fk = model.ForwardKinematics(th, &guess);
    }
    if (fk != FkStatus::kOk) {
      throw ConfigError(args.in + ": row " + std::to_string(r + 2) +
                        ": no pose of the robot has these joint angles near the previous one (" +
                        FkStatusMessage(fk) + ")");
    }
    X = guess;
    typename ActiveJointModel<Mech>::Pose q;
    model.CalcPose(th, X, &q);
    const Vec<double, kN> tau = model.CalcInverseDynamics(q, dth, ddth);
    out.emplace_back(tau.data(), tau.data() + kN);
  }
  std::vector<std::string> header;
  for (int i = 0; i < kN; ++i) header.push_back("tau" + std::to_string(i + 1));
  const std::string text = FormatCsv(header, out);
  if (args.out.empty()) {
    std::cout << text;
  } else {
    WriteFileAtomic(args.out, text);
  }
  return 0;
}

}  // namespace

int RunDynamics(const DynamicsArgs& args) {
  const RobotParams<double> robot = ReadRobotOrScenario(args.robot);
  CheckOutputFile({"--out", args.out}, {{"--robot", args.robot}, {"--in", args.in}});
  int status = 0;
  DispatchRobot(robot, [&](auto tag) {
    status = Run<typename decltype(tag)::template Of<double>>(robot, args);
  });
  return status;
}

}  // namespace fassmc
