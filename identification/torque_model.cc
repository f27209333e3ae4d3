// The model's torques on a recording, their Jets, and the filtered equation
// error of the fitted rows.
#include "identification/torque_model.h"

#include "common/parallel.h"

#include <ceres/jet.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "models/registry.h"

namespace fassmc::identification::internal {

int ParamIndex(const std::vector<std::string>& names, const std::string& name) {
  for (size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return static_cast<int>(k);
  }
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown parameter \"" + name + "\" (expected one of " + known + ")");
}

int ParamIndex(const std::string& name) { return ParamIndex(DynamicParamNames(), name); }

ParamVector GetDynamicParams(const RobotParams<double>& robot) {
  ParamVector p;
  if (!robot.tree_values) {
    for (const auto member : DynamicParamMembers<double>()) p.push_back(robot.*member);
    return p;
  }
  for (int i : InertialBodies(*robot.tree_values)) {
    const SpatialInertia<double>& in = robot.tree_values->tree.bodies[i].inertia;
    p.insert(p.end(), {in.m, in.h[0], in.h[1], in.h[2], in.I(0, 0), in.I(0, 1), in.I(0, 2), in.I(1, 1), in.I(1, 2),
                       in.I(2, 2)});
  }
  p.push_back(robot.b_v);
  p.push_back(robot.f_c);
  return p;
}

namespace {

std::string FormatNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

template <class Tag>
using PosesOf = std::vector<typename ActiveJointModel<typename Tag::template Of<double>>::Pose>;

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
  const PosesOf<Tag>* poses = nullptr;

  template <typename J>
  void operator()(const J* p, J* out) const {
    using M = typename Tag::template Of<J>;
    RobotParams<J> P = robot->template Cast<J>();
    SetDynamicParams(p, &P);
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
// joint i, column i * width the torque and, when width is 1 + the number of
// parameters, the next columns its derivatives by them (Jets, ten
// parameters a pass: one pass for a hand-written mechanism). Samples go
// through the model in chunks, so the Jets' workspace stays small.
template <class Tag>
void EvalModelTorques(const RobotParams<double>& robot, const StateSamples& states, const PosesOf<Tag>* poses,
                      const double* p, int width, int begin, int end, Eigen::MatrixXd* out) {
  constexpr int kN = Tag::template Of<double>::kNumActive, kChunk = 64, kPass = kNumMechanismParams;
  if (width > 1) {
    using Jet = ceres::Jet<double, kPass>;
    const int np = width - 1;
    std::vector<Jet> pj(np);
    std::vector<Jet> t(kChunk * kN);
    for (int first = 0; first < np; first += kPass) {
      const int count = std::min(kPass, np - first);
      for (int k = 0; k < np; ++k) pj[k] = k >= first && k < first + count ? Jet(p[k], k - first) : Jet(p[k]);
      for (int b = begin; b < end; b += kChunk) {
        const int e = std::min(end, b + kChunk);
        ModelTorques<Tag>{&robot, &states, b, e, poses}(pj.data(), t.data());
        for (int s = b; s < e; ++s) {
          for (int i = 0; i < kN; ++i) {
            const Jet& v = t[(s - b) * kN + i];
            (*out)(s, i * width) = v.a;
            out->row(s).segment(i * width + 1 + first, count) = v.v.head(count).transpose();
          }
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
  constexpr int kN = Tag::template Of<double>::kNumActive;
  const ParamVector p = GetDynamicParams(robot);
  const int np = static_cast<int>(p.size()), kW = 1 + np;
  const int n = static_cast<int>(states.theta.rows());
  Eigen::MatrixXd t(n, kN * kW);
  EvalModelTorques<Tag>(robot, states, nullptr, p.data(), kW, 0, n, &t);
  Eigen::MatrixXd J(n * kN, np);
  for (int s = 0; s < n; ++s) {
    for (int i = 0; i < kN; ++i) J.row(s * kN + i) = t.row(s).segment(i * kW + 1, np);
  }
  return J;
}

}  // namespace

ModelData MakeData(const RobotParams<double>& robot, const Recording& rec, const PreprocessOptions& opt) {
  ModelData d;
  DispatchRobot(robot, [&](auto tag) {
    using Mech = typename decltype(tag)::template Of<double>;
    if (rec.num_joints() != Mech::kNumActive) {
      throw RecordingError("theta", 0, "the log has " + std::to_string(rec.num_joints()) + " joints, the robot (a " +
                                           robot.type + ") has " + std::to_string(Mech::kNumActive));
    }
    d.prepared = Prepare(rec, opt);
    // A torque no robot has (1e308) overflows the least squares (its square
    // is not a double): bad input, named at the log's largest torque of that joint.
    for (int i = 0; i < Mech::kNumActive; ++i) {
      if (d.prepared.tau_filtered.col(i).array().square().allFinite()) continue;
      Eigen::Index k = 0;
      rec.tau.col(i).cwiseAbs().maxCoeff(&k);
      throw RecordingError("tau" + std::to_string(i + 1), rec.line(static_cast<int>(k)),
                           "a torque of " + FormatNumber(rec.tau(k, i)) + " N m is beyond what a least-squares fit can square");
    }
    const ActiveJointModel<Mech> model(robot);
    d.states.theta = d.prepared.theta;
    d.states.dtheta = d.prepared.dtheta;
    d.states.ddtheta = d.prepared.ddtheta;
    d.states.X = SolvePoses(model, d.prepared.theta, d.prepared.lines);
  });
  return d;
}

// The mechanism's part of FilteredModel: the model torques of a range of samples.
class FilteredModel::Mechanism {
 public:
  virtual ~Mechanism() = default;
  // As EvalModelTorques.
  virtual void Eval(const double* p, int width, int begin, int end, Eigen::MatrixXd* out) const = 0;
};

namespace {

template <class Tag>
class MechanismOf : public FilteredModel::Mechanism {
 public:
  MechanismOf(const RobotParams<double>& robot, const StateSamples& states) : robot_(robot), states_(states) {
    // The kinematics do not depend on what is identified: solve every pose once.
    const ActiveJointModel<typename Tag::template Of<double>> model(robot);
    poses_.resize(states.theta.rows());
    for (Eigen::Index s = 0; s < states.theta.rows(); ++s) {
      model.CalcPose(states.theta.row(s).transpose(), states.X.row(s).transpose(), &poses_[s]);
    }
  }
  void Eval(const double* p, int width, int begin, int end, Eigen::MatrixXd* out) const override {
    EvalModelTorques<Tag>(robot_, states_, &poses_, p, width, begin, end, out);
  }

 private:
  const RobotParams<double>& robot_;
  const StateSamples& states_;
  PosesOf<Tag> poses_;
};

}  // namespace

FilteredModel::FilteredModel(const RobotParams<double>& robot, const ModelData& data, int threads)
    : robot_(robot), data_(data), threads_(std::max(1, threads)),
      num_params_(static_cast<int>(DynamicParamNames(robot).size())) {
  DispatchRobot(robot, [&](auto tag) {
    using Tag = decltype(tag);
    num_joints_ = Tag::template Of<double>::kNumActive;
    mechanism_ = std::make_unique<MechanismOf<Tag>>(robot, data.states);
  });
}

FilteredModel::~FilteredModel() = default;

void FilteredModel::AddPayload(const ModelData& payload, double mass) {
  payload_ = &payload;
  payload_mass_ = mass;
  if (robot_.tree_values) {
    throw FieldError("drive_gains", "drive gains take a hand-written mechanism (its platform mass m_p); "
                                    "a URDF robot has no such parameter yet");
  }
  payload_index_ = ParamIndex("m_p");
  DispatchRobot(robot_, [&](auto tag) {
    payload_mechanism_ = std::make_unique<MechanismOf<decltype(tag)>>(robot_, payload.states);
  });
}

Eigen::MatrixXd FilteredModel::FilteredTorques(const Mechanism& mech, const ModelData& data, const double* p,
                                               int width) const {
  const int n = data.prepared.num_samples(), kN = num_joints_;
  // The model's torques at every sample, the samples split among the threads.
  Eigen::MatrixXd model(n, kN * width);  // per joint: value, then the derivatives
  const int per = (n + threads_ - 1) / threads_;
  ParallelFor(threads_, threads_, [&](int t) {
    mech.Eval(p, width, std::min(n, t * per), std::min(n, (t + 1) * per), &model);
  });
  // Every column through F.
  for (int c = 0; c < model.cols(); ++c) model.col(c) = data.prepared.FilterTorque(model.col(c));
  return model;
}

void FilteredModel::Evaluate(const double* p, Eigen::VectorXd* r, Eigen::MatrixXd* J, const double* g,
                             Eigen::MatrixXd* Jg) const {
  const int kN = num_joints_;
  const int width = J ? 1 + num_params_ : 1;
  r->resize(num_residuals());
  if (J) J->resize(num_residuals(), num_params_);
  if (Jg) Jg->setZero(num_residuals(), kN);
  // One log's fitted rows from row `first` on.
  auto fill = [&](const Eigen::MatrixXd& model, const ModelData& data, int first) {
    const std::vector<int>& rows = data.prepared.rows;
    for (size_t k = 0; k < rows.size(); ++k) {
      const size_t at = (first + k) * kN;
      for (int i = 0; i < kN; ++i) {
        const double measured = data.prepared.tau_filtered(rows[k], i);
        (*r)[at + i] = (g ? g[i] : 1.0) * measured - model(rows[k], i * width);
        if (J) J->row(at + i) = -model.row(rows[k]).segment(i * width + 1, num_params_);
        if (Jg) (*Jg)(at + i, i) = measured;
      }
    }
  };
  fill(FilteredTorques(*mechanism_, data_, p, width), data_, 0);
  if (payload_) {
    ParamVector q(p, p + num_params_);
    q[payload_index_] += payload_mass_;
    fill(FilteredTorques(*payload_mechanism_, *payload_, q.data(), width), *payload_, main_rows());
  }
}

void FilteredModel::Torques(const double* p, Eigen::MatrixXd* model, Eigen::MatrixXd* measured, const double* g) const {
  const Eigen::MatrixXd m = FilteredTorques(*mechanism_, data_, p, 1);
  const std::vector<int>& rows = data_.prepared.rows;
  const int kN = num_joints_;
  model->resize(rows.size(), kN);
  measured->resize(rows.size(), kN);
  for (size_t k = 0; k < rows.size(); ++k) {
    for (int i = 0; i < kN; ++i) {
      (*measured)(k, i) = (g ? g[i] : 1.0) * data_.prepared.tau_filtered(rows[k], i);
      (*model)(k, i) = m(rows[k], i);
    }
  }
}

}  // namespace fassmc::identification::internal

namespace fassmc::identification {

Eigen::MatrixXd CalcTorqueJacobian(const RobotParams<double>& robot, const StateSamples& states) {
  Eigen::MatrixXd J;
  DispatchRobot(robot, [&](auto tag) { J = internal::TorqueJacobian<decltype(tag)>(robot, states); });
  return J;
}

}  // namespace fassmc::identification
