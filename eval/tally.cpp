#include "eval/tally.h"

namespace lost3dsg::sim {

void Tally::add(const RunOutput& run, int object_count) {
  const Report& r = run.report;
  auto plus = [](Count& into, const Count& c) {
    into.hit += c.hit;
    into.total += c.total;
  };
  plus(detections, r.detections);
  plus(deletions, r.deletions);
  plus(updates, r.updates);
  plus(same_id, r.updates_same_id);
  false_deletions += r.false_deletions;
  final_f1 += r.final.f1;
  history_f1 += r.history_f1;
  objects += object_count;
  seconds += run.seconds;
  ++runs;
}

nlohmann::json Tally::to_json() const {
  return {{"runs", runs},
          {"objects", mean(objects)},
          {"detections", {{"hit", detections.hit}, {"total", detections.total}}},
          {"deletions", {{"hit", deletions.hit}, {"total", deletions.total}}},
          {"updates", {{"hit", updates.hit}, {"total", updates.total}}},
          {"updates_same_id", {{"hit", same_id.hit}, {"total", same_id.total}}},
          {"false_deletions", false_deletions},
          {"final_f1", mean(final_f1)},
          {"history_f1", mean(history_f1)},
          {"seconds", seconds}};
}

}  // namespace lost3dsg::sim
