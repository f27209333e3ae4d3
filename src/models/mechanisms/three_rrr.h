// The 3-RRR planar parallel manipulator of the paper (spec section 1): three
// RR dyads from base joints A_i = R_b (cos alpha_i, sin alpha_i) to platform
// joints C_i = P + r_p (cos(phi + alpha_i), sin(phi + alpha_i)); task pose
// X = (x, y, phi) of the platform centre P, which is also its centre of mass
// (assumed, spec 1).
#pragma once

#include "models/rr_dyad_mechanism.h"

namespace fassmc {

struct ThreeRrrPlatform {
  static constexpr int kNumChains = 3;
  static constexpr int kNumTask = 3;
  static constexpr const char* kName = "3rrr";

  static RobotParams<double> DefaultParams() {
    RobotParams<double> p;  // the struct's defaults are the spec's paper-3rrr
    p.type = kName;
    return p;
  }
  static Vec<double, 3> HomePose() { return Vec<double, 3>(0.0, 0.0, 0.0); }
  static const char* const* TaskNames() {
    static const char* const names[] = {"x", "y", "phi"};
    return names;
  }

  template <typename T>
  static void Attachment(const RobotParams<T>& p, int i, const Vec<T, 3>& X, Vec2<T>* C,
                         Mat<T, 2, 3>* dC) {
    using std::cos;
    using std::sin;
    const T beta = X[2] + p.alpha_deg[i] * T(M_PI / 180.0);
    const T cb = cos(beta), sb = sin(beta);
    *C = Vec2<T>(X[0] + p.r_p * cb, X[1] + p.r_p * sb);
    *dC << T(1), T(0), -p.r_p * sb,
           T(0), T(1), p.r_p * cb;
  }

  // d2C/dphi2 = -r_p e(phi + alpha_i) = -(C - P); every other second derivative is zero.
  template <typename T>
  static Vec2<T> AttachmentQuadratic(const RobotParams<T>& p, int i, const Vec2<T>& C,
                                     const Vec<T, 3>& X, const Vec<T, 3>& v,
                                     const Vec<T, 3>& w) {
    return -(v[2] * w[2]) * Vec2<T>(C.x() - X[0], C.y() - X[1]);
  }

  template <typename T>
  static void PlatformBody(const RobotParams<T>& p, Mat<T, 3, 3>* M, Vec<T, 3>* G) {
    M->setZero();
    (*M)(0, 0) = (*M)(1, 1) = p.m_p;
    (*M)(2, 2) = p.I_p;
    *G << -p.m_p * p.gravity.x(), -p.m_p * p.gravity.y(), T(0);
  }
};

template <typename T>
using ThreeRrr = RrDyadMechanism<T, ThreeRrrPlatform>;

}  // namespace fassmc

FASSMC_REGISTER_MECHANISM(ThreeRrr)
