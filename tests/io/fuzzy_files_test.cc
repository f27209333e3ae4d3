// The fuzzy system through .fis and .fll: what is written reads back to the
// same outputs (W^T Phi(s)) to 1e-12 for both structures and both membership
// shapes, inside and far outside the centres; the evaluator is eq. 11 rule by
// rule; and what the project's system cannot be is refused, naming the line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "io/fuzzy_files.h"
#include "random_fuzzy.h"

namespace fassmc {
namespace {

TEST(FuzzyFilesTest, FisAndFllReadBackToTheSameTorquesInsideAndOutsideTheCentres) {
  unsigned seed = 1;
  for (const FuzzyCase& c : kFuzzyCases) {
    const FuzzySnapshot s = RandomFuzzySnapshot(c.structure, c.membership, c.n, c.m, seed++);
    const FuzzyEvaluator original(s);
    for (const bool fis : {true, false}) {
      SCOPED_TRACE(std::string(fis ? "fis " : "fll ") + FuzzyStructureName(c.structure) + " " + MembershipName(c.membership));
      const FuzzySnapshot back = fis ? ParseFis(FisText(s), "f.fis") : ParseFll(FllText(s), "f.fll");
      EXPECT_EQ(back.inputs, s.inputs);
      EXPECT_EQ(back.fuzzy.structure, s.fuzzy.structure);
      EXPECT_EQ(back.fuzzy.membership, s.fuzzy.membership);
      EXPECT_EQ(back.W, s.W);  // the constants are written with 17 digits
      const FuzzyEvaluator read(back);
      std::mt19937 rng(seed);
      double lo = 1e9, hi = -1e9;
      for (const auto& ci : s.fuzzy.centers) {
        lo = std::min(lo, ci.front());
        hi = std::max(hi, ci.back());
      }
      // Inputs over three times the centres' span: half of them outside it.
      std::uniform_real_distribution<double> x(lo - (hi - lo), hi + (hi - lo));
      std::vector<double> in(c.n), a(c.n), b(c.n);
      int outside = 0;
      double worst = 0.0;
      for (int k = 0; k < 1000; ++k) {
        for (double& v : in) {
          v = x(rng);
          outside += v < lo || v > hi;
        }
        original.Evaluate(in.data(), a.data());
        read.Evaluate(in.data(), b.data());
        for (int i = 0; i < c.n; ++i) {
          ASSERT_TRUE(std::isfinite(a[i]) && std::isfinite(b[i]));
          worst = std::max(worst, std::abs(a[i] - b[i]));
        }
      }
      EXPECT_GT(outside, 300 * c.n);
      EXPECT_LE(worst, 1e-12);
    }
  }
}

// u = W^T Phi with Phi straight from eq. 10 (grid), or u_i = sum_j W(j, i)
// mu_ij / sum_j mu_ij (per joint).
TEST(FuzzyFilesTest, EvaluatorIsTheWeightedAverageOfTheRules) {
  for (const FuzzyCase& c : kFuzzyCases) {
    const FuzzySnapshot s = RandomFuzzySnapshot(c.structure, c.membership, c.n, c.m, 7);
    const FuzzyEvaluator eval(s);
    const FuzzySystem<double> f(s.fuzzy, s.inputs);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> x(-1.5, 1.5);
    for (int k = 0; k < 100; ++k) {
      std::vector<double> in(c.n), u(c.n), expected(c.n, 0.0);
      for (double& v : in) v = x(rng);
      eval.Evaluate(in.data(), u.data());
      if (c.structure == FuzzyStructure::kGrid) {
        std::vector<double> phi(s.num_rules());
        f.CalcBasisNaive(in.data(), phi.data());
        for (int r = 0; r < s.num_rules(); ++r) {
          for (int i = 0; i < c.n; ++i) expected[i] += s.W[r][i] * phi[r];
        }
      } else {
        for (int i = 0; i < c.n; ++i) {
          double num = 0.0, den = 0.0;
          for (int j = 0; j < c.m; ++j) {
            num += s.W[j][i] * f.Membership(i, j, in[i]);
            den += f.Membership(i, j, in[i]);
          }
          expected[i] = num / den;
        }
      }
      for (int i = 0; i < c.n; ++i) {
        ASSERT_TRUE(std::isfinite(u[i]));
        EXPECT_NEAR(u[i], expected[i], 1e-13);
      }
    }
  }
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

int LineOf(const std::string& text, const std::string& what) {
  const size_t at = text.find(what);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

// Each bad file fails with its line and what is wrong there.
TEST(FuzzyFilesTest, WhatTheSystemCannotBeIsRefusedNamingTheLine) {
  const FuzzySnapshot grid = RandomFuzzySnapshot(FuzzyStructure::kGrid, MembershipType::kTriangular, 3, 5, 11);
  const FuzzySnapshot gauss = RandomFuzzySnapshot(FuzzyStructure::kGrid, MembershipType::kGaussian, 2, 3, 12);
  const std::string fis = FisText(grid), fll = FllText(grid), gfis = FisText(gauss), gfll = FllText(gauss);
  struct Bad {
    bool is_fis;
    std::string text, at, says;
  };
  const std::string tri = fis.substr(fis.find("MF2='m2':'trimf',["));
  const std::string tri_line = tri.substr(0, tri.find('\n'));
  std::vector<Bad> bad = {
      {true, Replace(fis, "Type='sugeno'", "Type='mamdani'"), "Type=", "Mamdani"},
      {true, Replace(fis, "AndMethod='prod'", "AndMethod='min'"), "AndMethod", "products"},
      {true, Replace(fis, "DefuzzMethod='wtaver'", "DefuzzMethod='wtsum'"), "DefuzzMethod", "weighted average"},
      {true, Replace(fis, tri_line, "MF2='m2':'trimf',[-0.5 -0.3 0.4]"), "MF2='m2':'trimf',[-0.5", "symmetric"},
      {true, Replace(fis, "MF1='m1':'trapmf',[-inf ", "MF1='m1':'trapmf',[-5 "), "MF1='m1':'trapmf',[-5", "shoulder"},
      {true, Replace(gfis, "'constant',[", "'linear',[1 2 "), "'linear'", "constant"},
      {true, Replace(gfis, "1 1, 1 1 (1) : 1", "1 1, 1 1 (0.5) : 1"), "(0.5)", "weight"},
      {true, Replace(gfis, "1 1, 1 1 (1) : 1", "1 1, 1 1 (1) : 2"), "(1) : 2", "OR"},
      {true, Replace(gfis, "1 1, 1 1 (1) : 1", "-1 1, 1 1 (1) : 1"), "-1 1, 1 1", "negated"},
      {true, Replace(gfis, "1 1, 1 1 (1) : 1", "1 2, 1 1 (1) : 1"), "1 2, 2 2 (1) : 1", "same antecedent"},
      {true, Replace(gfis, "MF2='m2':'gaussmf'", "MF2='m2':'gbellmf'"), "'gbellmf'", "gaussmf"},
      {true, Replace(gfis, "1 1, 1 1 (1) : 1", "1 1e65, 1 1 (1) : 1"), "1 1e65", "no membership"},  // found by fuzzing
      {false, Replace(fll, "conjunction: AlgebraicProduct", "conjunction: Minimum"), "conjunction: Minimum", "AlgebraicProduct"},
      {false, Replace(fll, "activation: General", "activation: Highest 3"), "activation: Highest", "General"},
      {false, Replace(fll, "defuzzifier: WeightedAverage TakagiSugeno", "defuzzifier: Centroid 100"), "defuzzifier: Centroid", "WeightedAverage"},
      {false, Replace(fll, "if s1 is m1 and", "if s1 is very m1 and"), "if s1 is very", "hedge"},
      {false, Replace(fll, "if s1 is m1 and", "if s1 is m1 or"), "if s1 is m1 or", "or"},
      {false, Replace(fll, "if s1 is m1 and", "if s1 is m9 and"), "if s1 is m9", "no term"},
      {false, Replace(gfll, "Constant", "Linear 1 2"), "Linear 1 2", "Constant"},
      {false, Replace(gfll, "Gaussian", "Bell"), "Bell", "Gaussian"},
      {false, Replace(gfll, "  lock-range: false", "  lock-range: true"), "lock-range: true", "clipped"},
  };
  // A missing rule: named at the rules' section.
  {
    std::string t = gfis;
    const size_t at = t.find("1 1, 1 1 (1) : 1\n");
    t.erase(at, std::string("1 1, 1 1 (1) : 1\n").size());
    t = Replace(t, "NumRules=9", "NumRules=8");
    bad.push_back({true, t, "[Rules]", "no rule"});
  }
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.at);
    const int line = LineOf(b.text, b.at);
    try {
      if (b.is_fis) {
        ParseFis(b.text, "bad.fis");
      } else {
        ParseFll(b.text, "bad.fll");
      }
      ADD_FAILURE() << "accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.path(), "line " + std::to_string(line)) << e.what();
      EXPECT_NE(std::string(e.what()).find(b.says), std::string::npos) << e.what();
    }
  }
}

TEST(FuzzyFilesTest, SnapshotJsonReadsBackExactly) {
  const FuzzySnapshot s = RandomFuzzySnapshot(FuzzyStructure::kPerJoint, MembershipType::kGaussian, 3, 5, 5);
  const std::string path = ::testing::TempDir() + "/fuzzy_snapshot_test.json";
  WriteFuzzySnapshot(s, path);
  const FuzzySnapshot back = ReadFuzzySnapshot(path);
  EXPECT_EQ(back.t, s.t);
  EXPECT_EQ(back.W, s.W);
  EXPECT_EQ(back.fuzzy.centers, s.fuzzy.centers);
  EXPECT_EQ(back.fuzzy.widths, s.fuzzy.widths);
  EXPECT_EQ(back.fuzzy.structure, s.fuzzy.structure);
}

}  // namespace
}  // namespace fassmc
