#include "fuzzy/fuzzy_system.h"

#include <sstream>

namespace fassmc {
namespace {

// Weights W (or W(0)) as rows: `rules` rows of `n` weights, one per output.
void CheckWeightRows(const std::string& key, const std::vector<std::vector<double>>& w, int rules, int n) {
  if (static_cast<int>(w.size()) != rules) {
    throw FieldError(key, "expected " + std::to_string(rules) + " rows (one per rule), got " + std::to_string(w.size()));
  }
  for (int k = 0; k < rules; ++k) {
    if (static_cast<int>(w[k].size()) != n) {
      throw FieldError(key + "[" + std::to_string(k) + "]", "expected " + std::to_string(n) +
                                                                " weights (one per output), got " + std::to_string(w[k].size()));
    }
  }
}

}  // namespace

void FuzzyOptions::Resolve(int num_inputs) {
  CheckFields(this, FieldContext{});
  if (!import.empty()) {
    throw FieldError("import", "a file to be read before resolving (the commands do): give its memberships and W(0) here");
  }
  if (structure == FuzzyStructure::kGrid) {
    double rules = std::pow(double(count), num_inputs);
    if (rules > 20000) throw FieldError("count", "a grid of more than 20000 rules");
  }
  if (centers.empty()) {
    for (int i = 0; i < num_inputs; ++i) {
      std::vector<double> c(count);
      for (int j = 0; j < count; ++j) c[j] = -range + 2.0 * range * j / (count - 1);
      centers.push_back(c);
    }
  }
  if (static_cast<int>(centers.size()) != num_inputs) {
    throw FieldError("centers", "expected " + std::to_string(num_inputs) + " lists (one per input), got " +
                                    std::to_string(centers.size()));
  }
  for (int i = 0; i < num_inputs; ++i) {
    const std::string key = "centers[" + std::to_string(i) + "]";
    if (static_cast<int>(centers[i].size()) != count) {
      throw FieldError(key, "expected " + std::to_string(count) + " centres, got " + std::to_string(centers[i].size()));
    }
    for (int j = 1; j < count; ++j) {
      if (!(centers[i][j] > centers[i][j - 1])) throw FieldError(key, "expected strictly increasing centres");
    }
  }
  if (widths.empty()) {
    for (int i = 0; i < num_inputs; ++i) {
      std::vector<double> w(count);
      for (int j = 0; j < count; ++j) {
        // Gaussians: the spacing to the nearest neighbour (neighbouring sets
        // cross at about 0.6). Triangles: to the farther one, so that
        // neighbours always overlap however uneven the centres (equal on an
        // even grid).
        const double left = j > 0 ? centers[i][j] - centers[i][j - 1] : centers[i][1] - centers[i][0];
        const double right = j + 1 < count ? centers[i][j + 1] - centers[i][j] : left;
        w[j] = membership == MembershipType::kGaussian ? std::min(left, right) : std::max(left, right);
      }
      widths.push_back(w);
    }
  }
  if (static_cast<int>(widths.size()) != num_inputs) {
    throw FieldError("widths", "expected " + std::to_string(num_inputs) + " lists (one per input), got " +
                                   std::to_string(widths.size()));
  }
  for (int i = 0; i < num_inputs; ++i) {
    if (static_cast<int>(widths[i].size()) != count) {
      throw FieldError("widths[" + std::to_string(i) + "]",
                       "expected " + std::to_string(count) + " widths, got " + std::to_string(widths[i].size()));
    }
  }
  if (!initial_weights.empty()) CheckWeightRows("initial_weights", initial_weights, NumRules(num_inputs), num_inputs);
  CheckFields(this, FieldContext{});  // the default widths too
}

int FuzzyOptions::NumRules(int num_inputs) const {
  if (structure == FuzzyStructure::kPerJoint) return count;
  int rules = 1;
  for (int i = 0; i < num_inputs; ++i) rules *= count;
  return rules;
}

void FuzzySnapshot::Resolve() {
  CheckFields(this, FieldContext{});
  fuzzy.import.clear();
  fuzzy.initial_weights.clear();
  fuzzy.Resolve(inputs);
  CheckWeightRows("W", W, num_rules(), inputs);
}

}  // namespace fassmc
