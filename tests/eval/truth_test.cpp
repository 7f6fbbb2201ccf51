// truth.json: writing and reading back, and refusing malformed files with the line, the field
// and the value.
#include <gtest/gtest.h>

#include <algorithm>

#include "eval/scenario.h"
#include "eval/truth.h"

namespace lost3dsg::sim {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_truth(text, "t.json");
  } catch (const TruthError& error) {
    return error.what();
  }
  return "";
}

const char* kValid = R"({"format": "lost3dsg.truth/1", "scenario": "s", "level": 2,
 "objects": [{"id": "hammer-1", "label": "hammer", "layer": "object"},
             {"id": "table-1", "label": "table", "layer": "support"}],
 "events": [
   {"seq": 0,  "kind": "place",  "id": "hammer-1", "min": [1.5, 1.1, 0.75], "max": [1.8, 1.2, 0.8]},
   {"seq": 55, "kind": "remove", "id": "hammer-1"},
   {"seq": 31, "kind": "move",   "id": "hammer-1", "min": [4.1, 0.3, 0.9],  "max": [4.4, 0.4, 0.95]}]})";

TEST(Truth, ParsesTheSpecExampleAndOrdersEventsBySeq) {
  const Truth truth = parse_truth(kValid);
  EXPECT_EQ(truth.scenario, "s");
  EXPECT_EQ(truth.level, 2);
  ASSERT_EQ(truth.objects.size(), 2u);
  EXPECT_TRUE(truth.objects[1].support);
  ASSERT_EQ(truth.events.size(), 3u);
  EXPECT_EQ(truth.events[1].kind, EventKind::kMove);
  EXPECT_EQ(truth.events[2].kind, EventKind::kRemove);
  // A remove carries the object's last box.
  EXPECT_EQ(truth.events[2].box, truth.events[1].box);
  EXPECT_FALSE(truth.events[0].in_view_seqs);
}

TEST(Truth, RoundTripsThroughTheWriter) {
  ScenarioOptions options;
  options.level = 2;
  options.seed = 3;
  const Truth written = generate_scenario(options).truth;
  const std::string text = format_truth(written);
  const Truth read = parse_truth(text);
  EXPECT_EQ(format_truth(read), text);
  ASSERT_EQ(read.events.size(), written.events.size());
  for (std::size_t i = 0; i < read.events.size(); ++i) {
    EXPECT_EQ(read.events[i].box, written.events[i].box);
    EXPECT_EQ(read.events[i].in_view_seqs, written.events[i].in_view_seqs);
    EXPECT_EQ(read.events[i].occluded_seqs, written.events[i].occluded_seqs);
    EXPECT_EQ(read.events[i].clear_seq, written.events[i].clear_seq);
  }
  EXPECT_TRUE(std::any_of(read.events.begin(), read.events.end(),
                          [](const TruthEvent& e) { return e.clear_seq.has_value(); }));
  // A level-2 day hides objects behind others: the simulator records it.
  EXPECT_TRUE(std::any_of(read.events.begin(), read.events.end(), [](const TruthEvent& e) {
    return e.occluded_seqs && !e.occluded_seqs->empty();
  }));
}

TEST(Truth, ErrorsNameLineFieldAndValue) {
  std::string text = kValid;
  text.replace(text.find("\"seq\": 31"), 9, "\"seq\": \"x\"");
  EXPECT_EQ(error_of(text), "t.json:7: events[2].seq: expected a non-negative integer, got \"x\"");

  text = kValid;
  text.replace(text.find("\"kind\": \"remove\""), 16, "\"kind\": \"vanish\"");
  EXPECT_EQ(error_of(text),
            "t.json:6: events[1].kind: expected \"place\", \"move\" or \"remove\", got \"vanish\"");

  text = kValid;
  text.replace(text.find("[4.4, 0.4, 0.95]"), 16, "[4.0, 0.4, 0.95]");
  EXPECT_EQ(error_of(text),
            "t.json:7: events[2].max: must be >= min in every component, got [4.0,0.4,0.95]");

  text = kValid;
  text.replace(text.find("\"id\": \"hammer-1\", \"min\": [4.1"), 16, "\"id\": \"saw-1\"");
  EXPECT_EQ(error_of(text), "t.json:7: events[2].id: not an id of \"objects\", got \"saw-1\"");
}

TEST(Truth, RefusesIncoherentLives) {
  std::string text = kValid;
  text.replace(text.find("\"seq\": 55"), 9, "\"seq\": 25");  // removed before it moves
  EXPECT_EQ(error_of(text), "t.json:7: events[2].id: move of an absent object, got \"hammer-1\"");
  text = kValid;
  text.replace(text.find("\"kind\": \"move\""), 14, "\"kind\": \"place\"");
  EXPECT_EQ(error_of(text),
            "t.json:7: events[2].id: placed while already present, got \"hammer-1\"");
}

TEST(Truth, RefusesWrongDocuments) {
  EXPECT_EQ(error_of("[1, 2]"), "t.json:1: (document): expected a JSON object, got [1,2]");
  EXPECT_EQ(error_of("{\"format\": \"other/2\", \"objects\": [], \"events\": []}"),
            "t.json:1: format: expected \"lost3dsg.truth/1\", got \"other/2\"");
  EXPECT_NE(error_of("{\"format\": \n\n  oops").find("t.json:3: not valid JSON"), std::string::npos)
      << error_of("{\"format\": \n\n  oops");
  EXPECT_EQ(error_of("{\"format\": \"lost3dsg.truth/1\", \"objects\": [{\"id\": \"a\", \"label\": "
                     "\"x\"}, {\"id\": \"a\", \"label\": \"y\"}], \"events\": []}"),
            "t.json:1: objects[1].id: duplicate id, got \"a\"");
  EXPECT_NE(error_of("{\"format\": \"lost3dsg.truth/1\", \"objects\": []}").find("events: missing"),
            std::string::npos);
}

}  // namespace
}  // namespace lost3dsg::sim
