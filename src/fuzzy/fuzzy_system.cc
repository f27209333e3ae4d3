#include "fuzzy/fuzzy_system.h"

#include <sstream>

namespace fassmc {

const char* MembershipName(MembershipType t) {
  return t == MembershipType::kGaussian ? "gaussian" : "triangular";
}

const char* FuzzyStructureName(FuzzyStructure s) {
  return s == FuzzyStructure::kGrid ? "grid" : "per_joint";
}

void FuzzyOptions::Resolve(int num_inputs) {
  if (count < 2 || count > 15) throw std::invalid_argument("fuzzy.count: expected 2 to 15 memberships per input");
  if (!(std::isfinite(range) && range > 0)) throw std::invalid_argument("fuzzy.range: expected a positive number");
  if (structure == FuzzyStructure::kGrid) {
    double rules = std::pow(double(count), num_inputs);
    if (rules > 20000) throw std::invalid_argument("fuzzy.count: a grid of more than 20000 rules");
  }
  if (centers.empty()) {
    for (int i = 0; i < num_inputs; ++i) {
      std::vector<double> c(count);
      for (int j = 0; j < count; ++j) c[j] = -range + 2.0 * range * j / (count - 1);
      centers.push_back(c);
    }
  }
  if (static_cast<int>(centers.size()) != num_inputs) {
    throw std::invalid_argument("fuzzy.centers: expected " + std::to_string(num_inputs) +
                                " lists (one per input), got " + std::to_string(centers.size()));
  }
  for (int i = 0; i < num_inputs; ++i) {
    const std::string key = "fuzzy.centers[" + std::to_string(i) + "]";
    if (static_cast<int>(centers[i].size()) != count) {
      throw std::invalid_argument(key + ": expected " + std::to_string(count) + " centres, got " +
                                  std::to_string(centers[i].size()));
    }
    for (int j = 0; j < count; ++j) {
      if (!std::isfinite(centers[i][j])) throw std::invalid_argument(key + ": expected finite numbers");
      if (j > 0 && !(centers[i][j] > centers[i][j - 1])) {
        throw std::invalid_argument(key + ": expected strictly increasing centres");
      }
    }
  }
  if (widths.empty()) {
    for (int i = 0; i < num_inputs; ++i) {
      std::vector<double> w(count);
      for (int j = 0; j < count; ++j) {
        // The spacing to the nearest neighbour: neighbouring sets cross at about 0.6.
        const double left = j > 0 ? centers[i][j] - centers[i][j - 1] : centers[i][1] - centers[i][0];
        const double right = j + 1 < count ? centers[i][j + 1] - centers[i][j] : left;
        w[j] = std::min(left, right);
      }
      widths.push_back(w);
    }
  }
  if (static_cast<int>(widths.size()) != num_inputs) {
    throw std::invalid_argument("fuzzy.widths: expected " + std::to_string(num_inputs) +
                                " lists (one per input), got " + std::to_string(widths.size()));
  }
  for (int i = 0; i < num_inputs; ++i) {
    if (static_cast<int>(widths[i].size()) != count) {
      throw std::invalid_argument("fuzzy.widths[" + std::to_string(i) + "]: expected " +
                                  std::to_string(count) + " widths, got " + std::to_string(widths[i].size()));
    }
    for (int j = 0; j < count; ++j) {
      if (!(std::isfinite(widths[i][j]) && widths[i][j] > 0)) {
        std::ostringstream os;
        os << "fuzzy.widths[" << i << "][" << j << "]: expected a positive width, got " << widths[i][j];
        throw std::invalid_argument(os.str());
      }
    }
  }
}

}  // namespace fassmc
