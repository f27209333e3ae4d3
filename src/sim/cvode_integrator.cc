#include "sim/cvode_integrator.h"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <sstream>
#include <stdexcept>

#include "models/mechanism_list.h"
#include "sim/simulator.h"

namespace fassmc {

template <class Mech>
struct CvodeIntegrator<Mech>::Impl {
  const ActiveJointModel<Mech>& plant;
  DisturbanceOptions disturbance;
  FkOptions fk;
  VecA tau = VecA::Zero();
  VecX X = VecX::Zero();    // forward-kinematics warm start of the right-hand side
  std::string last_error;
  long rhs_evaluations = 0;
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  void* mem = nullptr;

  Impl(const ActiveJointModel<Mech>& p, const DisturbanceOptions& d, const FkOptions& f)
      : plant(p), disturbance(d), fk(f) {}

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  // y = (theta, theta'); y' = (theta', theta''). A failed forward kinematics
  // is recoverable (CVODE retries with a smaller step); no exception leaves.
  static int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    Impl* self = static_cast<Impl*>(user_data);
    ++self->rhs_evaluations;
    const sunrealtype* yy = N_VGetArrayPointer(y);
    sunrealtype* yd = N_VGetArrayPointer(ydot);
    VecA theta, dtheta, ddtheta;
    for (int i = 0; i < kN; ++i) {
      theta[i] = yy[i];
      dtheta[i] = yy[kN + i];
    }
    VecX X = self->X;
    if (!internal::PlantAcceleration(self->plant, self->disturbance, double(t), theta, dtheta,
                                     self->tau, &X, self->fk, &ddtheta)) {
      return 1;
    }
    self->X = X;
    for (int i = 0; i < kN; ++i) {
      yd[i] = dtheta[i];
      yd[kN + i] = ddtheta[i];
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
                                       double atol, const FkOptions& fk)
    : impl_(std::make_unique<Impl>(plant, disturbance, fk)) {
  Impl& m = *impl_;
  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(2 * kN, m.ctx);
  N_VConst(0.0, m.y);
  m.mem = CVodeCreate(CV_ADAMS, m.ctx);
  if (!m.y || !m.mem) throw std::runtime_error("CVODE: out of memory");
  CVodeSetErrHandlerFn(m.mem, &Impl::ErrorHandler, &m);
  CVodeInit(m.mem, &Impl::Rhs, 0.0, m.y);
  CVodeSStolerances(m.mem, rtol, atol);
  CVodeSetUserData(m.mem, &m);
  m.A = SUNDenseMatrix(2 * kN, 2 * kN, m.ctx);
  m.LS = SUNLinSol_Dense(m.y, m.A, m.ctx);
  CVodeSetLinearSolver(m.mem, m.LS, m.A);
  CVodeSetMaxNumSteps(m.mem, 200000);
}

template <class Mech>
CvodeIntegrator<Mech>::~CvodeIntegrator() = default;

template <class Mech>
bool CvodeIntegrator<Mech>::Advance(double t0, double t1, const VecA& tau, VecA* theta,
                                    VecA* dtheta, VecX* X, std::string* message) {
  Impl& m = *impl_;
  sunrealtype* yy = N_VGetArrayPointer(m.y);
  for (int i = 0; i < kN; ++i) {
    yy[i] = (*theta)[i];
    yy[kN + i] = (*dtheta)[i];
  }
  m.tau = tau;
  m.X = *X;
  // The held torque jumps at t0: restart the multistep history there.
  CVodeReInit(m.mem, t0, m.y);
  CVodeSetStopTime(m.mem, t1);
  sunrealtype t_reached = t0;
  const int flag = CVode(m.mem, t1, m.y, &t_reached, CV_NORMAL);
  if (flag < 0) {
    std::ostringstream os;
    os << "CVODE failed (flag " << flag << ")" << (m.last_error.empty() ? "" : ": ") << m.last_error;
    *message = os.str();
    return false;
  }
  for (int i = 0; i < kN; ++i) {
    (*theta)[i] = yy[i];
    (*dtheta)[i] = yy[kN + i];
  }
  *X = m.X;
  return true;
}

template <class Mech>
long CvodeIntegrator<Mech>::num_rhs_evaluations() const {
  return impl_->rhs_evaluations;
}

#define FASSMC_INSTANTIATE_CVODE(M) template class CvodeIntegrator<M<double>>;
FASSMC_FOR_EACH_MECHANISM(FASSMC_INSTANTIATE_CVODE)
#undef FASSMC_INSTANTIATE_CVODE

}  // namespace fassmc
