#include "query/ast.h"

#include <charconv>

namespace lost3dsg::query {

namespace {

//! Shortest fixed-point text that reads back to the same double ("0.5", "300", "1765650000.25").
std::string format_number(double value) {
  char buffer[400];
  auto result = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed);
  return std::string(buffer, result.ptr);
}

const char* why_word(WhyKind kind) {
  switch (kind) {
    case WhyKind::kSpawn:
      return "spawned";
    case WhyKind::kUpdate:
      return "updated";
    case WhyKind::kMove:
      return "moved";
    case WhyKind::kUncertain:
      return "uncertain";
    case WhyKind::kRecover:
      return "recovered";
    case WhyKind::kRemove:
      return "removed";
    case WhyKind::kReparent:
      return "reparented";
  }
  return "removed";
}

void append(std::string& out, const std::string& part) {
  if (part.empty()) return;
  if (!out.empty()) out += ' ';
  out += part;
}

//! "revision 12", "seq 40", "2026-12-13T10:00Z", "time 1765650000", "300 seconds ago", "head".
std::string reference(const TimeRef& time) {
  switch (time.kind) {
    case TimeRef::Kind::kHead:
      return "head";
    case TimeRef::Kind::kRevision:
      return "revision " + std::to_string(time.number);
    case TimeRef::Kind::kSeq:
      return "seq " + std::to_string(time.number);
    case TimeRef::Kind::kStamp:
      return time.text.find('-') != std::string::npos ? time.text : "time " + time.text;
    case TimeRef::Kind::kAgo:
      return format_number(time.seconds) + " seconds ago";
  }
  return "head";
}

}  // namespace

bool Phrase::empty() const {
  return words.empty() && node_class == NodeClass::kUnspecified && state == StateFilter::kAny &&
         !place;
}

const char* to_string(NodeClass node_class) {
  switch (node_class) {
    case NodeClass::kUnspecified:
      return "";
    case NodeClass::kThing:
      return "thing";
    case NodeClass::kObject:
      return "object";
    case NodeClass::kSurface:
      return "surface";
    case NodeClass::kRoom:
      return "room";
  }
  return "";
}

const char* to_string(StateFilter state) {
  switch (state) {
    case StateFilter::kAny:
      return "";
    case StateFilter::kPersistent:
      return "persistent";
    case StateFilter::kUncertain:
      return "uncertain";
  }
  return "";
}

const char* to_string(Relation relation) {
  switch (relation) {
    case Relation::kOn:
      return "on";
    case Relation::kIn:
      return "in";
    case Relation::kNear:
      return "near";
    case Relation::kWithin:
      return "within";
    case Relation::kUnder:
      return "under";
    case Relation::kAbove:
      return "above";
  }
  return "near";
}

const char* to_string(Form form) {
  switch (form) {
    case Form::kLocate:
      return "locate";
    case Form::kList:
      return "list";
    case Form::kCount:
      return "count";
    case Form::kHistory:
      return "history";
    case Form::kChanges:
      return "changes";
    case Form::kWhy:
      return "why";
    case Form::kAsk:
      return "ask";
  }
  return "locate";
}

const char* to_string(WhyKind kind) {
  switch (kind) {
    case WhyKind::kSpawn:
      return "spawn";
    case WhyKind::kUpdate:
      return "update";
    case WhyKind::kMove:
      return "move";
    case WhyKind::kUncertain:
      return "uncertain";
    case WhyKind::kRecover:
      return "recover";
    case WhyKind::kRemove:
      return "remove";
    case WhyKind::kReparent:
      return "reparent";
  }
  return "remove";
}

std::string to_string(const Phrase& phrase) {
  std::string out = to_string(phrase.state);
  for (std::size_t i = 0; i < phrase.detail_begin && i < phrase.words.size(); ++i)
    append(out, phrase.words[i].text);
  append(out, to_string(phrase.node_class));
  if (phrase.detail_begin < phrase.words.size()) {
    append(out, "with");
    for (std::size_t i = phrase.detail_begin; i < phrase.words.size(); ++i)
      append(out, phrase.words[i].text);
  }
  if (phrase.place) {
    const Place& place = *phrase.place;
    if (place.relation == Relation::kWithin) {
      append(out, "within " + format_number(place.distance) + " m of");
    } else {
      append(out, to_string(place.relation));
    }
    append(out, to_string(place.anchor));
  }
  return out;
}

std::string to_string(const TimeRef& time) {
  return time.kind == TimeRef::Kind::kAgo ? reference(time) : "at " + reference(time);
}

std::string to_string(const Query& query) {
  std::string out;
  const Phrase& subject = query.subject;
  switch (query.form) {
    case Form::kLocate: {
      const bool place_only = subject.words.empty() &&
                              subject.node_class == NodeClass::kUnspecified &&
                              subject.state == StateFilter::kAny && subject.place;
      out = place_only ? "what is " : "where is ";
      out += to_string(subject);
      break;
    }
    case Form::kList:
      out = "list " + to_string(subject);
      break;
    case Form::kCount:
      out = "how many " + to_string(subject) + " are there";
      break;
    case Form::kAsk:
      out = "is there " + to_string(subject);
      break;
    case Form::kHistory:
      out = "history of " + to_string(subject);
      break;
    case Form::kWhy:
      out = "why was " + to_string(subject) + " " + why_word(query.why);
      break;
    case Form::kChanges:
      if (!query.since) {
        out = "changes";
      } else if (query.at) {
        out = "changes between " + reference(*query.since) + " and " + reference(*query.at);
        return out;
      } else {
        out = "changes since " + reference(*query.since);
        return out;
      }
      break;
  }
  if (query.at) append(out, to_string(*query.at));
  return out;
}

}  // namespace lost3dsg::query
