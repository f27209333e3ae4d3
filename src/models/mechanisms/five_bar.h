// The 2-DOF five-bar (2-RR, or 5R) planar parallel manipulator: two RR dyads
// from base joints A_i = R_b (cos alpha_i, sin alpha_i) that meet at one
// point P = C_1 = C_2, which carries a point payload m_p. Task pose X = (x, y).
// r_p and I_p have no body here and are not used.
#pragma once

#include "models/rr_dyad_mechanism.h"

namespace fassmc {

struct FiveBarPlatform {
  static constexpr int kNumChains = 2;
  static constexpr int kNumTask = 2;
  static constexpr const char* kName = "five_bar";

  // Default geometry (assumed): base joints 0.3 m apart on the x axis, links
  // of 0.25 m and 0.35 m, the right chain elbow-out (sigma = -1) and the left
  // one elbow-out (sigma = +1), so P works above the base, around (0, 0.35).
  static RobotParams<double> DefaultParams() {
    RobotParams<double> p;
    p.type = kName;
    p.R_b = 0.15;
    p.alpha_deg = {0.0, 180.0};
    p.sigma = {-1, 1};
    p.l1 = 0.25;
    p.l2 = 0.35;
    p.r_p = 0.0;
    p.m1 = 0.6; p.r1 = 0.125; p.I1 = 0.6 * 0.25 * 0.25 / 12.0;
    p.m2 = 0.8; p.r2 = 0.175; p.I2 = 0.8 * 0.35 * 0.35 / 12.0;
    p.m_p = 0.3;
    p.I_p = 0.0;
    return p;
  }
  static Vec<double, 2> HomePose() { return Vec<double, 2>(0.0, 0.35); }
  static const char* const* TaskNames() {
    static const char* const names[] = {"x", "y"};
    return names;
  }

  // Both chains meet at P itself.
  template <typename T>
  static Vec2<T> BodyPoint(const RobotParams<T>& p, int i) {
    return Vec2<T>::Zero();
  }

  template <typename T>
  static void PlatformBody(const RobotParams<T>& p, Mat<T, 2, 2>* M, Vec<T, 2>* G) {
    M->setZero();
    (*M)(0, 0) = (*M)(1, 1) = p.m_p;
    *G = -p.m_p * Vec2<T>(p.gravity[0], p.gravity[1]);
  }
};

template <typename T>
using FiveBar = RrDyadMechanism<T, FiveBarPlatform>;

}  // namespace fassmc

FASSMC_REGISTER_MECHANISM(FiveBar)
