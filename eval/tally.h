// eval/tally.h: sums of scored runs (eval/run.h) for the suites' tables: counts add up, F1s,
// object counts and wall times accumulate to be averaged (mean) or reported whole (seconds).
// A plain value: no errors, no shared state.
#pragma once

#include <nlohmann/json.hpp>

#include "eval/metrics.h"
#include "eval/run.h"

namespace lost3dsg::sim {

struct Tally {
  Count detections, deletions, updates, same_id;
  double final_f1 = 0, history_f1 = 0, objects = 0, seconds = 0;
  int false_deletions = 0;
  int runs = 0;

  //! Adds one run of a scenario with `object_count` object-layer objects.
  void add(const RunOutput& run, int object_count);
  //! sum / runs; 0 before the first run.
  double mean(double sum) const { return runs ? sum / runs : 0; }
  //! {"runs", "objects" (mean), "detections", "deletions", "updates", "updates_same_id" (each
  //! {"hit", "total"}), "false_deletions", "final_f1" and "history_f1" (means), "seconds"}.
  nlohmann::json to_json() const;
};

}  // namespace lost3dsg::sim
