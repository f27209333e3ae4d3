// The physical description of a parallel manipulator, with the names of
// docs/model.md#geometry-of-the-3-rrr (`R_b, alpha_deg, l1, l2, r_p, m1, r1, I1, m2, r2, I2, m_p,
// I_p, b_v, f_c, v_s, gravity`). One struct serves every mechanism, planar
// (RR dyads) or spatial (the Delta, docs/delta.md#geometry); a mechanism ignores what it
// has no body for (the five-bar has no platform inertia I_p and no platform
// radius r_p, the Delta's platform only translates and has no I_p).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/eigen_types.h"
#include "common/fields.h"
#include "models/tree/closed_tree.h"

namespace fassmc {

// A loop closure of a URDF robot: the two links (usually small links fixed
// where the loop closes) whose frames' origins coincide (docs/urdf.md#the-robot-file).
struct UrdfClosureOptions {
  std::vector<std::string> frames;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(frames, "the two links whose origins the loop keeps together (a ball joint)").Required());
  }
};

// The task of a URDF robot: a link's frame and the coordinates of its pose.
struct UrdfTaskOptions {
  std::string link;
  std::vector<std::string> coordinates;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(link, "the link whose frame the task pose is of").Required());
    a->Visit(FASSMC_FIELD(coordinates, "its pose's coordinates, in order: x, y, z, roll, pitch, yaw "
                                       "(R = Rz(yaw) Ry(pitch) Rx(roll))")
                 .OneOf(TaskCoordinateNames(), "task coordinate")
                 .Required());
  }
  static const std::vector<std::string>& TaskCoordinateNames() {
    static const std::vector<std::string> names = EnumNames<TaskCoordinate>();
    return names;
  }
};

// A moving link's inertial parameters in its own frame, replacing what the
// URDF gives (docs/urdf.md#inertial-parameters), as identification writes
// them: the mass, the first moment h = m c (c the centre of mass) and the
// inertia about the frame's origin, of the link with the links fixed to it.
struct UrdfInertialOptions {
  double m = 0.0;
  std::vector<double> h{0.0, 0.0, 0.0};
  std::vector<double> I{0.0, 0.0, 0.0, 0.0, 0.0, 0.0};

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(m, "mass [kg]").Positive("mass [kg]").Required());
    a->Visit(FASSMC_FIELD(h, "first moment m c in the link's frame [kg m]: 3 numbers").Required());
    a->Visit(FASSMC_FIELD(I, "inertia about the link frame's origin [kg m^2]: ixx, ixy, ixz, iyy, iyz, izz").Required());
  }
};

template <typename T>
struct RobotParams {
  std::string type = "3rrr";  // mechanism name, see models/mechanisms/
  // Geometry [m, deg].
  T R_b = T(0.8);                       // radius of the base circle through A_i
  std::vector<T> alpha_deg{T(90), T(210), T(330)};  // angle of A_i (and of C_i on the platform)
  std::vector<int> sigma{1, 1, 1};      // working mode of each chain, +1 or -1 (docs/model.md#geometry-of-the-3-rrr)
  T l1 = T(0.4);                        // active link length A_i B_i
  T l2 = T(0.6);                        // passive link length B_i C_i
  T r_p = T(0.2);                       // platform radius P C_i
  // Inertia [kg, m, kg m^2]; CoM distances are measured along the link from its proximal joint.
  T m1 = T(1.0), r1 = T(0.2), I1 = T(0.0033);
  T m2 = T(1.2), r2 = T(0.3), I2 = T(0.0072);
  T m_p = T(0.5), I_p = T(0.005);
  // Active-joint friction, paper eq. 6: F = b_v theta' + f_c tanh(theta' / v_s).
  T b_v = T(0), f_c = T(0), v_s = T(0.01);
  // Gravity acceleration [m/s^2], one component per dimension of the
  // mechanism's space (Mech::kSpaceDim): (g_x, g_y) in the plane of motion of
  // a planar robot, zero for a horizontal install; (g_x, g_y, g_z) for a
  // spatial one.
  std::vector<T> gravity{T(0), T(0)};
  // A robot read from a URDF (type "urdf", docs/urdf.md#the-robot-file): the
  // file (its path absolute once read), the actuated joints, the closures,
  // the task, the home task pose and the joints Newton starts from there.
  std::string urdf;
  std::vector<std::string> actuated;
  std::vector<UrdfClosureOptions> closures;
  UrdfTaskOptions task;
  std::vector<double> home;
  std::map<std::string, double> start;
  std::map<std::string, UrdfInertialOptions> inertials;
  // A robot read from a URDF (docs/urdf.md): its closed tree, assembled and
  // checked, with the home pose; null for a hand-written mechanism. Shared
  // and immutable; `tree` holds the inertial parameters in T, `tree_values`
  // the same robot in double, for Newton on values. Not a field of the
  // declaration: the robot file's URDF fields make it.
  std::shared_ptr<const ClosedTree<T>> tree;
  std::shared_ptr<const ClosedTree<double>> tree_values;

  // The actuated joints: one per chain of a hand-written mechanism.
  int num_chains() const {
    return tree_values ? tree_values->num_active() : static_cast<int>(alpha_deg.size());
  }

  // The fields, their meaning and their constraints (common/fields.h); one
  // alpha and one sigma per chain. `type` is checked against the registered
  // mechanisms where files are read.
  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(type, "mechanism: selects the defaults of every other field").Discriminator());
    if (type == kUrdfType) {
      SerializeUrdf(a);
    } else {
      SerializeDyads(a);
    }
    a->Visit(FASSMC_FIELD(b_v, "viscous friction at the active joints [N m s/rad]").NonNegative("viscous friction [N m s/rad]"));
    a->Visit(FASSMC_FIELD(f_c, "Coulomb friction at the active joints [N m]").NonNegative("Coulomb friction [N m]"));
    a->Visit(FASSMC_FIELD(v_s, "velocity scale of the tanh friction model [rad/s]").Positive("Stribeck velocity [rad/s]"));
    a->Visit(FASSMC_FIELD(gravity, "gravity acceleration [m/s^2]: (g_x, g_y) in the plane of motion of a planar robot, "
                                   "(g_x, g_y, g_z) for a spatial one and for a URDF robot (in its base frame)")
                 .Finite("a finite acceleration [m/s^2]"));
  }

  // The type of a robot read from a URDF.
  static constexpr const char* kUrdfType = "urdf";

  template <class Archive>
  void SerializeUrdf(Archive* a) {
    a->Visit(FASSMC_FIELD(urdf, "the URDF file, relative to this file").Required());
    a->Visit(FASSMC_FIELD(actuated, "the actuated joints, in the order of theta").Required());
    a->Visit(FASSMC_FIELD(closures, "the loop closures: pairs of links whose origins coincide"));
    a->Visit(FASSMC_FIELD(task, "the task pose: a link's frame and its coordinates").Required());
    a->Visit(FASSMC_FIELD(home, "the home task pose, where the robot is checked [m, rad]").Required());
    a->Visit(FASSMC_FIELD(start, "joint values [rad, m] Newton starts from to close the loops at home "
                                 "(the assembly branch); default 0"));
    a->Visit(FASSMC_FIELD(inertials, "per moving link, inertial parameters replacing the URDF's "
                                     "(what identify finds)"));
  }

  template <class Archive>
  void SerializeDyads(Archive* a) {
    a->Visit(FASSMC_FIELD(R_b, "radius of the base circle through the joints A_i [m]").NonNegative("length [m]"));
    a->Visit(FASSMC_FIELD(alpha_deg, "angle of A_i on the base circle (and of C_i on the platform) [deg]")
                 .PerJoint().Finite("a finite angle [deg]"));
    a->Visit(FASSMC_FIELD(sigma, "working mode of each chain: +1 or -1").PerJoint().Within(-1, 1, false, false, "+1 or -1"));
    a->Visit(FASSMC_FIELD(l1, "active link length A_i B_i [m]").Positive("length [m]"));
    a->Visit(FASSMC_FIELD(l2, "passive link length B_i C_i [m]").Positive("length [m]"));
    a->Visit(FASSMC_FIELD(r_p, "platform radius P C_i [m]").NonNegative("length [m]"));
    a->Visit(FASSMC_FIELD(m1, "mass of an active link [kg]").Positive("mass [kg]"));
    a->Visit(FASSMC_FIELD(r1, "CoM distance of an active link from A_i [m]").NonNegative("CoM distance [m]"));
    a->Visit(FASSMC_FIELD(I1, "inertia of an active link about its CoM [kg m^2]").NonNegative("inertia [kg m^2]"));
    a->Visit(FASSMC_FIELD(m2, "mass of a passive link [kg]").Positive("mass [kg]"));
    a->Visit(FASSMC_FIELD(r2, "CoM distance of a passive link from B_i [m]").NonNegative("CoM distance [m]"));
    a->Visit(FASSMC_FIELD(I2, "inertia of a passive link about its CoM [kg m^2]").NonNegative("inertia [kg m^2]"));
    a->Visit(FASSMC_FIELD(m_p, "platform (or payload) mass [kg]").Positive("mass [kg]"));
    a->Visit(FASSMC_FIELD(I_p, "platform inertia about P [kg m^2]").NonNegative("inertia [kg m^2]"));
  }

  // The same parameters in another scalar type (double to a Jet, say).
  template <typename U>
  RobotParams<U> Cast() const {
    RobotParams<U> out;
    out.type = type;  // the discriminator first: the two must visit the same fields
    CastFields(*this, &out);
    out.tree_values = tree_values;
    if constexpr (std::is_same_v<U, double>) {
      out.tree = tree_values;
    } else if (tree_values) {
      out.tree = std::make_shared<const ClosedTree<U>>(tree_values->template Cast<U>());
    }
    return out;
  }
};

// Checks the physical sense of a parameter set, as declared in Serialize:
// positive masses and lengths, non-negative inertias and friction, a positive
// v_s, `num_chains` chains each with one alpha and one sigma (+1 or -1).
// Throws FieldError, e.g. field "m1", "expected a positive mass [kg], got -1".
void ValidateRobotParams(const RobotParams<double>& p, int num_chains);

// The gravity of `p` as a vector of the mechanism's space, kDim components
// (Mech::kSpaceDim). Throws FieldError, field "gravity", when `p.gravity`
// has another number of components (a planar robot's 2 for a Delta, say).
template <int kDim, typename T>
Vec<T, kDim> GravityVector(const RobotParams<T>& p) {
  if (p.tree_values && static_cast<int>(p.gravity.size()) >= kDim) {
    // A URDF robot gives 3 numbers, its base frame's; a planar one moves in x, y.
    Vec<T, kDim> g;
    for (int k = 0; k < kDim; ++k) g[k] = p.gravity[k];
    return g;
  }
  if (static_cast<int>(p.gravity.size()) != kDim) {
    throw FieldError("gravity", "expected " + std::to_string(kDim) + " numbers for a " + p.type + ", got " +
                                    std::to_string(p.gravity.size()));
  }
  Vec<T, kDim> g;
  for (int k = 0; k < kDim; ++k) g[k] = p.gravity[k];
  return g;
}

// The robot with `mass` more at P: m_p, or for a robot read from a URDF a
// point mass at its task frame's origin (a payload the gripper picks).
template <typename T>
RobotParams<T> WithPayload(RobotParams<T> p, double mass) {
  if (!p.tree_values) {
    p.m_p += T(mass);
    return p;
  }
  auto values = std::make_shared<ClosedTree<double>>(*p.tree_values);
  AddTaskPointMass(values.get(), mass);
  p.tree_values = values;
  if constexpr (std::is_same_v<T, double>) {
    p.tree = values;
  } else {
    auto tree = std::make_shared<ClosedTree<T>>(*p.tree);
    AddTaskPointMass(tree.get(), T(mass));
    p.tree = tree;
  }
  return p;
}

// The defaults of a robot of type "urdf": no friction, no gravity (3 numbers,
// the URDF's base frame); the robot file gives the rest.
RobotParams<double> UrdfRobotDefaults();

// Names of the inertial and friction parameters, in the order of docs/model.md.
const std::vector<std::string>& DynamicParamNames();

// The bodies of a URDF robot's tree that carry dynamic parameters: those
// with mass, in the tree's order.
inline std::vector<int> InertialBodies(const ClosedTree<double>& ct) {
  std::vector<int> out;
  for (int i = 0; i < ct.num_q(); ++i) {
    if (ct.tree.bodies[i].inertia.m > 0.0) out.push_back(i);
  }
  return out;
}

// The ten names of a body's inertial parameters after "<link>.", in order:
// the mass, the first moment, the inertia about the link frame's origin.
const std::vector<std::string>& LinkParamSuffixes();

// The dynamic parameters of `robot`, in order: DynamicParamNames() for a
// hand-written mechanism; for a URDF robot the ten of each body with mass
// ("<link>.m", "<link>.mx", ..., "<link>.izz", docs/urdf.md#inertial-parameters),
// then "b_v" and "f_c".
std::vector<std::string> DynamicParamNames(const RobotParams<double>& robot);

}  // namespace fassmc

namespace fassmc {

namespace internal {
template <typename T>
struct ScalarFieldFinder {
  const std::string& name;
  T* found = nullptr;
  template <typename V>
  void Visit(const Field<V>& f) {
    if constexpr (std::is_same_v<V, T>) {
      if (name == f.name) found = f.value;
    }
  }
};
}  // namespace internal

// The scalar fields of RobotParams by their documented name (R_b, l1, ..., v_s),
// for plant overrides; nullptr if no such field.
template <typename T>
T* FindScalarField(RobotParams<T>* p, const std::string& name) {
  internal::ScalarFieldFinder<T> finder{name};
  p->Serialize(&finder);
  return finder.found;
}

// Names accepted by FindScalarField, in the documented order.
const std::vector<std::string>& ScalarFieldNames();

}  // namespace fassmc
