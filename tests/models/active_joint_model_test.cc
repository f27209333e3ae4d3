// Physical properties of the active-joint model (docs/model.md#dynamics-in-active-joint-space), for every mechanism:
// M_a symmetric positive definite; dM_a/dt - 2 C_a skew-symmetric; Psi and
// dPsi/dt equal to derivatives of the loop closure; the power balance
// dT/dt = tau . theta'; kinetic energy equal to the bodies' own; IK and FK
// inverse to each other; Jets give the double values. A deliberately broken
// model fails the same checks, so they can fail. The shipped robots read
// from their URDF files (docs/urdf.md), the twins and the 3-PRR, run through
// the same checks.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <random>

#include "io/scenario.h"
#include "models/tree/tree_shapes.h"
#include "test_util.h"

namespace fassmc {
namespace {

using testing::Jet1;
using testing::RandomVector;
using testing::SampleWorkspace;

// A mechanism whose closure acceleration term is 10 % off: a plausible bug
// (a wrong dPsi/dt) that every dynamic property below must catch.
template <typename T>
class BrokenThreeRrr : public ThreeRrr<T> {
 public:
  using ThreeRrr<T>::ThreeRrr;
  typename ThreeRrr<T>::VecO CalcQuadraticAcceleration(const typename ThreeRrr<T>::Pose& q,
                                                       const typename ThreeRrr<T>::VecA& v,
                                                       const typename ThreeRrr<T>::VecA& w) const {
    return T(0.9) * ThreeRrr<T>::CalcQuadraticAcceleration(q, v, w);
  }
};

// The same bug in the Delta: its dPsi/dt (the closure's quadratic term,
// which carries the forearms' relative motion) 10 % off.
template <typename T>
class BrokenDelta : public Delta<T> {
 public:
  using Delta<T>::Delta;
  typename Delta<T>::VecO CalcQuadraticAcceleration(const typename Delta<T>::Pose& q,
                                                    const typename Delta<T>::VecA& v,
                                                    const typename Delta<T>::VecA& w) const {
    return T(0.9) * Delta<T>::CalcQuadraticAcceleration(q, v, w);
  }
};

// A shipped robot read from its URDF twin (experiments/<kFile>) on the
// generic mechanism M.
template <template <typename> class M, const char* kFile>
struct UrdfRobotTag {
  template <typename T>
  using Of = M<T>;
  static constexpr const char* kName = "urdf";
  static constexpr const char* kScenario = kFile;
};
inline constexpr char k3RrrUrdf[] = "paper/3rrr_urdf.json";
inline constexpr char kFiveBarUrdf[] = "five_bar/five_bar_urdf.json";
inline constexpr char kDeltaUrdf[] = "delta/delta_urdf.json";
inline constexpr char k3PrrUrdf[] = "3prr/3prr.json";  // no hand-written twin: prismatic actuators
using Urdf3Rrr = UrdfRobotTag<Urdf3, k3RrrUrdf>;
using Urdf3Prr = UrdfRobotTag<Urdf3, k3PrrUrdf>;
using UrdfFiveBar = UrdfRobotTag<Urdf2, kFiveBarUrdf>;
using UrdfDelta = UrdfRobotTag<Urdf3, kDeltaUrdf>;

template <class Tag, typename = void>
struct IsUrdfTag : std::false_type {};
template <class Tag>
struct IsUrdfTag<Tag, std::void_t<decltype(Tag::kScenario)>> : std::true_type {};

// A URDF robot with gravity g: the tree's (which its dynamics use) and the
// robot's (its potential energy).
RobotParams<double> WithTreeGravity(RobotParams<double> p, const Vec3<double>& g) {
  auto tree = std::make_shared<ClosedTree<double>>(*p.tree_values);
  tree->tree.gravity = g;
  p.tree = tree;
  p.tree_values = tree;
  p.gravity = {g[0], g[1], g[2]};
  return p;
}

template <class Tag>
class ModelTest : public ::testing::Test {
 public:
  using Mech = typename Tag::template Of<double>;
  using JetMech = typename Tag::template Of<Jet1>;
  using Model = ActiveJointModel<Mech>;
  using JetModel = ActiveJointModel<JetMech>;
  static constexpr int kN = Mech::kNumActive;
  static constexpr int kNX = Mech::kNumTask;
  static constexpr int kNO = Mech::kNumOpen;
  using VecA = Vec<double, kN>;
  using VecX = Vec<double, kNX>;

  // Horizontal, or with gravity along the last axis: -y for a planar
  // mechanism (a vertical-plane install), -z for a spatial one.
  static RobotParams<double> Params(bool gravity = false) {
    if constexpr (IsUrdfTag<Tag>::value) {
      const RobotParams<double> p =
          ReadScenario(std::string(FASSMC_SOURCE_DIR) + "/experiments/" + Tag::kScenario).robot;
      Vec3<double> g = Vec3<double>::Zero();
      if (gravity) g[Mech::kSpaceDim - 1] = -9.81;
      return WithTreeGravity(p, g);
    } else {
      RobotParams<double> p = Mech::DefaultParams();
      std::fill(p.gravity.begin(), p.gravity.end(), 0.0);
      if (gravity) p.gravity.back() = -9.81;
      return p;
    }
  }
};

using Mechanisms = ::testing::Types<MechanismTag<ThreeRrr>, MechanismTag<FiveBar>, MechanismTag<BrokenThreeRrr>,
                                    MechanismTag<Delta>, MechanismTag<BrokenDelta>, Urdf3Rrr, UrdfFiveBar, UrdfDelta, Urdf3Prr>;
class MechanismNamer {
 public:
  template <typename Tag>
  static std::string GetName(int) {
    if (std::is_same_v<Tag, MechanismTag<BrokenThreeRrr>>) return "BrokenThreeRrr";
    if (std::is_same_v<Tag, MechanismTag<BrokenDelta>>) return "BrokenDelta";
    if (std::is_same_v<Tag, Urdf3Rrr>) return "Urdf3Rrr";
    if (std::is_same_v<Tag, UrdfFiveBar>) return "UrdfFiveBar";
    if (std::is_same_v<Tag, UrdfDelta>) return "UrdfDelta";
    if (std::is_same_v<Tag, Urdf3Prr>) return "Urdf3Prr";
    if (Tag::kName == std::string("delta")) return "Delta";
    return Tag::kName == std::string("3rrr") ? "ThreeRrr" : "FiveBar";
  }
};
TYPED_TEST_SUITE(ModelTest, Mechanisms, MechanismNamer);

template <class Tag>
constexpr bool kBroken =
    std::is_same_v<Tag, MechanismTag<BrokenThreeRrr>> || std::is_same_v<Tag, MechanismTag<BrokenDelta>>;

// The rate of a body's orientation from central differences: the angle's for
// a planar body, the unit axis's for a spatial one (1/2 inertia rate^2 is its
// rotational energy either way).
double OrientationRate(const BodyFrame<double>& plus, const BodyFrame<double>& minus, double h) {
  return (plus.angle - minus.angle) / (2 * h);
}
double OrientationRate(const SpatialBodyFrame<double>& plus, const SpatialBodyFrame<double>& minus, double h) {
  return (plus.axis - minus.axis).norm() / (2 * h);
}

// The pose's Jet version: theta(t) = theta + theta' t as Jets, X by Jet FK from the double X.
template <class JetModel, class VecA, class VecX>
typename JetModel::Pose JetPose(const JetModel& jm, const VecA& theta, const VecA& dtheta,
                                const VecX& X) {
  typename JetModel::VecA th;
  typename JetModel::VecX x;
  for (int i = 0; i < VecA::RowsAtCompileTime; ++i) th[i] = testing::MakeJet(theta[i], dtheta[i]);
  for (int i = 0; i < VecX::RowsAtCompileTime; ++i) x[i] = Jet1(X[i]);
  EXPECT_EQ(jm.ForwardKinematics(th, &x), FkStatus::kOk);
  typename JetModel::Pose q;
  jm.CalcPose(th, x, &q);
  return q;
}

TYPED_TEST(ModelTest, MassMatrixIsSymmetricPositiveDefiniteOverTheWorkspace) {
  using TF = TestFixture;
  typename TF::Model model(TF::Params());
  const auto samples = SampleWorkspace(model, 200);
  ASSERT_GE(samples.size(), 100u);
  for (const auto& s : samples) {
    typename TF::Model::Pose q;
    model.CalcPose(s.theta, s.X, &q);
    const auto M = model.CalcMassMatrix(q);
    EXPECT_LE((M - M.transpose()).norm(), 1e-14 * M.norm());
    Eigen::SelfAdjointEigenSolver<Mat<double, TF::kN, TF::kN>> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  }
}

TYPED_TEST(ModelTest, MassMatrixDerivativeMinusTwoCoriolisIsSkewSymmetric) {
  using TF = TestFixture;
  typename TF::Model model(TF::Params());
  typename TF::JetModel jet_model(TF::Params().template Cast<Jet1>());
  std::mt19937 rng(3);
  double worst = 0.0;
  for (const auto& s : SampleWorkspace(model, 50)) {
    const typename TF::VecA dtheta = RandomVector<TF::kN>(&rng, 2.0);
    // dM_a/dt exactly, as the Jet derivative of M_a along theta'.
    const auto qj = JetPose(jet_model, s.theta, dtheta, s.X);
    const auto Mj = jet_model.CalcMassMatrix(qj);
    Mat<double, TF::kN, TF::kN> dM;
    for (int i = 0; i < TF::kN; ++i)
      for (int j = 0; j < TF::kN; ++j) dM(i, j) = Mj(i, j).v[0];
    typename TF::Model::Pose q;
    model.CalcPose(s.theta, s.X, &q);
    const auto C = model.CalcCoriolisMatrix(q, dtheta);
    const auto N = dM - 2.0 * C;
    worst = std::max(worst, (N + N.transpose()).cwiseAbs().maxCoeff() / std::max(1.0, dM.norm()));
  }
  if (kBroken<TypeParam>) {
    EXPECT_GT(worst, 1e-4) << "the broken model must fail the skew test";
  } else {
    EXPECT_LT(worst, 1e-10);
  }
}

TYPED_TEST(ModelTest, PsiEqualsFiniteDifferenceOfTheLoopClosure) {
  using TF = TestFixture;
  typename TF::Model model(TF::Params());
  const double h = 1e-6;
  for (const auto& s : SampleWorkspace(model, 30)) {
    typename TF::Model::Pose q;
    model.CalcPose(s.theta, s.X, &q);
    // theta_O(theta): the open-chain coordinates where the loops close.
    auto open = [&](const typename TF::VecA& th) {
      typename TF::VecX X = s.X;
      EXPECT_EQ(model.ForwardKinematics(th, &X), FkStatus::kOk);
      typename TF::Model::Pose p;
      model.CalcPose(th, X, &p);
      Eigen::VectorXd o(model.NumOpen());
      o << th, model.mechanism().CalcPassiveAngles(p), X;
      return o;
    };
    for (int j = 0; j < TF::kN; ++j) {
      typename TF::VecA e = TF::VecA::Zero();
      e[j] = h;
      const Eigen::VectorXd fd = (open(s.theta + e) - open(s.theta - e)) / (2 * h);
      EXPECT_LT((fd - q.Psi.col(j)).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, fd.norm()));
    }
  }
}

TYPED_TEST(ModelTest, PsiDotEqualsTheTimeDerivativeOfPsi) {
  using TF = TestFixture;
  typename TF::Model model(TF::Params());
  typename TF::JetModel jet_model(TF::Params().template Cast<Jet1>());
  std::mt19937 rng(5);
  double worst = 0.0;
  for (const auto& s : SampleWorkspace(model, 30)) {
    const typename TF::VecA dtheta = RandomVector<TF::kN>(&rng, 2.0);
    const auto qj = JetPose(jet_model, s.theta, dtheta, s.X);
    typename TF::Model::Pose q;
    model.CalcPose(s.theta, s.X, &q);
    const auto dPsi = model.CalcPsiDot(q, dtheta);
    for (int r = 0; r < model.NumOpen(); ++r)
      for (int c = 0; c < TF::kN; ++c) worst = std::max(worst, std::abs(qj.Psi(r, c).v[0] - dPsi(r, c)));
  }
  if (kBroken<TypeParam>) {
    EXPECT_GT(worst, 1e-3);
  } else {
    EXPECT_LT(worst, 1e-10);
  }
}

// d(T + V)/dt = tau . theta' for tau from inverse dynamics (no friction): the
// power balance that ties C_a and G_a to M_a, checked with Jets along
// theta(t) = theta + theta' t + theta'' t^2 / 2.
TYPED_TEST(ModelTest, InverseDynamicsSatisfiesThePowerBalance) {
  using TF = TestFixture;
  for (bool gravity : {false, true}) {
    const RobotParams<double> p = TF::Params(gravity);
    typename TF::Model model(p);
    typename TF::JetModel jet_model(p.template Cast<Jet1>());
    std::mt19937 rng(11);
    double worst = 0.0;
    for (const auto& s : SampleWorkspace(model, 40)) {
      const typename TF::VecA v = RandomVector<TF::kN>(&rng, 2.0);
      const typename TF::VecA a = RandomVector<TF::kN>(&rng, 5.0);
      typename TF::Model::Pose q;
      model.CalcPose(s.theta, s.X, &q);
      const typename TF::VecA tau = model.CalcInverseDynamics(q, v, a);
      const auto qj = JetPose(jet_model, s.theta, v, s.X);
      typename TF::JetModel::VecA vj;
      for (int i = 0; i < TF::kN; ++i) vj[i] = testing::MakeJet(v[i], a[i]);
      const Jet1 E = jet_model.CalcKineticEnergy(qj, vj) + jet_model.CalcPotentialEnergy(qj);
      const double power = tau.dot(v);
      worst = std::max(worst, std::abs(E.v[0] - power) / std::max(1.0, std::abs(power)));
    }
    if (kBroken<TypeParam>) {
      EXPECT_GT(worst, 1e-4);
    } else {
      EXPECT_LT(worst, 1e-11) << (gravity ? "with gravity" : "horizontal");
    }
  }
}

// 1/2 theta'^T M_a theta' equals the sum of the bodies' kinetic energies with
// body velocities from central differences of their positions: an
// independent check of M_O and Psi. For a URDF robot, the bodies' energies
// are the tree's own (RNEA's velocity pass) at the tree's rates q' from
// central differences of its coordinates.
template <class Model, class VecA, class Sample>
double BodiesKineticEnergy(const Model& model, const Sample& s, const VecA& v, double h) {
  auto pose = [&](double t) {
    const VecA th = s.theta + t * v;
    auto X = s.X;
    EXPECT_EQ(model.ForwardKinematics(th, &X), FkStatus::kOk);
    typename Model::Pose p;
    model.CalcPose(th, X, &p);
    return p;
  };
  const auto plus = pose(h), minus = pose(-h);
  if constexpr (internal::SolvesByNewton<typename Model::Mechanism>::value) {
    const auto& ct = model.mechanism().closed_tree();
    TreeKinematics<double, Model::Mechanism::kMaxQ> kin;
    const auto dq = ((plus.q - minus.q) / (2 * h)).eval();
    CalcTreeKinematics(ct.tree, pose(0).q, dq, &kin);
    return CalcKineticEnergy(ct.tree, kin);
  } else {
    const auto bp = model.mechanism().CalcBodies(plus), bm = model.mechanism().CalcBodies(minus);
    double energy = 0.0;
    for (size_t b = 0; b < bp.size(); ++b) {
      const auto vel = ((bp[b].com - bm[b].com) / (2 * h)).eval();
      const double w = OrientationRate(bp[b], bm[b], h);
      energy += 0.5 * bp[b].mass * vel.squaredNorm() + 0.5 * bp[b].inertia * w * w;
    }
    return energy;
  }
}

TYPED_TEST(ModelTest, KineticEnergyEqualsTheBodiesKineticEnergy) {
  using TF = TestFixture;
  typename TF::Model model(TF::Params());
  std::mt19937 rng(13);
  for (const auto& s : SampleWorkspace(model, 30)) {
    const typename TF::VecA v = RandomVector<TF::kN>(&rng, 2.0);
    const double T_bodies = BodiesKineticEnergy(model, s, v, 1e-6);
    typename TF::Model::Pose q;
    model.CalcPose(s.theta, s.X, &q);
    EXPECT_NEAR(model.CalcKineticEnergy(q, v), T_bodies, 1e-7 * std::max(1e-3, T_bodies));
  }
}

TYPED_TEST(ModelTest, ForwardAndInverseDynamicsAreInverse) {
  using TF = TestFixture;
  RobotParams<double> p = TF::Params(true);
  p.b_v = 0.05;
  p.f_c = 0.05;
  typename TF::Model model(p);
  std::mt19937 rng(17);
  for (const auto& s : SampleWorkspace(model, 30)) {
    const typename TF::VecA v = RandomVector<TF::kN>(&rng, 2.0);
    const typename TF::VecA a = RandomVector<TF::kN>(&rng, 5.0);
    typename TF::Model::Pose q;
    model.CalcPose(s.theta, s.X, &q);
    const typename TF::VecA tau = model.CalcInverseDynamics(q, v, a);
    EXPECT_LT((model.CalcForwardDynamics(q, v, tau) - a).norm(), 1e-10 * (1 + a.norm()));
  }
}

TYPED_TEST(ModelTest, InverseAndForwardKinematicsAreInverse) {
  using TF = TestFixture;
  typename TF::Model model(TF::Params());
  std::mt19937 rng(19);
  for (const auto& s : SampleWorkspace(model, 100)) {
    // FK from a warm start 5 mm (or 0.05 rad) away returns the IK pose.
    typename TF::VecX X = s.X + RandomVector<TF::kNX>(&rng, 0.005);
    ASSERT_EQ(model.ForwardKinematics(s.theta, &X), FkStatus::kOk);
    EXPECT_LT((X - s.X).cwiseAbs().maxCoeff(), 1e-12);
    typename TF::VecA theta;
    ASSERT_TRUE(model.InverseKinematics(X, &theta));
    EXPECT_LT((theta - s.theta).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// Forward kinematics never returns a wrong pose: whatever the warm start,
// kOk means the loops close, the working modes hold and the pose is near the
// start; an impossible theta is reported.
TYPED_TEST(ModelTest, ForwardKinematicsReportsFailureInsteadOfAWrongPose) {
  using TF = TestFixture;
  typename TF::Model model(TF::Params());
  std::mt19937 rng(23);
  int failures = 0;
  for (const auto& s : SampleWorkspace(model, 50)) {
    for (int k = 0; k < 10; ++k) {
      typename TF::VecX X = s.X + RandomVector<TF::kNX>(&rng, 0.5);
      const typename TF::VecX start = X;
      typename TF::Model::Pose q;
      const FkStatus st = model.ForwardKinematics(s.theta, &X, FkOptions(), &q);
      if (st != FkStatus::kOk) {
        ++failures;
        EXPECT_EQ(X, start) << "a failed FK must leave the warm start unchanged";
        continue;
      }
      if constexpr (IsUrdfTag<TypeParam>::value) {
        // The configuration FK found (a fresh pose would solve its loops
        // from home, possibly into another assembly mode): the loops
        // closed, X its task pose, theta its actuated joints.
        const auto& ct = model.mechanism().closed_tree();
        EXPECT_LT(CalcClosureResidual(ct, q.kin).cwiseAbs().maxCoeff(), 1e-13);
        for (int j = 0; j < TF::kN; ++j) EXPECT_EQ(q.q[ct.actuated[j]], s.theta[j]);
      } else {
        model.CalcPose(s.theta, X, &q);
      }
      EXPECT_LT(q.residual.cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_TRUE(model.mechanism().InWorkingMode(q));
      EXPECT_LE((X - start).cwiseAbs().maxCoeff(), FkOptions().max_change + 1e-9);
    }
  }
  EXPECT_GT(failures, 0) << "far warm starts should be refused sometimes";
  // Joint angles that no pose satisfies: all links folded inward.
  // (A URDF robot's joints have no such angles by construction; its
  // refusals are the far warm starts above.)
  if constexpr (!IsUrdfTag<TypeParam>::value) {
    typename TF::VecX X = TF::Mech::HomePose();
    typename TF::VecA theta = TF::VecA::Constant(0.0);
    for (int i = 0; i < TF::kN; ++i) theta[i] = model.params().alpha_deg[i] * M_PI / 180.0;
    EXPECT_NE(model.ForwardKinematics(theta, &X), FkStatus::kOk);
  }
}

TYPED_TEST(ModelTest, InverseKinematicsDerivativesAreExact) {
  using TF = TestFixture;
  typename TF::Model model(TF::Params());
  typename TF::JetModel jet_model(TF::Params().template Cast<Jet1>());
  std::mt19937 rng(29);
  double worst = 0.0;
  for (const auto& s : SampleWorkspace(model, 30)) {
    const typename TF::VecX dX = RandomVector<TF::kNX>(&rng, 0.2);
    const typename TF::VecX ddX = RandomVector<TF::kNX>(&rng, 1.0);
    typename TF::VecA th, dth, ddth;
    ASSERT_TRUE(model.InverseKinematics(s.X, dX, ddX, &th, &dth, &ddth));
    // theta' as the Jet derivative of closed-form IK along X + X' t.
    typename TF::JetModel::VecX Xj;
    for (int i = 0; i < TF::kNX; ++i) Xj[i] = testing::MakeJet(s.X[i], dX[i]);
    typename TF::JetModel::VecA thj;
    ASSERT_TRUE(jet_model.InverseKinematics(Xj, &thj));
    for (int i = 0; i < TF::kN; ++i) EXPECT_NEAR(thj[i].v[0], dth[i], 1e-11);
    // theta'' as the central difference of theta'(t) along X(t) = X + X' t + X'' t^2 / 2.
    const double h = 1e-5;
    auto rate = [&](double t) {
      typename TF::VecA a, b, c;
      EXPECT_TRUE(model.InverseKinematics(s.X + dX * t + 0.5 * ddX * t * t, dX + ddX * t, ddX, &a, &b, &c));
      return b;
    };
    worst = std::max(worst, ((rate(h) - rate(-h)) / (2 * h) - ddth).cwiseAbs().maxCoeff() /
                                (1 + ddth.norm()));
  }
  if (kBroken<TypeParam>) {
    EXPECT_GT(worst, 1e-4) << "theta'' uses the closure's quadratic term";
  } else {
    EXPECT_LT(worst, 1e-6);
  }
}

TYPED_TEST(ModelTest, JetValuesEqualDoubleValues) {
  using TF = TestFixture;
  typename TF::Model model(TF::Params(true));
  typename TF::JetModel jet_model(TF::Params(true).template Cast<Jet1>());
  std::mt19937 rng(31);
  for (const auto& s : SampleWorkspace(model, 20)) {
    const typename TF::VecA v = RandomVector<TF::kN>(&rng, 2.0);
    const typename TF::VecA tau = RandomVector<TF::kN>(&rng, 1.0);
    typename TF::Model::Pose q;
    model.CalcPose(s.theta, s.X, &q);
    const auto qj = JetPose(jet_model, s.theta, v, s.X);
    typename TF::JetModel::VecA vj, tj;
    for (int i = 0; i < TF::kN; ++i) {
      vj[i] = Jet1(v[i]);
      tj[i] = Jet1(tau[i]);
    }
    const auto a = model.CalcForwardDynamics(q, v, tau);
    const auto aj = jet_model.CalcForwardDynamics(qj, vj, tj);
    for (int i = 0; i < TF::kN; ++i) EXPECT_NEAR(aj[i].a, a[i], 1e-12 * (1 + std::abs(a[i])));
  }
}

// A gravity of the wrong dimension (a planar robot's two components for the
// Delta, three for the 3-RRR) is refused naming the field, never read past
// its end.
TEST(RobotParamsTest, GravityHasOneComponentPerDimensionOfTheSpace) {
  RobotParams<double> planar_gravity = Delta<double>::DefaultParams();
  planar_gravity.gravity = {0.0, -9.81};
  try {
    ActiveJointModel<Delta<double>> model(planar_gravity);
    ADD_FAILURE() << "a 2-component gravity was accepted for the Delta";
  } catch (const FieldError& e) {
    EXPECT_EQ(e.field(), "gravity");
  }
  RobotParams<double> spatial_gravity = ThreeRrr<double>::DefaultParams();
  spatial_gravity.gravity = {0.0, 0.0, -9.81};
  EXPECT_THROW(ActiveJointModel<ThreeRrr<double>>{spatial_gravity}, FieldError);
}

TEST(SingularityTest, MeasuresVanishAtTheSingularities) {
  using Model = ActiveJointModel<ThreeRrr<double>>;
  Model model(ThreeRrr<double>::DefaultParams());
  // Type I: a chain stretched (|C - A| = l1 + l2) gives sin(psi - theta) = 0.
  // Reached by moving the platform away from base joint 1 at (0, 0.8), with
  // the edge of the workspace found by bisection.
  auto inverse_measure = [&](double y, double* measure) {
    Vec<double, 3> X(0.0, y, 0.0), theta;
    if (!model.InverseKinematics(X, &theta)) return false;
    Model::Pose q;
    model.CalcPose(theta, X, &q);
    *measure = model.CalcSingularity(q).inverse;
    return true;
  };
  double inside = 0.0, outside = -0.6, m = 0.0;
  ASSERT_TRUE(inverse_measure(inside, &m));
  EXPECT_GT(m, 0.3);
  ASSERT_FALSE(inverse_measure(outside, &m));
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (inside + outside);
    (inverse_measure(mid, &m) ? inside : outside) = mid;
  }
  ASSERT_TRUE(inverse_measure(inside, &m));
  EXPECT_LT(m, 1e-5);
  // Type II: rotate the platform until the passive links' lines meet in one
  // point; the direct measure must dip close to zero somewhere on the way.
  double min_direct = 1.0;
  for (double phi = -1.5; phi <= 1.5; phi += 0.001) {
    Vec<double, 3> X(0.0, 0.0, phi), theta;
    if (!model.InverseKinematics(X, &theta)) continue;
    Model::Pose q;
    model.CalcPose(theta, X, &q);
    min_direct = std::min(min_direct, model.CalcSingularity(q).direct);
  }
  EXPECT_LT(min_direct, 1e-2);
}

}  // namespace
}  // namespace fassmc
