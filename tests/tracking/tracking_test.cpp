// The Scene Update Module against the paper's known weaknesses (docs/similarity.md): each
// scenario runs with both profiles; ours must keep the scene right, and the paper profile must
// show the weakness it is known for (so the test can tell the two apart).
#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/embedding/minilm.h"
#include "engine/export/scene_export.h"
#include "engine/similarity/word_vectors.h"
#include "engine/similarity/wordnet.h"
#include "engine/store/scene_graph.h"
#include "engine/store/scene_reader.h"
#include "engine/tracking/scene_update.h"
#include "engine/tracking/visibility.h"
#include "tests/support/test_support.h"

namespace lost3dsg {
namespace {

// The real offline models (setup.sh makes them); the tests skip without them.
struct Models {
  std::unique_ptr<MiniLm> minilm;
  const WordVectors* word_vectors = nullptr;
  std::string missing;

  static Models& get() {
    static Models models = [] {
      Models m;
      try {
        m.minilm = MiniLm::load();
        m.word_vectors = &WordVectors::shared_default();
      } catch (const std::exception& error) {
        m.missing = error.what();
      }
      return m;
    }();
    return models;
  }
  SimilarityModels similarity() const {
    return SimilarityModels({word_vectors, WordNet::shared_default()}, minilm.get());
  }
};

// A camera at the origin of the optical frame looking along +x (world z up) or -x.
Camera camera_looking(double direction_x) {
  Camera camera;
  Eigen::Matrix3d world_R_camera;
  if (direction_x > 0) {
    world_R_camera << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  } else {
    world_R_camera << 0, 0, -1, 1, 0, 0, 0, -1, 0;
  }
  camera.world_T_camera = Eigen::Translation3d(0, 0, 0.5) * Eigen::Quaterniond(world_R_camera);
  return camera;
}

Detection object(const std::string& label, const std::string& colour, const std::string& material,
                 const std::string& description, Eigen::Vector3d center) {
  Detection d;
  d.label = label;
  if (colour != "unknown") d.color = colour;
  if (material != "unknown") d.material = material;
  if (description != "unknown") d.description = description;
  d.box = {center - Eigen::Vector3d(0.05, 0.05, 0.05), center + Eigen::Vector3d(0.05, 0.05, 0.05)};
  d.layer = Layer::kObject;
  return d;
}

class Scenario {
 public:
  //! `overrides`: config keys changed from the profile's values.
  explicit Scenario(const std::string& profile, nlohmann::json overrides = nlohmann::json::object())
      : profile_(profile),
        overrides_(std::move(overrides)),
        store_(Store::open(dir_ / "scene.db", OpenMode::kCreate)) {
    restart();
  }

  //! A new updater on the same database, as after a restart of the process.
  void restart() {
    updater_.reset();
    updater_ = std::make_unique<SceneUpdater>(
        store_, UpdateConfig::with_overrides(UpdateConfig::builtin(profile_), overrides_),
        Models::get().similarity());
  }

  void frame(Mode mode, std::optional<Camera> camera, std::vector<Detection> detections,
             std::optional<DepthGrid> depth = std::nullopt) {
    frame_of("default", mode, std::move(camera), std::move(detections), std::move(depth));
  }
  //! A frame of `source`, numbered by that source's own seqs.
  void frame_of(const std::string& source, Mode mode, std::optional<Camera> camera,
                std::vector<Detection> detections, std::optional<DepthGrid> depth = std::nullopt) {
    Frame f;
    f.source = source;
    f.seq = ++seqs_[source];
    f.stamp = static_cast<double>(++frames_);
    f.mode = mode;
    f.camera = camera;
    f.depth = depth;
    f.detections = std::move(detections);
    updater_->apply(f);
  }

  //! Live node ids labelled `label` (persistent or uncertain).
  std::vector<std::int64_t> live(const std::string& label) {
    std::vector<std::int64_t> ids;
    for (const Node& node : SceneReader(store_).live_nodes()) {
      if (node.label == label) ids.push_back(node.id);
    }
    return ids;
  }
  //! The live node labelled `label` whose box centre is within 0.1 m of `at`; -1 if none.
  std::int64_t node_at(const std::string& label, const Eigen::Vector3d& at) {
    for (const Node& node : SceneReader(store_).live_nodes()) {
      if (node.label == label && (node.box.center() - at).norm() < 0.1) return node.id;
    }
    return -1;
  }
  Store& store() { return store_; }

 private:
  std::string profile_;
  nlohmann::json overrides_;
  testing::TempDir dir_;
  Store store_;
  std::unique_ptr<SceneUpdater> updater_;
  std::map<std::string, std::int64_t> seqs_;
  std::int64_t frames_ = 0;
};

class TrackingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!Models::get().missing.empty()) GTEST_SKIP() << Models::get().missing;
  }
};

const Eigen::Vector3d kHere(1.5, 0, 0.5);
const Eigen::Vector3d kThere(-2.0, 0.5, 0.5);  // behind the camera looking +x

Detection mug(Eigen::Vector3d center,
              const std::string& description = "white mug with a blue logo") {
  return object("mug", "white", "ceramic", description, center);
}

// A VLM words its description anew on every frame: ours keeps the text nearest the node's mean
// embedding, so paraphrases are neither versions nor events; the paper takes the latest text.
// A failed VLM call leaves the detector's label alone, and a detector names one object in
// several ways that word vectors do not rank as alike ("tea cup" for a mug): on the node's box,
// the place decides, and the mug is not doubled.
TEST_F(TrackingTest, ADetectionWithOnlyALabelOnANodesBoxIsThatNode) {
  auto run = [](nlohmann::json overrides) {
    Scenario s("default", std::move(overrides));
    s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
    const Eigen::Vector3d nudged = kHere + Eigen::Vector3d(0.02, 0, 0);
    for (int i = 0; i < 2; ++i) {
      s.frame(Mode::kTracking, camera_looking(1),
              {object("tea cup", "unknown", "unknown", "unknown", nudged)});
    }
    return SceneReader(s.store()).live_nodes().size();
  };
  EXPECT_EQ(run(nlohmann::json::object()), 1u);
  EXPECT_EQ(run({{"label_only_place_iou", 0}}), 2u) << "premise: the labels alone do not match";
}

// ... but the place alone never renames the node, nor stands in for the LSF that brings a node
// back: a banana on the mug's box with a failed VLM call leaves the mug a mug, and a removed mug
// seen again by a label-only detection at its place is recovered, not doubled.
TEST_F(TrackingTest, APlaceOnlyMatchNeitherRenamesNorBlocksARecovery) {
  Scenario s("default");
  s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
  const std::vector<std::int64_t> mug_id = s.live("mug");
  ASSERT_EQ(mug_id.size(), 1u);
  for (int i = 0; i < 2; ++i) {
    s.frame(Mode::kTracking, camera_looking(1),
            {object("banana", "unknown", "unknown", "unknown", kHere)});
  }
  EXPECT_EQ(s.live("mug"), mug_id);
  EXPECT_TRUE(s.live("banana").empty());
  for (int i = 0; i < 3; ++i) s.frame(Mode::kTracking, camera_looking(1), {});
  ASSERT_TRUE(s.live("mug").empty()) << "premise: removed after three misses";
  s.frame(Mode::kTracking, camera_looking(1),
          {object("mug", "unknown", "unknown", "unknown", kHere)});
  EXPECT_EQ(s.live("mug"), mug_id);
}

TEST_F(TrackingTest, AParaphrasedDescriptionIsNotAChange) {
  const std::string texts[] = {"white ceramic mug with a blue logo",
                               "a white mug of ceramic with a blue logo on it",
                               "white ceramic mug, a blue logo on its side"};
  auto run = [&](const std::string& profile) {
    Scenario s(profile);
    for (int i = 0; i < 6; ++i)
      s.frame(Mode::kExploration, camera_looking(1), {mug(kHere, texts[i % 3])});
    const std::vector<Node> live = SceneReader(s.store()).live_nodes();
    EXPECT_EQ(live.size(), 1u) << profile;
    auto versions = s.store().db().prepare("SELECT count(*) FROM node_versions");
    versions.step();
    return std::pair(live.empty() ? "" : live[0].description.value_or(""), versions.column_int(0));
  };
  const auto [ours_text, ours_versions] = run("default");
  EXPECT_THAT(ours_text, ::testing::AnyOf(texts[0], texts[1], texts[2]));
  EXPECT_LE(ours_versions, 3) << "the spawn and at most two texts nearer the mean";
  const auto [paper_text, paper_versions] = run("paper");
  EXPECT_EQ(paper_text, texts[2]) << "the latest";
  EXPECT_EQ(paper_versions, 6);
}

TEST_F(TrackingTest, TwoLookAlikeMugsStayTwoNodes) {
  auto run = [](const std::string& profile) {
    Scenario s(profile);
    const Eigen::Vector3d left = kHere + Eigen::Vector3d(0, 0.15, 0);
    const Eigen::Vector3d right = kHere - Eigen::Vector3d(0, 0.15, 0);
    s.frame(Mode::kExploration, camera_looking(1),
            {mug(left, "white mug with a blue logo"), mug(right, "white mug with a red stripe")});
    const std::vector<std::int64_t> first = s.live("mug");
    // Tracking: the VLM no longer tells them apart (no description).
    for (int i = 0; i < 3; ++i) {
      s.frame(Mode::kTracking, camera_looking(1), {mug(left, "unknown"), mug(right, "unknown")});
    }
    return std::pair(first, s.live("mug"));
  };
  auto [ours_before, ours_after] = run("default");
  ASSERT_EQ(ours_before.size(), 2u);
  EXPECT_EQ(ours_after, ours_before) << "the same two nodes, ids kept";
  auto [paper_before, paper_after] = run("paper");
  ASSERT_EQ(paper_before.size(), 2u);
  EXPECT_NE(paper_after, paper_before) << "the paper's many-to-one association churns them";
}

TEST_F(TrackingTest, AnObjectOccludedBehindABoxIsNotDeleted) {
  // The depth grid sees the background at 1.7 m except a nearer box (1.0 m) in the middle
  // columns, right in front of the mug at 1.5 m.
  DepthGrid depth{4, 4, std::vector<float>(16, 1.7f)};
  for (int r = 0; r < 4; ++r) depth.data[r * 4 + 1] = depth.data[r * 4 + 2] = 1.0f;
  auto run = [&](const std::string& profile) {
    Scenario s(profile);
    s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
    for (int i = 0; i < 5; ++i) s.frame(Mode::kTracking, camera_looking(1), {}, depth);
    return s.live("mug").size();
  };
  EXPECT_EQ(run("default"), 1u);
  EXPECT_EQ(run("paper"), 0u) << "the paper's visible volume ignores occlusion";
}

TEST_F(TrackingTest, AnObjectMovedWhileUnobservedKeepsItsId) {
  auto run = [](const std::string& profile) {
    Scenario s(profile);
    s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
    const std::int64_t id = s.live("mug").at(0);
    // Moved while the robot looked away; then seen at its new place.
    s.frame(Mode::kTracking, camera_looking(-1),
            {mug(kThere, "white coffee mug with a blue logo")});
    return std::pair(id, s.live("mug"));
  };
  auto [ours_id, ours_live] = run("default");
  EXPECT_EQ(ours_live, std::vector<std::int64_t>{ours_id});
  auto [paper_id, paper_live] = run("paper");
  EXPECT_THAT(paper_live, ::testing::Contains(::testing::Ne(paper_id)))
      << "the paper deletes the node and spawns a new one";
}

//! A mug mapped at kHere whose place is then seen empty three times; returns its id.
std::int64_t mug_whose_place_is_seen_empty(Scenario& s) {
  s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
  const std::int64_t id = s.live("mug").at(0);
  for (int i = 0; i < 3; ++i) s.frame(Mode::kTracking, camera_looking(1), {});
  return id;
}

TEST_F(TrackingTest, AnObjectMovedAfterItsPlaceWasSeenEmptyKeepsItsId) {
  auto run = [](const std::string& profile) {
    Scenario s(profile);
    const std::int64_t id = mug_whose_place_is_seen_empty(s);
    const std::size_t while_away = s.live("mug").size();
    s.frame(Mode::kTracking, camera_looking(-1), {mug(kThere)});
    return std::tuple(id, while_away, s.live("mug"));
  };
  auto [ours_id, ours_away, ours_found] = run("default");
  EXPECT_EQ(ours_away, 0u) << "its place seen empty: removed";
  EXPECT_EQ(ours_found, std::vector<std::int64_t>{ours_id}) << "found elsewhere: the same node";
  auto [paper_id, paper_away, paper_found] = run("paper");
  ASSERT_EQ(paper_found.size(), 1u);
  EXPECT_NE(paper_found[0], paper_id) << "the paper never recovers a node";
}

TEST_F(TrackingTest, AnObjectSeenGoneExplainsAFarSightingBeforeALookAlikeThatNeverLeft) {
  auto run = [](const std::string& profile) {
    Scenario s(profile);
    const Eigen::Vector3d aside(0, 3, 0.5);  // out of both cameras' view
    s.frame(Mode::kExploration, camera_looking(1), {mug(kHere), mug(aside)});
    const std::vector<std::int64_t> both = s.live("mug");
    const std::int64_t moved = s.node_at("mug", kHere);
    for (int i = 0; i < 3; ++i) s.frame(Mode::kTracking, camera_looking(1), {});
    // The same look far away: the mug whose place was seen empty, not its twin that never left.
    s.frame(Mode::kTracking, camera_looking(-1), {mug(kThere)});
    return std::tuple(both, moved, s.live("mug"), s.node_at("mug", kThere));
  };
  auto [both, moved, after, at_there] = run("default");
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(after, both) << "no new node";
  EXPECT_EQ(at_there, moved) << "the removed mug is back, with its id";
  auto [paper_both, paper_moved, paper_after, paper_there] = run("paper");
  EXPECT_NE(paper_there, paper_moved) << "the paper never recovers a node";
}

TEST_F(TrackingTest, AMovedObjectFirstSeenByAFailedVlmCallGetsItsIdBackWhenDescribed) {
  auto run = [](const std::string& profile) {
    Scenario s(profile);
    const std::int64_t id = mug_whose_place_is_seen_empty(s);
    // Found elsewhere, first with only a label (which cannot claim a move), then described.
    s.frame(Mode::kTracking, camera_looking(-1),
            {object("mug", "unknown", "unknown", "unknown", kThere)});
    const std::vector<std::int64_t> label_only = s.live("mug");
    s.frame(Mode::kTracking, camera_looking(-1), {mug(kThere)});
    return std::tuple(id, label_only, s.live("mug"));
  };
  auto [ours_id, ours_label_only, ours_described] = run("default");
  ASSERT_EQ(ours_label_only.size(), 1u);
  EXPECT_NE(ours_label_only[0], ours_id) << "a label alone is a new node";
  EXPECT_EQ(ours_described, std::vector<std::int64_t>{ours_id}) << "described: the old id again";
  auto [paper_id, paper_label_only, paper_described] = run("paper");
  EXPECT_THAT(paper_described, ::testing::Not(::testing::Contains(paper_id)))
      << "the paper never gives an id back";
}

TEST_F(TrackingTest, ADoubtfulMoveIsResolvedWhenTheOldPlaceIsSeenEmpty) {
  Scenario s("default");
  s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
  const std::int64_t id = s.live("mug").at(0);
  // Seen far away with a failed attribute call: the label alone cannot claim a move.
  s.frame(Mode::kTracking, camera_looking(-1),
          {object("mug", "unknown", "unknown", "unknown", kThere)});
  EXPECT_EQ(s.live("mug").size(), 2u) << "until the old place is seen, two candidates";
  for (int i = 0; i < 3; ++i) s.frame(Mode::kTracking, camera_looking(1), {});
  ASSERT_EQ(s.live("mug"), std::vector<std::int64_t>{id}) << "one object that moved: its id";
  EXPECT_LT((SceneReader(s.store()).find_node(id)->box.center() - kThere).norm(), 1e-6);
  auto last = s.store().db().prepare(
      "SELECT kind, reason FROM events WHERE node_id = ?1 ORDER BY id DESC LIMIT 1");
  last.bind(1, id);
  ASSERT_TRUE(last.step());
  EXPECT_EQ(last.column_text(0), "move");
  EXPECT_THAT(last.column_text(1), ::testing::HasSubstr("the same object, moved"));
}

TEST_F(TrackingTest, AMovedObjectSeenWithAWrongColourKeepsItsIdWhenItsOldPlaceIsSeenEmpty) {
  struct Outcome {
    std::int64_t id;
    std::vector<std::int64_t> while_doubtful, found;
    std::string last_reason;
  };
  auto run = [](const std::string& profile) {
    Scenario s(profile);
    s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
    Outcome o{s.live("mug").at(0), {}, {}, {}};
    // Found elsewhere by a detection whose colour is wrong: too unlike the mug to claim a move.
    Detection seen_there = mug(kThere);
    seen_there.color = "green";
    s.frame(Mode::kTracking, camera_looking(-1), {seen_there});
    o.while_doubtful = s.live("mug");
    for (int i = 0; i < 3; ++i) s.frame(Mode::kTracking, camera_looking(1), {});
    o.found = s.live("mug");
    if (o.found == std::vector<std::int64_t>{o.id}) {
      EXPECT_LT((SceneReader(s.store()).find_node(o.id)->box.center() - kThere).norm(), 1e-6);
    }
    auto last = s.store().db().prepare(
        "SELECT reason FROM events WHERE node_id = ?1 ORDER BY id DESC LIMIT 1");
    last.bind(1, o.id);
    if (last.step()) o.last_reason = last.column_text(0);
    return o;
  };
  const Outcome ours = run("default");
  EXPECT_EQ(ours.while_doubtful.size(), 2u) << "a wrong colour far away is a new node at first";
  EXPECT_EQ(ours.found, std::vector<std::int64_t>{ours.id})
      << "its old place empty: one object, moved";
  EXPECT_THAT(ours.last_reason, ::testing::HasSubstr("a node first seen since is like it"));
  const Outcome paper = run("paper");
  EXPECT_THAT(paper.found, ::testing::Not(::testing::Contains(paper.id)))
      << "the paper deletes the old node and keeps the new one";
}

TEST_F(TrackingTest, AnotherObjectPutAtAnObjectsPlaceDoesNotTakeItsNode) {
  Scenario s("default");
  s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
  const std::int64_t mug_id = s.live("mug").at(0);
  // The mug is gone; a vase of the same colour and material stands where it was. Colour and
  // material alone would carry the LSF over tau_near.
  const Detection vase = object("vase", "white", "ceramic", "tall vase with dried flowers", kHere);
  for (int i = 0; i < 3; ++i) s.frame(Mode::kTracking, camera_looking(1), {vase});
  EXPECT_TRUE(s.live("mug").empty()) << "the mug's place was seen without it three times";
  const std::vector<std::int64_t> vases = s.live("vase");
  ASSERT_EQ(vases.size(), 1u);
  EXPECT_NE(vases[0], mug_id) << "the vase is a node of its own";
  auto first = s.store().db().prepare(
      "SELECT s_label, s_description, score FROM observations WHERE label = 'vase' ORDER BY id "
      "LIMIT 1");
  ASSERT_TRUE(first.step());
  EXPECT_LT(first.column_double(0), 0.5) << "the premise: the labels disagree";
  EXPECT_LT(first.column_double(1), 0.5) << "the premise: the descriptions disagree";
  EXPECT_GE(first.column_double(2), UpdateConfig{}.match.tau_near)
      << "the premise: LSF alone would match";
}

// A lunch box was moved, unobserved, to where a glass of its colour stood, and the glass was
// taken away. There, the detection is like the glass just enough to match at its place, and far
// more like the lunch box: the lunch box moved, the glass is not renamed.
TEST_F(TrackingTest, AnObjectPutWhereAnotherWasIsTheObjectMovedNotTheOther) {
  struct Outcome {
    bool to_lunch_box = false, to_glass = false, glass_kept = false;
    double s_label = 0, score = 0;  // of the detection against the node that took it
  };
  auto run = [](const nlohmann::json& overrides) {
    Scenario s("default", overrides);
    s.frame(Mode::kExploration, camera_looking(1),
            {object("glass", "blue", "glass",
                    "blue glass with water left inside and a small brand logo", kHere)});
    s.frame(
        Mode::kExploration, camera_looking(-1),
        {object("lunch box", "blue", "plastic",
                "blue plastic lunch box with a superhero print and a dent near the top", kThere)});
    const std::int64_t glass_id = s.live("glass").at(0), lunch_box_id = s.live("lunch box").at(0);
    s.frame(
        Mode::kTracking, camera_looking(1),
        {object("lunch box", "blue", "plastic",
                "a plastic lunch box, blue, with a superhero on the lid and a dent near the top",
                kHere + Eigen::Vector3d(0, 0.1, 0))});
    auto last = s.store().db().prepare(
        "SELECT node_id, s_label, score FROM observations ORDER BY id DESC LIMIT 1");
    EXPECT_TRUE(last.step());
    return Outcome{last.column_int(0) == lunch_box_id, last.column_int(0) == glass_id,
                   s.live("glass") == std::vector<std::int64_t>{glass_id}, last.column_double(1),
                   last.column_double(2)};
  };
  const Outcome ours = run(nlohmann::json::object());
  EXPECT_TRUE(ours.to_lunch_box) << "the lunch box moved where the glass was";
  EXPECT_TRUE(ours.glass_kept) << "the glass is not seen gone yet, nor renamed";
  const Outcome without = run({{"weak_near_yields", false}});
  ASSERT_TRUE(without.to_glass) << "the premise: at the glass's place, it matches the glass";
  EXPECT_FALSE(without.glass_kept) << "the glass node is renamed a lunch box";
  EXPECT_LT(without.s_label, OursAssociation{}.near_min_agreement)
      << "the premise: labels disagree";
  EXPECT_LT(without.score, OursAssociation{}.tau_move) << "the premise: a weak match";
}

TEST_F(TrackingTest, ALookAlikeFarAwayDuringExplorationIsANewNode) {
  Scenario s("default");
  s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
  s.frame(Mode::kExploration, camera_looking(-1), {mug(kThere)});
  EXPECT_EQ(s.live("mug").size(), 2u) << "exploration maps a static world: nothing moves";
}

Detection with_confidence(Detection detection, double confidence) {
  detection.confidence = confidence;
  return detection;
}

TEST_F(TrackingTest, ADoubtfulDetectionSeenOnceNeverBecomesANode) {
  auto run = [](const std::string& profile) {
    Scenario s(profile);
    s.frame(Mode::kTracking, camera_looking(1), {with_confidence(mug(kHere), 0.5)});
    const std::size_t after_one = s.live("mug").size();
    s.frame(Mode::kTracking, camera_looking(1), {});
    s.frame(Mode::kTracking, camera_looking(1), {with_confidence(mug(kHere), 0.5)});
    return std::pair(after_one, s.live("mug").size());
  };
  auto [ours_once, ours_later] = run("default");
  EXPECT_EQ(ours_once, 0u) << "a confidence of 0.5 waits for a second sighting";
  EXPECT_EQ(ours_later, 0u) << "its place was seen empty in between: that first one lapsed";
  auto [paper_once, paper_later] = run("paper");
  EXPECT_EQ(paper_once, 1u) << "the paper spawns every detection";
}

TEST_F(TrackingTest, ASecondSightingConfirmsADoubtfulDetectionEvenAfterARestart) {
  Scenario s("default");
  s.frame(Mode::kTracking, camera_looking(1), {with_confidence(mug(kHere), 0.5)});
  s.frame(Mode::kTracking, camera_looking(-1), {});  // looking away: no evidence either way
  s.restart();
  s.frame(Mode::kTracking, camera_looking(1), {with_confidence(mug(kHere), 0.6)});
  const std::vector<std::int64_t> ids = s.live("mug");
  ASSERT_EQ(ids.size(), 1u);
  EXPECT_EQ(SceneReader(s.store()).find_node(ids[0])->observations, 2)
      << "both sightings make the node";
  EXPECT_EQ(SceneReader(s.store()).find_node(ids[0])->first_seen_seq, 1);
  auto decisions = s.store().db().prepare("SELECT decision FROM observations ORDER BY id");
  std::vector<std::string> seen;
  while (decisions.step()) seen.push_back(decisions.column_text(0));
  EXPECT_EQ(seen, (std::vector<std::string>{"spawn", "spawn"}));
}

// A restarted updater remembers what a running one does: an object removed long ago (here 1,001
// revisions, beyond the window a restart once read back) and put back is recovered with its id
// whether or not the process restarted in between.
TEST_F(TrackingTest, AnObjectRemovedLongAgoIsRecoveredAfterARestartAsWithoutOne) {
  auto run = [](bool restart) {
    Scenario s("default");
    s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
    const std::int64_t id = s.live("mug").at(0);
    for (int i = 0; i < 4; ++i) s.frame(Mode::kTracking, camera_looking(1), {});
    EXPECT_TRUE(s.live("mug").empty()) << "premise: seen empty for 4 frames, removed";
    for (int i = 0; i < 1001; ++i) s.frame(Mode::kTracking, camera_looking(-1), {});
    if (restart) s.restart();
    s.frame(Mode::kTracking, camera_looking(1), {mug(kHere)});
    return std::pair(id, s.live("mug"));
  };
  const auto [id, back] = run(false);
  EXPECT_EQ(back, std::vector<std::int64_t>{id}) << "premise: a running updater recovers it";
  const auto [restarted_id, restarted_back] = run(true);
  EXPECT_EQ(restarted_back, std::vector<std::int64_t>{restarted_id});
}

TEST_F(TrackingTest, AnObjectRemovedAndPutBackIsRecovered) {
  auto run = [](const std::string& profile) {
    Scenario s(profile);
    s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
    const std::int64_t id = s.live("mug").at(0);
    for (int i = 0; i < 4; ++i) s.frame(Mode::kTracking, camera_looking(1), {});
    const std::size_t while_away = s.live("mug").size();
    s.frame(Mode::kTracking, camera_looking(1), {mug(kHere)});
    return std::tuple(id, while_away, s.live("mug"));
  };
  auto [ours_id, ours_away, ours_back] = run("default");
  EXPECT_EQ(ours_away, 0u) << "seen empty for 4 frames: removed";
  EXPECT_EQ(ours_back, std::vector<std::int64_t>{ours_id}) << "put back: the same node again";
  auto [paper_id, paper_away, paper_back] = run("paper");
  EXPECT_EQ(paper_away, 0u);
  ASSERT_EQ(paper_back.size(), 1u);
  EXPECT_NE(paper_back[0], paper_id) << "the paper never recovers a node";
}

TEST_F(TrackingTest, AFailedVlmCallDoesNotMergeTwoObjects) {
  auto run = [](const std::string& profile) {
    Scenario s(profile);
    const Eigen::Vector3d a = kHere + Eigen::Vector3d(0, 0.4, 0);
    const Eigen::Vector3d b = kHere - Eigen::Vector3d(0, 0.4, 0);
    auto failed = [](Eigen::Vector3d at) {
      return object("unknown", "unknown", "unknown", "unknown", at);
    };
    s.frame(Mode::kExploration, camera_looking(1), {failed(a), failed(b)});
    const std::vector<std::int64_t> first = s.live("unknown");
    s.frame(Mode::kTracking, camera_looking(1), {failed(a), failed(b)});
    s.frame(Mode::kTracking, camera_looking(1), {failed(a), failed(b)});
    return std::pair(first, s.live("unknown"));
  };
  auto [ours_before, ours_after] = run("default");
  ASSERT_EQ(ours_before.size(), 2u);
  EXPECT_EQ(ours_after, ours_before);
  auto [paper_before, paper_after] = run("paper");
  EXPECT_NE(paper_after, paper_before) << "in the paper \"unknown\" meets \"unknown\" as equal";
}

TEST_F(TrackingTest, ASingleMissedDetectionDoesNotDelete) {
  auto run = [](const std::string& profile) {
    Scenario s(profile);
    s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
    s.frame(Mode::kTracking, camera_looking(1), {});
    return s.live("mug").size();
  };
  EXPECT_EQ(run("default"), 1u);
  EXPECT_EQ(run("paper"), 0u) << "the paper deletes after one missed frame in the volume";
}

// A depth grid fine enough that the centre cell's ray passes through the mug at kHere.
DepthGrid flat_depth(float metres) {
  return DepthGrid{33, 33, std::vector<float>(33 * 33, metres)};
}

TEST(Visibility, DepthAtTheBoxIsInViewBeyondItIsSeenThroughNearerIsOccluded) {
  const Box box = mug(kHere).box;  // 1.45 to 1.55 m in front of the camera
  const Camera camera = camera_looking(1);
  const VisibilityRule rule = visibility_rule(ViewConfig{});
  const DepthGrid at_box = flat_depth(1.46f), behind = flat_depth(2.5f), nearer = flat_depth(0.8f);
  EXPECT_EQ(visibility_of(box, camera, &at_box, rule), Visibility::kInView);
  EXPECT_EQ(visibility_of(box, camera, &behind, rule), Visibility::kSeenThrough);
  EXPECT_EQ(visibility_of(box, camera, &nearer, rule), Visibility::kOccluded);
  EXPECT_EQ(visibility_of(box, camera, nullptr, rule), Visibility::kInView);
  // A coarse grid whose cell ray passes beside the box proves nothing about its space.
  const DepthGrid coarse{4, 4, std::vector<float>(16, 2.5f)};
  EXPECT_EQ(visibility_of(box, camera, &coarse, rule), Visibility::kInView);
}

// A box 0.6 m wide (y) at 1.5 m; its sample points lie at y = centre - 0.2, centre, centre + 0.2.
Box wide_box(double centre_y) {
  return {Eigen::Vector3d(1.45, centre_y - 0.3, 0.45), Eigen::Vector3d(1.55, centre_y + 0.3, 0.55)};
}

TEST(Visibility, AThirdOfABoxInsideTheImageIsInViewThoughItsCentreIsOutside) {
  const Camera camera = camera_looking(1);  // the image's detectable part ends at y = 0.82 m
  VisibilityRule rule = visibility_rule(ViewConfig{});
  ASSERT_LE(rule.min_visible, 1.0 / 3);
  EXPECT_EQ(visibility_of(wide_box(0.85), camera, nullptr, rule), Visibility::kInView);
  EXPECT_EQ(visibility_of(wide_box(1.3), camera, nullptr, rule), Visibility::kOutOfView);
  rule.min_visible = 0.5;
  EXPECT_EQ(visibility_of(wide_box(0.85), camera, nullptr, rule), Visibility::kOutOfView);
}

TEST(Visibility, ABoxBehindAPoleIsInViewBehindAWallOrUnmeasuredItIsNot) {
  const Camera camera = camera_looking(1);
  const VisibilityRule rule = visibility_rule(ViewConfig{});
  // Columns of a 33 x 33 grid: the box's sample points fall in columns 12, 16 and 20.
  auto grid_with_nearer_columns = [](int first, int last) {
    DepthGrid grid = flat_depth(1.46f);
    for (int row = 0; row < grid.rows; ++row) {
      for (int col = first; col <= last; ++col) grid.data[row * grid.cols + col] = 0.8f;
    }
    return grid;
  };
  const DepthGrid pole = grid_with_nearer_columns(16, 16), wall = grid_with_nearer_columns(11, 21);
  EXPECT_EQ(visibility_of(wide_box(0), camera, &pole, rule), Visibility::kInView);
  EXPECT_EQ(visibility_of(wide_box(0), camera, &wall, rule), Visibility::kOccluded);
  const DepthGrid unmeasured{33, 33, std::vector<float>(33 * 33, 0.0f)};
  EXPECT_EQ(visibility_of(wide_box(0), camera, &unmeasured, rule), Visibility::kOccluded);
}

// Depth measures an object's near face: its far parts are not hidden behind it.
TEST(Visibility, ALongBoxSeenEndOnIsInViewWhereDepthMeetsItsNearFace) {
  const Camera camera = camera_looking(1);
  const Box long_box{Eigen::Vector3d(1.0, -0.1, 0.45), Eigen::Vector3d(3.0, 0.1, 0.55)};
  const DepthGrid near_face = flat_depth(1.05f), wall = flat_depth(0.5f);
  for (double min_visible : {ViewConfig{}.min_visible_fraction, 1.0}) {
    VisibilityRule rule = visibility_rule(ViewConfig{});
    rule.min_visible = min_visible;
    EXPECT_EQ(visibility_of(long_box, camera, &near_face, rule), Visibility::kInView);
    EXPECT_EQ(visibility_of(long_box, camera, &wall, rule), Visibility::kOccluded);
  }
}

// Depth from inside a box says nothing about whether it is empty (and must not divide by 0).
TEST(Visibility, ABoxAroundTheEyeIsNotSeenThrough) {
  const Camera camera = camera_looking(1);  // the eye at (0, 0, 0.5)
  const Box around{Eigen::Vector3d(-0.2, -0.5, 0), Eigen::Vector3d(3, 0.5, 1)};
  const DepthGrid far_wall = flat_depth(2.5f);
  EXPECT_EQ(visibility_of(around, camera, &far_wall, visibility_rule(ViewConfig{})),
            Visibility::kInView);
}

// What a 33 x 33 depth grid measures of a table top at z = 0.3 m (nothing above the eye's
// horizon) with, or without, a box on it.
DepthGrid table_depth(const Camera& camera, const std::optional<Box>& on_table) {
  DepthGrid grid = flat_depth(0.0f);
  const Intrinsics& k = camera.intrinsics;
  const Eigen::Vector3d eye = camera.world_T_camera.translation();
  for (int row = 0; row < grid.rows; ++row) {
    for (int col = 0; col < grid.cols; ++col) {
      // Along this ray the parameter is the depth z in the optical frame.
      const Eigen::Vector3d ray =
          camera.world_T_camera.linear() *
          Eigen::Vector3d(((col + 0.5) * k.width / grid.cols - k.cx) / k.fx,
                          ((row + 0.5) * k.height / grid.rows - k.cy) / k.fy, 1);
      float& cell = grid.data[row * grid.cols + col];
      if (ray.z() < 0) cell = static_cast<float>((0.3 - eye.z()) / ray.z());
      if (!on_table) continue;
      if (const auto hit = ray_crossing(eye, ray, *on_table)) cell = static_cast<float>(hit->first);
    }
  }
  return grid;
}

// An object lying on a table leaves, when taken away, only the table just below its box: depth
// tells it is gone when the box is tall enough against the depth noise.
TEST(Visibility, AFlatObjectTakenFromATableIsSeenGoneWhenDepthIsPreciseEnough) {
  const Camera camera = camera_looking(1);
  const Box book{Eigen::Vector3d(1.3, -0.15, 0.3), Eigen::Vector3d(1.6, 0.15, 0.34)};
  VisibilityRule rule = visibility_rule(ViewConfig{});
  const DepthGrid bare = table_depth(camera, std::nullopt), with_book = table_depth(camera, book);
  EXPECT_EQ(visibility_of(book, camera, &bare, rule), Visibility::kSeenThrough);
  EXPECT_EQ(visibility_of(book, camera, &with_book, rule), Visibility::kInView);
  rule.depth_noise = 0.2;  // 30 cm at 1.5 m: the book's 4 cm tell nothing
  EXPECT_EQ(visibility_of(book, camera, &bare, rule), Visibility::kInView);
}

TEST_F(TrackingTest, DepthThroughAnUndetectedObjectsPlaceRemovesItAtOnce) {
  auto live_after = [](float depth_metres) {
    Scenario s("default");
    s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
    s.frame(Mode::kTracking, camera_looking(1), {}, flat_depth(depth_metres));
    return s.live("mug").size();
  };
  EXPECT_EQ(live_after(1.46f), 1u) << "depth meets the mug: only the detection was missed";
  EXPECT_EQ(live_after(2.5f), 0u) << "depth passes through its place: it is gone";
}

// A mug moved in sight: its old place is seen empty (removed at once), then the first detection
// at its new place is too noisy to bring it back (wrong colour and material), the next are not.
TEST_F(TrackingTest, AnObjectMovedInSightKeepsItsIdThoughItsFirstDetectionThereIsNoisy) {
  auto ids_after_move = [](std::int64_t reidentify_within) {
    Scenario s("default", {{"reidentify_within", reidentify_within}});
    s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
    const std::vector<std::int64_t> before = s.live("mug");
    s.frame(Mode::kTracking, camera_looking(1), {}, flat_depth(2.5f));
    EXPECT_TRUE(s.live("mug").empty()) << "premise: its place seen empty removes it";
    s.frame(Mode::kTracking, camera_looking(-1),
            {object("mug", "black", "metal", "white mug with a blue logo", kThere)});
    EXPECT_NE(s.live("mug"), before) << "premise: the noisy detection spawns a node";
    s.frame(Mode::kTracking, camera_looking(-1), {mug(kThere)});
    // The node that took the new one's place was seen in that frame: no miss for it.
    auto misses = s.store().db().prepare("SELECT misses FROM nodes WHERE id = ?1");
    misses.bind(1, before.at(0));
    EXPECT_TRUE(misses.step());
    if (reidentify_within > 0) {
      EXPECT_EQ(misses.column_int(0), 0);
    }
    s.frame(Mode::kTracking, camera_looking(-1), {mug(kThere)});
    return std::make_pair(before, s.live("mug"));
  };
  const auto [before, after] = ids_after_move(ReidentifyConfig{}.within);
  EXPECT_EQ(after, before);
  const auto [before_off, after_off] = ids_after_move(0);
  EXPECT_NE(after_off, before_off) << "premise: without the window the new node stays";
}

// Two robots number their frames each from 1: robot-a's sightings of the mug (seqs 1-5) and
// robot-b's first detection of it moved (its seq 1) are ordered by the database's revisions, not
// by seqs that mean nothing across sources.
TEST_F(TrackingTest, AnObjectMovedInOneRobotsSightIsFoundByTheOtherWithItsId) {
  auto ids_after_move = [](std::int64_t reidentify_within) {
    Scenario s("default", {{"reidentify_within", reidentify_within}});
    for (int i = 0; i < 5; ++i)
      s.frame_of("robot-a", Mode::kExploration, camera_looking(1), {mug(kHere)});
    const std::vector<std::int64_t> before = s.live("mug");
    s.frame_of("robot-a", Mode::kTracking, camera_looking(1), {}, flat_depth(2.5f));
    EXPECT_TRUE(s.live("mug").empty()) << "premise: its place seen empty removes it";
    s.frame_of("robot-b", Mode::kTracking, camera_looking(-1),
               {object("mug", "black", "metal", "white mug with a blue logo", kThere)});
    EXPECT_NE(s.live("mug"), before) << "premise: the noisy detection spawns a node";
    for (int i = 0; i < 2; ++i)
      s.frame_of("robot-b", Mode::kTracking, camera_looking(-1), {mug(kThere)});
    return std::make_pair(before, s.live("mug"));
  };
  const auto [before, after] = ids_after_move(ReidentifyConfig{}.within);
  EXPECT_EQ(after, before) << "robot-b found robot-a's mug: the same id";
  const auto [before_off, after_off] = ids_after_move(0);
  EXPECT_NE(after_off, before_off) << "premise: without the window the new node stays";
}

TEST_F(TrackingTest, OutOfViewIsNoEvidenceAndNoCameraNeverPrunes) {
  Scenario s("default");
  s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
  for (int i = 0; i < 5; ++i) s.frame(Mode::kTracking, camera_looking(-1), {});
  for (int i = 0; i < 5; ++i) s.frame(Mode::kTracking, std::nullopt, {});
  EXPECT_EQ(s.live("mug").size(), 1u);
}

TEST_F(TrackingTest, TheAuditTrailSaysWhy) {
  Scenario s("default");
  s.frame(Mode::kExploration, camera_looking(1), {mug(kHere)});
  s.frame(Mode::kTracking, camera_looking(-1), {mug(kThere)});
  for (int i = 0; i < 3; ++i) s.frame(Mode::kTracking, camera_looking(-1), {});
  auto events = s.store().db().prepare("SELECT kind, reason, details FROM events ORDER BY id");
  std::vector<std::string> kinds;
  while (events.step()) {
    kinds.push_back(events.column_text(0));
    EXPECT_FALSE(events.column_text(1).empty());
    if (kinds.back() == "move") {
      EXPECT_THAT(events.column_text(1), ::testing::HasSubstr("moved 3.54 m"));
      auto details = nlohmann::json::parse(events.column_text(2));
      EXPECT_TRUE(details.contains("description"));
      EXPECT_TRUE(details.contains("from"));
    }
  }
  EXPECT_EQ(kinds, (std::vector<std::string>{"spawn", "move", "remove"}));
}

}  // namespace
}  // namespace lost3dsg
