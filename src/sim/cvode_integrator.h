// The plant integrated by SUNDIALS CVODE(S) between two control samples, the
// accurate reference path (double only). Restarted at every sample, since the
// zero-order-hold torque jumps there, and never steps past t1. No SUNDIALS
// type appears here.
#pragma once

#include <memory>
#include <string>

#include "models/active_joint_model.h"
#include "sim/plant.h"

namespace fassmc {

template <class Mech>
class CvodeIntegrator {
 public:
  static constexpr int kN = Mech::kNumActive;
  static constexpr int kNX = Mech::kNumTask;
  using VecA = Vec<double, kN>;
  using VecX = Vec<double, kNX>;

  // Adams-Moulton on the task state (X, X'), as Rk4Step; rtol and atol are
  // CVODE's relative and absolute tolerances on it, and `newton` chooses
  // Newton iterations with a dense linear solver over fixed-point ones.
  // `first_step` is the first step after each restart as a fraction of the
  // interval (t1 - t0) of Advance; 0 leaves it to CVODE's own estimate.
  CvodeIntegrator(const ActiveJointModel<Mech>& plant, const DisturbanceOptions& disturbance,
                  double rtol, double atol, bool newton = false, double first_step = 1e-8);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  using Pose = typename ActiveJointModel<Mech>::Pose;

  // From (t0, theta, dtheta) whose configuration is *pose to t1 under
  // constant tau; all three end at t1 (as Rk4Step: the pose may lack Psi,
  // which the next step completes). False with a message on failure.
  bool Advance(double t0, double t1, const VecA& tau, VecA* theta, VecA* dtheta, Pose* pose,
               std::string* message);

  long num_rhs_evaluations() const;
  // The plant the next Advance integrates (a payload changes it between
  // samples; each Advance restarts CVODE anyway).
  void SetPlant(const ActiveJointModel<Mech>& plant);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fassmc
