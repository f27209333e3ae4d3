// The study file: a tuning file (robot, plant, trajectory, sim, `tuning`)
// whose `study` section names the controllers to compare, the cost weight
// to sweep over a log-spaced grid, the multistarts per point, the tuning
// budgets and the validation every tuned gain set is judged on.
#pragma once

#include <string>
#include <vector>

#include "io/tuning_config.h"

namespace fassmc {

// One definition of "equal budget": at most `evaluations` cost evaluations,
// at most `seconds` of one core (turned into a number of evaluations per
// controller by a measurement of what one of its evaluations costs), or both.
struct StudyBudget {
  std::string name;        // names the budget's points (a folder-safe word)
  int evaluations = 0;     // 0: no bound on evaluations
  double seconds = 0.0;    // 0: no bound on time

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(name, "what the budget's points are called (evaluations, time, ...)").Required());
    a->Visit(FASSMC_FIELD(evaluations, "at most this many cost evaluations per tuning; 0: not bounded")
                 .Within(0, 1e6, false, false, "a number of evaluations from 0 to 1000000"));
    a->Visit(FASSMC_FIELD(seconds, "at most this many seconds of one core per tuning; 0: not bounded")
                 .Within(0, 1e5, false, false, "a time from 0 to 100000 s"));
  }
};

// The weight swept over `points` log-spaced values from `from` to `to`.
struct StudySweep {
  std::string weight = "weight_chattering";
  double from = 1e-4;
  double to = 1.0;
  int points = 6;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(weight, "the cost weight swept: weight_chattering or weight_energy")
                 .OneOf(SweptWeights(), "weight"));
    a->Visit(FASSMC_FIELD(from, "its smallest value").Within(0, 1e12, true, false, "a positive weight"));
    a->Visit(FASSMC_FIELD(to, "its largest value").Within(0, 1e12, true, false, "a positive weight"));
    a->Visit(FASSMC_FIELD(points, "how many log-spaced values, from `from` to `to`")
                 .Within(1, 100, false, false, "a number of points from 1 to 100"));
  }
  static const std::vector<std::string>& SweptWeights();
};

// The `study` section as declared (but `controllers`, read on its own).
struct StudySection {
  StudySweep sweep;
  int starts = 2;
  unsigned seed = 1;
  std::vector<StudyBudget> budgets;
  ValidationSection validation;

  template <class Archive>
  void Serialize(Archive* a) {
    a->Visit(FASSMC_FIELD(sweep, "the cost weight swept and its grid"));
    a->Visit(FASSMC_FIELD(starts, "tunings per point: the controller's gains, then seeded random starts; the best "
                                  "by tuning cost is the point's gain set")
                 .Within(1, 100, false, false, "a number of starts from 1 to 100"));
    a->Visit(FASSMC_FIELD(seed, "seed of the random starts"));
    a->Visit(FASSMC_FIELD(budgets, "the budget definitions, each giving every controller's fronts; default: 30 "
                                   "evaluations, and 5 s of one core"));
    a->Visit(FASSMC_FIELD(validation, "what every tuned gain set is judged on (held-out scenarios with CVODE, a "
                                      "Monte Carlo over the plant); default: the file's own scenario"));
  }
};

// A controller of the study: its tuning job, with the swept weight at 0
// (each point sets it) and the budget unset (each budget sets it).
struct StudyController {
  std::string name;
  TuningJob job;
};

struct Study {
  std::string file;
  std::string text;            // the file's bytes
  std::string sha256;          // of the bytes (and of --robot's, when given)
  std::string robot_file;
  StudySweep sweep;
  std::vector<double> weights;  // the grid
  int starts = 2;
  unsigned seed = 1;
  std::vector<StudyBudget> budgets;
  std::vector<StudyController> controllers;
  ValidationJob validation;

  bool NeedsCalibration() const;
  int ControllerIndex(const std::string& name) const;  // -1 when absent
  int BudgetIndex(const std::string& name) const;
};

// Reads and checks a study file; ConfigError naming the key otherwise (an
// empty grid or no controllers, a controller with nothing to tune, a budget of
// 0, keys that the study itself sets: the controller, tuning.algorithm,
// tuning.maxeval, tuning.maxtime, tuning.seed, the swept weight).
Study ReadStudy(const std::string& path, const std::string& robot_file = "");

// The keys of the tuning section a study sets itself, so its file leaves
// them out: algorithm and local_algorithm (per controller), maxeval and
// maxtime (the budgets), seed.
std::vector<std::string> StudySetsOfTuning();

// The controller's tuning job at one point: the swept weight set, the search
// bounded by `evaluations` (and not by time, so that the result is a
// function of its inputs), the seed of the study.
TuningJob PointJob(const Study& study, int controller, int weight, int evaluations);

}  // namespace fassmc
