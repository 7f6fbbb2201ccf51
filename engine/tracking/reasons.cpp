#include "engine/tracking/reasons.h"

#include <cstdio>

namespace lost3dsg {

using nlohmann::json;

std::string fixed(double value, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

std::string describe(const LsfComponents& c) {
  std::string text = "LSF " + (c.total ? fixed(*c.total) : std::string("-")) + " (";
  for (std::size_t i = 0; i < c.parts.size(); ++i) {
    text += std::string(i ? ", " : "") + std::string(kLsfPartNames[i]) + " " +
            (c.parts[i].similarity ? fixed(*c.parts[i].similarity) : std::string("-"));
  }
  return text + ")";
}

json box_json(const Box& box) {
  return {{"min", {box.min.x(), box.min.y(), box.min.z()}},
          {"max", {box.max.x(), box.max.y(), box.max.z()}}};
}

json components_json(const LsfComponents& c) {
  json j = {{"lsf", c.total ? json(*c.total) : json()}};
  for (std::size_t i = 0; i < c.parts.size(); ++i) {
    j[std::string(kLsfPartNames[i])] =
        c.parts[i].similarity ? json(*c.parts[i].similarity) : json();
  }
  return j;
}

MatchScore match_score(const LsfComponents& c) {
  auto part = [&](LsfPart p) { return c[p].similarity; };
  return {c.total, part(LsfPart::label), part(LsfPart::colour), part(LsfPart::material),
          part(LsfPart::description)};
}

json decision_figures(const Decision& decision, const Box& detection) {
  json figures = components_json(decision.components);
  figures["distance"] = decision.distance;
  figures["detection"] = box_json(detection);
  return figures;
}

namespace reasons {

namespace {
std::string id(std::int64_t node_id) { return "#" + std::to_string(node_id); }
}  // namespace

std::string paper_moved(const LsfComponents& c, double iou, double tracking_iou, double distance) {
  return "paper: matched by " + describe(c) + " but the boxes overlap by IoU " + fixed(iou) +
         " < " + fixed(tracking_iou) + ", " + fixed(distance) + " m away";
}

std::string replaced_by_new_node(const std::string& why) {
  return why + "; replaced by a new node";
}

std::string paper_replaces(std::int64_t old_id) { return "paper: replaces " + id(old_id); }

std::string look_alike_spawn(std::int64_t matched_id, double distance, const LsfComponents& c,
                             std::int64_t other_id) {
  return "like " + id(matched_id) + " " + fixed(distance) + " m away (" + describe(c) +
         "), but so is " + id(other_id) + ": a new node, not a move";
}

std::string look_alike_seen(double distance, std::int64_t seq) {
  return "a look-alike was seen " + fixed(distance) + " m away at seq " + std::to_string(seq) +
         "; its place is doubtful";
}

std::string best_unmatched(std::int64_t best_id, double distance, const LsfComponents& c) {
  return "no node matched; the best, " + id(best_id) + " " + fixed(distance) + " m away, has " +
         describe(c);
}

std::string nothing_alike(Layer layer) {
  return "no node of layer " + std::string(to_string(layer)) + " at its place or like it";
}

std::string confirms(std::int64_t seq, std::optional<double> confidence,
                     const std::string& reason) {
  return "confirms the detection of seq " + std::to_string(seq) +
         (confidence ? " (confidence " + fixed(*confidence) + ")" : "") + "; " + reason;
}

std::string may_be_it_moved(std::int64_t far_id) {
  return "; " + id(far_id) + " may be it, moved: its place will tell";
}

std::string seen_at_its_place(double distance, const LsfComponents& c) {
  return "seen at its place, " + fixed(distance) + " m from its box: " + describe(c);
}

std::string moved(double distance, const LsfComponents& c) {
  return "moved " + fixed(distance) + " m: " + describe(c) + ", no other candidate as close";
}

std::string seen_again(NodeState before, double distance, bool far, const LsfComponents& c) {
  return std::string("seen again (it was ") + to_string(before) + "), " + fixed(distance) +
         " m from its box" + (far ? ", moved while unobserved: " : ": ") + describe(c);
}

std::string not_detected(int misses, std::int64_t seq, bool uncertain) {
  return "in view and not detected in " + std::to_string(misses) +
         " consecutive frames, the last at seq " + std::to_string(seq) +
         (uncertain ? " (it was uncertain)" : "");
}

std::string like_first_seen_since(const LsfComponents& c) {
  return "; a node first seen since is like it: " + describe(c);
}

std::string paper_volume(bool uncertain) {
  return uncertain ? "paper: uncertain and its centre is inside the visible volume"
                   : "paper: its centre is inside the visible volume and it was not seen";
}

std::string surface_removed(std::int64_t surface_id) {
  return "its surface " + id(surface_id) + " was removed";
}

std::string removed_then_seen(std::int64_t seen_id, bool first_description,
                              std::int64_t revisions_after, const LsfComponents& c) {
  const std::string how =
      first_description ? "described for the first time"
                        : "first seen " + std::to_string(revisions_after) + " frames after it";
  return "removed when its place was seen empty; " + id(seen_id) + ", " + how +
         ", is like it: " + describe(c);
}

std::string same_object_moved(const std::string& why, std::int64_t twin_id, double distance) {
  return why + ", and " + id(twin_id) + ", seen " + fixed(distance) +
         " m away, may be it: the same object, moved";
}

std::string merged_into(std::int64_t into_id) {
  return "the same object as " + id(into_id) + ", which moved here";
}

std::string map_node(const Node& node, bool is_new) {
  const std::string what =
      std::string(node.layer == Layer::kRoom ? "room" : "surface") + " \"" + *node.name + "\"";
  return what + (is_new ? " added by the map" : " replaced by the map");
}

std::string map_reparent() { return "the map changed where it belongs"; }

}  // namespace reasons

}  // namespace lost3dsg
