#include "query/format.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/base/text.h"

namespace lost3dsg::query {

namespace {

using nlohmann::json;

template <typename T>
json optional(const std::optional<T>& value) {
  return value ? json(*value) : json();
}

json optional_score(const std::optional<double>& value) {
  return value ? json(round3(*value)) : json();
}

json point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

json place_name(const std::optional<PlaceRef>& place) {
  return place ? json(place->display()) : json();
}
json place_id(const std::optional<PlaceRef>& place) { return place ? json(place->id) : json(); }

json node_json(const NodeHit& hit) {
  json node = {{"id", hit.id},
               {"label", hit.label},
               {"name", optional(hit.name)},
               {"layer", hit.layer},
               {"score", round3(hit.score)},
               {"state", hit.state},
               {"room", place_name(hit.room)},
               {"room_id", place_id(hit.room)},
               {"surface", place_name(hit.surface)},
               {"surface_id", place_id(hit.surface)},
               {"min", point(hit.box.min)},
               {"max", point(hit.box.max)},
               {"color", optional(hit.color)},
               {"material", optional(hit.material)},
               {"description", optional(hit.description)}};
  if (hit.distance) node["distance"] = round3(*hit.distance);
  if (hit.anchor_id) node["anchor_id"] = *hit.anchor_id;
  if (hit.removal)
    node["removed"] = {{"revision", hit.removal->revision},
                       {"seq", optional(hit.removal->seq)},
                       {"reason", hit.removal->reason}};
  return node;
}

json event_json(const EventEntry& event) {
  json out = {{"id", event.id},
              {"rev", event.rev},
              {"seq", optional(event.seq)},
              {"stamp", optional(event.stamp)},
              {"kind", event.kind},
              {"reason", event.reason},
              {"details", event.details},
              {"observation", nullptr}};
  if (event.observation) {
    const ObservationRef& o = *event.observation;
    out["observation"] = {{"id", o.id},
                          {"det_index", o.det_index},
                          {"decision", o.decision},
                          {"detected",
                           {{"label", o.label},
                            {"color", optional(o.color)},
                            {"material", optional(o.material)},
                            {"description", optional(o.description)}}},
                          {"lsf", optional_score(o.score)},
                          {"components",
                           {{"label", optional_score(o.s_label)},
                            {"colour", optional_score(o.s_colour)},
                            {"material", optional_score(o.s_material)},
                            {"description", optional_score(o.s_description)}}}};
  }
  return out;
}

json step_json(const HistoryStep& step) {
  json events = json::array();
  for (const EventEntry& event : step.events) events.push_back(event_json(event));
  return {{"rev", step.rev},
          {"seq", optional(step.seq)},
          {"stamp", optional(step.stamp)},
          {"until_rev", optional(step.until_rev)},
          {"state", step.state},
          {"label", step.label},
          {"color", optional(step.color)},
          {"material", optional(step.material)},
          {"description", optional(step.description)},
          {"room", place_name(step.room)},
          {"surface", place_name(step.surface)},
          {"min", step.box ? point(step.box->min) : json()},
          {"max", step.box ? point(step.box->max) : json()},
          {"events", std::move(events)}};
}

// ---- tables ----

std::size_t display_width(const std::string& text) {
  std::size_t width = 0;
  for (unsigned char c : text) width += (c & 0xC0) != 0x80;
  return width;
}

std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string vec(const Eigen::Vector3d& p) {
  return "[" + fixed(p.x(), 2) + ", " + fixed(p.y(), 2) + ", " + fixed(p.z(), 2) + "]";
}

std::string place_cell(const std::optional<PlaceRef>& place) {
  return place ? place->display() : "-";
}

std::string when(const std::optional<std::int64_t>& seq, const std::optional<double>& stamp) {
  std::string out = seq ? "seq " + std::to_string(*seq) : "";
  if (stamp) out += (out.empty() ? "" : ", ") + format_stamp(*stamp);
  return out;
}

std::string revision_line(const RevisionRef& ref) {
  const std::string frame = when(ref.seq, ref.stamp);
  return "revision " + std::to_string(ref.revision) +
         (frame.empty() ? " (before any frame)" : " (" + frame + ")");
}

std::string node_title(const NodeHit& hit) {
  std::string title = "#" + std::to_string(hit.id) + " " + hit.label;
  if (hit.name && *hit.name != hit.label) title += " \"" + *hit.name + "\"";
  return title + " (" + hit.layer + ", " + hit.state + ", score " + fixed(hit.score, 3) + ")";
}

std::string observation_line(const ObservationRef& o) {
  std::string line = "detection " + std::to_string(o.det_index) + " \"" + o.label + "\"";
  if (o.score) line += ", LSF " + fixed(*o.score, 3);
  std::vector<std::pair<const char*, std::optional<double>>> parts = {
      {"label", o.s_label},
      {"colour", o.s_colour},
      {"material", o.s_material},
      {"description", o.s_description}};
  std::string components;
  for (const auto& [name, value] : parts) {
    if (!value) continue;
    components += (components.empty() ? "" : ", ") + std::string(name) + " " + fixed(*value, 3);
  }
  if (!components.empty()) line += " (" + components + ")";
  return line;
}

std::string event_cell(const std::vector<EventEntry>& events) {
  std::string out;
  for (const EventEntry& event : events)
    out += (out.empty() ? "" : "; ") + event.kind + ": " + event.reason;
  return out.empty() ? "-" : out;
}

std::string nodes_table(const Answer& answer) {
  bool distances = false;
  for (const NodeHit& hit : answer.results) distances = distances || hit.distance.has_value();
  std::vector<std::string> header = {"id", "label", "score", "state", "room", "surface"};
  if (distances) header.push_back("distance");
  header.insert(header.end(), {"min", "max"});
  std::vector<std::vector<std::string>> rows;
  for (const NodeHit& hit : answer.results) {
    std::vector<std::string> row = {
        std::to_string(hit.id),
        hit.name && *hit.name != hit.label ? hit.label + " \"" + *hit.name + "\"" : hit.label,
        fixed(hit.score, 3),
        hit.state,
        place_cell(hit.room),
        place_cell(hit.surface)};
    if (distances) row.push_back(hit.distance ? fixed(*hit.distance, 2) + " m" : "-");
    row.push_back(vec(hit.box.min));
    row.push_back(vec(hit.box.max));
    rows.push_back(std::move(row));
  }
  return render_table(header, rows, "");
}

std::string history_block(const NodeHistory& history) {
  std::string out = node_title(history.node) + "\n";
  std::vector<std::vector<std::string>> rows;
  for (const HistoryStep& step : history.steps) {
    rows.push_back({std::to_string(step.rev), step.seq ? std::to_string(*step.seq) : "-",
                    step.stamp ? format_stamp(*step.stamp) : "-", step.state, place_cell(step.room),
                    place_cell(step.surface), step.box ? vec(step.box->min) : "-",
                    step.box ? vec(step.box->max) : "-", event_cell(step.events)});
  }
  return out + render_table({"rev", "seq", "time", "state", "room", "surface", "min", "max", "why"},
                            rows, "  ");
}

std::string audit_block(const NodeAudit& audit) {
  std::string out = node_title(audit.node) + "\n";
  if (audit.events.empty()) out += "  no such event\n";
  for (const EventEntry& event : audit.events) {
    const std::string frame = when(event.seq, event.stamp);
    out += "  revision " + std::to_string(event.rev) + (frame.empty() ? "" : " (" + frame + ")") +
           ": " + event.kind + ": " + event.reason + "\n";
    if (event.observation) out += "    " + observation_line(*event.observation) + "\n";
    if (!event.details.is_null()) out += "    details " + event.details.dump() + "\n";
  }
  return out;
}

std::string changes_table(const Answer& answer) {
  std::vector<std::vector<std::string>> rows;
  for (const ChangeEntry& change : answer.changes) {
    const EventEntry& event = change.event;
    rows.push_back({std::to_string(event.rev), event.seq ? std::to_string(*event.seq) : "-",
                    std::to_string(change.node_id),
                    change.name && *change.name != change.label
                        ? change.label + " \"" + *change.name + "\""
                        : change.label,
                    event.kind, change.box ? vec(change.box->min) : "-",
                    change.box ? vec(change.box->max) : "-", event.reason});
  }
  return render_table({"rev", "seq", "node", "label", "kind", "min", "max", "reason"}, rows, "");
}

std::string plural(std::size_t count, const char* word) {
  return std::to_string(count) + " " + word + (count == 1 ? "" : "s");
}

}  // namespace

std::string render_table(const std::vector<std::string>& header,
                         const std::vector<std::vector<std::string>>& rows,
                         const std::string& indent) {
  // Cells as printed: a stored text's control characters shown, never sent to the terminal.
  std::vector<std::vector<std::string>> cells_of;
  cells_of.reserve(rows.size() + 1);
  const auto print = [&](const std::vector<std::string>& row) {
    std::vector<std::string>& printed = cells_of.emplace_back();
    for (const std::string& cell : row) printed.push_back(text::printable(cell));
  };
  print(header);
  for (const auto& row : rows) print(row);
  std::vector<std::size_t> widths(header.size(), 0);
  for (const auto& row : cells_of)
    for (std::size_t i = 0; i < row.size() && i < widths.size(); ++i)
      widths[i] = std::max(widths[i], display_width(row[i]));
  std::string out;
  for (const auto& cells : cells_of) {
    std::string text = indent;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      text += cells[i];
      if (i + 1 < cells.size() && i < widths.size())
        text += std::string(widths[i] - display_width(cells[i]) + 2, ' ');
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out += text + "\n";
  }
  return out;
}

std::string format_stamp(double unix_seconds) {
  const double whole = std::floor(unix_seconds);
  const auto seconds = static_cast<std::int64_t>(whole);
  std::int64_t days = seconds / 86400;
  std::int64_t rest = seconds % 86400;
  if (rest < 0) rest += 86400, days -= 1;
  // H. Hinnant's civil_from_days.
  days += 719468;
  const std::int64_t era = (days >= 0 ? days : days - 146096) / 146097;
  const auto day_of_era = static_cast<unsigned>(days - era * 146097);
  const unsigned year_of_era =
      (day_of_era - day_of_era / 1460 + day_of_era / 36524 - day_of_era / 146096) / 365;
  const unsigned day_of_year =
      day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
  const unsigned mp = (5 * day_of_year + 2) / 153;
  const unsigned day = day_of_year - (153 * mp + 2) / 5 + 1;
  const unsigned month = mp < 10 ? mp + 3 : mp - 9;
  const std::int64_t year = static_cast<std::int64_t>(year_of_era) + era * 400 + (month <= 2);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%04lld-%02u-%02uT%02d:%02d:%02d",
                static_cast<long long>(year), month, day, static_cast<int>(rest / 3600),
                static_cast<int>(rest / 60 % 60), static_cast<int>(rest % 60));
  std::string out = buffer;
  const double fraction = unix_seconds - whole;
  if (fraction > 5e-4) {
    std::string digits = fixed(fraction, 3).substr(1);  // ".250"
    while (digits.back() == '0') digits.pop_back();
    if (digits != ".") out += digits;
  }
  return out + "Z";
}

json to_json(const Answer& answer) {
  json out = {{"query", answer.query},
              {"canonical", answer.canonical},
              {"form", to_string(answer.form)},
              {"scorer", answer.scorer},
              {"revision", answer.revision.revision},
              {"seq", optional(answer.revision.seq)},
              {"stamp", optional(answer.revision.stamp)}};
  json results = json::array();
  switch (answer.form) {
    case Form::kLocate:
    case Form::kList:
    case Form::kCount:
    case Form::kAsk:
      for (const NodeHit& hit : answer.results) results.push_back(node_json(hit));
      if (answer.count) out["count"] = *answer.count;
      if (answer.yes) out["yes"] = *answer.yes;
      break;
    case Form::kHistory:
      for (const NodeHistory& history : answer.histories) {
        json node = node_json(history.node);
        node["history"] = json::array();
        for (const HistoryStep& step : history.steps) node["history"].push_back(step_json(step));
        results.push_back(std::move(node));
      }
      break;
    case Form::kWhy:
      out["why"] = to_string(answer.why);
      for (const NodeAudit& audit : answer.audits) {
        json node = node_json(audit.node);
        node["events"] = json::array();
        for (const EventEntry& event : audit.events) node["events"].push_back(event_json(event));
        results.push_back(std::move(node));
      }
      break;
    case Form::kChanges:
      out["since"] = {{"revision", answer.since->revision},
                      {"seq", optional(answer.since->seq)},
                      {"stamp", optional(answer.since->stamp)}};
      for (const ChangeEntry& change : answer.changes) {
        json entry = event_json(change.event);
        entry["node"] = {{"id", change.node_id},
                         {"label", change.label},
                         {"name", optional(change.name)},
                         {"layer", change.layer}};
        entry["state"] = optional(change.state);
        entry["min"] = change.box ? point(change.box->min) : json();
        entry["max"] = change.box ? point(change.box->max) : json();
        results.push_back(std::move(entry));
      }
      break;
  }
  out["results"] = std::move(results);
  if (!answer.anchors.empty()) {
    json anchors = json::array();
    for (const NodeHit& anchor : answer.anchors)
      anchors.push_back({{"id", anchor.id},
                         {"label", anchor.label},
                         {"name", optional(anchor.name)},
                         {"layer", anchor.layer},
                         {"score", round3(anchor.score)}});
    out["anchors"] = std::move(anchors);
  }
  json unmatched = json::array();
  for (const UnmatchedWord& word : answer.unmatched)
    unmatched.push_back({{"word", word.word},
                         {"suggestion", word.suggestion.empty() ? json() : json(word.suggestion)}});
  out["unmatched"] = std::move(unmatched);
  if (!answer.notes.empty()) out["notes"] = answer.notes;
  return out;
}

std::string to_table(const Answer& answer) {
  std::string out = revision_line(answer.revision);
  switch (answer.form) {
    case Form::kLocate:
    case Form::kList:
    case Form::kCount:
    case Form::kAsk:
      if (answer.count) {
        out += ": count " + std::to_string(*answer.count) + "\n";
      } else if (answer.yes) {
        out += std::string(": ") + (*answer.yes ? "yes" : "no") + ", " +
               plural(answer.results.size(), "result") + "\n";
      } else {
        out += ": " + plural(answer.results.size(), "result") + "\n";
      }
      if (!answer.results.empty()) out += nodes_table(answer);
      break;
    case Form::kHistory:
      out += ": history of " + plural(answer.histories.size(), "node") + "\n";
      for (const NodeHistory& history : answer.histories) out += history_block(history);
      break;
    case Form::kWhy:
      out += ": why " + std::string(to_string(answer.why)) + ", " +
             plural(answer.audits.size(), "node") + "\n";
      for (const NodeAudit& audit : answer.audits) out += audit_block(audit);
      break;
    case Form::kChanges:
      out += ": " + plural(answer.changes.size(), "change") + " since revision " +
             std::to_string(answer.since->revision) + "\n";
      if (!answer.changes.empty()) out += changes_table(answer);
      break;
  }
  if (!answer.anchors.empty()) {
    std::string anchors;
    for (const NodeHit& anchor : answer.anchors) {
      anchors += (anchors.empty() ? "" : ", ") + ("#" + std::to_string(anchor.id) + " ") +
                 (anchor.name ? *anchor.name : anchor.label) + " (" + fixed(anchor.score, 3) + ")";
    }
    out += "place read as: " + anchors + "\n";
  }
  for (const NodeHit& hit : answer.results) {
    if (!hit.removal) continue;
    out += "note: #" + std::to_string(hit.id) + " " + hit.label + " was removed at revision " +
           std::to_string(hit.removal->revision) +
           (hit.removal->seq ? " (seq " + std::to_string(*hit.removal->seq) + ")" : "") + ": " +
           hit.removal->reason;
    if (hit.surface || hit.room)
      out += "; last seen " + std::string(hit.surface ? "on " : "in ") +
             (hit.surface ? hit.surface : hit.room)->display();
    out += "\n";
  }
  for (const std::string& note : answer.notes) out += "note: " + note + "\n";
  for (const UnmatchedWord& word : answer.unmatched) {
    out += "note: no node fits the word '" + word.word + "'" +
           (word.suggestion.empty() ? "" : " (did you mean '" + word.suggestion + "'?)") + "\n";
  }
  return text::printable(out, /*keep_newlines=*/true);
}

}  // namespace lost3dsg::query
