// A robot as a tree of rigid bodies, each moved by one joint coordinate
// (docs/urdf.md#the-tree): what the generic mechanism computes with. The URDF
// reader (io/urdf_robot.h) fills it: fixed joints are merged into their
// parent body, planar and floating joints are expanded into chains of
// prismatic and revolute joints with massless bodies, so every body here has
// exactly one degree of freedom and body i is moved by q_i. Templated on the
// scalar: identification makes the inertial parameters Jets.
#pragma once

#include <string>
#include <vector>

#include "models/tree/spatial.h"

namespace fassmc {

enum class TreeJointType { kRevolute, kPrismatic };

template <typename T>
struct TreeBody {
  std::string name;   // the URDF link (or "<joint>/<k>" for a body a joint's expansion adds)
  std::string joint;  // the URDF joint that moves it
  int parent = -1;    // the parent body, -1 for the base; always below this body's index
  TreeJointType type = TreeJointType::kRevolute;
  // From the parent's frame to the joint frame at q_i = 0 (the URDF joint's
  // origin); the body's frame is the joint frame moved by q_i.
  Transform<T> X_tree;
  Vec3<T> axis = Vec3<T>::UnitZ();  // unit, in the joint frame
  SpatialInertia<T> inertia;        // in the body's frame
  bool limited = false;             // the URDF gives lower and upper
  double lower = 0.0, upper = 0.0;  // [rad] or [m]

  template <typename U>
  TreeBody<U> Cast() const {
    TreeBody<U> b;
    b.name = name;
    b.joint = joint;
    b.parent = parent;
    b.type = type;
    b.X_tree = X_tree.template Cast<U>();
    b.axis = axis.template cast<U>();
    b.inertia = {U(inertia.m), inertia.h.template cast<U>(), inertia.I.template cast<U>()};
    b.limited = limited;
    b.lower = lower;
    b.upper = upper;
    return b;
  }
};

// A frame fixed to a body (or to the base, body -1): the closure frames and
// the task link's frame. `X` goes from the body's frame to this one.
template <typename T>
struct TreeFrame {
  std::string name;
  int body = -1;
  Transform<T> X;

  template <typename U>
  TreeFrame<U> Cast() const {
    return {name, body, X.template Cast<U>()};
  }
};

template <typename T>
struct KinematicTree {
  std::vector<TreeBody<T>> bodies;  // parents before children; q has one coordinate per body
  Vec3<T> gravity = Vec3<T>::Zero();  // [m/s^2], in the base frame

  int num_q() const { return static_cast<int>(bodies.size()); }

  template <typename U>
  KinematicTree<U> Cast() const {
    KinematicTree<U> t;
    for (const auto& b : bodies) t.bodies.push_back(b.template Cast<U>());
    t.gravity = gravity.template cast<U>();
    return t;
  }
};

}  // namespace fassmc
