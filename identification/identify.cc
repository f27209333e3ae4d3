// Identification as a short driver over its stages: the prepared log and
// the model's torques on it (torque_model.cc), the identifiability at the
// initial guess and the choice of what to fit (identifiability.cc), the fit
// by equation error (equation_error.cc) or output error (output_error.cc) on
// the shared Ceres plumbing (solve.cc), and the report (report.cc).
#include "common/parallel.h"
#include "common/stopwatch.h"
#include "identification/identify.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "common/stopwatch.h"
#include "identification/internal.h"
#include "identification/torque_model.h"

namespace fassmc::identification {

using internal::ParamVector;

void IdentifyOptions::Validate() const {
  IdentifyOptions copy = *this;
  CheckFields(&copy, FieldContext{});  // names, limits, the filter
  for (const auto& [name, b] : bounds) {
    if (!(b.first <= b.second)) throw FieldError("bounds." + name, "expected lower <= upper");
  }
}

namespace {

// One fit of an identification by its method, from p = setup.initial.
struct Fitter {
  const RobotParams<double>& robot;
  const Recording& rec;
  const internal::FilteredModel& fm;
  const IdentifyOptions& opt;

  void operator()(const internal::SolveSetup& setup, ParamVector* p, internal::SolveReport* report,
                  const std::function<void(int, double)>& progress) const {
    *p = setup.initial;
    if (opt.method == Method::kEquationError) {
      internal::FitEquationError(fm, opt, setup, p, report, progress);
    } else {
      internal::FitOutputError(robot, rec, opt, setup, p, report, progress);
    }
  }

  // The residual standard deviation of a fit without priors, the unit the
  // priors are expressed in.
  double ResidualScale(const internal::SolveSetup& setup) const {
    internal::SolveSetup plain = setup;
    plain.priors.clear();
    ParamVector q;
    internal::SolveReport first;
    (*this)(plain, &q, &first, {});
    return std::sqrt(2.0 * first.final_cost / std::max(1, first.num_residuals));
  }
};

// The fit, then, up to twice while some free parameter is dependent, the
// choice redone for base parameters that end at a bound (Reselect on dtau0,
// d tau_model / d p at the initial guess) and the fit repeated. The
// iterations of all fits add up in the report.
void FitWithinBounds(const Fitter& fit, const Eigen::MatrixXd& dtau0, const std::function<void(int, double)>& progress,
                     internal::Selection* sel, internal::SolveSetup* setup, ParamVector* p,
                     internal::SolveReport* report, std::vector<std::string>* warnings) {
  auto stopped = [&] { return setup->interrupt && setup->interrupt->load(); };
  fit(*setup, p, report, progress);
  for (int round = 0; round < 2 && !sel->analysis.dependent.empty() && !stopped(); ++round) {
    const std::vector<std::string> blocked = internal::VariedAtBounds(*setup, *p);
    if (blocked.empty() || !internal::Reselect(dtau0, fit.opt, blocked, sel, setup, warnings)) break;
    const int before = report->iterations;
    fit(*setup, p, report, progress);
    report->iterations += before;
  }
}

// The result at the solution p: the solver's summary, the identified robot,
// the identifiability and the torque fit at p, every parameter's result,
// the base parameters and the warnings.
void ReportSolution(const Fitter& fit, const internal::Selection& sel, const internal::SolveSetup& setup,
                    const ParamVector& p, const internal::SolveReport& report, IdentifyResult* res) {
  res->interrupted = setup.interrupt && setup.interrupt->load();
  if (res->interrupted) res->warnings.push_back("interrupted: the values are where the solver had got to");
  res->iterations = report.iterations;
  res->initial_cost = report.initial_cost;
  res->final_cost = report.final_cost;
  res->termination = report.termination;
  res->termination_message = report.termination_message;
  res->num_windows = report.num_windows;
  res->before = sel.analysis;

  res->robot = fit.robot;
  internal::SetDynamicParams(p.data(), &res->robot);
  const double* g = report.gains.empty() ? nullptr : report.gains.data();
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  fit.fm.Evaluate(p.data(), &r, &J, g);
  const Eigen::MatrixXd dtau = -J;
  res->after = AnalyzeIdentifiability(dtau, sel.free, fit.opt.priority, fit.opt.rank_tolerance, setup.names);
  Eigen::MatrixXd model, measured;
  fit.fm.Torques(p.data(), &model, &measured, g);
  res->fit = internal::CompareTorques(measured, model, fit.fm.data().prepared);
  res->num_samples = fit.fm.main_rows();
  res->payload_samples = fit.fm.payload_rows();
  if (g) {
    // Standard errors as the parameters': sigma^2 = 2 cost / (residuals - unknowns).
    const int unknowns = static_cast<int>(setup.vary.size() + report.gains.size());
    const double sigma2 = 2.0 * report.final_cost / std::max(1, report.num_residuals - unknowns);
    res->gains = report.gains;
    res->gain_std_errors.assign(report.gains.size(), -1.0);
    for (size_t i = 0; i < report.gains.size() && report.gain_covariance.size() > 0; ++i) {
      res->gain_std_errors[i] = std::sqrt(sigma2 * report.gain_covariance(i, i));
    }
    std::ostringstream os;
    os << "the payload log's known " << fit.opt.drive_gains->payload_mass
       << " kg at the platform: without it, multiplying every gain and every mass, inertia and friction by one "
          "factor fits both logs equally, so only the gains' ratios would be determined";
    res->gain_scale = os.str();
  }

  res->params = internal::ParameterResults(sel, setup, p, report, &res->warnings);
  res->base = internal::BaseParameters(dtau, sel, setup, p, res->params, &res->warnings);
  internal::AddFitWarnings(res);
}

// The checks before any work: the options, the log and, with drive gains,
// the method (equation error only) and the payload log. Throws FieldError
// or RecordingError.
void ValidateInputs(const Recording& rec, const IdentifyOptions& opt, const Recording* payload) {
  opt.Validate();
  ValidateRecording(rec);
  if (opt.drive_gains) {
    if (opt.method != Method::kEquationError) {
      throw FieldError("drive_gains", "drive gains are fitted by equation_error only");
    }
    if (!payload) throw FieldError("drive_gains.payload_log", "drive gains need the payload log");
    ValidateRecording(*payload);
  }
}

// The prepared log and the model's filtered torques on it (MakeData); a
// preprocessing setting's error is named within `filter`.
internal::ModelData PrepareData(const RobotParams<double>& robot, const Recording& rec, const IdentifyOptions& opt) {
  try {
    return internal::MakeData(robot, rec, opt.preprocess);
  } catch (const RecordingError&) {
    throw;  // the log's fault, with its column and row
  } catch (const FieldError& e) {
    throw e.Within("filter");  // a preprocessing setting: `filter` in IdentifyOptions
  }
}

// An equation-error fit with standard errors needs at least 10 residuals
// per free parameter; throws FieldError (filter.decimation) otherwise.
void CheckResidualCount(const internal::FilteredModel& fm, const IdentifyOptions& opt) {
  const int free_count = static_cast<int>(internal::FreeParameters(opt, opt.parameter_names()).size());
  if (opt.method == Method::kEquationError && fm.num_residuals() < 10 * free_count) {
    throw FieldError("filter.decimation",
                     "the preprocessing leaves " + std::to_string(fm.num_rows()) + " fitted rows (" +
                         std::to_string(fm.num_residuals()) + " residuals), fewer than the " +
                         std::to_string(10 * free_count) + " (10 per free parameter) a fit with standard errors needs");
  }
}

// Identifiability at the initial guess p0 decides which parameters are
// fitted: *sel, the base of the free parameters' columns of
// d tau_model / d p = -J0 (AnalyzeIdentifiability), with r0 and J0 the
// residual and its Jacobian at p0 (*J0 kept for the fit). They also tell
// which of them would leave their bounds (ReselectByStep). Returns the
// solver's setup, with the priors' scale when there are priors. Throws
// RecordingError when the log determines none of the parameters.
internal::SolveSetup SelectParameters(const Fitter& fit, const std::atomic<bool>* interrupt, internal::Selection* sel,
                                      Eigen::MatrixXd* J0, std::vector<std::string>* warnings) {
  const IdentifyOptions& opt = fit.opt;
  sel->free = internal::FreeParameters(opt, opt.parameter_names());
  Eigen::VectorXd r0;
  fit.fm.Evaluate(internal::GetDynamicParams(fit.robot).data(), &r0, J0);
  sel->analysis = AnalyzeIdentifiability(-*J0, sel->free, opt.priority, opt.rank_tolerance, opt.parameter_names());
  if (sel->analysis.base.empty()) {
    // Nothing reaches the torques: a robot that never moved (no velocity, no
    // acceleration) or a log of constant angles.
    throw RecordingError("theta", 0, "the log determines none of the free parameters (their torque columns are all zero): "
                                     "the robot does not move in it; record an excitation (fassmc excite)");
  }
  internal::SolveSetup setup = internal::MakeSolveSetup(fit.robot, opt, sel->analysis.base, interrupt);
  if (!setup.priors.empty()) setup.prior_scale = fit.ResidualScale(setup);
  internal::ReselectByStep(*J0, r0, opt, sel, &setup, warnings);
  return setup;
}

}  // namespace

// The driver: the checks, the prepared data and the model on it (with the
// payload log's, for drive gains), the choice of what to fit, the fit, and
// the report at its solution.
IdentifyResult Identify(const RobotParams<double>& robot, const Recording& rec, const IdentifyOptions& given,
                        const std::function<void(int, double)>& progress, const std::atomic<bool>* interrupt,
                        const Recording* payload) {
  const Stopwatch watch;
  // The options name the robot's own parameters.
  IdentifyOptions opt = given;
  opt.set_parameter_names(DynamicParamNames(robot));
  ValidateInputs(rec, opt, payload);
  IdentifyResult res;
  res.method = opt.method;
  // The prepared log and the model's filtered torques on it.
  const internal::ModelData data = PrepareData(robot, rec, opt);
  res.preprocessing = data.prepared.description;
  res.segments = data.prepared.segments;
  res.gaps = data.prepared.gaps;
  res.nominal_step = data.prepared.step;
  internal::FilteredModel fm(robot, data, internal::NumThreads(opt));
  CheckResidualCount(fm, opt);
  internal::ModelData payload_data;
  if (opt.drive_gains) {
    payload_data = internal::MakeData(robot, *payload, opt.preprocess);
    fm.AddPayload(payload_data, opt.drive_gains->payload_mass);
  }
  const Fitter fit{robot, rec, fm, opt};

  // What is fitted, from the identifiability at the initial guess.
  internal::Selection sel;
  Eigen::MatrixXd J0;
  internal::SolveSetup setup = SelectParameters(fit, interrupt, &sel, &J0, &res.warnings);

  // The fit, and the report at its solution.
  ParamVector p;
  internal::SolveReport report;
  FitWithinBounds(fit, -J0, progress, &sel, &setup, &p, &report, &res.warnings);
  ReportSolution(fit, sel, setup, p, report, &res);
  res.seconds = watch.Seconds();
  return res;
}

TorqueFit PredictTorques(const RobotParams<double>& robot, const Recording& rec, const PreprocessOptions& opt,
                         int threads, const std::vector<double>* gains) {
  ValidateRecording(rec);
  const internal::ModelData data = internal::MakeData(robot, rec, opt);
  const internal::FilteredModel fm(robot, data, threads > 0 ? threads : DefaultThreads());
  Eigen::MatrixXd model, measured;
  const ParamVector p = internal::GetDynamicParams(robot);
  fm.Torques(p.data(), &model, &measured, gains && !gains->empty() ? gains->data() : nullptr);
  return internal::CompareTorques(measured, model, data.prepared);
}

}  // namespace fassmc::identification
