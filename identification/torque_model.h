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
// DynamicParamNames(robot) order),
//   r_(k n + i)(p) = g_i F(tau_meas)_(k, i) - F(tau_model(theta, theta', theta''; p))_(k, i),
// and its Jacobian d r / d p. The model's torques are the simulator's inverse
// dynamics at every sample (on `threads` threads, Jets for the derivatives),
// each column then through the zero-phase filter F, the fitted rows picked
// out. The poses are solved once, in double, since they do not depend on p.
// The drive gains g are 1 unless given (the log's torques as read).
//
// With a payload log (AddPayload), its fitted rows follow the main log's,
// its model torques at p with `mass` added to m_p: the known mass fixes the
// scale the gains and the parameters share.
// `robot` and the data must outlive the model.
class FilteredModel {
 public:
  FilteredModel(const RobotParams<double>& robot, const ModelData& data, int threads);
  ~FilteredModel();

  // A second log of the robot carrying `mass` [kg] more at the platform.
  void AddPayload(const ModelData& payload, double mass);

  const ModelData& data() const { return data_; }
  int num_joints() const { return num_joints_; }
  int num_params() const { return num_params_; }  // DynamicParamNames(robot)
  // Fitted rows: the main log's, then the payload log's.
  int num_rows() const { return main_rows() + payload_rows(); }
  int main_rows() const { return static_cast<int>(data_.prepared.rows.size()); }
  int payload_rows() const { return payload_ ? static_cast<int>(payload_->prepared.rows.size()) : 0; }
  int num_residuals() const { return num_rows() * num_joints_; }
  bool has_payload() const { return payload_ != nullptr; }

  // r (num_residuals) and, if J is not null, d r / d p (num_residuals x
  // num_params), at drive gains g (num_joints; null: all 1), and, if Jg is
  // not null, d r / d g (num_residuals x num_joints). The values of r differ
  // in the last bits between the cases with and without J (a Jet's value is
  // not always rounded as the double's).
  void Evaluate(const double* p, Eigen::VectorXd* r, Eigen::MatrixXd* J, const double* g = nullptr,
                Eigen::MatrixXd* Jg = nullptr) const;

  // g F(tau_meas) and F(tau_model(p)) of the main log's fitted rows (rows x joints).
  void Torques(const double* p, Eigen::MatrixXd* model, Eigen::MatrixXd* measured, const double* g = nullptr) const;

  class Mechanism;  // the robot's mechanism: its poses and inverse dynamics (torque_model.cc)

 private:
  // One log's filtered model torques at p, with derivatives when width > 1.
  Eigen::MatrixXd FilteredTorques(const Mechanism& mech, const ModelData& data, const double* p, int width) const;

  const RobotParams<double>& robot_;
  const ModelData& data_;
  int threads_;
  int num_params_;
  int num_joints_;
  std::unique_ptr<const Mechanism> mechanism_;
  const ModelData* payload_ = nullptr;
  double payload_mass_ = 0.0;
  int payload_index_ = 0;  // m_p in the parameter vector, resolved once
  std::unique_ptr<const Mechanism> payload_mechanism_;
};

}  // namespace fassmc::identification::internal
