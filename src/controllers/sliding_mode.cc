#include "controllers/sliding_mode.h"

#include <sstream>

namespace fassmc {
namespace {

void PerJoint(const std::string& key, std::vector<double>* v, int n, bool positive,
              const std::string& what) {
  if (static_cast<int>(v->size()) != n) {
    std::ostringstream os;
    os << key << ": expected " << n << " " << what << " (one per active joint), got " << v->size();
    throw std::invalid_argument(os.str());
  }
  for (double x : *v) {
    if (!std::isfinite(x) || (positive && !(x > 0))) {
      std::ostringstream os;
      os << key << ": expected positive " << what << ", got " << x;
      throw std::invalid_argument(os.str());
    }
  }
}

void NotFor(const std::string& key, bool given, SlidingModeKind kind) {
  if (given) throw std::invalid_argument(key + ": not a gain of " + SlidingModeKindName(kind));
}

}  // namespace

const char* SlidingModeKindName(SlidingModeKind k) {
  switch (k) {
    case SlidingModeKind::kSmc: return "smc";
    case SlidingModeKind::kSmcBoundaryLayer: return "smc_bl";
    case SlidingModeKind::kSyncSmc: return "sync_smc";
    case SlidingModeKind::kFassmc: return "fassmc";
  }
  return "?";
}

void SlidingModeOptions::Resolve(int n) {
  PerJoint("Lambda", &Lambda, n, true, "gains");
  PerJoint("Gamma", &Gamma, n, true, "gains");
  const bool synced = kind == SlidingModeKind::kSyncSmc || kind == SlidingModeKind::kFassmc;
  if (kind == SlidingModeKind::kFassmc) {
    NotFor("K", !K.empty(), kind);
  } else {
    PerJoint("K", &K, n, true, "gains");
  }
  if (kind == SlidingModeKind::kSmcBoundaryLayer) {
    PerJoint("boundary_layer", &boundary_layer, n, true, "widths [rad/s]");
  } else {
    NotFor("boundary_layer", !boundary_layer.empty(), kind);
  }
  if (synced) {
    if (!(std::isfinite(mu) && mu >= 0)) throw std::invalid_argument("mu: expected a non-negative coupling gain");
    if (c.empty()) c.assign(n, 1.0);
    PerJoint("c", &c, n, true, "coupling coefficients");
  } else {
    // The classic controllers have the synchronization switched off (spec 4).
    NotFor("mu", mu != 0.0, kind);
    NotFor("c", !c.empty() && c != std::vector<double>(n, 1.0), kind);
    mu = 0.0;
    c.assign(n, 1.0);
  }
  if (kind == SlidingModeKind::kFassmc) {
    if (!(std::isfinite(eta) && eta >= 0)) throw std::invalid_argument("eta: expected a non-negative adaptation rate");
    if (!(std::isfinite(leakage) && leakage >= 0)) throw std::invalid_argument("leakage: expected a non-negative rate [1/s]");
    if (!(std::isfinite(w_max) && w_max >= 0)) throw std::invalid_argument("w_max: expected a non-negative bound (0: none)");
    fuzzy.Resolve(n);
  } else {
    NotFor("eta", eta != 0.0, kind);
    NotFor("leakage", leakage != 0.0, kind);
    NotFor("w_max", w_max != 0.0, kind);
  }
}

}  // namespace fassmc
