// The equation-error method: Levenberg-Marquardt on the filtered torque
// residual F(tau_meas) - F(tau_model(p)) of every fitted row. The filter
// couples all samples, so the model's torques are computed for all rows at
// once, before Ceres asks the rows' residual blocks for their parts.
#include <ceres/ceres.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <memory>

#include "identification/internal.h"
#include "identification/torque_model.h"

namespace fassmc::identification::internal {

// The residual and Jacobian of the FilteredModel at the point Ceres is about
// to evaluate (the parameter block p, which Ceres has updated), shared by
// the residual blocks of all rows: computed once per point, before Ceres
// asks the blocks for their rows. A point first evaluated without its
// Jacobian is evaluated again, with Jets, when Ceres asks for the Jacobian.
//
// A point is new when its values are: Ceres also says new_evaluation_point
// when it evaluates again a point it has just evaluated. Its projected line
// search (the problem has bounds) evaluates x + delta with the gradient, and
// then, the full step taken, x + delta once more as the candidate; the
// candidate's cost then comes from the same evaluation, with Jets.
class EquationErrorProblem::SharedTorques : public ceres::EvaluationCallback {
 public:
  SharedTorques(const FilteredModel& model, const double* p) : model_(model), p_(p) {}

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override {
    if (new_evaluation_point && valid_ && !std::equal(p_, p_ + kNumParams, at_.begin())) valid_ = false;
    if (valid_ && (!evaluate_jacobians || has_jacobian_)) return;
    model_.Evaluate(p_, &r_, evaluate_jacobians ? &J_ : nullptr);
    std::copy(p_, p_ + kNumParams, at_.begin());
    valid_ = true;
    has_jacobian_ = evaluate_jacobians;
  }

  const Eigen::VectorXd& residuals() const { return r_; }
  const Eigen::MatrixXd& jacobian() const { return J_; }
  bool has_jacobian() const { return has_jacobian_; }

 private:
  const FilteredModel& model_;
  const double* p_;
  ParamVector at_{};  // the point of r_ and J_
  bool valid_ = false, has_jacobian_ = false;
  Eigen::VectorXd r_;
  Eigen::MatrixXd J_;
};

namespace {

// The residual of one fitted row, the joints' torques: rows of what
// SharedTorques prepared.
class RowCost : public ceres::CostFunction {
 public:
  RowCost(const EquationErrorProblem::SharedTorques* shared, int row, int num_joints)
      : shared_(shared), row_(row), n_(num_joints) {
    set_num_residuals(num_joints);
    mutable_parameter_block_sizes()->push_back(kNumParams);
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const Eigen::VectorXd& r = shared_->residuals();
    const bool need = jacobians && jacobians[0];
    assert(!need || shared_->has_jacobian());
    for (int i = 0; i < n_; ++i) {
      residuals[i] = r[row_ * n_ + i];
      if (!std::isfinite(residuals[i])) return false;
      if (need) {
        for (int k = 0; k < kNumParams; ++k) jacobians[0][i * kNumParams + k] = shared_->jacobian()(row_ * n_ + i, k);
      }
    }
    return true;
  }

 private:
  const EquationErrorProblem::SharedTorques* shared_;
  int row_, n_;
};

}  // namespace

EquationErrorProblem::EquationErrorProblem(const FilteredModel& fm, const IdentifyOptions& opt,
                                           const SolveSetup& setup, double* p)
    : shared_(std::make_unique<SharedTorques>(fm, p)) {
  ceres::Problem::Options popt;
  popt.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  popt.evaluation_callback = shared_.get();
  problem_ = std::make_unique<ceres::Problem>(popt);
  AddParameterBlock(setup, p, problem_.get());
  for (int k = 0; k < fm.num_rows(); ++k) {
    problem_->AddResidualBlock(new RowCost(shared_.get(), k, fm.num_joints()), MakeLoss(opt.loss, opt.loss_scale), p);
  }
}

EquationErrorProblem::~EquationErrorProblem() = default;

void FitEquationError(const FilteredModel& fm, const IdentifyOptions& opt, const SolveSetup& setup, ParamVector* p,
                      SolveReport* report, const std::function<void(int, double)>& progress) {
  EquationErrorProblem eq(fm, opt, setup, p->data());
  IdentifyOptions serial = opt;
  serial.threads = 1;  // the model's evaluation has its own threads
  Solve(serial, ceres::DENSE_QR, progress, setup.interrupt, eq.problem(), report);
  ComputeCovariance(p->data(), eq.problem(), /*sparse=*/false, 1, report);
}

}  // namespace fassmc::identification::internal
