// The 3-RRR planar parallel manipulator of the paper (docs/model.md#geometry-of-the-3-rrr): three
// RR dyads from base joints A_i = R_b (cos alpha_i, sin alpha_i) to platform
// joints C_i = P + r_p (cos(phi + alpha_i), sin(phi + alpha_i)); task pose
// X = (x, y, phi) of the platform centre P, which is also its centre of mass
// (assumed, docs/model.md#geometry-of-the-3-rrr).
#pragma once

#include "models/rr_dyad_mechanism.h"

namespace fassmc {

struct ThreeRrrPlatform {
  static constexpr int kNumChains = 3;
  static constexpr int kNumTask = 3;
  static constexpr const char* kName = "3rrr";

  static RobotParams<double> DefaultParams() {
    RobotParams<double> p;  // the struct's defaults are paper-3rrr (docs/model.md)
    p.type = kName;
    return p;
  }
  static Vec<double, 3> HomePose() { return Vec<double, 3>(0.0, 0.0, 0.0); }
  static const char* const* TaskNames() {
    static const char* const names[] = {"x", "y", "phi"};
    return names;
  }

  // c_i = r_p (cos alpha_i, sin alpha_i): C_i = P + r_p (cos(phi + alpha_i), sin(phi + alpha_i)).
  template <typename T>
  static Vec2<T> BodyPoint(const RobotParams<T>& p, int i) {
    return p.r_p * UnitVector(T(p.alpha_deg[i] * (M_PI / 180.0)));
  }

  template <typename T>
  static void PlatformBody(const RobotParams<T>& p, Mat<T, 3, 3>* M, Vec<T, 3>* G) {
    M->setZero();
    (*M)(0, 0) = (*M)(1, 1) = p.m_p;
    (*M)(2, 2) = p.I_p;
    *G << -p.m_p * p.gravity[0], -p.m_p * p.gravity[1], T(0);
  }
};

template <typename T>
using ThreeRrr = RrDyadMechanism<T, ThreeRrrPlatform>;

}  // namespace fassmc

FASSMC_REGISTER_MECHANISM(ThreeRrr)
