#include "io/urdf_robot.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <mutex>

#include "io/config_error.h"
#include "io/files.h"

namespace fassmc {
namespace {

// What the parser says: its last error, kept for the one line of the message
// instead of the lines it would print.
class ParserMessages : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) last_error = text;
  }
  std::string last_error;
};

// The parser's model, or a ConfigError with its complaint.
urdf::ModelInterfaceSharedPtr Parse(const std::string& xml, const std::string& path) {
  static std::mutex parser;  // console_bridge's handler is global
  const std::lock_guard<std::mutex> lock(parser);
  ParserMessages messages;
  console_bridge::useOutputHandler(&messages);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    std::string why = messages.last_error.empty() ? "not a URDF robot" : messages.last_error;
    while (!why.empty() && (why.back() == '\n' || why.back() == '.')) why.pop_back();
    throw ConfigError(path, "", "cannot read the URDF: " + why);
  }
  return model;
}

Transform<double> ToTransform(const urdf::Pose& p) {
  const Eigen::Quaterniond rot(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  return Transform<double>::FromPose(rot.normalized().toRotationMatrix(),
                                     Vec3<double>(p.position.x, p.position.y, p.position.z));
}

// A link's inertia in its own frame; ConfigError for one without physical sense.
SpatialInertia<double> LinkInertia(const urdf::Link& link, const std::string& path) {
  if (!link.inertial) return {};
  const urdf::Inertial& in = *link.inertial;
  const std::string where = "link \"" + link.name + "\"";
  if (!(in.mass >= 0) || !std::isfinite(in.mass)) {
    throw ConfigError(path, where, "expected a mass >= 0 [kg], got " + FormatExact(in.mass));
  }
  Mat3<double> I_c;
  I_c << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!I_c.allFinite() || Eigen::SelfAdjointEigenSolver<Mat3<double>>(I_c).eigenvalues().minCoeff() < -1e-12 * (1 + I_c.norm())) {
    throw ConfigError(path, where, "the inertia (ixx..izz) about its centre of mass is not positive semidefinite");
  }
  const Transform<double> X = ToTransform(in.origin);  // link frame -> inertial frame
  const Mat3<double> R = X.Rotation();
  return SpatialInertia<double>::FromMassCom(in.mass, X.Origin(), R * I_c * R.transpose());
}

const char* TypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FIXED: return "fixed";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FLOATING: return "floating";
    default: return "unknown";
  }
}

// Builds the tree from the root down.
class TreeBuilder {
 public:
  TreeBuilder(const urdf::ModelInterface& model, const std::string& path) : model_(model), path_(path) {}

  UrdfTree Build() {
    out_.name = model_.getName();
    const urdf::LinkConstSharedPtr root = model_.getRoot();
    if (!root) throw ConfigError(path_, "", "the URDF has no root link");
    out_.root = root->name;
    AddLink(*root, -1, Transform<double>());
    for (const auto& [name, link] : model_.links_) {
      if (!out_.links.count(name)) {
        throw ConfigError(path_, "link \"" + name + "\"", "not connected to the root link \"" + out_.root + "\"");
      }
    }
    return out_;
  }

 private:
  // `link` on body `body`, its frame at X from the body's frame; then its children.
  void AddLink(const urdf::Link& link, int body, const Transform<double>& X) {
    if (out_.links.count(link.name)) {
      throw ConfigError(path_, "link \"" + link.name + "\"",
                        "reached twice from the root: the joints form a loop (give loops as closures in the robot "
                        "file, docs/urdf.md)");
    }
    out_.links[link.name] = {link.name, body, X};
    if (body >= 0) {
      // X goes from the body to the link: the link's inertia in the body's frame.
      out_.tree.bodies[body].inertia = out_.tree.bodies[body].inertia + LinkInertia(link, path_).InParent(X);
    }
    for (const urdf::JointSharedPtr& joint : link.child_joints) {
      const urdf::LinkConstSharedPtr child = model_.getLink(joint->child_link_name);
      if (!child) throw ConfigError(path_, "joint \"" + joint->name + "\"", "no child link \"" + joint->child_link_name + "\"");
      const Transform<double> to_joint = ToTransform(joint->parent_to_joint_origin_transform) * X;
      if (joint->type == urdf::Joint::FIXED) {
        out_.joint_types[joint->name] = TypeName(joint->type);
        AddLink(*child, body, to_joint);
        continue;
      }
      const int child_body = AddJoint(*joint, child->name, body, to_joint);
      AddLink(*child, child_body, Transform<double>());
    }
  }

  // The bodies one moving joint adds after `parent` (the joint frame at
  // X_tree from the parent's frame); the index of the last, which carries
  // the child link and is named after it.
  int AddJoint(const urdf::Joint& joint, const std::string& child, int parent, const Transform<double>& X_tree) {
    const std::string where = "joint \"" + joint.name + "\"";
    Vec3<double> axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (joint.type != urdf::Joint::FLOATING) {  // a floating joint has no axis
      if (!(axis.norm() > 1e-12)) throw ConfigError(path_, where, "expected a non-zero axis");
      axis.normalize();
    }
    out_.joints[joint.name] = static_cast<int>(out_.tree.bodies.size());
    out_.joint_types[joint.name] = TypeName(joint.type);
    switch (joint.type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
      case urdf::Joint::PRISMATIC: {
        const TreeJointType type = joint.type == urdf::Joint::PRISMATIC ? TreeJointType::kPrismatic : TreeJointType::kRevolute;
        const int b = Push(child, joint.name, parent, type, X_tree, axis);
        if (joint.type != urdf::Joint::CONTINUOUS && joint.limits && joint.limits->upper > joint.limits->lower) {
          out_.tree.bodies[b].limited = true;
          out_.tree.bodies[b].lower = joint.limits->lower;
          out_.tree.bodies[b].upper = joint.limits->upper;
        }
        return b;
      }
      case urdf::Joint::PLANAR: return AddPlanar(joint.name, child, parent, X_tree, axis);
      case urdf::Joint::FLOATING: return AddFloating(joint.name, child, parent, X_tree);
      default: throw ConfigError(path_, where, "unknown joint type");
    }
  }

  // A planar joint: translations along two axes normal to `normal`, then the
  // rotation about it (docs/urdf.md#from-a-urdf-to-the-tree).
  int AddPlanar(const std::string& name, const std::string& child, int parent, const Transform<double>& X_tree,
                const Vec3<double>& normal) {
    const Vec3<double> u = normal.unitOrthogonal();
    const Vec3<double> w = normal.cross(u);
    int b = Push(name + "/x", name, parent, TreeJointType::kPrismatic, X_tree, u);
    b = Push(name + "/y", name, b, TreeJointType::kPrismatic, Transform<double>(), w);
    return Push(child, name, b, TreeJointType::kRevolute, Transform<double>(), normal);
  }

  // A floating joint: x, y, z, then the rotations about z, y and x.
  int AddFloating(const std::string& name, const std::string& child, int parent, const Transform<double>& X_tree) {
    int b = parent;
    const char* names[] = {"x", "y", "z", "yaw", "pitch", "roll"};
    const Vec3<double> axes[] = {Vec3<double>::UnitX(), Vec3<double>::UnitY(), Vec3<double>::UnitZ(),
                                 Vec3<double>::UnitZ(), Vec3<double>::UnitY(), Vec3<double>::UnitX()};
    for (int k = 0; k < 6; ++k) {
      b = Push(k == 5 ? child : name + "/" + names[k], name, b, k < 3 ? TreeJointType::kPrismatic : TreeJointType::kRevolute,
               k == 0 ? X_tree : Transform<double>(), axes[k]);
    }
    return b;
  }

  int Push(const std::string& name, const std::string& joint, int parent, TreeJointType type, const Transform<double>& X_tree,
           const Vec3<double>& axis) {
    TreeBody<double> b;
    b.name = name;
    b.joint = joint;
    b.parent = parent;
    b.type = type;
    b.X_tree = X_tree;
    b.axis = axis;
    out_.tree.bodies.push_back(b);
    return static_cast<int>(out_.tree.bodies.size()) - 1;
  }

  const urdf::ModelInterface& model_;
  const std::string& path_;
  UrdfTree out_;
};

}  // namespace

UrdfTree ParseUrdfTree(const std::string& xml, const std::string& path) {
  const urdf::ModelInterfaceSharedPtr model = Parse(xml, path);
  // Each link owns its children; a loop written into the URDF makes that a
  // cycle the model's own release would leak, so the links let go of each
  // other first, whether the tree is built or refused.
  struct ReleaseLinks {
    urdf::ModelInterface& m;
    ~ReleaseLinks() {
      for (auto& [name, link] : m.links_) link->child_links.clear();
    }
  } release{*model};
  return TreeBuilder(*model, path).Build();
}

UrdfTree ReadUrdfTree(const std::string& path) {
  return ParseUrdfTree(ReadTextFile(path, "URDF file", 16u << 20), path);
}

}  // namespace fassmc
