#include "engine/export/scene_export.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "engine/base/text.h"
#include "engine/store/scene_reader.h"

namespace lost3dsg {

namespace {

// ---- JSON text. The scene is written as text directly: a tree of 10,000 nlohmann objects cost
// more than reading them (bench/query_bench.cpp). Members are written in alphabetical order, as
// nlohmann::json (a std::map) prints them.

bool is_plain(unsigned char c) { return c >= 0x20 && c < 0x80 && c != '"' && c != '\\'; }

//! Appends `text` as a JSON string: quote, backslash and control characters escaped as
//! nlohmann::json escapes them; a byte that is not valid UTF-8 becomes U+FFFD.
void append_string(std::string& out, std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  out += '"';
  for (std::size_t i = 0; i < text.size();) {
    std::size_t plain = i;  // a run of printable ASCII that needs no escape goes in at once
    while (plain < text.size() && is_plain(static_cast<unsigned char>(text[plain]))) ++plain;
    out.append(text, i, plain - i);
    if (plain == text.size()) break;
    i = plain;
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x80) {
      const std::size_t length = lost3dsg::text::utf8_length(text, i);
      if (length == 0) {
        out += "\xEF\xBF\xBD";
        ++i;
      } else {
        out.append(text, i, length);
        i += length;
      }
      continue;
    }
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:  // the other control characters
        out += "\\u00";
        out += kHex[c >> 4];
        out += kHex[c & 0xF];
    }
    ++i;
  }
  out += '"';
}

void append_int(std::string& out, std::int64_t value) {
  char buffer[24];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  out.append(buffer, end);
}

//! The shortest text that reads back as `value`, with ".0" when it looks like an integer (a
//! double stays a double for JSON readers that tell them apart); null when not finite.
void append_double(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  out.append(buffer, end);
  if (std::find_if(buffer, end, [](char c) { return c == '.' || c == 'e'; }) == end) out += ".0";
}

//! "key": before each member, a comma before all but the first of an object.
class Members {
 public:
  explicit Members(std::string& out) : out_(out) {}
  std::string& operator()(std::string_view key) {
    if (!first_) out_ += ',';
    first_ = false;
    out_ += '"';
    out_ += key;
    out_ += "\":";
    return out_;
  }

 private:
  std::string& out_;
  bool first_ = true;
};

void append_optional_text(std::string& out, const std::optional<std::string_view>& text) {
  if (text) {
    append_string(out, *text);
  } else {
    out += "null";
  }
}

void append_optional_int(std::string& out, const std::optional<std::int64_t>& value) {
  if (value) {
    append_int(out, *value);
  } else {
    out += "null";
  }
}

void append_point(std::string& out, const Eigen::Vector3d& point) {
  out += '[';
  for (int axis = 0; axis < 3; ++axis) {
    if (axis > 0) out += ',';
    append_double(out, point[axis]);
  }
  out += ']';
}

// ---- reading the scene

//! [seq, detection index] of every detection associated with each node up to `revision`, as the
//! JSON text of the list without its closing bracket.
std::map<std::int64_t, std::string> load_provenance(const SceneReader& reader,
                                                    std::int64_t revision) {
  std::map<std::int64_t, std::string> provenance;
  for (const Sighting& sighting : reader.sightings_until(revision)) {
    std::string& list = provenance[sighting.node_id];
    list += list.empty() ? "[[" : ",[";
    append_int(list, sighting.seq);
    list += ',';
    append_int(list, sighting.det_index);
    list += ']';
  }
  return provenance;
}

//! Where a piece of JSON text lies in Rows::text.
struct Piece {
  std::size_t begin = 0, end = 0;
};

//! A node alive at the revision, its members already written into Rows::text. An OBJECT is
//! '{' before ',' after '}'; a surface puts its "name" and "objects" in between (alphabetical).
struct Row {
  std::int64_t id = 0;
  Layer layer = Layer::kObject;
  NodeState state = NodeState::kPersistent;
  std::optional<std::int64_t> parent_id;
  bool named = false;
  Piece name;    //!< the map name as a JSON string, or null
  Piece before;  //!< rooms: id, max, min; others: color .. min
  Piece after;   //!< observations, provenance (if asked), state; empty for rooms
};

//! The nodes alive at a revision, ordered by id, and the text of their members: one buffer
//! rather than a string per member or node (allocations were most of the cost).
struct Rows {
  std::vector<Row> rows;
  std::string text;
  void append(std::string& out, Piece piece) const {
    out.append(text, piece.begin, piece.end - piece.begin);
  }
};

Row read_row(const NodeAtRevision& node, const std::map<std::int64_t, std::string>* provenance,
             std::string& text) {
  Row row;
  row.id = node.id;
  row.layer = node.layer;
  row.state = node.state;
  row.parent_id = node.parent_id;
  row.named = node.name.has_value();
  row.name.begin = text.size();
  append_optional_text(text, node.name);
  row.name.end = row.before.begin = text.size();
  Members member(text);
  if (row.layer == Layer::kRoom) {
    append_int(member("id"), row.id);
    append_point(member("max"), node.box.max);
    append_point(member("min"), node.box.min);
    row.before.end = row.after.begin = row.after.end = text.size();
    return row;
  }
  append_optional_text(member("color"), node.color);
  append_optional_text(member("description"), node.description);
  append_optional_int(member("first_seen_seq"), node.first_seen_seq);
  append_int(member("id"), row.id);
  append_string(member("label"), node.label);
  append_optional_int(member("last_seen_seq"), node.last_seen_seq);
  append_optional_text(member("material"), node.material);
  append_point(member("max"), node.box.max);
  append_point(member("min"), node.box.min);
  row.before.end = row.after.begin = text.size();
  Members later(text);
  append_int(later("observations"), node.observations);
  if (provenance != nullptr) {
    auto it = provenance->find(row.id);
    if (it == provenance->end()) {
      later("provenance") += "[]";
    } else {
      later("provenance") += it->second;
      text += ']';
    }
  }
  append_string(later("state"), to_string(row.state));
  row.after.end = text.size();
  return row;
}

//! The nodes alive right after `revision`, ordered by id.
Rows load_rows(Store& store, std::int64_t revision,
               const std::map<std::int64_t, std::string>* provenance) {
  Rows rows;
  // Room for about 400 bytes of every node ever created: address space, touched only as used,
  // so that the text never moves (copying and faulting in pages was most of the time).
  rows.text.reserve(static_cast<std::size_t>(store.max_node_id()) * 400);
  SceneReader(store).for_each_node_at(revision, [&](const NodeAtRevision& node) {
    rows.rows.push_back(read_row(node, provenance, rows.text));
  });
  std::sort(rows.rows.begin(), rows.rows.end(),
            [](const Row& a, const Row& b) { return a.id < b.id; });
  return rows;
}

// ---- the hierarchy

struct SurfacePlace {
  const Row* row;
  std::vector<const Row*> objects;
};
struct RoomPlace {
  const Row* row;
  std::vector<SurfacePlace*> surfaces;
  std::vector<const Row*> objects;
};

//! Writes the scene's lists: rooms -> surfaces -> objects, each ordered by node id.
class Writer {
 public:
  Writer(const Rows& rows, std::string& out) : rows_(rows), out_(out) {}

  void object(const Row& row) {
    out_ += '{';
    rows_.append(out_, row.before);
    out_ += ',';
    rows_.append(out_, row.after);
    out_ += '}';
  }

  void objects(const std::vector<const Row*>& list) {
    out_ += '[';
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (i > 0) out_ += ',';
      object(*list[i]);
    }
    out_ += ']';
  }

  void surfaces(const std::vector<SurfacePlace*>& list) {
    out_ += '[';
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (i > 0) out_ += ',';
      const SurfacePlace& surface = *list[i];
      out_ += '{';
      rows_.append(out_, surface.row->before);
      if (surface.row->named) {
        out_ += ",\"name\":";
        rows_.append(out_, surface.row->name);
      }
      out_ += ",\"objects\":";
      objects(surface.objects);
      out_ += ',';
      rows_.append(out_, surface.row->after);
      out_ += '}';
    }
    out_ += ']';
  }

  void rooms(const std::map<std::int64_t, RoomPlace>& list) {
    out_ += '[';
    for (auto it = list.begin(); it != list.end(); ++it) {
      if (it != list.begin()) out_ += ',';
      const RoomPlace& room = it->second;
      out_ += '{';
      rows_.append(out_, room.row->before);
      out_ += ",\"name\":";
      rows_.append(out_, room.row->name);
      out_ += ",\"objects\":";
      objects(room.objects);
      out_ += ",\"surfaces\":";
      surfaces(room.surfaces);
      out_ += '}';
    }
    out_ += ']';
  }

 private:
  const Rows& rows_;
  std::string& out_;
};

}  // namespace

std::string export_scene_json(Store& store, const ExportOptions& options) {
  const ReadTransaction snapshot = store.read_snapshot();  // everything read from one commit
  const std::int64_t revision = options.revision;
  const SceneReader reader(store);
  std::map<std::int64_t, std::string> provenance;
  if (options.provenance) provenance = load_provenance(reader, revision);
  const Rows rows = load_rows(store, revision, options.provenance ? &provenance : nullptr);

  // Index the rooms and persistent surfaces, then hang every node under its parent; lists stay
  // ordered by node id.
  std::map<std::int64_t, RoomPlace> rooms;
  std::map<std::int64_t, SurfacePlace> surfaces;
  for (const Row& row : rows.rows) {
    if (row.layer == Layer::kRoom) rooms[row.id] = {&row, {}, {}};
    if (row.layer == Layer::kSupport && row.state == NodeState::kPersistent)
      surfaces[row.id] = {&row, {}};
  }
  std::vector<const Row*> uncertain, unplaced;
  std::vector<SurfacePlace*> loose_surfaces;
  for (const Row& row : rows.rows) {
    if (row.layer == Layer::kRoom) continue;
    auto surface = row.parent_id ? surfaces.find(*row.parent_id) : surfaces.end();
    auto room = row.parent_id ? rooms.find(*row.parent_id) : rooms.end();
    if (row.state == NodeState::kUncertain) {
      uncertain.push_back(&row);
    } else if (row.layer == Layer::kSupport) {
      (room != rooms.end() ? room->second.surfaces : loose_surfaces).push_back(&surfaces[row.id]);
    } else if (surface != surfaces.end()) {
      surface->second.objects.push_back(&row);
    } else if (room != rooms.end()) {
      room->second.objects.push_back(&row);
    } else {
      unplaced.push_back(&row);
    }
  }

  std::string out = "{";
  out.reserve(rows.text.size() + 8 * rows.rows.size() + 256);
  Writer writer(rows, out);
  Members member(out);
  append_string(member("format"), "lost3dsg.scene/1");
  append_int(member("revision"), revision);
  member("rooms");
  writer.rooms(rooms);
  if (const std::optional<FrameMark> frame = reader.last_frame_at(revision)) {
    append_int(member("seq"), frame->seq);
    append_double(member("stamp"), frame->stamp);
  } else {
    member("seq") += "null";
    member("stamp") += "null";
  }
  member("surfaces");
  writer.surfaces(loose_surfaces);
  member("uncertain");
  writer.objects(uncertain);
  member("unplaced");
  writer.objects(unplaced);
  out += '}';
  return out;
}

nlohmann::json export_scene(Store& store, const ExportOptions& options) {
  return nlohmann::json::parse(export_scene_json(store, options));
}

}  // namespace lost3dsg
