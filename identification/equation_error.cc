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
  // g: the drive gains' block (num_joints), or null when they are not fitted.
  SharedTorques(const FilteredModel& model, const double* p, const double* g) : model_(model), p_(p), g_(g) {}

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override {
    if (new_evaluation_point && valid_ && !Same()) valid_ = false;
    if (valid_ && (!evaluate_jacobians || has_jacobian_)) return;
    model_.Evaluate(p_, &r_, evaluate_jacobians ? &J_ : nullptr, g_, evaluate_jacobians && g_ ? &Jg_ : nullptr);
    at_.assign(p_, p_ + model_.num_params());
    if (g_) at_g_.assign(g_, g_ + model_.num_joints());
    valid_ = true;
    has_jacobian_ = evaluate_jacobians;
  }

  const Eigen::VectorXd& residuals() const { return r_; }
  const Eigen::MatrixXd& jacobian() const { return J_; }
  const Eigen::MatrixXd& gain_jacobian() const { return Jg_; }
  bool has_jacobian() const { return has_jacobian_; }

 private:
  bool Same() const {
    return std::equal(p_, p_ + model_.num_params(), at_.begin()) && (!g_ || std::equal(g_, g_ + model_.num_joints(), at_g_.begin()));
  }

  const FilteredModel& model_;
  const double* p_;
  const double* g_;
  ParamVector at_;  // the point of r_ and J_
  std::vector<double> at_g_;
  bool valid_ = false, has_jacobian_ = false;
  Eigen::VectorXd r_;
  Eigen::MatrixXd J_, Jg_;
};

namespace {

// The residual of one fitted row, the joints' torques: rows of what
// SharedTorques prepared. Its blocks: p, and the drive gains when fitted.
class RowCost : public ceres::CostFunction {
 public:
  RowCost(const EquationErrorProblem::SharedTorques* shared, int row, int num_joints, int num_params, bool gains)
      : shared_(shared), row_(row), n_(num_joints), np_(num_params), gains_(gains) {
    set_num_residuals(num_joints);
    mutable_parameter_block_sizes()->push_back(num_params);
    if (gains) mutable_parameter_block_sizes()->push_back(num_joints);
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const Eigen::VectorXd& r = shared_->residuals();
    const bool need = jacobians && jacobians[0];
    const bool need_g = gains_ && jacobians && jacobians[1];
    assert(!(need || need_g) || shared_->has_jacobian());
    for (int i = 0; i < n_; ++i) {
      residuals[i] = r[row_ * n_ + i];
      if (!std::isfinite(residuals[i])) return false;
      if (need) {
        for (int k = 0; k < np_; ++k) jacobians[0][i * np_ + k] = shared_->jacobian()(row_ * n_ + i, k);
      }
      if (need_g) {
        for (int j = 0; j < n_; ++j) jacobians[1][i * n_ + j] = shared_->gain_jacobian()(row_ * n_ + i, j);
      }
    }
    return true;
  }

 private:
  const EquationErrorProblem::SharedTorques* shared_;
  int row_, n_, np_;
  bool gains_;
};

}  // namespace

EquationErrorProblem::EquationErrorProblem(const FilteredModel& fm, const IdentifyOptions& opt,
                                           const SolveSetup& setup, double* p, double* g)
    : shared_(std::make_unique<SharedTorques>(fm, p, g)) {
  ceres::Problem::Options popt;
  popt.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  popt.evaluation_callback = shared_.get();
  problem_ = std::make_unique<ceres::Problem>(popt);
  AddParameterBlock(setup, p, problem_.get());
  if (g) {
    problem_->AddParameterBlock(g, fm.num_joints());
    for (int i = 0; i < fm.num_joints(); ++i) problem_->SetParameterLowerBound(g, i, 1e-6);
  }
  for (int k = 0; k < fm.num_rows(); ++k) {
    auto* cost = new RowCost(shared_.get(), k, fm.num_joints(), fm.num_params(), g != nullptr);
    if (g) problem_->AddResidualBlock(cost, MakeLoss(opt.loss, opt.loss_scale), p, g);
    else problem_->AddResidualBlock(cost, MakeLoss(opt.loss, opt.loss_scale), p);
  }
}

EquationErrorProblem::~EquationErrorProblem() = default;

void FitEquationError(const FilteredModel& fm, const IdentifyOptions& opt, const SolveSetup& setup, ParamVector* p,
                      SolveReport* report, const std::function<void(int, double)>& progress) {
  const bool gains = opt.drive_gains.has_value();
  std::vector<double> g(fm.num_joints(), 1.0);
  EquationErrorProblem eq(fm, opt, setup, p->data(), gains ? g.data() : nullptr);
  IdentifyOptions serial = opt;
  serial.threads = 1;  // the model's evaluation has its own threads
  Solve(serial, ceres::DENSE_QR, progress, setup.interrupt, eq.problem(), report);
  ComputeCovariance(p->data(), eq.problem(), /*sparse=*/false, 1, report, gains ? g.data() : nullptr, fm.num_joints());
  if (gains) report->gains = g;
}

}  // namespace fassmc::identification::internal
