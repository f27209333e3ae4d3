#include "sim/cvode_integrator.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <sstream>
#include <stdexcept>

#include "models/mechanism_list.h"
#include "models/tree/tree_shapes.h"
#include "sim/simulator.h"

namespace fassmc {

template <class Mech>
struct CvodeIntegrator<Mech>::Impl {
  const ActiveJointModel<Mech>* plant;
  const Pose* start = nullptr;  // the step's first configuration, where each right-hand side's starts
  DisturbanceOptions disturbance;
  VecA tau = VecA::Zero();
  std::string last_error;
  double first_step = 0;
  long rhs_evaluations = 0;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  void* mem = nullptr;

  Impl(const ActiveJointModel<Mech>& p, const DisturbanceOptions& d) : plant(&p), disturbance(d) {}

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (NLS) SUNNonlinSolFree(NLS);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  // y = (X, X'); y' = (X', X''), the task state as in Rk4Step: the
  // configuration comes from closed-form inverse kinematics, with no Newton.
  // A pose out of reach is recoverable (CVODE retries with a smaller step);
  // no exception leaves.
  static int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    Impl* self = static_cast<Impl*>(user_data);
    ++self->rhs_evaluations;
    const sunrealtype* yy = N_VGetArrayPointer(y);
    sunrealtype* yd = N_VGetArrayPointer(ydot);
    VecX X, dX;
    for (int j = 0; j < kNX; ++j) {
      X[j] = yy[j];
      dX[j] = yy[kNX + j];
    }
    typename ActiveJointModel<Mech>::Pose q;
    const ActiveJointModel<Mech>& plant = *self->plant;
    plant.SeedPose(*self->start, &q);
    if (!plant.PoseAtTask(X, nullptr, &q)) return 1;
    const VecX ddX = internal::PlantTaskAcceleration(
        plant, q, plant.JointVelocity(q, dX),
        internal::NetTorque<Mech>(self->disturbance, double(t), self->tau));
    for (int j = 0; j < kNX; ++j) {
      yd[j] = dX[j];
      yd[kNX + j] = ddX[j];
    }
    return 0;
  }

  static void ErrorHandler(int code, const char* module, const char* function, char* msg,
                           void* data) {
    static_cast<Impl*>(data)->last_error = std::string(function) + ": " + msg;
  }
};

template <class Mech>
CvodeIntegrator<Mech>::CvodeIntegrator(const ActiveJointModel<Mech>& plant,
                                       const DisturbanceOptions& disturbance, double rtol,
                                       double atol, bool newton, double first_step)
    : impl_(std::make_unique<Impl>(plant, disturbance)) {
  Impl& m = *impl_;
  m.first_step = first_step;
  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(2 * kNX, m.ctx);
  N_VConst(0.0, m.y);
  m.mem = CVodeCreate(CV_ADAMS, m.ctx);
  if (!m.y || !m.mem) throw std::runtime_error("CVODE: out of memory");
  CVodeSetErrHandlerFn(m.mem, &Impl::ErrorHandler, &m);
  CVodeInit(m.mem, &Impl::Rhs, 0.0, m.y);
  CVodeSStolerances(m.mem, rtol, atol);
  CVodeSetUserData(m.mem, &m);
  if (newton) {  // CVODE's default nonlinear solver, with a dense linear one
    m.A = SUNDenseMatrix(2 * kNX, 2 * kNX, m.ctx);
    m.LS = SUNLinSol_Dense(m.y, m.A, m.ctx);
    if (!m.A || !m.LS) throw std::runtime_error("CVODE: out of memory");
    CVodeSetLinearSolver(m.mem, m.LS, m.A);
  } else {
    m.NLS = SUNNonlinSol_FixedPoint(m.y, 0, m.ctx);
    if (!m.NLS) throw std::runtime_error("CVODE: out of memory");
    CVodeSetNonlinearSolver(m.mem, m.NLS);
  }
  CVodeSetMaxNumSteps(m.mem, 200000);
}

template <class Mech>
CvodeIntegrator<Mech>::~CvodeIntegrator() = default;

template <class Mech>
bool CvodeIntegrator<Mech>::Advance(double t0, double t1, const VecA& tau, VecA* theta,
                                    VecA* dtheta, Pose* pose, std::string* message) {
  Impl& m = *impl_;
  m.plant->CompletePsi(pose);
  m.start = pose;
  const VecX dX = m.plant->TaskVelocity(*pose, *dtheta);
  sunrealtype* yy = N_VGetArrayPointer(m.y);
  for (int j = 0; j < kNX; ++j) {
    yy[j] = pose->X[j];
    yy[kNX + j] = dX[j];
  }
  m.tau = tau;
  // The held torque jumps at t0: restart the multistep history there. A tiny
  // first step costs one right-hand side, passes its error test, and CVODE
  // then grows the step up to 10^4 times from its error estimate; its own
  // initial-step estimate costs about three right-hand sides per restart and
  // overshoots into rejected steps about twice per sample.
  CVodeReInit(m.mem, t0, m.y);
  if (m.first_step > 0) CVodeSetInitStep(m.mem, m.first_step * (t1 - t0));
  CVodeSetStopTime(m.mem, t1);
  sunrealtype t_reached = t0;
  const int flag = CVode(m.mem, t1, m.y, &t_reached, CV_NORMAL);
  if (flag < 0) {
    std::ostringstream os;
    os << "CVODE failed (flag " << flag << ")" << (m.last_error.empty() ? "" : ": ") << m.last_error;
    *message = os.str();
    return false;
  }
  VecX X_new, dX_new;
  for (int j = 0; j < kNX; ++j) {
    X_new[j] = yy[j];
    dX_new[j] = yy[kNX + j];
  }
  int chain = -1;
  Pose q;
  m.plant->SeedPose(*pose, &q);
  if (!m.plant->PoseAtTask(X_new, theta, &q, &chain, /*with_psi=*/false)) {
    *message = "CVODE: chain " + std::to_string(chain + 1) + " cannot reach the pose at the step's end";
    return false;
  }
  *theta = q.theta;
  *dtheta = m.plant->JointVelocity(q, dX_new);
  *pose = q;
  return true;
}

template <class Mech>
void CvodeIntegrator<Mech>::SetPlant(const ActiveJointModel<Mech>& plant) {
  impl_->plant = &plant;
}

template <class Mech>
long CvodeIntegrator<Mech>::num_rhs_evaluations() const {
  return impl_->rhs_evaluations;
}

#define FASSMC_INSTANTIATE_CVODE(M) template class CvodeIntegrator<M<double>>;
FASSMC_FOR_EACH_MECHANISM(FASSMC_INSTANTIATE_CVODE)
FASSMC_FOR_EACH_TREE_MECHANISM(FASSMC_INSTANTIATE_CVODE)
#undef FASSMC_INSTANTIATE_CVODE

}  // namespace fassmc
