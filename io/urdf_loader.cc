// A robot file of type "urdf" into its closed tree (docs/urdf.md#the-robot-file).
#include <filesystem>
#include <memory>
#include <set>

#include "io/config_error.h"
#include "io/urdf_robot.h"
#include "models/registry.h"
#include "models/tree/closed_tree_check.h"

namespace fassmc {
namespace {

// What the robot file names, found in its URDF; errors at the robot's fields.
class UrdfLinker {
 public:
  UrdfLinker(const std::string& file, const std::string& at, const RobotParams<double>& robot, const UrdfTree& u)
      : file_(file), at_(at), robot_(robot), u_(u) {}

  ClosedTree<double> Link() {
    ClosedTree<double> ct;
    ct.tree = u_.tree;
    ct.tree.gravity = Gravity();
    ct.actuated = Actuated();
    for (int i = 0; i < ct.tree.num_q(); ++i) {
      if (std::find(ct.actuated.begin(), ct.actuated.end(), i) == ct.actuated.end()) ct.passive.push_back(i);
    }
    for (size_t k = 0; k < robot_.closures.size(); ++k) ct.closures.push_back(Closure(k));
    ct.task = LinkFrame(robot_.task.link, "task.link");
    ct.coordinates = Coordinates();
    CheckPositionFirst(ct);
    if (robot_.home.size() != ct.coordinates.size()) {
      Fail("home", "expected " + std::to_string(ct.coordinates.size()) + " numbers (one per task coordinate), got " +
                       std::to_string(robot_.home.size()));
    }
    return ct;
  }

  // The joints Newton starts from: zero, but those `start` gives.
  Eigen::VectorXd Start() const {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(u_.tree.num_q());
    for (const auto& [joint, value] : robot_.start) q[MovingJoint(joint, "start." + joint)] = value;
    return q;
  }

  [[noreturn]] void Fail(const std::string& field, const std::string& message) const {
    throw ConfigError(file_, FieldError::JoinPath(at_, field), message);
  }

  // The robot file's `inertials` in place of the URDF's, each on the moving
  // link it names (docs/urdf.md#inertial-parameters).
  void ApplyInertials(ClosedTree<double>* ct) const {
    for (const auto& [name, in] : robot_.inertials) {
      const std::string at = "inertials." + name;
      int body = -1;
      for (int i = 0; i < ct->num_q(); ++i) {
        if (ct->tree.bodies[i].name == name) body = i;
      }
      if (body < 0) {
        Fail(at, "no moving link \"" + name + "\" in " + robot_.urdf +
                     " (a link a joint moves; the links fixed to it are part of it)");
      }
      if (in.h.size() != 3) Fail(at + ".h", "expected 3 numbers, got " + std::to_string(in.h.size()));
      if (in.I.size() != 6) Fail(at + ".I", "expected 6 numbers, got " + std::to_string(in.I.size()));
      SpatialInertia<double>& out = ct->tree.bodies[body].inertia;
      out.m = in.m;
      out.h = Vec3<double>(in.h[0], in.h[1], in.h[2]);
      out.I << in.I[0], in.I[1], in.I[2], in.I[1], in.I[3], in.I[4], in.I[2], in.I[4], in.I[5];
    }
  }

  // A compiled shape of the generic mechanism for the counts.
  void CheckShape(const ClosedTree<double>& ct) const {
    const int dim = SpaceDimOf(ct.coordinates);
    if (!HasTreeShape(ct.num_active(), ct.num_q(), dim)) {
      Fail("actuated", std::to_string(ct.num_active()) + " actuated joints with " + std::to_string(ct.num_q()) +
                           " joint coordinates and a " + (dim == 3 ? "spatial" : "planar") +
                           " task: fassmc computes robots of 2 or 3 actuated joints, planar or spatial, " +
                           "with at most " + std::to_string(kMaxUrdfTreeQ) + " joint coordinates");
    }
  }

 private:
  Vec3<double> Gravity() const {
    if (robot_.gravity.size() != 3) {
      Fail("gravity", "expected 3 numbers (the URDF's base frame) for a urdf robot, got " +
                          std::to_string(robot_.gravity.size()));
    }
    return Vec3<double>(robot_.gravity[0], robot_.gravity[1], robot_.gravity[2]);
  }

  // The body of a one-coordinate joint (revolute, continuous, prismatic).
  int MovingJoint(const std::string& name, const std::string& field) const {
    const auto type = u_.joint_types.find(name);
    if (type == u_.joint_types.end()) Fail(field, "no joint \"" + name + "\" in " + robot_.urdf);
    if (type->second == "fixed") Fail(field, "joint \"" + name + "\" is fixed: it cannot move, nor be actuated");
    if (type->second == "planar" || type->second == "floating") {
      Fail(field, "joint \"" + name + "\" is " + type->second + " (several coordinates): give a revolute, continuous "
                  "or prismatic joint");
    }
    return u_.joints.at(name);
  }

  std::vector<int> Actuated() const {
    std::vector<int> out;
    for (size_t k = 0; k < robot_.actuated.size(); ++k) {
      const std::string field = "actuated[" + std::to_string(k) + "]";
      const int body = MovingJoint(robot_.actuated[k], field);
      if (std::find(out.begin(), out.end(), body) != out.end()) Fail(field, "joint \"" + robot_.actuated[k] + "\" twice");
      out.push_back(body);
    }
    return out;
  }

  TreeFrame<double> LinkFrame(const std::string& name, const std::string& field) const {
    const auto link = u_.links.find(name);
    if (link == u_.links.end()) Fail(field, "no link \"" + name + "\" in " + robot_.urdf);
    return link->second;
  }

  TreeClosure<double> Closure(size_t k) const {
    const std::string at = "closures[" + std::to_string(k) + "]";
    const std::vector<std::string>& f = robot_.closures[k].frames;
    if (f.size() != 2) Fail(at + ".frames", "expected two links, got " + std::to_string(f.size()));
    TreeClosure<double> c{LinkFrame(f[0], at + ".frames[0]"), LinkFrame(f[1], at + ".frames[1]")};
    if (c.a.body == c.b.body) {
      Fail(at + ".frames", "links \"" + f[0] + "\" and \"" + f[1] + "\" are on the same rigid body: no loop to close");
    }
    return c;
  }

  // The position first (x, y, and z for a spatial robot).
  void CheckPositionFirst(const ClosedTree<double>& ct) const {
    const int dim = SpaceDimOf(ct.coordinates);
    for (int k = 0; k < dim; ++k) {
      if (k >= static_cast<int>(ct.coordinates.size()) || static_cast<int>(ct.coordinates[k]) != k) {
        Fail("task.coordinates", std::string("expected the position first: x, y") + (dim == 3 ? ", z" : "") +
                                     " (the metrics and figures take it as the first coordinates)");
      }
    }
  }

  std::vector<TaskCoordinate> Coordinates() const {
    std::vector<TaskCoordinate> out;
    std::set<std::string> seen;
    for (size_t k = 0; k < robot_.task.coordinates.size(); ++k) {
      const std::string& name = robot_.task.coordinates[k];
      TaskCoordinate c{};
      if (!EnumFromName(name, &c)) Fail("task.coordinates[" + std::to_string(k) + "]", "unknown task coordinate \"" + name + "\"");
      if (!seen.insert(name).second) Fail("task.coordinates[" + std::to_string(k) + "]", "\"" + name + "\" twice");
      out.push_back(c);
    }
    return out;
  }

  const std::string& file_;
  const std::string& at_;
  const RobotParams<double>& robot_;
  const UrdfTree& u_;
};

// The URDF's path: relative to the robot file unless absolute.
std::string UrdfPath(const std::string& file, const std::string& urdf) {
  std::filesystem::path path(urdf);
  if (path.is_relative()) path = std::filesystem::path(file).parent_path() / path;
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  return (ec ? path : absolute).lexically_normal().string();
}

}  // namespace

void LoadUrdfRobot(const std::string& file, const std::string& at, RobotParams<double>* robot) {
  robot->urdf = UrdfPath(file, robot->urdf);
  const UrdfTree u = ReadUrdfTree(robot->urdf);
  UrdfLinker linker(file, at, *robot, u);
  ClosedTree<double> ct = linker.Link();
  linker.ApplyInertials(&ct);
  const Eigen::VectorXd home = Eigen::VectorXd::Map(robot->home.data(), robot->home.size());
  Eigen::VectorXd q;
  try {
    q = AssembleClosedTree(&ct, home, linker.Start());
  } catch (const FieldError& e) {
    linker.Fail(e.field(), e.message());
  }
  linker.CheckShape(ct);
  ct.home = robot->home;
  ct.home_q.assign(q.data(), q.data() + q.size());
  robot->tree_values = std::make_shared<const ClosedTree<double>>(std::move(ct));
  robot->tree = robot->tree_values;
}

}  // namespace fassmc
