#include "engine/tracking/tracker.h"

#include <algorithm>
#include <cctype>

#include "engine/store/scene_reader.h"
#include "engine/tracking/hierarchy.h"
#include "engine/tracking/reasons.h"

namespace lost3dsg {

namespace {

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// The label a detection votes for: none when it matched on the place alone (another object
// put there with a failed VLM call must not rename the node).
std::optional<std::string> voted_label(const Encoded& e, const Decision* decision) {
  if (decision && decision->place_only) return std::nullopt;
  return e.detection.label;
}

}  // namespace

Tracker::Tracker(Store& store, const UpdateConfig& config, const SimilarityModels& models)
    : store_(store),
      config_(config),
      options_(lsf_options(config.lsf)),
      encoder_(models.sentences() ? std::make_unique<CachedEncoder>(store, *models.sentences())
                                  : nullptr),
      attribute_memo_(models.lexicon()) {
  load();
}

void Tracker::reload() {
  nodes_.clear();
  parents_.clear();
  pending_.clear();
  for (NodeIndex& i : index_) i.clear();
  load();
}

// Everything a running updater holds is read back, so that a restarted one continues exactly as an
// uninterrupted one would: every node, removed ones included (a running updater keeps them all:
// they may be recovered or re-identified however long ago they went), and every pending detection.
void Tracker::load() {
  const SceneReader reader(store_);
  const std::vector<Node> all = reader.all_nodes();
  const std::vector<NodeEvidence> evidence = reader.node_evidence();
  for (std::size_t i = 0; i < all.size(); ++i) {
    const NodeEvidence& e = evidence[i];
    Tracked tracked;
    tracked.node = all[i];
    tracked.misses = e.misses;
    tracked.moved_to = e.moved_to;
    if (e.box_mean) {
      tracked.box_mean = *e.box_mean;
      tracked.box_samples = e.box_samples;
    }
    tracked.first_seen_rev = e.first_seen_rev.value_or(0);
    tracked.last_seen_rev = e.last_seen_rev.value_or(0);
    // Vectors of another model than the current one are never compared: the node starts over.
    if (encoder_ && !e.embedding.empty() && e.embedding_model == encoder_->model_id()) {
      tracked.description_count = e.embedding_count;
      tracked.description = e.embedding;
    }
    for (const NodeEvidence::Vote& vote : e.votes) {
      for (int a = 0; a < 3; ++a) {
        if (vote.attribute == kVotedAttributes[a]) {
          tracked.votes[a][vote.value] = {vote.votes, vote.last_rev};
        }
      }
    }
    append(std::move(tracked));
  }
  for (std::size_t n = 0; n < nodes_.size(); ++n) {
    nodes_[n].encode(attribute_memo_);
    file(n);
  }

  std::vector<StoredObservation> stored = reader.pending_observations();
  std::vector<Detection> detections;
  detections.reserve(stored.size());
  for (const StoredObservation& o : stored) detections.push_back(o.detection);
  std::vector<Encoded> encoded = encode(std::move(detections));
  for (std::size_t i = 0; i < stored.size(); ++i) {
    pending_.push_back({std::move(encoded[i]), stored[i].id, stored[i].rev, stored[i].seq});
    pending_.back().encoded.bind();
  }
}

Layer Tracker::layer_of(const Detection& detection) const {
  if (detection.layer) return *detection.layer;
  const auto& labels = config_.hierarchy.support_labels;
  return std::find(labels.begin(), labels.end(), lower(detection.label)) != labels.end()
             ? Layer::kSupport
             : Layer::kObject;
}

std::vector<Encoded> Tracker::encode(std::vector<Detection> detections) {
  std::vector<Encoded> encoded;
  std::vector<std::string> texts;
  for (Detection& d : detections) {
    if (d.description && encoder_) texts.push_back(*d.description);
    LsfAttributes attributes{attribute_memo_.term(d.label),
                             attribute_memo_.colour(d.color.value_or("")),
                             attribute_memo_.term(d.material.value_or("")),
                             {}};
    const Layer layer = layer_of(d);
    encoded.push_back({std::move(d), layer, {}, attributes});
  }
  if (!texts.empty()) {
    std::vector<std::vector<float>> vectors = encoder_->embed(texts);
    std::size_t next = 0;
    for (Encoded& e : encoded) {
      if (e.detection.description) e.description = std::move(vectors[next++]);
    }
  }
  for (Encoded& e : encoded) e.bind();
  return encoded;
}

std::vector<std::size_t> Tracker::near_candidates(const Encoded& e) const {
  const NodeIndex& same_layer = index_[static_cast<int>(e.layer)];
  const double reach = near_gate(same_layer.max_diagonal(), box_diagonal(e.detection.box));
  std::vector<std::size_t> pool = same_layer.near(e.detection.box.center(), reach);
  std::sort(pool.begin(), pool.end());
  return pool;
}

std::vector<std::size_t> Tracker::far_candidates(Layer layer, const LsfAttributes& attributes) {
  // A move, a link to one or a re-identification: when both sides have a description it must
  // agree (tau_move_description, reidentify.description), and the embedding index finds exactly
  // the nodes that pass the lower bar. Nodes without a description, or a detection without one,
  // fall back to the label.
  const NodeIndex& same_layer = index_[static_cast<int>(layer)];
  const bool by_description = !attributes.description.empty();
  std::vector<std::size_t> pool;
  if (by_description) {
    const double bar = std::min(config_.match.tau_move_description, config_.reidentify.description);
    pool = same_layer.described_like(attributes.description, static_cast<float>(bar));
  }
  auto label_alike = [&](const std::string& label) {
    const auto similarity =
        compare_terms(attributes.label, attribute_memo_.term(label), options_).similarity;
    return similarity && *similarity >= config_.match.move_min_label_similarity;
  };
  if (by_description) {
    for (std::size_t n : same_layer.undescribed()) {
      if (label_alike(lower(nodes_[n].node.label))) pool.push_back(n);
    }
  } else {
    for (const auto& [label, members] : same_layer.by_label()) {
      if (label_alike(label)) pool.insert(pool.end(), members.begin(), members.end());
    }
  }
  std::sort(pool.begin(), pool.end());
  return pool;
}

std::vector<std::size_t> Tracker::in_camera_range(const Camera& camera) const {
  const Eigen::Vector3d camera_at = camera.world_T_camera.translation();
  std::vector<std::size_t> in_range;
  for (Layer layer : {Layer::kSupport, Layer::kObject}) {
    const NodeIndex& by_place = index_[static_cast<int>(layer)];
    std::vector<std::size_t> found = by_place.near(camera_at, camera.far + by_place.max_diagonal());
    in_range.insert(in_range.end(), found.begin(), found.end());
  }
  std::sort(in_range.begin(), in_range.end());
  return in_range;
}

Visibility Tracker::visibility_in(const Box& box, const Frame& frame) const {
  const DepthGrid* depth = config_.view.occlusion && frame.depth ? &*frame.depth : nullptr;
  return visibility_of(box, *frame.camera, depth, visibility_rule(config_.view));
}

Box Tracker::resting_box(const Tracked& tracked) const {
  const Node& node = tracked.node;
  if (node.layer != Layer::kObject || !node.parent_id) return node.box;
  for (std::size_t p : parents_) {
    const Node& parent = nodes_[p].node;
    if (parent.id != *node.parent_id) continue;
    // A parent the object no longer rests on (its surface's box moved since) changes nothing.
    if (parent.layer != Layer::kSupport ||
        !at_resting_height(node.box, parent.box, config_.hierarchy))
      return node.box;
    const Eigen::Vector3d lift(0, 0, parent.box.max.z() - node.box.min.z());
    return Box{node.box.min + lift, node.box.max + lift};
  }
  return node.box;
}

bool Tracker::needs_confirmation(const Detection& detection) const {
  return detection.confidence && *detection.confidence < config_.confirmation.below_confidence;
}

// The pending detection that `e` confirms: same layer, at its place, LSF >= tau_near.
std::optional<Pending> Tracker::take_confirmed(const Encoded& e) {
  std::optional<std::size_t> best;
  double best_total = 0;
  for (std::size_t p = 0; p < pending_.size(); ++p) {
    Encoded& candidate = pending_[p].encoded;
    if (candidate.layer != e.layer) continue;
    const double distance = (candidate.detection.box.center() - e.detection.box.center()).norm();
    const double gate =
        near_gate(box_diagonal(candidate.detection.box), box_diagonal(e.detection.box));
    if (distance > gate) continue;
    LsfComponents c = lsf(e.attributes, candidate.bind(), options_);
    if (c.total && *c.total >= config_.match.tau_near && (!best || *c.total > best_total)) {
      best = p;
      best_total = *c.total;
    }
  }
  if (!best) return std::nullopt;
  std::optional<Pending> confirmed = std::move(pending_[*best]);
  pending_.erase(pending_.begin() + static_cast<std::ptrdiff_t>(*best));
  return confirmed;
}

void Tracker::wait_for_confirmation(Pending pending) {
  pending_.push_back(std::move(pending));
  pending_.back().encoded.bind();
}

// A pending detection lapses when its place is in view again without it (tracking or not: it is
// not a node yet), or after confirm_within revisions.
void Tracker::expire_pending(RevisionWriter& writer, const Frame& frame, std::int64_t rev) {
  std::erase_if(pending_, [&](const Pending& p) {
    if (p.rev == rev) return false;
    const bool lapsed = rev - p.rev > config_.confirmation.within ||
                        (frame.camera && in_view(visibility_in(p.encoded.detection.box, frame)));
    if (lapsed) writer.resolve_observation(p.observation, std::nullopt, "unconfirmed");
    return lapsed;
  });
}

void Tracker::file(std::size_t n) {
  const Node& node = nodes_[n].node;
  index_[static_cast<int>(node.layer)].place(n, node.box, lower(node.label), nodes_[n].description);
}

void Tracker::add(Tracked tracked) {
  append(std::move(tracked));
  file(nodes_.size() - 1);
}

void Tracker::append(Tracked tracked) {
  if (tracked.node.layer != Layer::kObject) parents_.push_back(nodes_.size());
  nodes_.push_back(std::move(tracked));
}

void Tracker::put_map_node(const Node& node, bool is_new) {
  if (is_new) {
    Tracked tracked;
    tracked.node = node;
    tracked.encode(attribute_memo_);
    add(std::move(tracked));
    return;
  }
  Tracked* existing = find_named(node.layer, *node.name);
  existing->node = node;
  existing->encode(attribute_memo_);
  file(static_cast<std::size_t>(existing - nodes_.data()));
}

Tracked* Tracker::find_named(Layer layer, const std::string& name) {
  for (Tracked& t : nodes_) {
    if (live(t) && t.node.layer == layer && t.node.name == name) return &t;
  }
  return nullptr;
}

void Tracker::follow_box(Tracked& tracked, const Box& seen, bool new_place) const {
  Box& mean = tracked.box_mean;
  // A box whose centre is beyond half a diagonal from the mean's is elsewhere (a nudge), not
  // jitter; a test of overlap instead would start over at every frame for a flat object.
  const double reach = 0.5 * std::max(mean.size().norm(), seen.size().norm());
  const bool start =
      new_place || tracked.box_samples == 0 || (seen.center() - mean.center()).norm() > reach;
  if (start) {
    mean = seen;
    tracked.box_samples = 1;
  } else {
    tracked.box_samples = std::min(tracked.box_samples + 1, config_.box.window);
    const double weight = 1.0 / tracked.box_samples;
    mean.min += weight * (seen.min - mean.min);
    mean.max += weight * (seen.max - mean.max);
  }
  Box& box = tracked.node.box;
  const double drift = std::max((mean.min - box.min).cwiseAbs().maxCoeff(),
                                (mean.max - box.max).cwiseAbs().maxCoeff());
  if (start || drift > config_.box.tolerance) box = mean;
}

void Tracker::observe(Tracked& tracked, const Encoded& e, std::int64_t seq, std::int64_t rev,
                      const Decision* decision) {
  const Detection& d = e.detection;
  Node& node = tracked.node;
  // A move, or a recovery far away, puts the node at a new place.
  const bool new_place =
      decision && (decision->kind == Decision::Kind::kMove ||
                   (decision->kind == Decision::Kind::kRecover && decision->far));
  if (!node.name) follow_box(tracked, d.box, new_place);  // the map's boxes are authoritative
  if (!node.first_seen_seq) node.first_seen_seq = seq;
  node.last_seen_seq = seq;
  if (!tracked.first_seen_rev) tracked.first_seen_rev = rev;
  tracked.last_seen_rev = rev;
  ++node.observations;
  const std::optional<std::string> observed[3] = {voted_label(e, decision), d.color, d.material};
  for (int a = 0; a < 3; ++a) {
    if (!observed[a]) continue;
    Vote& vote = tracked.votes[a][*observed[a]];
    ++vote.votes;
    vote.last_rev = rev;
    std::string value = *observed[a];
    if (config_.attributes.aggregate) {
      // The majority, ties to the most recent.
      auto best = std::max_element(tracked.votes[a].begin(), tracked.votes[a].end(),
                                   [](const auto& x, const auto& y) {
                                     return std::pair(x.second.votes, x.second.last_rev) <
                                            std::pair(y.second.votes, y.second.last_rev);
                                   });
      value = best->first;
    }
    if (a == 0) node.label = value;
    if (a == 1) node.color = value;
    if (a == 2) node.material = value;
  }
  if (!e.description.empty()) {
    if (config_.attributes.aggregate && tracked.description.size() == e.description.size()) {
      const double count = static_cast<double>(tracked.description_count);
      for (std::size_t i = 0; i < e.description.size(); ++i) {
        tracked.description[i] =
            static_cast<float>((tracked.description[i] * count + e.description[i]) / (count + 1));
      }
      l2_normalise(tracked.description);
      ++tracked.description_count;
    } else {
      tracked.description = e.description;
      tracked.description_count = 1;
    }
  }
  if (d.description && d.description != node.description) choose_description(tracked, e);
  tracked.encode(attribute_memo_);
}

void Tracker::choose_description(Tracked& tracked, const Encoded& e) {
  std::optional<std::string>& text = tracked.node.description;
  const std::vector<float>& mean = tracked.description;
  std::optional<std::vector<float>> current;
  if (config_.attributes.aggregate && text && encoder_ && !e.description.empty()) {
    current = encoder_->cached(*text);
  }
  if (current && current->size() == mean.size() && e.description.size() == mean.size()) {
    auto fit = [&](std::span<const float> v) {
      return compare_descriptions(v, mean, options_).similarity.value_or(-1);
    };
    if (fit(e.description) <= fit(*current)) return;
  }
  text = e.detection.description;
}

void Tracker::write_aggregates(RevisionWriter& writer, Tracked& tracked, const Encoded& e,
                               const Decision* decision) {
  const Detection& d = e.detection;
  writer.vote(tracked.node.id, voted_label(e, decision), d.color, d.material);
  writer.set_sightings(tracked.node.id, tracked.first_seen_rev, tracked.last_seen_rev,
                       tracked.box_mean, tracked.box_samples);
  if (!e.description.empty() && encoder_) {
    writer.set_embedding(tracked.node.id, encoder_->model_id(), tracked.description_count,
                         tracked.description);
  }
}

std::vector<Node> Tracker::live_parents() const {
  std::vector<Node> result;
  for (std::size_t n : parents_) {
    if (live(nodes_[n])) result.push_back(nodes_[n].node);
  }
  return result;
}

void Tracker::reparent(Tracked& tracked) {
  tracked.node.parent_id = parent_for(tracked.node, live_parents(), config_.hierarchy);
}

void Tracker::clear_misses(RevisionWriter& writer, Tracked& tracked) {
  if (tracked.misses == 0) return;
  tracked.misses = 0;
  writer.set_misses(tracked.node.id, 0);
}

void Tracker::link_move(RevisionWriter& writer, Tracked& tracked,
                        std::optional<std::int64_t> moved_to) {
  if (tracked.moved_to == moved_to) return;
  tracked.moved_to = moved_to;
  writer.set_moved_to(tracked.node.id, moved_to);
}

void Tracker::remove(RevisionWriter& writer, std::size_t index, const std::string& reason,
                     const nlohmann::json& details) {
  Tracked& tracked = nodes_[index];
  tracked.node.state = NodeState::kRemoved;
  clear_misses(writer, tracked);
  link_move(writer, tracked, std::nullopt);
  writer.remove(tracked.node.id, {EventKind::kRemove, reason, std::nullopt, details});
  // Whatever rested on it belongs elsewhere now.
  for (Tracked& child : nodes_) {
    if (!live(child) || child.node.parent_id != tracked.node.id) continue;
    reparent(child);
    writer.update(child.node, {EventKind::kReparent, reasons::surface_removed(tracked.node.id),
                               std::nullopt, nullptr});
  }
}

}  // namespace lost3dsg
