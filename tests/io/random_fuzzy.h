// Random fuzzy systems for the tests of the file formats.
#pragma once

#include <algorithm>
#include <random>
#include <vector>

#include "fuzzy/fuzzy_system.h"

namespace fassmc {

// A snapshot with uneven centres, widths off the spacing and random weights.
inline FuzzySnapshot RandomFuzzySnapshot(FuzzyStructure structure, MembershipType membership, int n, int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  FuzzySnapshot s;
  s.t = 1.25;
  s.inputs = n;
  s.fuzzy.structure = structure;
  s.fuzzy.membership = membership;
  s.fuzzy.count = m;
  for (int i = 0; i < n; ++i) {
    std::vector<double> c{-0.6 - 0.2 * u(rng)}, w;
    for (int j = 1; j < m; ++j) c.push_back(c.back() + 0.1 + 0.3 * u(rng));
    // Gaussians of any width; triangles at least as wide as the spacing to
    // either neighbour, so that every input has a set (as the defaults do).
    for (int j = 0; j < m; ++j) {
      const double left = j > 0 ? c[j] - c[j - 1] : 0.0, right = j + 1 < m ? c[j + 1] - c[j] : 0.0;
      w.push_back(membership == MembershipType::kGaussian ? 0.08 + 0.3 * u(rng) : std::max(left, right) * (1.0 + u(rng)));
    }
    s.fuzzy.centers.push_back(c);
    s.fuzzy.widths.push_back(w);
  }
  s.W.assign(s.fuzzy.NumRules(n), std::vector<double>(n));
  for (auto& row : s.W) {
    for (double& x : row) x = 4.0 * u(rng) - 2.0;
  }
  s.Resolve();
  return s;
}

struct FuzzyCase {
  FuzzyStructure structure;
  MembershipType membership;
  int n, m;
};

inline const FuzzyCase kFuzzyCases[] = {
    {FuzzyStructure::kGrid, MembershipType::kGaussian, 3, 5},
    {FuzzyStructure::kGrid, MembershipType::kTriangular, 3, 5},
    {FuzzyStructure::kPerJoint, MembershipType::kGaussian, 3, 7},
    {FuzzyStructure::kPerJoint, MembershipType::kTriangular, 3, 7},
    {FuzzyStructure::kGrid, MembershipType::kTriangular, 2, 4},
};

}  // namespace fassmc
