#include "eval/truth.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

namespace lost3dsg::sim {

namespace {

using nlohmann::json;

// An input iterator over text that counts the newlines it has passed, so that the parser
// callback knows on which line each value starts.
class LineCountingIterator {
 public:
  using iterator_category = std::forward_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  LineCountingIterator(const char* at, int* line) : at_(at), line_(line) {}
  reference operator*() const { return *at_; }
  LineCountingIterator& operator++() {
    if (*at_ == '\n') ++*line_;
    ++at_;
    return *this;
  }
  LineCountingIterator operator++(int) {
    LineCountingIterator before = *this;
    ++*this;
    return before;
  }
  bool operator==(const LineCountingIterator& other) const { return at_ == other.at_; }
  bool operator!=(const LineCountingIterator& other) const { return at_ != other.at_; }

 private:
  const char* at_;
  int* line_;
};

// Parses JSON and records the line of every value by its path ("events[3].seq").
class LocatedJson {
 public:
  LocatedJson(std::string_view text, const std::string& name) : name_(name) {
    int line = 1;
    auto callback = [&](int, json::parse_event_t event, json& parsed) {
      switch (event) {
        case json::parse_event_t::object_start:
        case json::parse_event_t::array_start:
          lines_.emplace(path(), line);
          stack_.push_back({event == json::parse_event_t::array_start, "", 0});
          break;
        case json::parse_event_t::key:
          stack_.back().key = parsed.get<std::string>();
          break;
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
          stack_.pop_back();
          if (!stack_.empty() && stack_.back().is_array) ++stack_.back().index;
          break;
        case json::parse_event_t::value:
          lines_.emplace(path(), line);
          if (!stack_.empty() && stack_.back().is_array) ++stack_.back().index;
          break;
      }
      return true;
    };
    try {
      root_ = json::parse(LineCountingIterator(text.data(), &line),
                          LineCountingIterator(text.data() + text.size(), &line), callback);
    } catch (const json::parse_error& error) {
      throw TruthError(name_ + ":" + std::to_string(line) + ": not valid JSON: " + error.what());
    }
  }

  const json& root() const { return root_; }

  [[noreturn]] void fail(const std::string& field, const std::string& problem,
                         const json* value) const {
    std::string message =
        name_ + ":" + std::to_string(line_of(field)) + ": " + field + ": " + problem;
    if (value) message += ", got " + value->dump();
    throw TruthError(message);
  }

 private:
  struct Level {
    bool is_array;
    std::string key;
    int index;
  };

  std::string path() const {
    std::string out;
    for (const Level& level : stack_) {
      if (level.is_array) {
        out += "[" + std::to_string(level.index) + "]";
      } else if (&level != &stack_.back() || !level.key.empty()) {
        if (!out.empty()) out += ".";
        out += level.key;
      }
    }
    return out;
  }

  // The line of `field`, else of the nearest enclosing value that has one.
  int line_of(std::string field) const {
    for (;;) {
      if (auto it = lines_.find(field); it != lines_.end()) return it->second;
      const std::size_t cut = field.find_last_of(".[");
      if (cut == std::string::npos) return lines_.count("") ? lines_.at("") : 1;
      field.resize(cut);
    }
  }

  std::string name_;
  json root_;
  std::vector<Level> stack_;
  std::map<std::string, int> lines_;
};

std::string string_field(const LocatedJson& doc, const json& object, const std::string& where,
                         const char* key, bool required) {
  const std::string field = where.empty() ? key : where + "." + key;
  if (!object.contains(key)) {
    if (required) doc.fail(field, "missing", nullptr);
    return "";
  }
  const json& value = object.at(key);
  if (!value.is_string()) doc.fail(field, "expected a string", &value);
  return value.get<std::string>();
}

Eigen::Vector3d point_field(const LocatedJson& doc, const json& object, const std::string& where,
                            const char* key) {
  const std::string field = where + "." + key;
  if (!object.contains(key)) doc.fail(field, "missing", nullptr);
  const json& value = object.at(key);
  if (!value.is_array() || value.size() != 3)
    doc.fail(field, "expected an array of 3 numbers", &value);
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!value[i].is_number() || !std::isfinite(value[i].get<double>()))
      doc.fail(field, "expected an array of 3 finite numbers", &value);
    out[i] = value[i].get<double>();
  }
  return out;
}

std::int64_t seq_value(const LocatedJson& doc, const json& value, const std::string& field) {
  if (!value.is_number_integer() || value.get<std::int64_t>() < 0)
    doc.fail(field, "expected a non-negative integer", &value);
  return value.get<std::int64_t>();
}

// The optional array of seqs `key` of `item`, ascending.
std::optional<std::vector<std::int64_t>> seqs_field(const LocatedJson& doc, const json& item,
                                                    const std::string& where, const char* key) {
  if (!item.contains(key)) return std::nullopt;
  const json& seqs = item[key];
  const std::string path = where + "." + key;
  if (!seqs.is_array()) doc.fail(path, "expected an array", &seqs);
  std::vector<std::int64_t> values;
  for (std::size_t k = 0; k < seqs.size(); ++k)
    values.push_back(seq_value(doc, seqs[k], path + "[" + std::to_string(k) + "]"));
  std::sort(values.begin(), values.end());
  return values;
}

nlohmann::ordered_json box_json(const Box& box) {
  return {{"min", {box.min.x(), box.min.y(), box.min.z()}},
          {"max", {box.max.x(), box.max.y(), box.max.z()}}};
}

}  // namespace

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::kPlace:
      return "place";
    case EventKind::kMove:
      return "move";
    case EventKind::kRemove:
      return "remove";
  }
  return "place";
}

int Truth::find(std::string_view id) const {
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].id == id) return static_cast<int>(i);
  return -1;
}

namespace {

// One object of "objects" at `where`, its id not among `ids`, which gets it.
TruthObject truth_object(const LocatedJson& doc, const json& item, const std::string& where,
                         std::set<std::string>& ids) {
  if (!item.is_object()) doc.fail(where, "expected an object", &item);
  TruthObject object;
  object.id = string_field(doc, item, where, "id", true);
  if (object.id.empty()) doc.fail(where + ".id", "must not be empty", &item["id"]);
  if (!ids.insert(object.id).second) doc.fail(where + ".id", "duplicate id", &item["id"]);
  object.label = string_field(doc, item, where, "label", true);
  const std::string layer = string_field(doc, item, where, "layer", false);
  if (!layer.empty() && layer != "object" && layer != "support")
    doc.fail(where + ".layer", "expected \"object\" or \"support\"", &item["layer"]);
  object.support = layer == "support";
  object.color = string_field(doc, item, where, "color", false);
  object.material = string_field(doc, item, where, "material", false);
  object.description = string_field(doc, item, where, "description", false);
  return object;
}

// One event of "events" at `where`, of an object of `truth`.
TruthEvent truth_event(const LocatedJson& doc, const json& item, const std::string& where,
                       const Truth& truth) {
  if (!item.is_object()) doc.fail(where, "expected an object", &item);
  TruthEvent event;
  if (!item.contains("seq")) doc.fail(where + ".seq", "missing", nullptr);
  event.seq = seq_value(doc, item["seq"], where + ".seq");
  const std::string kind = string_field(doc, item, where, "kind", true);
  if (kind == "place") {
    event.kind = EventKind::kPlace;
  } else if (kind == "move") {
    event.kind = EventKind::kMove;
  } else if (kind == "remove") {
    event.kind = EventKind::kRemove;
  } else {
    doc.fail(where + ".kind", "expected \"place\", \"move\" or \"remove\"", &item["kind"]);
  }
  event.id = string_field(doc, item, where, "id", true);
  if (truth.find(event.id) < 0) doc.fail(where + ".id", "not an id of \"objects\"", &item["id"]);
  if (event.kind != EventKind::kRemove) {
    event.box.min = point_field(doc, item, where, "min");
    event.box.max = point_field(doc, item, where, "max");
    if ((event.box.max.array() < event.box.min.array()).any())
      doc.fail(where + ".max", "must be >= min in every component", &item["max"]);
  }
  event.in_view_seqs = seqs_field(doc, item, where, "in_view_seqs");
  event.occluded_seqs = seqs_field(doc, item, where, "occluded_seqs");
  if (item.contains("clear_seq"))
    event.clear_seq = seq_value(doc, item["clear_seq"], where + ".clear_seq");
  if (item.contains("witnessed")) {
    if (!item["witnessed"].is_boolean())
      doc.fail(where + ".witnessed", "expected true or false", &item["witnessed"]);
    event.witnessed = item["witnessed"].get<bool>();
  }
  return event;
}

// The events in seq order, each move and remove checked to concern a present object, and each
// removal given the box it had.
void replay_in_seq_order(const LocatedJson& doc, const std::vector<std::string>& wheres,
                         Truth& truth) {
  const json& root = doc.root();
  std::vector<std::size_t> order(truth.events.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return truth.events[a].seq < truth.events[b].seq;
  });
  std::map<std::string, Box> present;
  for (std::size_t i : order) {
    TruthEvent& event = truth.events[i];
    const bool is_present = present.count(event.id) > 0;
    const json& id = root["events"][i]["id"];
    if (event.kind == EventKind::kPlace && is_present)
      doc.fail(wheres[i] + ".id", "placed while already present", &id);
    if (event.kind != EventKind::kPlace && !is_present)
      doc.fail(wheres[i] + ".id", std::string(to_string(event.kind)) + " of an absent object", &id);
    if (event.kind == EventKind::kRemove) {
      event.box = present[event.id];
      present.erase(event.id);
    } else {
      present[event.id] = event.box;
    }
  }
  std::vector<TruthEvent> sorted;
  sorted.reserve(order.size());
  for (std::size_t i : order) sorted.push_back(std::move(truth.events[i]));
  truth.events = std::move(sorted);
}

}  // namespace

Truth parse_truth(std::string_view text, const std::string& name) {
  const LocatedJson doc(text, name);
  const json& root = doc.root();
  if (!root.is_object()) doc.fail("(document)", "expected a JSON object", &root);
  Truth truth;

  if (!root.contains("format")) doc.fail("format", "missing", nullptr);
  if (root["format"] != kTruthFormat)
    doc.fail("format", std::string("expected \"") + kTruthFormat + "\"", &root["format"]);
  truth.scenario = string_field(doc, root, "", "scenario", false);
  if (root.contains("level")) {
    if (!root["level"].is_number_integer())
      doc.fail("level", "expected an integer", &root["level"]);
    truth.level = root["level"].get<int>();
  }
  for (const char* key : {"seed", "noise", "generator"})
    if (root.contains(key)) truth.extra[key] = root[key];

  if (!root.contains("objects")) doc.fail("objects", "missing", nullptr);
  if (!root["objects"].is_array()) doc.fail("objects", "expected an array", &root["objects"]);
  std::set<std::string> ids;
  for (std::size_t i = 0; i < root["objects"].size(); ++i) {
    const std::string where = "objects[" + std::to_string(i) + "]";
    truth.objects.push_back(truth_object(doc, root["objects"][i], where, ids));
  }

  if (!root.contains("events")) doc.fail("events", "missing", nullptr);
  if (!root["events"].is_array()) doc.fail("events", "expected an array", &root["events"]);
  std::vector<std::string> wheres;
  for (std::size_t i = 0; i < root["events"].size(); ++i) {
    const std::string where = "events[" + std::to_string(i) + "]";
    truth.events.push_back(truth_event(doc, root["events"][i], where, truth));
    wheres.push_back(where);
  }
  replay_in_seq_order(doc, wheres, truth);
  return truth;
}

Truth read_truth_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TruthError(path.string() + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_truth(text.str(), path.string());
}

std::string format_truth(const Truth& truth) {
  using ordered = nlohmann::ordered_json;
  ordered head = {{"format", kTruthFormat}, {"scenario", truth.scenario}, {"level", truth.level}};
  for (const auto& [key, value] : truth.extra.items()) head[key] = value;
  std::string out = head.dump();
  out.pop_back();  // reopen the object to append the arrays line by line
  out += ",\n \"objects\": [";
  for (std::size_t i = 0; i < truth.objects.size(); ++i) {
    const TruthObject& o = truth.objects[i];
    ordered item = {{"id", o.id}, {"label", o.label}, {"layer", o.support ? "support" : "object"}};
    if (!o.color.empty()) item["color"] = o.color;
    if (!o.material.empty()) item["material"] = o.material;
    if (!o.description.empty()) item["description"] = o.description;
    out += (i ? ",\n  " : "\n  ") + item.dump();
  }
  out += "],\n \"events\": [";
  for (std::size_t i = 0; i < truth.events.size(); ++i) {
    const TruthEvent& e = truth.events[i];
    ordered item = {{"seq", e.seq}, {"kind", to_string(e.kind)}, {"id", e.id}};
    if (e.kind != EventKind::kRemove) {
      const ordered box = box_json(e.box);
      item["min"] = box["min"];
      item["max"] = box["max"];
    }
    if (e.witnessed) item["witnessed"] = *e.witnessed;
    if (e.in_view_seqs) item["in_view_seqs"] = *e.in_view_seqs;
    if (e.occluded_seqs) item["occluded_seqs"] = *e.occluded_seqs;
    if (e.clear_seq) item["clear_seq"] = *e.clear_seq;
    out += (i ? ",\n  " : "\n  ") + item.dump();
  }
  out += "]}\n";
  return out;
}

}  // namespace lost3dsg::sim
