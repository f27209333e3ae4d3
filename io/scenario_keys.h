// The keys of a scenario file's top level and of the files built on it
// (docs/formats/scenario.md), each spelled here once. The sections with a
// declaration of their own (plant, trajectory, sim, recording) are read
// through it; the others are read by hand, because the robot's `type` selects
// the defaults of its other fields, `controllers` is keyed by name, and tune,
// validate and study read their own section of the same file.
#pragma once

namespace fassmc::scenario_key {

inline constexpr char kDescription[] = "description";
inline constexpr char kRobot[] = "robot";
inline constexpr char kPlant[] = "plant";
inline constexpr char kTrajectory[] = "trajectory";
inline constexpr char kSim[] = "sim";
inline constexpr char kRecording[] = "recording";
inline constexpr char kController[] = "controller";
inline constexpr char kControllers[] = "controllers";
inline constexpr char kTuning[] = "tuning";
inline constexpr char kValidation[] = "validation";
inline constexpr char kStudy[] = "study";
// The discriminator of a robot, a controller and a trajectory.
inline constexpr char kType[] = "type";
// A trajectory file's own simulated time, beside its trajectory.
inline constexpr char kDuration[] = "duration";

}  // namespace fassmc::scenario_key
