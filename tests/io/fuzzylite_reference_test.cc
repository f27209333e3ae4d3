// The exported files in fuzzylite, the reference implementation of .fll
// (which reads .fis too): its outputs equal the project's W^T Phi(s) to
// 1e-12 on 1000 inputs inside and outside the centres, for both structures
// and both membership shapes.
//
// fuzzylite compares numbers with a tolerance, fl::fuzzylite::macheps (1e-6
// by default): a rule whose activation is below it does not fire, and a ramp
// or triangle within it of a break point snaps to it. The check sets it to 0,
// so that fuzzylite computes the system as written; what the default costs
// is printed (docs/fuzzy-interchange.md).
#include <fl/Headers.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "io/fuzzy_files.h"
#include "random_fuzzy.h"

namespace fassmc {
namespace {

struct Difference {
  double inside = 0.0, outside = 0.0;  // the largest |u - u_fuzzylite| with every input inside the centres, or not
};

Difference Compare(const FuzzySnapshot& s, const std::string& text, bool fis, double macheps) {
  fl::fuzzylite::setMachEps(macheps);
  std::unique_ptr<fl::Engine> engine(fis ? fl::FisImporter().fromString(text) : fl::FllImporter().fromString(text));
  std::string status;
  EXPECT_TRUE(engine->isReady(&status)) << status;
  const FuzzyEvaluator eval(s);
  double lo = 1e9, hi = -1e9;
  for (const auto& c : s.fuzzy.centers) {
    lo = std::min(lo, c.front());
    hi = std::max(hi, c.back());
  }
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> x(lo - (hi - lo), hi + (hi - lo));
  Difference d;
  std::vector<double> in(s.inputs), u(s.inputs);
  for (int k = 0; k < 1000; ++k) {
    bool inside = true;
    for (int i = 0; i < s.inputs; ++i) {
      in[i] = x(rng);
      inside = inside && in[i] >= lo && in[i] <= hi;
      engine->getInputVariable(i)->setValue(in[i]);
    }
    engine->process();
    eval.Evaluate(in.data(), u.data());
    for (int i = 0; i < s.inputs; ++i) {
      const double v = engine->getOutputVariable(i)->getValue();
      const double e = std::isfinite(v) ? std::abs(v - u[i]) : INFINITY;
      (inside ? d.inside : d.outside) = std::max(inside ? d.inside : d.outside, e);
    }
  }
  fl::fuzzylite::setMachEps(1e-6);
  return d;
}

TEST(FuzzyliteReferenceTest, ExportedFilesEvaluateToTheProjectsOutputs) {
  unsigned seed = 21;
  for (const FuzzyCase& c : kFuzzyCases) {
    const FuzzySnapshot s = RandomFuzzySnapshot(c.structure, c.membership, c.n, c.m, seed++);
    for (const bool fis : {false, true}) {
      const std::string name = std::string(fis ? ".fis " : ".fll ") + std::to_string(c.n) + " inputs, " +
                               std::to_string(c.m) + " " + MembershipName(c.membership) + " " +
                               FuzzyStructureName(c.structure);
      SCOPED_TRACE(name);
      const std::string text = fis ? FisText(s) : FllText(s);
      const Difference exact = Compare(s, text, fis, 0.0);
      EXPECT_LE(exact.inside, 1e-12);
      EXPECT_LE(exact.outside, 1e-12);
      const Difference def = Compare(s, text, fis, 1e-6);
      std::printf("  %-40s macheps 0: %.2g inside, %.2g outside the centres; default 1e-6: %.2g inside, %.2g outside\n",
                  name.c_str(), exact.inside, exact.outside, def.inside, def.outside);
    }
  }
}

// What fuzzylite writes when it converts the files (its .fll of our .fis,
// its .fis of our .fll, 17 decimals) reads back to the same system.
TEST(FuzzyliteReferenceTest, FilesFuzzyliteWritesReadBack) {
  unsigned seed = 41;
  const int decimals = fl::fuzzylite::decimals();
  fl::fuzzylite::setDecimals(17);
  for (const FuzzyCase& c : kFuzzyCases) {
    const FuzzySnapshot s = RandomFuzzySnapshot(c.structure, c.membership, c.n, c.m, seed++);
    SCOPED_TRACE(std::string(FuzzyStructureName(c.structure)) + " " + MembershipName(c.membership));
    std::unique_ptr<fl::Engine> from_fis(fl::FisImporter().fromString(FisText(s)));
    std::unique_ptr<fl::Engine> from_fll(fl::FllImporter().fromString(FllText(s)));
    const FuzzySnapshot a = ParseFll(fl::FllExporter().toString(from_fis.get()), "converted.fll");
    const FuzzySnapshot b = ParseFis(fl::FisExporter().toString(from_fll.get()), "converted.fis");
    const FuzzyEvaluator original(s), ea(a), eb(b);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> x(-2.0, 2.0);
    std::vector<double> in(s.inputs), u(s.inputs), ua(s.inputs), ub(s.inputs);
    for (int k = 0; k < 200; ++k) {
      for (double& v : in) v = x(rng);
      original.Evaluate(in.data(), u.data());
      ea.Evaluate(in.data(), ua.data());
      eb.Evaluate(in.data(), ub.data());
      for (int i = 0; i < s.inputs; ++i) {
        EXPECT_NEAR(ua[i], u[i], 1e-12);
        EXPECT_NEAR(ub[i], u[i], 1e-12);
      }
    }
  }
  fl::fuzzylite::setDecimals(decimals);
}

}  // namespace
}  // namespace fassmc
