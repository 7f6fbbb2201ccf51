#include "eval/metrics.h"

#include <algorithm>
#include <optional>
#include <set>
#include <stdexcept>
#include <tuple>

namespace lost3dsg::sim {

namespace {

using nlohmann::json;

const json& field(const json& object, const char* key, const std::string& path) {
  if (!object.is_object() || !object.contains(key))
    throw std::invalid_argument("scene export: " + path + "." + key + " is missing");
  return object.at(key);
}

Eigen::Vector3d point(const json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 3)
    throw std::invalid_argument("scene export: " + path + " is not [x, y, z]");
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!value[i].is_number())
      throw std::invalid_argument("scene export: " + path + " is not [x, y, z]");
    out[i] = value[i].get<double>();
  }
  return out;
}

NodeSnapshot node_from(const json& object, bool support, const std::string& path) {
  NodeSnapshot node;
  const json& id = field(object, "id", path);
  if (!id.is_number_integer())
    throw std::invalid_argument("scene export: " + path + ".id is not an integer");
  node.id = id.get<std::int64_t>();
  node.support = support;
  if (object.contains("layer") && object["layer"].is_string())
    node.support = object["layer"] == "support";
  node.uncertain = object.value("state", "persistent") == "uncertain";
  node.box.min = point(field(object, "min", path), path + ".min");
  node.box.max = point(field(object, "max", path), path + ".max");
  const json& provenance = field(object, "provenance", path);
  if (!provenance.is_array())
    throw std::invalid_argument("scene export: " + path + ".provenance is not an array");
  for (const json& entry : provenance) {
    if (!entry.is_array() || entry.size() != 2 || !entry[0].is_number_integer() ||
        !entry[1].is_number_integer())
      throw std::invalid_argument("scene export: " + path + ".provenance has an entry " +
                                  entry.dump() + ", not [seq, index]");
    node.provenance.emplace_back(entry[0].get<std::int64_t>(), entry[1].get<int>());
  }
  return node;
}

// Collects the nodes of the arrays `key` of `container`: surfaces (with their objects) or
// objects.
void collect(const json& container, const char* key, bool support, const std::string& path,
             std::vector<NodeSnapshot>& out) {
  if (!container.contains(key)) return;
  const json& list = container.at(key);
  if (!list.is_array())
    throw std::invalid_argument("scene export: " + path + key + " is not an array");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = path + key + "[" + std::to_string(i) + "]";
    out.push_back(node_from(list[i], support, where));
    if (support) collect(list[i], "objects", false, where + ".", out);
  }
}

// Truth ids by index, and every node's truth at one snapshot.
class Judge {
 public:
  Judge(const Truth& truth, const RunRecord& run) : truth_(truth), run_(run) {
    for (const auto& [key, id] : run.detections) {
      const int index = truth.find(id);
      if (index >= 0) first_detected_.emplace(index, key.first);  // map keeps the earliest
    }
  }

  //! The node's truth object index (-1 for a phantom) and how many of its observations have it.
  struct Majority {
    int truth = -1;
    int observations = 0;
  };
  Majority majority_of(const NodeSnapshot& node) const {
    std::map<int, std::pair<int, std::pair<std::int64_t, int>>> tally;  // count, first seen
    for (const auto& key : node.provenance) {
      auto it = run_.detections.find(key);
      if (it == run_.detections.end()) continue;
      const int index = truth_.find(it->second);
      if (index < 0) continue;
      auto [entry, fresh] = tally.try_emplace(index, 0, key);
      ++entry->second.first;
      if (!fresh) entry->second.second = std::min(entry->second.second, key);
    }
    Majority best;
    for (const auto& [index, stats] : tally) {
      if (best.truth < 0 || stats.first > best.observations ||
          (stats.first == best.observations && stats.second < tally.at(best.truth).second))
        best = {index, stats.first};
    }
    return best;
  }

  //! The node's truth object index, -1 for a phantom. Remembered per node and provenance: a
  //! node's provenance grows a little per frame and every metric asks about every frame.
  int truth_of(const NodeSnapshot& node) const {
    if (node.provenance.empty()) return -1;
    const auto key = std::make_tuple(node.id, node.provenance.size(), node.provenance.back());
    auto it = truths_.find(key);
    if (it == truths_.end()) it = truths_.emplace(key, majority_of(node).truth).first;
    return it->second;
  }

  //! The first detection's seq of `object`, if it was ever detected.
  std::optional<std::int64_t> first_detection(int object) const {
    auto it = first_detected_.find(object);
    if (it == first_detected_.end()) return std::nullopt;
    return it->second;
  }

  //! Nodes that are scored: all but the prior map's surfaces.
  static bool scored(const NodeSnapshot& node) {
    return !(node.support && node.provenance.empty());
  }

  //! Where each truth object is after all events with seq <= `seq` (absent: not in the map).
  std::map<int, Box> present_at(std::int64_t seq) const {
    std::map<int, Box> present;
    for (const TruthEvent& event : truth_.events) {
      if (event.seq > seq) break;
      const int index = truth_.find(event.id);
      if (event.kind == EventKind::kRemove) {
        present.erase(index);
      } else {
        present[index] = event.box;
      }
    }
    return present;
  }

  bool detected_by(int object, std::int64_t seq) const {
    auto it = first_detected_.find(object);
    return it != first_detected_.end() && it->second <= seq;
  }
  bool ever_detected(int object) const { return first_detected_.count(object) > 0; }

  enum class Layers { kAll, kObjects };

  Score score(const SceneSnapshot& scene, std::int64_t seq, Layers layers) const {
    const std::map<int, Box> present = present_at(seq);
    auto counted_object = [&](int object) {
      return layers == Layers::kAll || !truth_.objects[object].support;
    };
    std::vector<int> truths;
    for (const NodeSnapshot& node : scene.nodes) truths.push_back(truth_of(node));
    std::set<std::int64_t> true_positives;
    Score s;
    for (const auto& [object, box] : present) {
      if (!counted_object(object)) continue;
      std::optional<std::int64_t> first;
      for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
        const NodeSnapshot& node = scene.nodes[n];
        if (!scored(node) || truths[n] != object) continue;
        if ((node.box.center() - box.center()).norm() > kPositionTolerance) continue;
        if (!first || node.id < *first) first = node.id;
      }
      if (first) {
        true_positives.insert(*first);
      } else if (detected_by(object, seq)) {
        ++s.fn;
      }
    }
    for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
      const NodeSnapshot& node = scene.nodes[n];
      if (!scored(node)) continue;
      const int object = truths[n];
      const bool in_layers =
          object >= 0 ? counted_object(object) : layers == Layers::kAll || !node.support;
      if (!in_layers) continue;
      if (true_positives.count(node.id)) {
        ++s.tp;
      } else {
        ++s.fp;
      }
    }
    s.precision = s.tp + s.fp ? static_cast<double>(s.tp) / (s.tp + s.fp) : 1.0;
    s.recall = s.tp + s.fn ? static_cast<double>(s.tp) / (s.tp + s.fn) : 1.0;
    s.f1 = s.precision + s.recall > 0 ? 2 * s.precision * s.recall / (s.precision + s.recall) : 0;
    return s;
  }

  //! Live nodes whose truth is `object`, ordered by id.
  std::vector<const NodeSnapshot*> nodes_of(const SceneSnapshot& scene, int object) const {
    std::vector<const NodeSnapshot*> out;
    for (const NodeSnapshot& node : scene.nodes)
      if (scored(node) && truth_of(node) == object) out.push_back(&node);
    return out;
  }

 private:
  const Truth& truth_;
  const RunRecord& run_;
  std::map<int, std::int64_t> first_detected_;  // truth index -> first seq with a detection
  mutable std::map<std::tuple<std::int64_t, std::size_t, std::pair<std::int64_t, int>>, int>
      truths_;
};

// The live snapshot right after the last frame with seq < `seq` (nullptr when none).
const SceneSnapshot* scene_before(const RunRecord& run, std::int64_t seq) {
  auto it = run.live.lower_bound(seq);
  if (it == run.live.begin()) return nullptr;
  return &std::prev(it)->second;
}

json score_json(const Score& s) {
  return {{"tp", s.tp},         {"fp", s.fp}, {"fn", s.fn}, {"precision", s.precision},
          {"recall", s.recall}, {"f1", s.f1}};
}

json count_json(const Count& c) { return {{"hit", c.hit}, {"total", c.total}}; }

json purity_json(const Purity& p) {
  return {{"nodes", p.nodes},        {"min", p.min},
          {"pooled", p.pooled},      {"below_target", p.below_target},
          {"target", kPurityTarget}, {"min_observations", kPurityMinObservations},
          {"worst_node", p.worst}};
}

}  // namespace

SceneSnapshot snapshot_from_export(const json& scene) {
  SceneSnapshot out;
  if (!scene.is_object()) throw std::invalid_argument("scene export: not a JSON object");
  const json& rooms = field(scene, "rooms", "scene");
  if (!rooms.is_array()) throw std::invalid_argument("scene export: rooms is not an array");
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    const std::string where = "rooms[" + std::to_string(i) + "].";
    collect(rooms[i], "surfaces", true, where, out.nodes);
    collect(rooms[i], "objects", false, where, out.nodes);
  }
  collect(scene, "surfaces", true, "", out.nodes);
  collect(scene, "unplaced", false, "", out.nodes);
  collect(scene, "uncertain", false, "", out.nodes);
  std::sort(out.nodes.begin(), out.nodes.end(),
            [](const NodeSnapshot& a, const NodeSnapshot& b) { return a.id < b.id; });
  return out;
}

std::vector<std::int64_t> sample_seqs(const std::vector<std::int64_t>& frame_seqs, int count) {
  if (count <= 0 || frame_seqs.empty()) return {};
  const std::size_t n = frame_seqs.size();
  if (n <= static_cast<std::size_t>(count)) return frame_seqs;
  std::vector<std::int64_t> out;
  for (int k = 1; k <= count; ++k) out.push_back(frame_seqs[(n * k) / count - 1]);
  return out;
}

namespace {

// Detections: every object ever detected that ever had a node of its truth.
void count_detections(const Truth& truth, const RunRecord& run, const Judge& judge,
                      Report& report) {
  std::set<int> ever_noded;
  for (const auto& [seq, scene] : run.live)
    for (const NodeSnapshot& node : scene.nodes)
      if (Judge::scored(node)) ever_noded.insert(judge.truth_of(node));
  for (std::size_t o = 0; o < truth.objects.size(); ++o) {
    if (!judge.ever_detected(static_cast<int>(o))) continue;
    Count& count = truth.objects[o].support ? report.support_detections : report.detections;
    ++count.total;
    if (ever_noded.count(static_cast<int>(o))) {
      ++count.hit;
    } else {
      report.never_noded.push_back(truth.objects[o].id);
    }
  }
}

// The id of the node a moved object had before event `e`: its match at the previous place, else
// its lowest-id live node.
std::optional<std::int64_t> node_before_move(const Truth& truth, const RunRecord& run,
                                             const Judge& judge, std::size_t e, int object) {
  const TruthEvent& event = truth.events[e];
  std::optional<std::int64_t> before_id;
  Box previous;
  for (std::size_t k = 0; k < e; ++k)
    if (truth.events[k].id == event.id) previous = truth.events[k].box;
  if (const SceneSnapshot* before = scene_before(run, event.seq)) {
    for (const NodeSnapshot* node : judge.nodes_of(*before, object))
      if ((node->box.center() - previous.center()).norm() <= kPositionTolerance) {
        before_id = node->id;
        break;
      }
    if (!before_id) {
      const auto all = judge.nodes_of(*before, object);
      if (!all.empty()) before_id = all.front()->id;
    }
  }
  return before_id;
}

// A deletion or update, judged just before the object's next event, counted into `report`.
EventOutcome judge_event(const Truth& truth, const RunRecord& run, const Judge& judge,
                         std::size_t e, Report& report) {
  const TruthEvent& event = truth.events[e];
  const int object = truth.find(event.id);
  std::optional<std::int64_t> next_seq;
  for (std::size_t k = e + 1; k < truth.events.size() && !next_seq; ++k)
    if (truth.events[k].id == event.id) next_seq = truth.events[k].seq;
  const std::int64_t horizon = next_seq.value_or(run.live.rbegin()->first + 1);

  EventOutcome outcome;
  outcome.event = e;
  if (event.in_view_seqs)
    for (std::int64_t seq : *event.in_view_seqs)
      if (seq >= event.seq && seq < horizon && run.live.count(seq)) outcome.evaluated = true;
  const SceneSnapshot* judged = scene_before(run, horizon);
  const std::vector<const NodeSnapshot*> nodes =
      judged ? judge.nodes_of(*judged, object) : std::vector<const NodeSnapshot*>{};
  outcome.live_nodes = static_cast<int>(nodes.size());

  if (event.kind == EventKind::kRemove) {
    outcome.hit = nodes.empty();
    if (outcome.evaluated) {
      ++report.deletions.total;
      report.deletions.hit += outcome.hit;
    }
    return outcome;
  }
  outcome.hit = nodes.size() == 1 &&
                (nodes[0]->box.center() - event.box.center()).norm() <= kPositionTolerance;
  const std::optional<std::int64_t> before_id = node_before_move(truth, run, judge, e, object);
  outcome.same_id = outcome.hit && before_id && nodes[0]->id == *before_id;
  if (outcome.evaluated) {
    ++report.updates.total;
    ++report.updates_same_id.total;
    report.updates.hit += outcome.hit;
    report.updates_same_id.hit += outcome.same_id;
  }
  return outcome;
}

// False deletions: an object present and unmoved from one frame to the next loses its nodes.
int count_false_deletions(const Truth& truth, const RunRecord& run, const Judge& judge) {
  int false_deletions = 0;
  std::set<int> noded_before;
  std::int64_t previous_seq = -1;
  for (const auto& [seq, scene] : run.live) {
    std::set<int> noded;
    for (const NodeSnapshot& node : scene.nodes)
      if (Judge::scored(node)) noded.insert(judge.truth_of(node));
    std::set<int> changed;  // objects with an event after the previous frame
    for (const TruthEvent& event : truth.events)
      if (event.seq > previous_seq && event.seq <= seq) changed.insert(truth.find(event.id));
    const std::map<int, Box> present = judge.present_at(seq);
    for (int object : noded_before)
      if (object >= 0 && present.count(object) && !changed.count(object) && !noded.count(object))
        ++false_deletions;
    noded_before = std::move(noded);
    previous_seq = seq;
  }
  return false_deletions;
}

// Identity purity over every node ever live, each with the provenance of its last export.
Purity measure_purity(const RunRecord& run, const Judge& judge) {
  std::map<std::int64_t, const NodeSnapshot*> last_seen;
  for (const auto& [seq, scene] : run.live)
    for (const NodeSnapshot& node : scene.nodes)
      if (Judge::scored(node)) last_seen[node.id] = &node;
  Purity purity;
  std::int64_t majority_total = 0, observation_total = 0;
  for (const auto& [id, node] : last_seen) {
    const int observations = static_cast<int>(node->provenance.size());
    const Judge::Majority majority = judge.majority_of(*node);
    if (majority.truth < 0 || observations < kPurityMinObservations) continue;
    const double share = static_cast<double>(majority.observations) / observations;
    ++purity.nodes;
    majority_total += majority.observations;
    observation_total += observations;
    if (share < kPurityTarget) ++purity.below_target;
    if (purity.worst < 0 || share < purity.min) {
      purity.min = share;
      purity.worst = id;
    }
  }
  if (observation_total > 0)
    purity.pooled = static_cast<double>(majority_total) / static_cast<double>(observation_total);
  return purity;
}

// Whether a live node of `object`'s truth is within kPositionTolerance of `place` in `scene`.
bool noded_at(const Judge& judge, const SceneSnapshot& scene, int object, const Box& place) {
  for (const NodeSnapshot* node : judge.nodes_of(scene, object))
    if ((node->box.center() - place.center()).norm() <= kPositionTolerance) return true;
  return false;
}

// Whether a live node of `object`'s truth is at its place right after frame `first` (its first
// detection's, or its first clear view's) or one of the next kFoundWithinFrames - 1 frames.
bool found_in_time(const RunRecord& run, const Judge& judge, int object, std::int64_t first) {
  int frames = 0;
  for (auto it = run.live.lower_bound(first); it != run.live.end() && frames < kFoundWithinFrames;
       ++it, ++frames) {
    const std::map<int, Box> present = judge.present_at(it->first);
    auto place = present.find(object);
    if (place == present.end()) return false;
    if (noded_at(judge, it->second, object, place->second)) return true;
  }
  return false;
}

Count count_kept_while_occluded(const Truth& truth, const RunRecord& run, const Judge& judge) {
  Count kept;
  for (const TruthEvent& event : truth.events) {
    if (!event.occluded_seqs) continue;
    const int object = truth.find(event.id);
    for (std::int64_t seq : *event.occluded_seqs) {
      auto after = run.live.find(seq);
      const SceneSnapshot* before = scene_before(run, seq);
      if (seq <= event.seq || after == run.live.end() || !before ||
          !noded_at(judge, *before, object, event.box))
        continue;
      ++kept.total;
      kept.hit += noded_at(judge, after->second, object, event.box);
    }
  }
  return kept;
}

Count count_found_in_time(const Truth& truth, const RunRecord& run, const Judge& judge) {
  Count found;
  for (std::size_t o = 0; o < truth.objects.size(); ++o) {
    const int object = static_cast<int>(o);
    const std::optional<std::int64_t> first = judge.first_detection(object);
    if (truth.objects[o].support || !first) continue;
    ++found.total;
    found.hit += found_in_time(run, judge, object, *first);
  }
  return found;
}

Count count_found_from_clear_view(const Truth& truth, const RunRecord& run, const Judge& judge) {
  Count found;
  for (const TruthEvent& event : truth.events) {
    if (!event.clear_seq) continue;
    const int object = truth.find(event.id);
    if (truth.objects[object].support) continue;
    ++found.total;
    found.hit += found_in_time(run, judge, object, *event.clear_seq);
  }
  return found;
}

}  // namespace

Report evaluate(const Truth& truth, const RunRecord& run) {
  if (run.live.empty()) throw std::invalid_argument("eval: no frame was applied");
  const Judge judge(truth, run);
  Report report;
  report.scenario = truth.scenario;
  const std::int64_t end_seq = run.live.rbegin()->first;
  const SceneSnapshot& end = run.live.rbegin()->second;

  count_detections(truth, run, judge, report);
  for (std::size_t e = 0; e < truth.events.size(); ++e) {
    if (truth.events[e].kind == EventKind::kPlace) continue;
    report.events.push_back(judge_event(truth, run, judge, e, report));
  }
  report.false_deletions += count_false_deletions(truth, run, judge);
  report.identity_purity = measure_purity(run, judge);
  report.found_within_3_frames = count_found_in_time(truth, run, judge);
  report.found_within_3_clear = count_found_from_clear_view(truth, run, judge);
  report.kept_while_occluded = count_kept_while_occluded(truth, run, judge);

  report.final = judge.score(end, end_seq, Judge::Layers::kAll);
  report.final_objects = judge.score(end, end_seq, Judge::Layers::kObjects);

  double sum = 0;
  for (const auto& [seq, scene] : run.history) {
    const Score s = judge.score(scene, seq, Judge::Layers::kAll);
    report.history.emplace_back(seq, s);
    sum += s.f1;
    auto live = run.live.find(seq);
    if (live != run.live.end() && live->second == scene) ++report.history_consistent;
  }
  report.history_f1 =
      report.history.empty() ? 1.0 : sum / static_cast<double>(report.history.size());
  return report;
}

json to_json(const Report& report, const Truth& truth) {
  json out = {{"scenario", report.scenario},
              {"detections", count_json(report.detections)},
              {"support_detections", count_json(report.support_detections)},
              {"deletions", count_json(report.deletions)},
              {"updates", count_json(report.updates)},
              {"updates_same_id", count_json(report.updates_same_id)},
              {"false_deletions", report.false_deletions},
              {"identity_purity", purity_json(report.identity_purity)},
              {"found_within_3_frames", count_json(report.found_within_3_frames)},
              {"found_within_3_clear", count_json(report.found_within_3_clear)},
              {"kept_while_occluded", count_json(report.kept_while_occluded)},
              {"final", score_json(report.final)},
              {"final_objects", score_json(report.final_objects)}};
  json history = json::array();
  for (const auto& [seq, s] : report.history) {
    json entry = score_json(s);
    entry["seq"] = seq;
    history.push_back(entry);
  }
  out["history"] = {{"f1", report.history_f1},
                    {"consistent", report.history_consistent},
                    {"sampled", report.history.size()},
                    {"seqs", history}};
  json events = json::array();
  for (const EventOutcome& o : report.events) {
    const TruthEvent& event = truth.events[o.event];
    json entry = {{"seq", event.seq}, {"kind", to_string(event.kind)},
                  {"id", event.id},   {"evaluated", o.evaluated},
                  {"hit", o.hit},     {"live_nodes", o.live_nodes}};
    if (event.kind == EventKind::kMove) entry["same_id"] = o.same_id;
    events.push_back(entry);
  }
  out["events"] = events;
  out["never_noded"] = report.never_noded;
  return out;
}

}  // namespace lost3dsg::sim
