// The discrete adjoint of one scenario's tuning cost: J_s and its gradient
// with respect to every tunable at the price of one forward run and one
// backward sweep, whatever the number of tunables.
//
// The closed loop is a map from the state z_k at sample t_k (plant angles,
// velocities and pose X, the previous torque the cost needs, the
// controller's integrals, weights W and model pose) to z_{k+1}, with a cost
// contribution L_k (tuning/cost.h), all depending on the tunables p:
//   z_{k+1} = F_k(z_k, p),  J_s = sum_k L_k(z_k, p),  z_0 independent of p.
// The forward run (double) keeps each z_k and its measurement noise; the
// sweep goes from the last sample to the first with the adjoint
// lambda_{num+1} = 0,
//   lambda_k = dL_k/dz_k + (dF_k/dz_k)^T lambda_{k+1},
//   dJ_s/dp += dL_k/dp + (dF_k/dp)^T lambda_{k+1},
// each product by reverse-mode differentiation (tuning/reverse.h) of the
// loop's own stages (Measure, Control, HoldAndLimit, Advance) replayed for
// sample k alone: the same templated code as the double run and the Jets,
// so the result is the derivative of the discrete computation, forward
// kinematics' Newton solves (with their extra step, the implicit
// derivative) included. It equals the forward-mode gradient to rounding.
//
// Memory: a stored sample is state_size doubles (about 400 for fassmc with
// 125 rules, 3.2 kB). When the run's samples would exceed max_memory_mb,
// the forward run keeps checkpoints every m samples instead and the sweep
// recomputes each segment from its checkpoint (one more forward run in all).
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "tuning/cost.h"
#include "tuning/reverse.h"
#include "tuning/reverse_fuzzy.h"

namespace fassmc::tuning {

// The stages a replayed sample records, in order.
enum class AdjointStage { kNone, kMeasure, kControl, kHoldAndLimit, kCost, kAdvance };
inline constexpr int kNumAdjointStages = 5;

struct AdjointOptions {
  double max_memory_mb = 256.0;  // what the sweep may keep per scenario run
  // A fault to inject, for tests that the gradient checks catch a wrong
  // stage derivative: every partial derivative `stage` records is
  // multiplied by `factor` (kNone: none).
  struct Fault {
    AdjointStage stage = AdjointStage::kNone;
    double factor = 1.0;
  } fault;
};

// What a sweep kept, for reports.
struct AdjointStats {
  int samples = 0;               // control samples of the run
  int state_size = 0;            // numbers kept per sample (state and noise)
  double bytes_per_sample = 0.0;
  double stored_bytes = 0.0;     // what was kept at most: samples and checkpoints
  int segments = 1;              // 1: every sample kept; more: checkpointed, each recomputed once
};

// J_s of scenario `sc` (exactly ScenarioCost's, in double) and, in *grad,
// dJ_s/dvalues (one entry per tunable, with respect to its value, not x).
// On a failed run: failure_cost, *reason, and a zero gradient.
template <class Tag>
double ScenarioCostAndAdjoint(const RobotParams<double>& robot, const ControllerOptions& base,
                              const std::vector<Tunable>& tunables, const std::vector<double>& values,
                              const TuningScenario& sc, const CostOptions& cost, const AdjointOptions& opt,
                              std::vector<double>* grad, std::string* reason, AdjointStats* stats = nullptr);

namespace internal {

// How a run of `samples` samples of row_bytes each is kept within `budget`
// bytes: every sample (one segment) when they fit, else a checkpoint of
// checkpoint_bytes every m samples, m about sqrt(samples checkpoint / row),
// the least memory, with one segment's rows at a time.
struct CheckpointPlan {
  int m = 0;              // samples per segment
  int segments = 1;
  double stored = 0.0;    // bytes kept at most
};
inline CheckpointPlan PlanCheckpoints(int samples, double row_bytes, double checkpoint_bytes, double budget) {
  CheckpointPlan plan;
  plan.m = samples;
  if (row_bytes * samples > budget) {
    plan.m = std::max(1, static_cast<int>(std::ceil(std::sqrt(samples * checkpoint_bytes / row_bytes))));
  }
  plan.segments = (samples + plan.m - 1) / plan.m;
  plan.stored = row_bytes * plan.m + (plan.segments > 1 ? checkpoint_bytes * plan.segments : 0.0);
  return plan;
}

// The layout of a stored sample: z_k, then the noise of sample k.
template <int kN, int kNX>
struct SampleLayout {
  int controller = 0;   // the controller's state size
  static constexpr int kTheta = 0, kDtheta = kN, kX = 2 * kN, kPrevTau = 2 * kN + kNX, kHavePrev = 3 * kN + kNX;
  static constexpr int kController = kHavePrev + 1;
  int state() const { return kController + controller; }  // z_k
  int noise() const { return state(); }                   // noise_theta, then noise_dtheta
  int size() const { return state() + 2 * kN; }
};

// The double run: the loop's workspace, the controller and the cost so far.
template <class Mech>
struct ForwardRun {
  LoopState<Mech> ws;
  SlidingModeController<Mech> controller;
  CostAccumulator<Mech> acc;
};

// z in the layout above, from the loop's workspace (theta, theta', X), the
// cost's carried torque and the controller: the double run writes each
// sample's row with it, the replay its outputs z_{k+1}.
template <class Mech, class Layout>
void SaveSample(const Layout& L, const LoopState<Mech>& ws, const SlidingModeController<Mech>& controller,
                const CostAccumulator<Mech>& acc, typename Mech::Scalar* z) {
  using T = typename Mech::Scalar;
  for (int i = 0; i < Mech::kNumActive; ++i) {
    z[L.kTheta + i] = ws.theta[i];
    z[L.kDtheta + i] = ws.dtheta[i];
  }
  for (int j = 0; j < Mech::kNumTask; ++j) z[L.kX + j] = ws.q.X[j];
  bool have_prev = false;
  acc.SaveState(z + L.kPrevTau, &have_prev);
  z[L.kHavePrev] = T(have_prev ? 1.0 : 0.0);
  controller.SaveState(z + L.kController);
}

// The inverse, for the replay: the plant's pose rebuilt at (theta, X).
template <class Mech, class Layout>
void LoadSample(const Layout& L, const ActiveJointModel<Mech>& plant, const typename Mech::Scalar* z,
                LoopState<Mech>* ws, SlidingModeController<Mech>* controller, CostAccumulator<Mech>* acc) {
  using T = typename Mech::Scalar;
  Vec<T, Mech::kNumTask> X;
  for (int i = 0; i < Mech::kNumActive; ++i) {
    ws->theta[i] = z[L.kTheta + i];
    ws->dtheta[i] = z[L.kDtheta + i];
  }
  for (int j = 0; j < Mech::kNumTask; ++j) X[j] = z[L.kX + j];
  plant.CalcPose(ws->theta, X, &ws->q);
  acc->LoadState(z + L.kPrevTau, z[L.kHavePrev] != T(0));
  controller->LoadState(z + L.kController);
}

template <class Tag>
class Adjoint {
 public:
  using MechD = typename Tag::template Of<double>;
  using MechV = typename Tag::template Of<ad::Var>;
  using Var = ad::Var;
  static constexpr int kN = MechD::kNumActive, kNX = MechD::kNumTask;
  using Layout = SampleLayout<kN, kNX>;

  Adjoint(const RobotParams<double>& robot, const ControllerOptions& base, const std::vector<Tunable>& tunables,
          const TuningScenario& sc, const CostOptions& cost, const AdjointOptions& opt)
      : base_(base), tunables_(tunables), sc_(sc), cost_(cost), opt_(opt),
        model_(robot), plant_(sc.plant_params), model_v_(robot.Cast<Var>()),
        plant_v_(sc.plant_params.Cast<Var>()),
        phases_(plant_, sc.plant.payload_events, 1.0 / sc.sim.control_rate_hz),
        phases_v_(plant_v_, sc.plant.payload_events, 1.0 / sc.sim.control_rate_hz) {
    sim_ = sc.sim;
    sim_.keep_samples = false;
    sim_.controller_log = false;
  }

  double Run(const std::vector<double>& values, std::vector<double>* grad, std::string* reason,
             AdjointStats* stats);

 private:
  // The double run from `f` over samples [k0, k1): each z_k and noise into
  // rows (when given, row k - k0), a copy of f every m samples into
  // checkpoints (when given). kOk, or why the run stopped.
  SimStatus Periods(int k0, int k1, ForwardRun<MechD>* f, std::vector<double>* rows,
                    std::vector<ForwardRun<MechD>>* checkpoints, int m, std::string* message) const;
  // The replay's workspace: the controller and cost in Var, the references
  // as constants, the input and output slots.
  void PrepareReplay(int samples);
  // One sample replayed on the tape from its stored row: lambda (lambda_{k+1}
  // on entry, lambda_k on return) and the gradient's share of sample k.
  void Replay(int k, const double* row, std::vector<double>* lambda, std::vector<double>* grad);

  // The stages of Run, in its order.
  // The references at every sample (ref_) and num_, as Simulate's; runs of
  // another integrator than rk4 are refused (kIntegratorFailed).
  SimStatus CalcRunReferences(std::string* message);
  // z_0's run before InitialState: a controller with the tunables at
  // `values`, reset, a fresh loop workspace and cost.
  ForwardRun<MechD> StartForward(const std::vector<double>& values) const;
  // The double run from `start` over every sample under `plan`: J_s into *J,
  // and the rows of the first segment (one segment: every sample) or the
  // checkpoints. kOk, or why the run stopped.
  SimStatus Forward(const ForwardRun<MechD>& start, const CheckpointPlan& plan, std::vector<double>* rows,
                    std::vector<ForwardRun<MechD>>* checkpoints, double* J, std::string* message) const;
  // The backward sweep from lambda_{num+1} = 0, segment by segment from the
  // last (more than one: each recomputed from its checkpoint into *rows),
  // sample by sample from the last (Replay):
  //   lambda_k = dL_k/dz_k + (dF_k/dz_k)^T lambda_{k+1},
  //   dJ_s/dp += dL_k/dp + (dF_k/dp)^T lambda_{k+1}.
  void Sweep(const CheckpointPlan& plan, const std::vector<ForwardRun<MechD>>& checkpoints, std::vector<double>* rows,
             std::vector<double>* grad);
  // What Run returns for a failed run: the failure cost, with the reason
  // (the scenario's name, then `why`) and a zero gradient.
  double Fail(const std::string& why, std::vector<double>* grad, std::string* reason) const;

  const ControllerOptions& base_;
  const std::vector<Tunable>& tunables_;
  const TuningScenario& sc_;
  const CostOptions& cost_;
  AdjointOptions opt_;
  SimOptions sim_;
  const ActiveJointModel<MechD> model_, plant_;
  const ActiveJointModel<MechV> model_v_, plant_v_;
  const PlantPhases<MechD> phases_;    // the plant with each payload event's mass
  const PlantPhases<MechV> phases_v_;
  ReferenceSamples<MechD> ref_;
  Layout layout_;
  int num_ = 0;
  // The replay's workspace (Var): reused from sample to sample.
  std::optional<SlidingModeController<MechV>> controller_v_;
  std::optional<CostAccumulator<MechV>> acc_v_;
  std::optional<LoopState<MechV>> ws_v_;
  ReferenceSamples<MechV> ref_v_;
  std::vector<double> values_;
  ad::Tape tape_;
  std::vector<double> adj_;
  std::vector<Var> params_, in_, out_;
};

template <class Tag>
SimStatus Adjoint<Tag>::Periods(int k0, int k1, ForwardRun<MechD>* f, std::vector<double>* rows,
                                std::vector<ForwardRun<MechD>>* checkpoints, int m, std::string* message) const {
  const LoopInputs<MechD> in{plant_, sc_.plant, ref_, sim_, sc_.plant.payload_events.empty() ? nullptr : &phases_};
  LoopState<MechD>& ws = f->ws;
  for (int k = k0; k < k1; ++k) {
    ws.k = k;
    if (checkpoints && k % m == 0) checkpoints->push_back(*f);
    double* row = rows ? rows->data() + static_cast<size_t>(k - k0) * layout_.size() : nullptr;
    if (row) SaveSample(layout_, ws, f->controller, f->acc, row);
    SampleAndControl(in, &f->controller, &ws);
    if (row) {
      for (int i = 0; i < kN; ++i) {
        row[layout_.noise() + i] = ws.noise_theta[i];
        row[layout_.noise() + kN + i] = ws.noise_dtheta[i];
      }
    }
    f->acc.Add(ws.sample);
    if (!ws.control_ok) {
      *message = f->controller.error();
      return SimStatus::kControllerFailed;
    }
    if (k == num_) break;
    const SimStatus status = StepToNext(in, &ws, message);
    if (status != SimStatus::kOk) return status;
  }
  return SimStatus::kOk;
}

template <class Tag>
void Adjoint<Tag>::Replay(int k, const double* row, std::vector<double>* lambda, std::vector<double>* grad) {
  const Layout& L = layout_;
  const int ns = L.state();
  tape_.Clear();
  // The tunables and z_k, inputs of this sample's tape.
  for (size_t j = 0; j < values_.size(); ++j) params_[j] = Var::Input(values_[j]);
  ApplyTunables(tunables_, params_, &*controller_v_);
  for (int i = 0; i < ns; ++i) in_[i] = Var::Input(row[i]);
  LoopState<MechV>& ws = *ws_v_;
  ws.k = k;
  LoadSample(L, plant_v_, in_.data(), &ws, &*controller_v_, &*acc_v_);
  for (int i = 0; i < kN; ++i) {
    ws.noise_theta[i] = row[L.noise() + i];
    ws.noise_dtheta[i] = row[L.noise() + kN + i];
  }
  // Sample k as the double run made it, then the step to k + 1.
  // Each stage's records, for a fault injected in tests.
  int begin[kNumAdjointStages + 1];
  begin[0] = tape_.size();
  Measure(plant_v_, ref_v_, sc_.plant.noise, &ws);
  begin[1] = tape_.size();
  Control(&*controller_v_, &ws);
  begin[2] = tape_.size();
  HoldAndLimit(sc_.plant.torque_limit, &ws);
  begin[3] = tape_.size();
  acc_v_->Add(ws.sample);
  const Var cost = acc_v_->Value();
  begin[4] = tape_.size();
  const bool last = k == num_;
  if (!last) {
    Advance(phases_v_.At(k), sc_.plant.disturbance, sim_, &ws);
    SaveSample(L, ws, *controller_v_, *acc_v_, out_.data());  // the cost carries this sample's torque
  }
  begin[5] = tape_.size();
  if (opt_.fault.stage != AdjointStage::kNone) {
    const int st = static_cast<int>(opt_.fault.stage) - 1;
    tape_.ScalePartials(begin[st], begin[st + 1], opt_.fault.factor);
  }
  // Seeds: 1 on L_k, lambda_{k+1} on z_{k+1}; one sweep gives both products.
  // adj_ is all zero between samples (Sweep leaves it so, the inputs are cleared below).
  if (static_cast<int>(adj_.size()) < tape_.size()) adj_.resize(tape_.size(), 0.0);
  if (!cost.constant()) adj_[cost.index()] += 1.0;
  if (!last) {
    for (int i = 0; i < ns; ++i) {
      if (!out_[i].constant()) adj_[out_[i].index()] += (*lambda)[i];
    }
  }
  tape_.Sweep(&adj_);
  for (int i = 0; i < ns; ++i) {
    (*lambda)[i] = adj_[in_[i].index()];
    adj_[in_[i].index()] = 0.0;
  }
  for (size_t j = 0; j < values_.size(); ++j) {
    (*grad)[j] += adj_[params_[j].index()];
    adj_[params_[j].index()] = 0.0;
  }
  adj_[0] = 0.0;
}

template <class Tag>
void Adjoint<Tag>::PrepareReplay(int samples) {
  controller_v_.emplace(model_v_, base_.sliding_mode);
  controller_v_->Reset();
  acc_v_.emplace(cost_, 1.0 / sim_.control_rate_hz, sim_.duration, PositionDimOf(model_.TaskNames()));
  ws_v_.emplace(sc_.plant.noise.seed);
  ws_v_->h = 1.0 / sim_.control_rate_hz;
  ws_v_->log_controller = false;
  ref_v_ = {};
  for (int k = 0; k < samples; ++k) {
    ref_v_.theta.push_back(ref_.theta[k].template cast<Var>());
    ref_v_.dtheta.push_back(ref_.dtheta[k].template cast<Var>());
    ref_v_.ddtheta.push_back(ref_.ddtheta[k].template cast<Var>());
    ref_v_.X.push_back(ref_.X[k].template cast<Var>());
  }
  params_.assign(values_.size(), Var());
  in_.assign(layout_.state(), Var());
  out_.assign(layout_.state(), Var());
}

template <class Tag>
SimStatus Adjoint<Tag>::CalcRunReferences(std::string* message) {
  const SimStatus status = CalcReferences(model_, sc_.trajectory, sim_, &ref_, message);
  if (status != SimStatus::kOk) return status;
  if (sim_.integrator != IntegratorType::kRk4) {
    *message = "sim.integrator: the adjoint differentiates rk4 runs only";
    return SimStatus::kIntegratorFailed;
  }
  num_ = sim_.num_samples();
  return SimStatus::kOk;
}

template <class Tag>
ForwardRun<typename Adjoint<Tag>::MechD> Adjoint<Tag>::StartForward(const std::vector<double>& values) const {
  SlidingModeController<MechD> controller(model_, base_.sliding_mode);
  ApplyTunables(tunables_, values, &controller);
  controller.Reset();
  ForwardRun<MechD> start{LoopState<MechD>(sc_.plant.noise.seed), controller,
                          CostAccumulator<MechD>(cost_, 1.0 / sim_.control_rate_hz, sim_.duration,
                                                 PositionDimOf(model_.TaskNames()))};
  start.ws.log_controller = false;
  return start;
}

template <class Tag>
SimStatus Adjoint<Tag>::Forward(const ForwardRun<MechD>& start, const CheckpointPlan& plan, std::vector<double>* rows,
                                std::vector<ForwardRun<MechD>>* checkpoints, double* J, std::string* message) const {
  const int samples = num_ + 1;
  rows->resize(static_cast<size_t>(plan.m) * layout_.size());
  ForwardRun<MechD> f = start;
  const SimStatus status = plan.segments == 1 ? Periods(0, samples, &f, rows, nullptr, plan.m, message)
                                              : Periods(0, samples, &f, nullptr, checkpoints, plan.m, message);
  if (status == SimStatus::kOk) *J = f.acc.Value();
  return status;
}

template <class Tag>
void Adjoint<Tag>::Sweep(const CheckpointPlan& plan, const std::vector<ForwardRun<MechD>>& checkpoints,
                         std::vector<double>* rows, std::vector<double>* grad) {
  const int samples = num_ + 1, m = plan.m, segments = plan.segments;
  PrepareReplay(samples);
  ad::TapeScope scope(&tape_);
  std::string message;  // a recomputed segment repeats a part of the forward run, which succeeded
  std::vector<double> lambda(layout_.state(), 0.0);
  for (int s = segments - 1; s >= 0; --s) {
    const int k0 = s * m, k1 = std::min(samples, k0 + m);
    if (segments > 1) {
      ForwardRun<MechD> g = checkpoints[s];
      Periods(k0, k1, &g, rows, nullptr, m, &message);
    }
    for (int k = k1 - 1; k >= k0; --k) {
      Replay(k, rows->data() + static_cast<size_t>(k - k0) * layout_.size(), &lambda, grad);
    }
  }
}

template <class Tag>
double Adjoint<Tag>::Fail(const std::string& why, std::vector<double>* grad, std::string* reason) const {
  *reason = sc_.name + ": " + why;
  grad->assign(values_.size(), 0.0);
  return cost_.failure_cost;
}

// A failed run's status and message, as the reason reads them.
inline std::string StatusReason(SimStatus status, const std::string& message) {
  return SimStatusName(status) + std::string(" (") + message + ")";
}

// The driver: the set-up and z_0, the memory plan, the forward run (J_s),
// then the backward sweep (dJ_s/dp).
template <class Tag>
double Adjoint<Tag>::Run(const std::vector<double>& values, std::vector<double>* grad, std::string* reason,
                         AdjointStats* stats) {
  grad->assign(values.size(), 0.0);
  values_ = values;
  // The double run's set-up, as Simulate's: the references, then the
  // controller at `values` and the initial state z_0.
  std::string message;
  SimStatus status = CalcRunReferences(&message);
  if (status != SimStatus::kOk) return Fail(StatusReason(status, message), grad, reason);
  ForwardRun<MechD> start = StartForward(values);
  status = InitialState(plant_, ref_, sim_, &start.ws, &message);
  if (status != SimStatus::kOk) return Fail(StatusReason(status, message), grad, reason);
  layout_.controller = start.controller.StateSize();

  // Keep every sample when they fit, else checkpoints every m samples.
  const int samples = num_ + 1;
  const double row_bytes = 8.0 * layout_.size();
  const CheckpointPlan plan = PlanCheckpoints(samples, row_bytes, sizeof(ForwardRun<MechD>) + 16.0 * layout_.controller,
                                              opt_.max_memory_mb * 1024.0 * 1024.0);
  if (plan.stored > opt_.max_memory_mb * 1024.0 * 1024.0) {
    return Fail("tuning.max_memory_mb = " + std::to_string(opt_.max_memory_mb) + " is too small for " +
                    std::to_string(samples) + " samples (at least " + std::to_string(plan.stored / 1048576.0) + " MB)",
                grad, reason);
  }
  if (stats) *stats = {samples, layout_.size(), row_bytes, plan.stored, plan.segments};

  // The forward run: J_s, and what the sweep needs.
  std::vector<double> rows;
  std::vector<ForwardRun<MechD>> checkpoints;
  double J = 0.0;
  status = Forward(start, plan, &rows, &checkpoints, &J, &message);
  if (status != SimStatus::kOk) return Fail(StatusReason(status, message), grad, reason);
  if (!std::isfinite(J)) return Fail("non-finite cost", grad, reason);

  // The sweep, from the last sample to the first: dJ_s/dp into *grad.
  Sweep(plan, checkpoints, &rows, grad);
  return J;
}

}  // namespace internal

template <class Tag>
double ScenarioCostAndAdjoint(const RobotParams<double>& robot, const ControllerOptions& base,
                              const std::vector<Tunable>& tunables, const std::vector<double>& values,
                              const TuningScenario& sc, const CostOptions& cost, const AdjointOptions& opt,
                              std::vector<double>* grad, std::string* reason, AdjointStats* stats) {
  internal::Adjoint<Tag> adjoint(robot, base, tunables, sc, cost, opt);
  return adjoint.Run(values, grad, reason, stats);
}

}  // namespace fassmc::tuning
