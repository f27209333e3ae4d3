// The model side of the equation error (not a public interface): a recording
// prepared for the fit, and the model's torques on it through the filter F,
// with their derivatives by the dynamic parameters (Jets).
#pragma once

#include <memory>

#include <Eigen/Dense>

#include "identification/filter.h"
#include "identification/identify.h"
#include "identification/internal.h"
#include "identification/recording.h"
#include "models/robot_params.h"

namespace fassmc::identification::internal {

// A recording prepared for the equation error (Prepare) and the task poses X
// of its samples, solved for the robot's mechanism.
struct ModelData {
  PreparedData prepared;
  StateSamples states;
};

// Prepares `rec` and solves its poses by forward kinematics. Throws
// std::invalid_argument for an unknown mechanism, a log of another number of
// joints, a log too short for the filter, or angles the loops cannot close.
ModelData MakeData(const RobotParams<double>& robot, const Recording& rec, const PreprocessOptions& opt);

// The equation error of the fitted rows k and joints i, at parameters p (in
// DynamicParamNames() order),
//   r_(k n + i)(p) = F(tau_meas)_(k, i) - F(tau_model(theta, theta', theta''; p))_(k, i),
// and its Jacobian d r / d p. The model's torques are the simulator's inverse
// dynamics at every sample (on `threads` threads, Jets for the derivatives),
// each column then through the zero-phase filter F, the fitted rows picked
// out. The poses are solved once, in double, since they do not depend on p.
// `robot` and `data` must outlive the model.
class FilteredModel {
 public:
  FilteredModel(const RobotParams<double>& robot, const ModelData& data, int threads);
  ~FilteredModel();

  const ModelData& data() const { return data_; }
  int num_joints() const { return num_joints_; }
  int num_rows() const { return static_cast<int>(data_.prepared.rows.size()); }
  int num_residuals() const { return num_rows() * num_joints_; }

  // r (num_residuals) and, if J is not null, d r / d p (num_residuals x
  // kNumParams). The values of r differ in the last bits between the two
  // cases (a Jet's value is not always rounded as the double's).
  void Evaluate(const double* p, Eigen::VectorXd* r, Eigen::MatrixXd* J) const;

  // F(tau_model(p)) and F(tau_meas) of the fitted rows (rows x joints).
  void Torques(const double* p, Eigen::MatrixXd* model, Eigen::MatrixXd* measured) const;

  class Mechanism;  // the robot's mechanism: its poses and inverse dynamics (torque_model.cc)

 private:
  const ModelData& data_;
  int threads_;
  int num_joints_;
  std::unique_ptr<const Mechanism> mechanism_;
};

}  // namespace fassmc::identification::internal
