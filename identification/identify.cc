// The equation-error method, the identifiability analysis and the results
// common to both methods.
#include "identification/identify.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <mutex>
#include <thread>

#include "identification/internal.h"
#include "models/registry.h"

namespace fassmc::identification {

using internal::kNumParams;
using internal::ParamVector;

const char* MethodName(Method m) { return m == Method::kEquationError ? "equation_error" : "output_error"; }

const char* LossName(Loss l) {
  switch (l) {
    case Loss::kNone: return "none";
    case Loss::kHuber: return "huber";
    case Loss::kCauchy: return "cauchy";
    case Loss::kSoftL1: return "soft_l1";
  }
  return "?";
}

const char* ParamStatusName(ParamStatus s) {
  switch (s) {
    case ParamStatus::kIdentified: return "identified";
    case ParamStatus::kNotIdentifiable: return "not identifiable";
    case ParamStatus::kFixed: return "fixed";
    case ParamStatus::kAtBound: return "at bound";
  }
  return "?";
}

const std::vector<std::string>& DefaultPriority() {
  static const std::vector<std::string> order{"I1", "I2", "I_p", "m_p", "b_v", "f_c", "r2", "m2", "r1", "m1"};
  return order;
}

void IdentifyOptions::Validate() const {
  for (const std::string& name : free) internal::ParamIndex(name);
  for (const std::string& name : priority) internal::ParamIndex(name);
  for (const auto& [name, b] : bounds) {
    internal::ParamIndex(name);
    if (!(b.first <= b.second)) {
      throw std::invalid_argument("bounds." + name + ": expected lower <= upper");
    }
  }
  for (const auto& [name, s] : prior_std) {
    internal::ParamIndex(name);
    if (!(s > 0)) throw std::invalid_argument("prior_std." + name + ": expected a positive standard deviation");
  }
  if (!(loss_scale > 0)) throw std::invalid_argument("loss_scale: expected a positive number");
  if (!(rank_tolerance > 0 && rank_tolerance < 1)) throw std::invalid_argument("rank_tolerance: expected (0, 1)");
  if (max_iterations < 1) throw std::invalid_argument("max_iterations: expected at least 1");
  if (threads < 0) throw std::invalid_argument("threads: expected >= 0 (0: all cores)");
  if (!(window_s > 0)) throw std::invalid_argument("window_s: expected a positive window length [s]");
  if (!(theta_std > 0)) throw std::invalid_argument("theta_std: expected a positive scale [rad]");
  if (!(dtheta_std > 0)) throw std::invalid_argument("dtheta_std: expected a positive scale [rad/s]");
  if (!(continuity_weight >= 0)) throw std::invalid_argument("continuity_weight: expected >= 0");
  try {
    preprocess.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("filter.") + e.what());
  }
}

std::string BaseParameter::Formula() const {
  std::ostringstream s;
  s.precision(4);
  for (size_t k = 0; k < terms.size(); ++k) {
    const double c = terms[k].second;
    if (k == 0) {
      s << terms[k].first;
      continue;
    }
    s << (c < 0 ? " - " : " + ") << std::abs(c) << " " << terms[k].first;
  }
  return s.str();
}

namespace internal {

int ParamIndex(const std::string& name) {
  const std::vector<std::string>& names = DynamicParamNames();
  for (int k = 0; k < kNumParams; ++k) {
    if (names[k] == name) return k;
  }
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown parameter \"" + name + "\" (expected one of " + known + ")");
}

ParamVector GetDynamicParams(const RobotParams<double>& robot) {
  ParamVector p{};
  RobotParams<double> copy = robot;
  for (int k = 0; k < kNumParams; ++k) p[k] = *FindScalarField(&copy, DynamicParamNames()[k]);
  return p;
}

}  // namespace internal

namespace {

// The model's torques tau_model(p) of the samples [begin, end), by the
// simulator's inverse dynamics, written from `out` on (kN per sample).
template <class Tag>
struct ModelTorques {
  using Mech = typename Tag::template Of<double>;
  static constexpr int kN = Mech::kNumActive, kNX = Mech::kNumTask;
  const RobotParams<double>* robot;
  const StateSamples* states;
  int begin, end;
  // The poses of the samples solved in double, if at hand: cast instead of recomputed.
  const std::vector<typename ActiveJointModel<Mech>::Pose>* poses = nullptr;

  template <typename J>
  void operator()(const J* p, J* out) const {
    using M = typename Tag::template Of<J>;
    RobotParams<J> P = robot->template Cast<J>();
    internal::SetDynamicParams(p, &P);
    const ActiveJointModel<M> model(P);
    typename ActiveJointModel<M>::Pose q;
    Vec<J, kN> th, dth, ddth;
    Vec<J, kNX> X;
    for (int s = begin; s < end; ++s) {
      for (int i = 0; i < kN; ++i) {
        th[i] = J(states->theta(s, i));
        dth[i] = J(states->dtheta(s, i));
        ddth[i] = J(states->ddtheta(s, i));
      }
      if (poses) {
        q = (*poses)[s].template Cast<J>();
      } else {
        for (int j = 0; j < kNX; ++j) X[j] = J(states->X(s, j));
        model.CalcPose(th, X, &q);
      }
      const Vec<J, kN> t = model.CalcInverseDynamics(q, dth, ddth);
      for (int i = 0; i < kN; ++i) out[(s - begin) * kN + i] = t[i];
    }
  }
};

// The model's torques of the samples [begin, end) into rows of `out`: per
// joint i, column i * width the torque and, when width is 1 + kNumParams,
// the next kNumParams columns its derivatives by the parameters (Jets).
template <class Tag>
void EvalModelTorques(const RobotParams<double>& robot, const StateSamples& states,
                      const std::vector<typename ActiveJointModel<typename Tag::template Of<double>>::Pose>* poses,
                      const double* p, int width, int begin, int end, Eigen::MatrixXd* out) {
  constexpr int kN = Tag::template Of<double>::kNumActive, kChunk = 64;
  if (width > 1) {
    using Jet = ceres::Jet<double, kNumParams>;
    std::array<Jet, kNumParams> pj;
    for (int k = 0; k < kNumParams; ++k) pj[k] = Jet(p[k], k);
    std::vector<Jet> t(kChunk * kN);
    for (int b = begin; b < end; b += kChunk) {
      const int e = std::min(end, b + kChunk);
      ModelTorques<Tag>{&robot, &states, b, e, poses}(pj.data(), t.data());
      for (int s = b; s < e; ++s) {
        for (int i = 0; i < kN; ++i) {
          const Jet& v = t[(s - b) * kN + i];
          (*out)(s, i * width) = v.a;
          out->row(s).segment(i * width + 1, kNumParams) = v.v.transpose();
        }
      }
    }
  } else {
    std::vector<double> t(kChunk * kN);
    for (int b = begin; b < end; b += kChunk) {
      const int e = std::min(end, b + kChunk);
      ModelTorques<Tag>{&robot, &states, b, e, poses}(p, t.data());
      for (int s = b; s < e; ++s) {
        for (int i = 0; i < kN; ++i) (*out)(s, i) = t[(s - b) * kN + i];
      }
    }
  }
}

template <class Tag>
Eigen::MatrixXd TorqueJacobian(const RobotParams<double>& robot, const StateSamples& states) {
  constexpr int kN = Tag::template Of<double>::kNumActive, kW = 1 + kNumParams;
  const ParamVector p = internal::GetDynamicParams(robot);
  const int n = static_cast<int>(states.theta.rows());
  Eigen::MatrixXd t(n, kN * kW);
  EvalModelTorques<Tag>(robot, states, nullptr, p.data(), kW, 0, n, &t);
  Eigen::MatrixXd J(n * kN, kNumParams);
  for (int s = 0; s < n; ++s) {
    for (int i = 0; i < kN; ++i) J.row(s * kN + i) = t.row(s).segment(i * kW + 1, kNumParams);
  }
  return J;
}

// A recording prepared and its poses solved, for the robot's mechanism.
struct Data {
  PreparedData prepared;
  StateSamples states;
};

template <class Tag>
Data MakeData(const RobotParams<double>& robot, const Recording& rec, const PreprocessOptions& opt) {
  using Mech = typename Tag::template Of<double>;
  if (rec.num_joints() != Mech::kNumActive) {
    throw std::invalid_argument("theta: the log has " + std::to_string(rec.num_joints()) + " joints, the robot (a " +
                                robot.type + ") has " + std::to_string(Mech::kNumActive));
  }
  Data d;
  d.prepared = Prepare(rec, opt);
  const ActiveJointModel<Mech> model(robot);
  d.states.theta = d.prepared.theta;
  d.states.dtheta = d.prepared.dtheta;
  d.states.ddtheta = d.prepared.ddtheta;
  d.states.X = internal::SolvePoses(model, d.prepared.theta, 0);
  return d;
}

// The equation error of the prepared rows, F(tau_meas) - F(tau_model(p)),
// and its Jacobian: the model's torques at every sample (Jets for the
// derivatives, on several threads), each column through the filter F, the
// fitted rows picked out.
template <class Tag>
class FilteredModel {
 public:
  static constexpr int kN = Tag::template Of<double>::kNumActive;

  FilteredModel(const RobotParams<double>& robot, const Data& data, int threads)
      : robot_(robot), data_(data), threads_(std::max(1, threads)) {
    // The kinematics do not depend on what is identified: solve every pose once.
    using Mech = typename Tag::template Of<double>;
    const ActiveJointModel<Mech> model(robot);
    const StateSamples& st = data.states;
    poses_.resize(st.theta.rows());
    for (Eigen::Index s = 0; s < st.theta.rows(); ++s) {
      model.CalcPose(st.theta.row(s).transpose(), st.X.row(s).transpose(), &poses_[s]);
    }
  }

  int num_residuals() const { return static_cast<int>(data_.prepared.rows.size()) * kN; }

  // r (num_residuals) and, if J is not null, d r / d p (num_residuals x kNumParams).
  void Evaluate(const double* p, Eigen::VectorXd* r, Eigen::MatrixXd* J) const {
    const int n = data_.prepared.num_samples();
    const int width = J ? 1 + kNumParams : 1;
    Eigen::MatrixXd model(n, kN * width);  // per joint: value, then the derivatives
    auto run = [&](int begin, int end) {
      EvalModelTorques<Tag>(robot_, data_.states, &poses_, p, width, begin, end, &model);
    };
    std::vector<std::thread> pool;
    const int per = (n + threads_ - 1) / threads_;
    for (int t = 1; t < threads_; ++t) pool.emplace_back(run, std::min(n, t * per), std::min(n, (t + 1) * per));
    run(0, std::min(n, per));
    for (auto& th : pool) th.join();
    for (int c = 0; c < model.cols(); ++c) model.col(c) = data_.prepared.torque_filter.Apply(model.col(c));
    const std::vector<int>& rows = data_.prepared.rows;
    r->resize(num_residuals());
    if (J) J->resize(num_residuals(), kNumParams);
    for (size_t k = 0; k < rows.size(); ++k) {
      for (int i = 0; i < kN; ++i) {
        (*r)[k * kN + i] = data_.prepared.tau_filtered(rows[k], i) - model(rows[k], i * width);
        if (J) J->row(k * kN + i) = -model.row(rows[k]).segment(i * width + 1, kNumParams);
      }
    }
  }

  // The filtered model torques of the fitted rows (rows x joints) and the measured ones.
  void Torques(const double* p, Eigen::MatrixXd* model, Eigen::MatrixXd* measured) const {
    Eigen::VectorXd r;
    Evaluate(p, &r, nullptr);
    const std::vector<int>& rows = data_.prepared.rows;
    model->resize(rows.size(), kN);
    measured->resize(rows.size(), kN);
    for (size_t k = 0; k < rows.size(); ++k) {
      for (int i = 0; i < kN; ++i) {
        (*measured)(k, i) = data_.prepared.tau_filtered(rows[k], i);
        (*model)(k, i) = (*measured)(k, i) - r[k * kN + i];
      }
    }
  }

 private:
  const RobotParams<double>& robot_;
  const Data& data_;
  int threads_;
  std::vector<typename ActiveJointModel<typename Tag::template Of<double>>::Pose> poses_;
};

// One evaluation of FilteredModel shared by the residual blocks of all rows
// (Ceres evaluates them one by one, maybe on several threads).
template <class Tag>
class SharedEvaluation {
 public:
  explicit SharedEvaluation(const FilteredModel<Tag>& model) : model_(model) {}
  // The residual and Jacobian at p, computed once per distinct p.
  void Get(const double* p, bool jacobian, const Eigen::VectorXd** r, const Eigen::MatrixXd** J) {
    std::lock_guard<std::mutex> lock(mutex_);
    bool same = valid_ && (!jacobian || has_jacobian_);
    for (int k = 0; same && k < kNumParams; ++k) same = p[k] == p_[k];
    if (!same) {
      model_.Evaluate(p, &r_, jacobian ? &J_ : nullptr);
      std::copy(p, p + kNumParams, p_.begin());
      valid_ = true;
      has_jacobian_ = jacobian;
    }
    *r = &r_;
    *J = &J_;
  }

 private:
  const FilteredModel<Tag>& model_;
  std::mutex mutex_;
  ParamVector p_{};
  bool valid_ = false, has_jacobian_ = false;
  Eigen::VectorXd r_;
  Eigen::MatrixXd J_;
};

// The residual of one fitted row: kN torques.
template <class Tag>
class RowCost : public ceres::SizedCostFunction<FilteredModel<Tag>::kN, kNumParams> {
 public:
  static constexpr int kN = FilteredModel<Tag>::kN;
  RowCost(SharedEvaluation<Tag>* shared, int row) : shared_(shared), row_(row) {}
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const Eigen::VectorXd* r;
    const Eigen::MatrixXd* J;
    const bool need = jacobians && jacobians[0];
    shared_->Get(params[0], need, &r, &J);
    for (int i = 0; i < kN; ++i) {
      residuals[i] = (*r)[row_ * kN + i];
      if (!std::isfinite(residuals[i])) return false;
      if (need) {
        for (int k = 0; k < kNumParams; ++k) jacobians[0][i * kNumParams + k] = (*J)(row_ * kN + i, k);
      }
    }
    return true;
  }

 private:
  SharedEvaluation<Tag>* shared_;
  int row_;
};

TorqueFit CompareTorques(const Eigen::MatrixXd& measured, const Eigen::MatrixXd& model, const PreparedData& prepared) {
  TorqueFit f;
  for (int k : prepared.rows) f.t.push_back(prepared.t[k]);
  f.measured = measured;
  f.model = model;
  f.num_samples = static_cast<int>(measured.rows());
  for (Eigen::Index i = 0; i < measured.cols(); ++i) {
    const Eigen::VectorXd m = measured.col(i), e = m - model.col(i);
    const double n = static_cast<double>(m.size());
    const double sse = e.squaredNorm(), sst = (m.array() - m.mean()).square().sum();
    f.rms_error.push_back(std::sqrt(sse / n));
    f.rms_torque.push_back(std::sqrt(m.squaredNorm() / n));
    f.r_squared.push_back(sst > 0 ? 1.0 - sse / sst : 0.0);
  }
  return f;
}

// (p_k - p0_k) / std_k in units of the data residuals' standard deviation.
struct PriorResidual {
  int k;
  double mean, inv_std;
  template <typename J>
  bool operator()(const J* p, J* r) const {
    r[0] = (p[k] - J(mean)) * J(inv_std);
    return true;
  }
};

}  // namespace

namespace internal {

ProgressCallback::ProgressCallback(const std::function<void(int, double)>& f, const std::atomic<bool>* interrupt)
    : f_(f), interrupt_(interrupt) {}

ceres::CallbackReturnType ProgressCallback::operator()(const ceres::IterationSummary& s) {
  if (f_) f_(s.iteration, s.cost);
  // Terminating "successfully" keeps the parameters of the last accepted step.
  return interrupt_ && interrupt_->load() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
}

ceres::LossFunction* MakeLoss(Loss loss, double scale) {
  switch (loss) {
    case Loss::kNone: return nullptr;
    case Loss::kHuber: return new ceres::HuberLoss(scale);
    case Loss::kCauchy: return new ceres::CauchyLoss(scale);
    case Loss::kSoftL1: return new ceres::SoftLOneLoss(scale);
  }
  return nullptr;
}

void AddParameterBlock(const SolveSetup& setup, double* p, ceres::Problem* problem) {
  problem->AddParameterBlock(p, kNumParams);
  std::vector<int> fixed;
  for (int k = 0; k < kNumParams; ++k) {
    if (std::find(setup.vary.begin(), setup.vary.end(), k) == setup.vary.end()) fixed.push_back(k);
  }
  if (!fixed.empty()) problem->SetManifold(p, new ceres::SubsetManifold(kNumParams, fixed));
  for (int k : setup.vary) {
    if (std::isfinite(setup.lower[k])) problem->SetParameterLowerBound(p, k, setup.lower[k]);
    if (std::isfinite(setup.upper[k])) problem->SetParameterUpperBound(p, k, setup.upper[k]);
  }
  for (const auto& [k, std] : setup.priors) {
    problem->AddResidualBlock(new ceres::AutoDiffCostFunction<PriorResidual, 1, kNumParams>(
                                  new PriorResidual{k, setup.initial[k], setup.prior_scale / std}),
                              nullptr, p);
  }
}

int NumThreads(const IdentifyOptions& opt) {
  return opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void Solve(const IdentifyOptions& opt, ceres::LinearSolverType solver, const std::function<void(int, double)>& progress,
           const std::atomic<bool>* interrupt, ceres::Problem* problem, SolveReport* report) {
  ceres::Solver::Options so;
  so.linear_solver_type = solver;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = NumThreads(opt);
  so.logging_type = ceres::SILENT;
  // Parameters to 1e-9 relative are far finer than any log determines them.
  so.function_tolerance = 1e-10;
  so.parameter_tolerance = 1e-9;
  so.gradient_tolerance = 1e-14;
  ProgressCallback cb(progress, interrupt);
  so.callbacks.push_back(&cb);
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem, &summary);
  report->iterations = static_cast<int>(summary.iterations.size()) - 1;
  report->initial_cost = summary.initial_cost;
  report->final_cost = summary.final_cost;
  report->termination = summary.message;
  report->num_residuals = summary.num_residuals;
}

bool ComputeCovariance(double* p, ceres::Problem* problem, bool sparse, int threads, SolveReport* report) {
  ceres::Covariance::Options copt;
  copt.algorithm_type = sparse ? ceres::SPARSE_QR : ceres::DENSE_SVD;
  if (!sparse) {
    copt.null_space_rank = -1;
    copt.min_reciprocal_condition_number = 1e-14;
  }
  copt.num_threads = threads;
  ceres::Covariance cov(copt);
  std::vector<std::pair<const double*, const double*>> blocks{{p, p}};
  if (!cov.Compute(blocks, problem)) {
    report->covariance_failure = "ceres::Covariance could not invert the problem's Jacobian";
    return false;
  }
  report->covariance.resize(kNumParams, kNumParams);
  cov.GetCovarianceBlock(p, p, report->covariance.data());
  return true;
}

}  // namespace internal

namespace {

// Equation error: Levenberg-Marquardt on the filtered torque residual of
// every fitted row.
template <class Tag>
void FitEquationError(const FilteredModel<Tag>& fm, const IdentifyOptions& opt, const internal::SolveSetup& setup,
                      ParamVector* p, internal::SolveReport* report, const std::function<void(int, double)>& progress) {
  SharedEvaluation<Tag> shared(fm);
  ceres::Problem::Options popt;
  popt.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  internal::AddParameterBlock(setup, p->data(), &problem);
  const int rows = fm.num_residuals() / FilteredModel<Tag>::kN;
  for (int k = 0; k < rows; ++k) {
    problem.AddResidualBlock(new RowCost<Tag>(&shared, k), internal::MakeLoss(opt.loss, opt.loss_scale), p->data());
  }
  IdentifyOptions serial = opt;
  serial.threads = 1;  // the shared evaluation has its own threads
  internal::Solve(serial, ceres::DENSE_QR, progress, setup.interrupt, &problem, report);
  internal::ComputeCovariance(p->data(), &problem, /*sparse=*/false, 1, report);
}

template <class Tag>
IdentifyResult IdentifyWith(const RobotParams<double>& robot, const Recording& rec, const IdentifyOptions& opt,
                            const std::function<void(int, double)>& progress, const std::atomic<bool>* interrupt) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::string>& names = DynamicParamNames();
  IdentifyResult res;
  res.method = opt.method;
  const Data data = MakeData<Tag>(robot, rec, opt.preprocess);
  res.preprocessing = data.prepared.description;
  const FilteredModel<Tag> fm(robot, data, internal::NumThreads(opt));
  auto jacobian_at = [&](const ParamVector& p) {
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    fm.Evaluate(p.data(), &r, &J);
    return Eigen::MatrixXd(-J);  // d tau_model / d p
  };

  // The free parameters in the order of the names.
  std::vector<std::string> free;
  for (const std::string& name : names) {
    if (opt.free.empty() || std::find(opt.free.begin(), opt.free.end(), name) != opt.free.end()) free.push_back(name);
  }
  if (free.empty()) throw std::invalid_argument("free: expected at least one parameter to identify");

  // Identifiability at the initial guess decides which parameters are fitted.
  // The residual and its Jacobian at the initial guess serve the analysis
  // and the check of bounds below.
  Eigen::VectorXd r0;
  Eigen::MatrixXd J0;
  fm.Evaluate(internal::GetDynamicParams(robot).data(), &r0, &J0);
  res.before = AnalyzeIdentifiability(-J0, free, opt.priority, opt.rank_tolerance);

  internal::SolveSetup setup;
  setup.interrupt = interrupt;
  auto stopped = [&] { return interrupt && interrupt->load(); };
  setup.initial = internal::GetDynamicParams(robot);
  for (int k = 0; k < kNumParams; ++k) {
    const std::string& name = names[k];
    const bool is_mass = name == "m1" || name == "m2" || name == "m_p";
    setup.lower[k] = is_mass ? 1e-6 : 0.0;
    setup.upper[k] = std::numeric_limits<double>::infinity();
    const auto b = opt.bounds.find(name);
    if (b != opt.bounds.end()) {
      setup.lower[k] = b->second.first;
      setup.upper[k] = b->second.second;
    }
    if (!(setup.initial[k] >= setup.lower[k] && setup.initial[k] <= setup.upper[k])) {
      throw std::invalid_argument("bounds." + name + ": the robot file's value " + std::to_string(setup.initial[k]) +
                                  " lies outside the bounds");
    }
  }
  for (const std::string& name : res.before.base) setup.vary.push_back(internal::ParamIndex(name));
  // Priors on identified parameters only; their unit is the residual's
  // standard deviation, which a first fit without priors estimates below.
  for (const auto& [name, s] : opt.prior_std) {
    const int k = internal::ParamIndex(name);
    if (std::find(setup.vary.begin(), setup.vary.end(), k) != setup.vary.end()) setup.priors.push_back({k, s});
  }

  auto fit = [&](const internal::SolveSetup& su, ParamVector* q, internal::SolveReport* rep,
                 const std::function<void(int, double)>& prog) {
    if (opt.method == Method::kEquationError) {
      FitEquationError<Tag>(fm, opt, su, q, rep, prog);
    } else {
      internal::FitOutputError(robot, rec, opt, su, q, rep, prog);
    }
  };
  ParamVector p = setup.initial;
  internal::SolveReport report;
  if (!setup.priors.empty()) {
    // First without priors, to learn the residual scale the priors are expressed in.
    internal::SolveSetup plain = setup;
    plain.priors.clear();
    ParamVector q = p;
    internal::SolveReport first;
    fit(plain, &q, &first, {});
    setup.prior_scale = std::sqrt(2.0 * first.final_cost / std::max(1, first.num_residuals));
  }
  // An identified parameter that would have to leave its bounds to carry its
  // whole combination with the others held at their priors (an inertia that
  // would have to be negative, say) goes to the end of the priority order
  // and is held at its prior; the next independent parameter carries the
  // combination instead. One Gauss-Newton step from the initial guess (the
  // torques are linear in most parameters) tells which before fitting; a
  // parameter that still ends at a bound after the fit is handled the same way.
  auto at_bound = [&](const ParamVector& q, int k) {
    const double scale = std::max(std::abs(q[k]), 1e-12);
    return std::abs(q[k] - setup.lower[k]) <= 1e-9 * scale || std::abs(q[k] - setup.upper[k]) <= 1e-9 * scale;
  };
  std::vector<std::string> demoted;
  auto reselect = [&](const std::vector<std::string>& blocked) {
    std::vector<std::string> order;
    for (const std::string& n : opt.priority.empty() ? DefaultPriority() : opt.priority) {
      if (std::find(blocked.begin(), blocked.end(), n) == blocked.end() &&
          std::find(demoted.begin(), demoted.end(), n) == demoted.end()) {
        order.push_back(n);
      }
    }
    for (const std::string& n : demoted) order.push_back(n);
    for (const std::string& n : blocked) order.push_back(n);
    const Identifiability again = AnalyzeIdentifiability(-J0, free, order, opt.rank_tolerance);
    if (again.base == res.before.base) return false;
    for (const std::string& n : blocked) demoted.push_back(n);
    std::string list;
    for (const auto& n : blocked) list += (list.empty() ? "" : ", ") + n;
    res.warnings.push_back(list + " would leave " + (blocked.size() > 1 ? "their bounds" : "its bounds") +
                           " to carry " + (blocked.size() > 1 ? "their combinations" : "its combination") +
                           " with the others at their priors; held at the prior, other parameters carry it");
    res.before = again;
    setup.vary.clear();
    for (const std::string& n : again.base) setup.vary.push_back(internal::ParamIndex(n));
    std::vector<std::pair<int, double>> priors;
    for (const auto& pr : setup.priors) {
      if (std::find(setup.vary.begin(), setup.vary.end(), pr.first) != setup.vary.end()) priors.push_back(pr);
    }
    setup.priors = priors;
    return true;
  };
  for (int round = 0; round < 3 && !res.before.dependent.empty(); ++round) {
    Eigen::MatrixXd JB(J0.rows(), setup.vary.size());
    for (size_t c = 0; c < setup.vary.size(); ++c) JB.col(c) = J0.col(setup.vary[c]);
    const Eigen::VectorXd step = -JB.colPivHouseholderQr().solve(r0);
    std::vector<std::string> blocked;
    for (size_t c = 0; c < setup.vary.size(); ++c) {
      const int k = setup.vary[c];
      const double v = setup.initial[k] + step[c];
      if (v < setup.lower[k] || v > setup.upper[k]) blocked.push_back(names[k]);
    }
    if (blocked.empty() || !reselect(blocked)) break;
  }
  fit(setup, &p, &report, progress);
  for (int round = 0; round < 2 && !res.before.dependent.empty() && !stopped(); ++round) {
    std::vector<std::string> blocked;
    for (int k : setup.vary) {
      if (at_bound(p, k)) blocked.push_back(names[k]);
    }
    if (blocked.empty() || !reselect(blocked)) break;
    const int before = report.iterations;
    p = setup.initial;
    fit(setup, &p, &report, progress);
    report.iterations += before;
  }
  res.interrupted = stopped();
  if (res.interrupted) res.warnings.push_back("interrupted: the values are where the solver had got to");
  res.iterations = report.iterations;
  res.initial_cost = report.initial_cost;
  res.final_cost = report.final_cost;
  res.termination = report.termination;
  res.num_samples = static_cast<int>(data.prepared.rows.size());
  res.num_windows = report.num_windows;

  // The identified robot and its fit.
  res.robot = robot;
  internal::SetDynamicParams(p.data(), &res.robot);
  const Eigen::MatrixXd J = jacobian_at(p);
  res.after = AnalyzeIdentifiability(J, free, opt.priority, opt.rank_tolerance);
  {
    Eigen::MatrixXd model, measured;
    fm.Torques(p.data(), &model, &measured);
    res.fit = CompareTorques(measured, model, data.prepared);
  }

  // Standard errors: the covariance scaled by the residual variance.
  const int dof = std::max(1, report.num_residuals - static_cast<int>(setup.vary.size()));
  const double sigma2 = 2.0 * report.final_cost / dof;
  if (!report.covariance_failure.empty()) res.warnings.push_back("standard errors: " + report.covariance_failure);

  for (int k = 0; k < kNumParams; ++k) {
    ParameterResult r;
    r.name = names[k];
    r.initial = setup.initial[k];
    r.value = p[k];
    const bool is_free = std::find(free.begin(), free.end(), names[k]) != free.end();
    const bool varied = std::find(setup.vary.begin(), setup.vary.end(), k) != setup.vary.end();
    if (!is_free) {
      r.status = ParamStatus::kFixed;
      r.note = "not free: the robot file's value";
    } else if (!varied) {
      r.status = ParamStatus::kNotIdentifiable;
      r.note = std::find(demoted.begin(), demoted.end(), names[k]) == demoted.end()
                   ? "the data do not determine it apart from the identified parameters; held at its prior"
                   : "could carry a combination, but only by leaving its bounds; held at its prior while another "
                     "parameter carries it";
    } else {
      r.status = ParamStatus::kIdentified;
      if (report.covariance.size() > 0 && report.covariance(k, k) >= 0) {
        r.std_error = std::sqrt(sigma2 * report.covariance(k, k));
      }
      if (at_bound(p, k)) {
        r.status = ParamStatus::kAtBound;
        r.note = "at its bound: the data push it beyond; its standard error does not apply";
        r.std_error = -1.0;
        res.warnings.push_back(r.name + " ended at its bound (" + std::to_string(p[k]) + ")");
      } else if (r.std_error > 0.1 * std::abs(p[k]) && std::abs(p[k]) > 0) {
        res.warnings.push_back(r.name + " is poorly determined: standard error " + std::to_string(r.std_error) +
                               " against a value of " + std::to_string(p[k]));
      }
    }
    res.params.push_back(r);
  }

  // Base parameters: each identified column absorbs the dependent ones,
  // J_d = J_B c_d (least squares, unscaled), to first order.
  std::vector<int> base_idx, dep_idx;
  for (int k : setup.vary) base_idx.push_back(k);
  for (const auto& n : res.before.dependent) dep_idx.push_back(internal::ParamIndex(n));
  Eigen::MatrixXd JB(J.rows(), base_idx.size());
  for (size_t c = 0; c < base_idx.size(); ++c) JB.col(c) = J.col(base_idx[c]);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(JB);
  std::vector<std::vector<std::pair<std::string, double>>> extra(base_idx.size());
  for (int d : dep_idx) {
    if (J.col(d).norm() == 0.0) {
      res.warnings.push_back(names[d] + " does not reach the torques at all on this log; held at its prior " +
                             std::to_string(p[d]));
      continue;
    }
    const Eigen::VectorXd c = qr.solve(J.col(d));
    std::string where;
    for (size_t b = 0; b < base_idx.size(); ++b) {
      const double scale = J.col(d).norm() / std::max(J.col(base_idx[b]).norm(), 1e-300);
      if (std::abs(c[b]) > 1e-6 * scale) {
        extra[b].push_back({names[d], c[b]});
        where += (where.empty() ? "" : ", ") + names[base_idx[b]];
      }
    }
    res.warnings.push_back(names[d] + " is not identifiable from this log (it reaches the torques only through " +
                           (where.empty() ? std::string("the other parameters") : where) + "); held at its prior " +
                           std::to_string(p[d]));
  }
  for (size_t b = 0; b < base_idx.size(); ++b) {
    BaseParameter bp;
    const int k = base_idx[b];
    bp.name = names[k];
    bp.terms.push_back({names[k], 1.0});
    bp.value = p[k];
    for (const auto& [n, c] : extra[b]) {
      bp.terms.push_back({n, c});
      bp.value += c * p[internal::ParamIndex(n)];
    }
    bp.std_error = res.params[k].std_error;
    res.base.push_back(bp);
  }
  if (res.after.rank != res.before.rank) {
    res.warnings.push_back("the rank changed from " + std::to_string(res.before.rank) + " at the initial guess to " +
                           std::to_string(res.after.rank) + " at the solution");
  }
  for (size_t i = 0; i < res.fit.r_squared.size(); ++i) {
    if (res.fit.r_squared[i] < 0.9) {
      res.warnings.push_back("joint " + std::to_string(i + 1) + ": the model explains only " +
                             std::to_string(100 * res.fit.r_squared[i]) +
                             " % of the torque variance; does the robot file match the robot of the log?");
    }
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace

Identifiability AnalyzeIdentifiability(const Eigen::MatrixXd& jacobian, const std::vector<std::string>& free,
                                       const std::vector<std::string>& priority, double rank_tolerance) {
  Identifiability id;
  const std::vector<std::string>& names = DynamicParamNames();
  for (const std::string& n : names) {
    if (std::find(free.begin(), free.end(), n) != free.end()) id.free.push_back(n);
  }
  // Columns of the free parameters, scaled to unit norm (a zero column stays zero).
  const int m = static_cast<int>(id.free.size());
  Eigen::MatrixXd A(jacobian.rows(), m);
  for (int c = 0; c < m; ++c) {
    const Eigen::VectorXd col = jacobian.col(internal::ParamIndex(id.free[c]));
    const double norm = col.norm();
    A.col(c) = norm > 0 ? Eigen::VectorXd(col / norm) : col;
  }
  // Singular values from the small Gram matrix A^T A.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(A.transpose() * A);
  Eigen::VectorXd sv = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().reverse();
  const double smax = sv.size() ? sv[0] : 0.0;
  for (int i = 0; i < sv.size(); ++i) {
    id.singular_values.push_back(smax > 0 ? sv[i] / smax : 0.0);
    if (smax > 0 && sv[i] > rank_tolerance * smax) ++id.rank;
  }
  // Greedy selection in priority order: a column joins the base if its
  // distance from the span of those already chosen exceeds the tolerance.
  const std::vector<std::string>& order = priority.empty() ? DefaultPriority() : priority;
  std::vector<std::string> ranked;
  for (const std::string& n : order) {
    if (std::find(id.free.begin(), id.free.end(), n) != id.free.end()) ranked.push_back(n);
  }
  for (const std::string& n : id.free) {  // free parameters the order leaves out come last
    if (std::find(ranked.begin(), ranked.end(), n) == ranked.end()) ranked.push_back(n);
  }
  std::vector<Eigen::VectorXd> basis;  // orthonormal
  std::vector<int> chosen;
  const double tol = rank_tolerance;
  for (const std::string& n : ranked) {
    const int c = static_cast<int>(std::find(id.free.begin(), id.free.end(), n) - id.free.begin());
    Eigen::VectorXd v = A.col(c);
    if (v.norm() == 0) {
      id.dependent.push_back(n);
      continue;
    }
    for (int pass = 0; pass < 2; ++pass) {
      for (const auto& b : basis) v -= b.dot(v) * b;
    }
    const double dist = v.norm();
    if (dist > tol) {
      basis.push_back(v / dist);
      chosen.push_back(c);
      id.base.push_back(n);
    } else {
      id.dependent.push_back(n);
    }
  }
  // The condition of the chosen columns.
  if (!chosen.empty()) {
    Eigen::MatrixXd B(A.rows(), chosen.size());
    for (size_t k = 0; k < chosen.size(); ++k) B.col(k) = A.col(chosen[k]);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> e(B.transpose() * B);
    const Eigen::VectorXd ev = e.eigenvalues().cwiseMax(0.0);
    id.condition = ev[0] > 0 ? std::sqrt(ev[ev.size() - 1] / ev[0]) : std::numeric_limits<double>::infinity();
  }
  return id;
}

Eigen::MatrixXd CalcTorqueJacobian(const RobotParams<double>& robot, const StateSamples& states) {
  Eigen::MatrixXd J;
  DispatchMechanism(robot.type, [&](auto tag) { J = TorqueJacobian<decltype(tag)>(robot, states); });
  return J;
}

IdentifyResult Identify(const RobotParams<double>& robot, const Recording& rec, const IdentifyOptions& opt,
                        const std::function<void(int, double)>& progress, const std::atomic<bool>* interrupt) {
  opt.Validate();
  ValidateRecording(rec);
  IdentifyResult res;
  DispatchMechanism(robot.type, [&](auto tag) { res = IdentifyWith<decltype(tag)>(robot, rec, opt, progress, interrupt); });
  return res;
}

TorqueFit PredictTorques(const RobotParams<double>& robot, const Recording& rec, const PreprocessOptions& opt) {
  ValidateRecording(rec);
  TorqueFit fit;
  DispatchMechanism(robot.type, [&](auto tag) {
    using Tag = decltype(tag);
    const Data data = MakeData<Tag>(robot, rec, opt);
    const FilteredModel<Tag> fm(robot, data, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    Eigen::MatrixXd model, measured;
    const ParamVector p = internal::GetDynamicParams(robot);
    fm.Torques(p.data(), &model, &measured);
    fit = CompareTorques(measured, model, data.prepared);
  });
  return fit;
}

}  // namespace fassmc::identification
