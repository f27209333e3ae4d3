// The fuzzy basis functions (paper eq. 10): positive, summing to one, equal
// to the naive rule-by-rule evaluation, robust far outside the centres, and
// the same through Jets.
#include <gtest/gtest.h>

#include <random>

#include "fuzzy/fuzzy_system.h"
#include "test_util.h"

namespace fassmc {
namespace {

FuzzySystem<double> Make(MembershipType type, int count, int inputs,
                         FuzzyStructure structure = FuzzyStructure::kGrid) {
  FuzzyOptions opt;
  opt.membership = type;
  opt.count = count;
  opt.structure = structure;
  opt.Resolve(inputs);
  return FuzzySystem<double>(opt, inputs);
}

TEST(FuzzySystemTest, BasisIsPositiveSumsToOneAndEqualsTheNaiveEvaluation) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (MembershipType type : {MembershipType::kGaussian, MembershipType::kTriangular}) {
    for (int count : {3, 5, 7}) {
      const FuzzySystem<double> f = Make(type, count, 3);
      ASSERT_EQ(f.num_rules(), count * count * count);
      std::vector<double> phi(f.num_rules()), naive(f.num_rules());
      for (int trial = 0; trial < 200; ++trial) {
        const double x[3] = {u(rng), u(rng), u(rng)};
        f.CalcBasis(x, phi.data());
        f.CalcBasisNaive(x, naive.data());
        double sum = 0.0;
        for (int k = 0; k < f.num_rules(); ++k) {
          EXPECT_GE(phi[k], 0.0);
          if (type == MembershipType::kGaussian) {
            EXPECT_GT(phi[k], 0.0);
          }
          EXPECT_NEAR(phi[k], naive[k], 1e-14);
          sum += phi[k];
        }
        EXPECT_NEAR(sum, 1.0, 1e-13);
      }
    }
  }
}

TEST(FuzzySystemTest, BasisStaysFiniteFarOutsideTheCentres) {
  const FuzzySystem<double> f = Make(MembershipType::kGaussian, 5, 3);
  std::vector<double> phi(f.num_rules());
  const double x[3] = {80.0, -120.0, 0.1};  // every Gaussian underflows in a naive sum
  f.CalcBasis(x, phi.data());
  double sum = 0.0;
  for (double p : phi) {
    EXPECT_TRUE(std::isfinite(p));
    sum += p;
  }
  EXPECT_NEAR(sum, 1.0, 1e-13);
  // The rules of the outermost sets (last of input 0, first of input 1) take it all.
  double outer = 0.0;
  for (int j = 0; j < 5; ++j) outer += phi[4 * 25 + 0 * 5 + j];
  EXPECT_NEAR(outer, 1.0, 1e-9);
}

TEST(FuzzySystemTest, PerJointSystemsAreNormalized) {
  const FuzzySystem<double> f = Make(MembershipType::kTriangular, 5, 3, FuzzyStructure::kPerJoint);
  EXPECT_EQ(f.num_rules(), 5);
  const double x[3] = {0.1, -0.7, 0.33};
  f.CalcNormalizedMemberships(x);
  for (int i = 0; i < 3; ++i) {
    double sum = 0.0;
    for (int j = 0; j < 5; ++j) sum += f.PerJointBasis(i)[j];
    EXPECT_NEAR(sum, 1.0, 1e-15);
  }
  // The shoulder: beyond the last centre the last set is full.
  EXPECT_DOUBLE_EQ(f.PerJointBasis(1)[0], 1.0);
}

TEST(FuzzySystemTest, JetsGiveTheValuesAndExactDerivatives) {
  FuzzyOptions opt;
  opt.Resolve(3);
  const FuzzySystem<double> f(opt, 3);
  const FuzzySystem<testing::Jet1> fj(opt, 3);
  const double x[3] = {0.12, -0.3, 0.05};
  testing::Jet1 xj[3] = {testing::MakeJet(x[0], 1.0), testing::Jet1(x[1]), testing::Jet1(x[2])};
  std::vector<double> phi(125), plus(125), minus(125);
  std::vector<testing::Jet1> phij(125);
  f.CalcBasis(x, phi.data());
  fj.CalcBasis(xj, phij.data());
  const double h = 1e-6, xp[3] = {x[0] + h, x[1], x[2]}, xm[3] = {x[0] - h, x[1], x[2]};
  f.CalcBasis(xp, plus.data());
  f.CalcBasis(xm, minus.data());
  for (int k = 0; k < 125; ++k) {
    EXPECT_NEAR(phij[k].a, phi[k], 1e-15);
    EXPECT_NEAR(phij[k].v[0], (plus[k] - minus[k]) / (2 * h), 1e-8);
  }
}

TEST(FuzzySystemTest, BadOptionsNameTheKey) {
  // The field's path and the complaint come apart, as data.
  auto error = [](FuzzyOptions o) {
    try {
      o.Resolve(3);
    } catch (const FieldError& e) {
      return std::make_pair(e.field(), e.message());
    }
    return std::make_pair(std::string(), std::string());
  };
  FuzzyOptions o;
  o.widths = {{0.2, 0.2, 0.0, 0.2, 0.2}, {0.2, 0.2, 0.2, 0.2, 0.2}, {0.2, 0.2, 0.2, 0.2, 0.2}};
  EXPECT_EQ(error(o).first, "widths[0][2]");
  EXPECT_EQ(error(o).second.rfind("expected a positive width", 0), 0u) << error(o).second;
  o = FuzzyOptions();
  o.centers = {{0, 1, 2, 3, 4}, {0, 1, 1, 3, 4}, {0, 1, 2, 3, 4}};
  EXPECT_EQ(error(o).first, "centers[1]");
  EXPECT_EQ(error(o).second.rfind("expected strictly increasing", 0), 0u) << error(o).second;
  o = FuzzyOptions();
  o.count = 1;
  EXPECT_EQ(error(o).first, "count");
}

// Default triangles overlap however uneven the given centres: every input
// is in some set (the Gaussians' nearer-neighbour width would leave a gap
// between 0.1 and 0.9 here).
TEST(FuzzySystemTest, DefaultTrianglesOverlapForUnevenCentres) {
  FuzzyOptions opt;
  opt.membership = MembershipType::kTriangular;
  opt.count = 4;
  opt.centers = {{0.0, 0.1, 0.9, 1.0}};
  opt.Resolve(1);
  const double expected[] = {0.1, 0.8, 0.8, 0.1};
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(opt.widths[0][j], expected[j], 1e-15);
  const FuzzySystem<double> f(opt, 1);
  for (double x = -0.5; x <= 1.5; x += 0.01) {
    f.CalcNormalizedMemberships(&x);
    double sum = 0.0;
    for (int j = 0; j < 4; ++j) sum += f.PerJointBasis(0)[j];
    EXPECT_NEAR(sum, 1.0, 1e-14) << x;
  }
}

}  // namespace
}  // namespace fassmc
