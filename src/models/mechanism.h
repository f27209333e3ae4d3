// The mechanism interface that ActiveJointModel<Mech> consumes. A mechanism
// is a class template Mech<T> on the scalar type with:
//
//   using Scalar = T;
//   static constexpr int kNumActive, kNumTask, kNumOpen;   // n, task dim, N_O
//   static constexpr int kPassiveOffset, kTaskOffset;       // blocks of theta_O
//   static constexpr int kSpaceDim;                         // 2 planar, 3 spatial: points, gravity
//   static constexpr const char* kName;                     // robot.type in JSON
//   static RobotParams<double> DefaultParams();
//   static Vec<double, kNumTask> HomePose();
//   static const char* const* TaskNames();
//   struct Pose { VecA theta; VecX X; VecA residual; MatXX J_closure_inv;  (and Cast<U>(): the pose in scalar U)
//                 MatXX J_x, J_x_inv; VecA J_theta, sin_rel; MatOA Psi; ...;
//                 (J_x X' = diag(J_theta) theta'; sin_rel = J_theta / l1, zero at an
//                 inverse singularity)
//                 Rebind<double>::Pose Values() const;  (its values, in double) };
//   template <typename U> using Rebind = ...;      // the same mechanism in scalar U
//   explicit Mech(const RobotParams<T>&);
//   bool CalcInverseKinematics(const VecX& X, VecA* theta, int* chain) const;
//   void CalcPose(theta, X, Pose*, bool with_psi = true) const;  // closure, Jacobians[, Psi]
//   bool CalcPoseAtTask(X, const VecA* theta_near, Pose*, int* chain, bool with_psi) const;  // IK and pose
//   void CalcPsi(Pose*) const;                     // completes a pose made without Psi
//   VecA CalcClosureResidual(theta, X) const;      // Pose::residual alone
//   VecO CalcQuadraticAcceleration(const Pose&, v, w) const;          // dPsi[v] w
//   VecO MultiplyMassOpen(const Pose&, x) const;                      // M_O x
//   VecO MultiplyCoriolisOpen(const Pose&, dq_O, x) const;            // C_O x
//   VecO CalcGravityOpen(const Pose&) const;                          // G_O
//   Vec<T, kTaskOffset - kPassiveOffset> CalcPassiveAngles(const Pose&) const;
//   bool InWorkingMode(const Pose&) const;
//   std::vector<Body> CalcBodies(const Pose&) const;  // Body: com (Vec<T, kSpaceDim>), mass, ...
//
// The bodies are BodyFrame<T> (models/rr_dyad_mechanism.h) for a planar
// mechanism, with an angle, and SpatialBodyFrame<T> (models/mechanisms/delta.h)
// for a spatial one, with a unit axis.
//
// RrDyadMechanism (models/rr_dyad_mechanism.h) implements it for every robot
// built of RR dyads; a mechanism of another topology implements it directly.
// A header in models/mechanisms/ that ends with FASSMC_REGISTER_MECHANISM(Name)
// is picked up by the build (src/CMakeLists.txt) and becomes selectable by
// its kName in robot files: nothing else has to change.
#pragma once

#ifndef FASSMC_REGISTER_MECHANISM
#define FASSMC_REGISTER_MECHANISM(Name)
#endif
