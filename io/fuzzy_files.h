// FASSMC's fuzzy system in the files other tools read: the snapshot JSON
// (fuzzy_final.json, fuzzy_t<time>.json), MATLAB/Octave's .fis and
// fuzzylite's .fll, both as a Takagi-Sugeno system (docs/fuzzy-interchange.md
// gives the mapping of every field):
//   inputs s1..sn (the sliding variables s*), outputs u1..un (the fuzzy
//   torque of each joint), memberships m1..m<count> per input (Gaussian, or
//   triangles between two linear shoulders), one constant term per rule and
//   output, product conjunction, weighted-average defuzzification, and the
//   rules of the grid or of the per-joint systems.
// Reading takes what the project's fuzzy system can be, and nothing else: any
// other shape, t-norm, defuzzifier, hedge, weight or a missing rule is a
// ConfigError naming the file and its line.
#pragma once

#include <optional>
#include <string>

#include "controllers/sliding_mode.h"
#include "io/json_archive.h"

namespace fassmc {

// The fuzzy system of a FASSMC controller as it stands (memberships, with
// tuned centres and widths, and W), at time t; nullopt for other controllers.
template <class Mech>
std::optional<FuzzySnapshot> TakeFuzzySnapshot(const Controller<Mech>& controller, double t) {
  const auto* c = dynamic_cast<const SlidingModeController<Mech>*>(&controller);
  if (!c || c->options().kind != SlidingModeKind::kFassmc) return std::nullopt;
  FuzzySnapshot s;
  s.controller = c->name();
  s.t = t;
  s.inputs = Mech::kNumActive;
  s.fuzzy = c->fuzzy().options();
  s.fuzzy.initial_weights.clear();
  s.fuzzy.import.clear();
  const int m = s.fuzzy.count;
  for (int i = 0; i < s.inputs; ++i) {
    for (int j = 0; j < m; ++j) {
      s.fuzzy.centers[i][j] = c->fuzzy().centers()[i * m + j];
      s.fuzzy.widths[i][j] = c->fuzzy().widths()[i * m + j];
    }
  }
  s.W.assign(c->W().rows(), std::vector<double>(s.inputs));
  for (Eigen::Index k = 0; k < c->W().rows(); ++k) {
    for (int i = 0; i < s.inputs; ++i) s.W[k][i] = c->W()(k, i);
  }
  return s;
}

// The snapshot's file name for a requested time: fuzzy_t1.5.json.
std::string FuzzySnapshotFileName(double t);

// Snapshot JSON: written whole (atomically), read strictly and checked.
void WriteFuzzySnapshot(const FuzzySnapshot& s, const std::string& path);
FuzzySnapshot ReadFuzzySnapshot(const std::string& path);

// The snapshot as a .fis or .fll file's text.
std::string FisText(const FuzzySnapshot& s);
std::string FllText(const FuzzySnapshot& s);

// The fuzzy system of a .fis or .fll text (`file` names it in errors); its
// t is 0 and W holds the rules' constants.
FuzzySnapshot ParseFis(const std::string& text, const std::string& file);
FuzzySnapshot ParseFll(const std::string& text, const std::string& file);

// Whether `path` ends in .fis or .fll; ConfigError naming `flag` otherwise.
enum class FuzzyFileFormat { kFis, kFll };
FuzzyFileFormat FuzzyFileFormatOf(const std::string& flag, const std::string& path);
// Reads a .fis or .fll file (by its extension).
FuzzySnapshot ReadFuzzyFile(const std::string& flag, const std::string& path);

// The outputs u (n values) of the snapshot's system at s (n values): W^T Phi(s).
class FuzzyEvaluator {
 public:
  explicit FuzzyEvaluator(const FuzzySnapshot& s);
  void Evaluate(const double* s, double* u) const;

 private:
  FuzzySystem<double> system_;
  Eigen::MatrixXd W_;
  mutable Eigen::VectorXd phi_;
};

// A fuzzy system's `import`, done: the memberships and W(0) from the file (a
// path relative to `base_file`'s folder) in place of the defaults, and
// `import` cleared, so the resolved config holds the values themselves.
// ConfigError at `at` ("controller.fuzzy") when the file is bad, when its
// number of inputs is not `num_joints`, or when `given` (the fuzzy object as
// written) also sets memberships or W(0).
void ApplyFuzzyImport(const std::string& base_file, const std::string& at, const nlohmann::json& given,
                      int num_joints, FuzzyOptions* fuzzy);

}  // namespace fassmc
