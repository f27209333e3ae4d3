#include "controllers/sliding_mode.h"

namespace fassmc {
namespace {

void NotFor(const std::string& key, bool given, SlidingModeKind kind) {
  if (given) throw FieldError(key, std::string("not a gain of ") + SlidingModeKindName(kind));
}

}  // namespace

void SlidingModeOptions::Resolve(int n) {
  if (kind == SlidingModeKind::kFassmc) NotFor("K", !K.empty(), kind);
  if (kind != SlidingModeKind::kSmcBoundaryLayer) NotFor("boundary_layer", !boundary_layer.empty(), kind);
  if (synchronized()) {
    if (c.empty()) c.assign(n, 1.0);
  } else {
    // The classic controllers have the synchronization switched off (docs/controllers.md#corrections-to-the-paper).
    NotFor("mu", mu != 0.0, kind);
    NotFor("c", !c.empty() && c != std::vector<double>(n, 1.0), kind);
    mu = 0.0;
    c.assign(n, 1.0);
  }
  if (kind != SlidingModeKind::kFassmc) {
    NotFor("eta", eta != 0.0, kind);
    NotFor("leakage", leakage != 0.0, kind);
    NotFor("w_max", w_max != 0.0, kind);
  } else {
    WithinField("fuzzy", [&] { fuzzy.Resolve(n); });
  }
  CheckFields(this, FieldContext{n, 0});
}

}  // namespace fassmc
