// The physical description of a planar parallel manipulator, with the names of
// spec section 1 (`R_b, alpha_deg, l1, l2, r_p, m1, r1, I1, m2, r2, I2, m_p,
// I_p, b_v, f_c, v_s, gravity`). One struct serves every mechanism made of RR
// dyads; a mechanism ignores what it has no body for (the five-bar has no
// platform inertia I_p and no platform radius r_p).
#pragma once

#include <string>
#include <vector>

#include "common/eigen_types.h"

namespace fassmc {

template <typename T>
struct RobotParams {
  std::string type = "3rrr";  // mechanism name, see models/mechanisms/
  // Geometry [m, deg].
  T R_b = T(0.8);                       // radius of the base circle through A_i
  std::vector<T> alpha_deg{T(90), T(210), T(330)};  // angle of A_i (and of C_i on the platform)
  std::vector<int> sigma{1, 1, 1};      // working mode of each chain, +1 or -1 (spec 1)
  T l1 = T(0.4);                        // active link length A_i B_i
  T l2 = T(0.6);                        // passive link length B_i C_i
  T r_p = T(0.2);                       // platform radius P C_i
  // Inertia [kg, m, kg m^2]; CoM distances are measured along the link from its proximal joint.
  T m1 = T(1.0), r1 = T(0.2), I1 = T(0.0033);
  T m2 = T(1.2), r2 = T(0.3), I2 = T(0.0072);
  T m_p = T(0.5), I_p = T(0.005);
  // Active-joint friction, paper eq. 6: F = b_v theta' + f_c tanh(theta' / v_s).
  T b_v = T(0), f_c = T(0), v_s = T(0.01);
  // Gravity acceleration in the plane of motion [m/s^2]; zero for a horizontal install.
  Vec2<T> gravity = Vec2<T>::Zero();

  int num_chains() const { return static_cast<int>(alpha_deg.size()); }

  // The same parameters in another scalar type (double to a Jet, say).
  template <typename U>
  RobotParams<U> Cast() const {
    RobotParams<U> out;
    out.type = type;
    out.R_b = U(R_b);
    out.alpha_deg.resize(alpha_deg.size());
    for (size_t i = 0; i < alpha_deg.size(); ++i) out.alpha_deg[i] = U(alpha_deg[i]);
    out.sigma = sigma;
    out.l1 = U(l1); out.l2 = U(l2); out.r_p = U(r_p);
    out.m1 = U(m1); out.r1 = U(r1); out.I1 = U(I1);
    out.m2 = U(m2); out.r2 = U(r2); out.I2 = U(I2);
    out.m_p = U(m_p); out.I_p = U(I_p);
    out.b_v = U(b_v); out.f_c = U(f_c); out.v_s = U(v_s);
    out.gravity = gravity.template cast<U>();
    return out;
  }
};

// Checks the physical sense of a parameter set: positive masses and lengths,
// non-negative inertias and friction, a positive v_s, one alpha and one sigma
// (+1 or -1) per chain, `num_chains` chains. Throws std::invalid_argument whose
// message starts with the field name, e.g. "m1: expected a positive mass [kg], got -1".
void ValidateRobotParams(const RobotParams<double>& p, int num_chains);

// Names of the inertial and friction parameters, in the order of the spec.
const std::vector<std::string>& DynamicParamNames();

}  // namespace fassmc

namespace fassmc {

// The scalar fields of RobotParams by their spec name (R_b, l1, ..., v_s),
// for plant overrides and identification; nullptr if no such field.
template <typename T>
T* FindScalarField(RobotParams<T>* p, const std::string& name) {
  struct Entry { const char* name; T RobotParams<T>::*member; };
  static const Entry kEntries[] = {
      {"R_b", &RobotParams<T>::R_b}, {"l1", &RobotParams<T>::l1}, {"l2", &RobotParams<T>::l2},
      {"r_p", &RobotParams<T>::r_p}, {"m1", &RobotParams<T>::m1}, {"r1", &RobotParams<T>::r1},
      {"I1", &RobotParams<T>::I1},   {"m2", &RobotParams<T>::m2}, {"r2", &RobotParams<T>::r2},
      {"I2", &RobotParams<T>::I2},   {"m_p", &RobotParams<T>::m_p}, {"I_p", &RobotParams<T>::I_p},
      {"b_v", &RobotParams<T>::b_v}, {"f_c", &RobotParams<T>::f_c}, {"v_s", &RobotParams<T>::v_s}};
  for (const Entry& e : kEntries) {
    if (name == e.name) return &(p->*e.member);
  }
  return nullptr;
}

// Names accepted by FindScalarField, in the spec's order.
const std::vector<std::string>& ScalarFieldNames();

}  // namespace fassmc
