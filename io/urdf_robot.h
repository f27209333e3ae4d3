// Reading a URDF file into the tree the generic mechanism computes with
// (docs/urdf.md#from-a-urdf-to-the-tree). The URDF's root link is the base;
// every other link is a body of the tree or, attached by a fixed joint, part
// of its parent's body; a planar joint becomes two prismatic joints and a
// revolute one, a floating joint three prismatic and three revolute (about
// z, y, x: R = Rz Ry Rx), with massless bodies between them. Each link keeps
// a frame on the body that carries it, for closures and the task.
#pragma once

#include <map>
#include <string>

#include "models/robot_params.h"
#include "models/tree/kinematic_tree.h"

namespace fassmc {

struct UrdfTree {
  std::string name;                                // the robot's name in the URDF
  std::string root;                                // the base link
  KinematicTree<double> tree;                      // gravity left zero: the robot file gives it
  std::map<std::string, TreeFrame<double>> links;  // every link's frame, by name
  std::map<std::string, int> joints;               // each moving URDF joint's first body (q index)
  std::map<std::string, std::string> joint_types;  // every URDF joint's type: "revolute", "fixed", ...
};

// Reads `path` (at most 16 MiB). ConfigError naming the file and the element
// ("F: joint \"j2\": ...") for a file that cannot be read or parsed, a joint
// whose axis is zero, a link with a negative mass or an inertia that is not
// positive semidefinite.
UrdfTree ReadUrdfTree(const std::string& path);

// The same from the XML text; `path` names it in messages.
UrdfTree ParseUrdfTree(const std::string& xml, const std::string& path);

// The closed tree of a robot of type "urdf" whose fields `robot` holds, read
// in `file` at `at` (docs/urdf.md#the-robot-file): reads its URDF (relative
// to `file`; robot->urdf becomes the absolute path), finds the actuated
// joints, the closures' and the task's links, assembles the loops at home
// and checks the mobility, and sets robot->tree and robot->tree_values.
// ConfigError naming the file and the field for each thing it cannot use.
void LoadUrdfRobot(const std::string& file, const std::string& at, RobotParams<double>* robot);

}  // namespace fassmc
