#include "query/parser.h"

#include <algorithm>
#include <array>
#include <initializer_list>
#include <string>

#include "query/lexer.h"

namespace lost3dsg::query {

namespace {

using Words = std::initializer_list<std::string_view>;

bool one_of(std::string_view word, Words words) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

// Words the grammar gives a meaning to (docs/query-language.md, "Vocabulary").
const Words kFillers = {"the",  "a",     "an",    "some",   "any", "all",   "every", "each",
                        "my",   "our",   "your",  "his",    "her", "their", "its",   "this",
                        "that", "these", "those", "please", "of",  "me",    "to"};
const Words kWith = {"with", "having", "has", "have", "showing"};
const Words kBe = {"is", "are", "was", "were"};
const Words kRevisionWords = {"revision", "rev"};
const Words kSeqWords = {"seq", "sequence", "frame"};
const Words kHeadWords = {"head", "now", "present", "latest"};
// Words that start a time before "seq N" or "revision N": every word a place "in" may be said
// with, since the canonical text writes them all "in" ("within seq 1" would read back as a time).
const Words kDuring = {"in", "during", "inside", "into", "within"};
// Parts of a thing: after "with", "on the bottom", "near the top", "in it" and "inside" say
// where a detail is on the thing ("with a barcode sticker on the bottom"), not where the thing
// is; so does a relation before a colour ("a name written in black marker").
const Words kParts = {"top",   "bottom", "side",  "sides",  "front", "back",   "lid", "edge",
                      "rim",   "neck",   "base",  "handle", "cover", "inside", "end", "corner",
                      "spine", "left",   "right", "middle", "it",    "them"};
const Words kForms = {"where", "what",    "find",    "locate", "list", "show", "how",
                      "count", "history", "changes", "why",    "is",   "are"};

struct Unit {
  std::string_view word;
  double factor;
};
constexpr std::array<Unit, 13> kLengthUnits = {{{"m", 1},
                                                {"metre", 1},
                                                {"metres", 1},
                                                {"meter", 1},
                                                {"meters", 1},
                                                {"cm", 0.01},
                                                {"centimetre", 0.01},
                                                {"centimetres", 0.01},
                                                {"centimeter", 0.01},
                                                {"centimeters", 0.01},
                                                {"mm", 0.001},
                                                {"millimetre", 0.001},
                                                {"millimetres", 0.001}}};
constexpr std::array<Unit, 19> kTimeUnits = {{{"s", 1},
                                              {"sec", 1},
                                              {"secs", 1},
                                              {"second", 1},
                                              {"seconds", 1},
                                              {"min", 60},
                                              {"mins", 60},
                                              {"minute", 60},
                                              {"minutes", 60},
                                              {"h", 3600},
                                              {"hr", 3600},
                                              {"hrs", 3600},
                                              {"hour", 3600},
                                              {"hours", 3600},
                                              {"day", 86400},
                                              {"days", 86400},
                                              {"week", 604800},
                                              {"weeks", 604800},
                                              {"d", 86400}}};
constexpr std::array<std::string_view, 13> kNumberWords = {
    "zero",  "one",   "two",  "three", "four",   "five",  "six",
    "seven", "eight", "nine", "ten",   "eleven", "twelve"};

template <std::size_t N>
const Unit* find_unit(const std::array<Unit, N>& units, std::string_view word) {
  for (const Unit& unit : units)
    if (unit.word == word) return &unit;
  return nullptr;
}

std::optional<double> number_word(std::string_view word) {
  if (word == "a" || word == "an") return 1.0;
  for (std::size_t i = 0; i < kNumberWords.size(); ++i)
    if (kNumberWords[i] == word) return static_cast<double>(i);
  return std::nullopt;
}

//! A few common colour words, enough to tell "written in black marker" from "in the kitchen".
bool colour_word(std::string_view word) {
  return one_of(word, {"black", "white", "red", "blue", "green", "yellow", "grey", "gray", "brown",
                       "pink", "orange", "purple", "silver", "gold"});
}

std::optional<NodeClass> class_word(std::string_view word) {
  if (one_of(word, {"thing", "things", "item", "items", "stuff", "something", "anything",
                    "everything", "one", "ones"}))
    return NodeClass::kThing;
  if (one_of(word, {"object", "objects"})) return NodeClass::kObject;
  if (one_of(word, {"surface", "surfaces", "support", "supports"})) return NodeClass::kSurface;
  if (one_of(word, {"room", "rooms"})) return NodeClass::kRoom;
  return std::nullopt;
}

std::optional<StateFilter> state_word(std::string_view word) {
  if (word == "uncertain") return StateFilter::kUncertain;
  if (one_of(word, {"persistent", "certain", "confirmed"})) return StateFilter::kPersistent;
  return std::nullopt;
}

struct KindWord {
  std::string_view word;
  WhyKind kind;
};
constexpr std::array<KindWord, 32> kWhyKinds = {{
    {"removed", WhyKind::kRemove},      {"deleted", WhyKind::kRemove},
    {"gone", WhyKind::kRemove},         {"missing", WhyKind::kRemove},
    {"disappear", WhyKind::kRemove},    {"disappeared", WhyKind::kRemove},
    {"lost", WhyKind::kRemove},         {"pruned", WhyKind::kRemove},
    {"uncertain", WhyKind::kUncertain}, {"doubtful", WhyKind::kUncertain},
    {"unsure", WhyKind::kUncertain},    {"moved", WhyKind::kMove},
    {"move", WhyKind::kMove},           {"relocated", WhyKind::kMove},
    {"updated", WhyKind::kUpdate},      {"update", WhyKind::kUpdate},
    {"changed", WhyKind::kUpdate},      {"change", WhyKind::kUpdate},
    {"spawned", WhyKind::kSpawn},       {"spawn", WhyKind::kSpawn},
    {"created", WhyKind::kSpawn},       {"added", WhyKind::kSpawn},
    {"appear", WhyKind::kSpawn},        {"appeared", WhyKind::kSpawn},
    {"new", WhyKind::kSpawn},           {"found", WhyKind::kSpawn},
    {"recovered", WhyKind::kRecover},   {"recover", WhyKind::kRecover},
    {"restored", WhyKind::kRecover},    {"back", WhyKind::kRecover},
    {"reparented", WhyKind::kReparent}, {"reparent", WhyKind::kReparent},
}};

std::optional<WhyKind> why_kind(std::string_view word) {
  for (const KindWord& entry : kWhyKinds)
    if (entry.word == word) return entry.kind;
  return std::nullopt;
}

const Words kWhyAuxiliaries = {"marked", "become", "became", "get",       "got",
                               "been",   "being",  "made",   "considered"};

// Words that end a phrase in a given form (besides places, times and the end of the query).
using Stops = bool (*)(std::string_view word);
bool no_stops(std::string_view) { return false; }
bool be_stops(std::string_view word) { return one_of(word, kBe); }
bool count_stops(std::string_view word) {
  return one_of(word, {"is", "are", "was", "were", "there", "exist", "exists", "do", "does"});
}
bool still_stops(std::string_view word) { return word == "still"; }
bool went_stops(std::string_view word) { return one_of(word, {"go", "went", "end"}); }
bool why_stops(std::string_view word) {
  return why_kind(word).has_value() || one_of(word, kWhyAuxiliaries);
}

//! The nearest of `candidates` to `word` if close enough to be a misspelling, else empty.
template <typename Range>
std::string_view nearest_in(std::string_view word, const Range& candidates) {
  std::string_view best;
  std::size_t best_distance = std::string_view::npos;
  for (std::string_view candidate : candidates) {
    const std::size_t distance = edit_distance(word, candidate);
    if (distance < best_distance) best = candidate, best_distance = distance;
  }
  const std::size_t allowed = std::max<std::size_t>(1, std::min(word.size(), best.size()) / 3);
  return best_distance <= allowed ? best : std::string_view();
}
std::string_view nearest(std::string_view word, Words candidates) {
  return nearest_in(word, candidates);
}

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text), tokens_(tokenize(text)) {}

  TimeRef parse_bare_time() {
    TimeRef time;
    if (peek().kind == TokenKind::kNumber && !ago_ahead()) {
      time.kind = TimeRef::Kind::kRevision;
      time.span = peek().span;
      time.number = expect_integer("revision");
    } else {
      time = parse_reference("the time");
    }
    while (peek().kind == TokenKind::kEnd && !peek().text.empty()) advance();
    if (!(peek().kind == TokenKind::kEnd && peek().text.empty()))
      fail("unexpected " + describe(peek()) + " after the time", peek().span);
    return time;
  }

  // "where is X", "where X is", "where did X go", after the first word `word`.
  void parse_where(Query& query, const std::string& word) {
    advance();
    query.form = Form::kLocate;
    if (word == "where" && peek_word_in({"did", "does", "do"})) {
      parse_where_did(query);
    } else if (word == "where" && !peek_word_in(kBe)) {
      // "(tell me) where the hammer is": the verb comes last.
      const Span verb{peek().span.offset, 0};
      query.subject = parse_subject(be_stops, "where is", "where is the red hammer");
      if (!peek_word_in(kBe)) fail("expected 'is' or 'was' here", verb, replace(verb, "is"));
      advance();
    } else {
      if (word == "where") advance();
      query.subject = parse_subject(no_stops, "where is", "where is the red hammer");
    }
  }

  // "list X", "show me the history of X", "list changes since ...", after "list" or "show".
  void parse_list(Query& query) {
    advance();
    // Fillers never start a phrase's meaning: "show me the history of", "list all changes".
    while (peek_word_in(kFillers)) advance();
    // "history" starts the history form only as "history of/for": "list history object" is a
    // list (its canonical text must read back the same, found by the fuzzer). Words the
    // canonical text drops or moves are looked past: "list history a for x" is x's history,
    // and "list surfaces history for x" is refused (its canonical text puts the kind last).
    // A state word before the form word stays first in the canonical text: a list.
    std::size_t form_at = 0;
    while (dropped_or_moved_back(form_at)) ++form_at;
    const bool history =
        peek_word("history", form_at) && word_past_movable({"of", "for"}, form_at + 1);
    const bool changes = peek_word("changes", form_at) && changes_clause_ahead(form_at + 1);
    if ((history || changes) && form_at > 0) {
      fail("'" + peek().text + "' before '" + peek(form_at).text +
               "' reads as neither a list nor " + (history ? "a history" : "changes") +
               ": put the kind after it",
           peek().span, history ? "history of the " + peek().text : std::string());
    }
    if (history) {
      parse_history(query);
    } else if (changes) {
      advance();
      parse_changes(query);
    } else {
      query.form = Form::kList;
      query.subject = parse_subject(no_stops, "list", "list objects");
    }
  }

  // What may follow any form: time clauses, a place after the time, "please"; then the end.
  void parse_ending(Query& query) {
    parse_time_clauses(query);
    // A place may also follow the time: "where was the mug at revision 3 on the desk".
    if (query.at && relation_ahead() &&
        (query.form == Form::kLocate || query.form == Form::kList || query.form == Form::kCount ||
         query.form == Form::kHistory)) {
      parse_trailing_place(query.subject, query.form == Form::kCount ? count_stops : no_stops);
      parse_time_clauses(query);
    }
    if (query.form == Form::kChanges && !query.since && !query.at)
      fail("expected since, between or at after 'changes'", peek().span,
           "changes since revision <n>");
    while (accept("please")) {
    }
    while (peek().kind == TokenKind::kEnd && !peek().text.empty()) advance();
    const Token& rest = peek();
    if (!(rest.kind == TokenKind::kEnd && rest.text.empty())) {
      if (rest.kind == TokenKind::kEnd)
        fail("'" + rest.text + "' may only end the query", rest.span);
      fail("unexpected " + describe(rest) + " after the end of the query", rest.span,
           rest.kind == TokenKind::kNumber ? replace(Span{rest.span.offset, 0}, "at revision")
                                           : std::string());
    }
  }

  Query parse_query() {
    Query query;
    skip_politeness();
    const Token& first = peek();
    if (first.kind != TokenKind::kWord) {
      fail(first.kind == TokenKind::kEnd && first.text.empty()
               ? "empty query"
               : "a query starts with where, what, find, list, how many, history, changes or why",
           first.span, "where is <thing>");
    }
    const std::string word = first.text;
    if (word == "where" || word == "where's" || word == "wheres") {
      parse_where(query, word);
    } else if (one_of(word, {"find", "locate", "search", "look"})) {
      advance();
      if (word == "search" || word == "look") accept("for");
      query.form = Form::kLocate;
      query.subject = parse_subject(no_stops, word, "find the red hammer");
    } else if (word == "what" || word == "what's" || word == "whats") {
      advance();
      parse_what(query, word != "what");
    } else if (word == "list" || word == "show") {
      parse_list(query);
    } else if (word == "how") {
      advance();
      if (!accept("many") && !accept("much"))
        fail("expected 'many' after 'how'", peek().span, replace(peek().span, "many"));
      parse_count(query);
    } else if (word == "count") {
      advance();
      parse_count(query);
    } else if (word == "history") {
      parse_history(query);
    } else if (word == "changes" || word == "changed") {
      advance();
      parse_changes(query);
    } else if (word == "why") {
      advance();
      parse_why(query);
    } else if (word == "is" || word == "are") {
      parse_ask(query);
    } else {
      unknown_start(first);
    }
    parse_ending(query);
    return query;
  }

 private:
  // ---- tokens ----
  const Token& peek(std::size_t ahead = 0) const {
    return tokens_[std::min(position_ + ahead, tokens_.size() - 1)];
  }
  void advance() {
    if (position_ + 1 < tokens_.size()) ++position_;
  }
  bool peek_word(std::string_view word, std::size_t ahead = 0) const {
    return peek(ahead).kind == TokenKind::kWord && peek(ahead).text == word;
  }
  bool peek_word_in(Words words, std::size_t ahead = 0) const {
    return peek(ahead).kind == TokenKind::kWord && one_of(peek(ahead).text, words);
  }
  bool accept(std::string_view word) {
    if (!peek_word(word)) return false;
    advance();
    return true;
  }
  std::size_t end_of_previous() const {
    if (position_ == 0) return 0;
    const Span span = tokens_[position_ - 1].span;
    return span.offset + span.length;
  }

  [[noreturn]] void fail(const std::string& message, Span span, std::string suggestion = {}) const {
    throw QueryError(message, span, std::move(suggestion));
  }
  std::string describe(const Token& token) const {
    switch (token.kind) {
      case TokenKind::kWord:
        return "word '" + token.text + "'";
      case TokenKind::kNumber:
        return "number " + token.text;
      case TokenKind::kTimestamp:
        return "time " + token.text;
      case TokenKind::kEnd:
        return token.text.empty() ? "end of query" : "'" + token.text + "'";
    }
    return "'" + token.text + "'";
  }
  //! The query text with `span` replaced by `replacement` (a corrected query to suggest).
  std::string replace(Span span, std::string_view replacement) const {
    std::string out(text_.substr(0, span.offset));
    std::string tail(text_.substr(std::min(text_.size(), span.offset + span.length)));
    if (span.length == 0) {
      if (!out.empty() && out.back() != ' ') out += ' ';
      out += replacement;
      if (!tail.empty() && tail.front() != ' ') out += ' ';
    } else {
      out += replacement;
    }
    return out + tail;
  }

  // ---- politeness and verbs ----
  void skip_politeness() {
    for (;;) {
      if (accept("please")) continue;
      if (peek_word_in({"can", "could", "would", "will"}) && peek_word("you", 1)) {
        advance(), advance();
        continue;
      }
      if (peek_word("tell") && peek_word("me", 1)) {
        advance(), advance();
        continue;
      }
      return;
    }
  }

  void expect_be(std::string_view example) {
    if (peek_word_in(kBe)) {
      advance();
      return;
    }
    const Token& token = peek();
    const std::string_view fix =
        token.kind == TokenKind::kWord ? nearest(token.text, kBe) : std::string_view();
    if (!fix.empty())
      fail("expected 'is' or 'was', not '" + token.text + "'", token.span,
           replace(token.span, fix));
    fail("expected 'is' or 'was' here", Span{token.span.offset, 0},
         token.kind == TokenKind::kEnd ? std::string(example)
                                       : replace(Span{token.span.offset, 0}, "is"));
  }

  [[noreturn]] void unknown_start(const Token& first) const {
    const std::string_view keyword = nearest(first.text, kForms);
    if (!keyword.empty())
      fail("unknown word '" + first.text + "' (a query starts with where, what, find, list, " +
               "how many, history, changes or why)",
           first.span, replace(first.span, keyword));
    // No verb at all ("the red hammer"): most likely a question of where it is.
    fail("unknown word '" + first.text +
             "' (a query starts with where, what, find, list, how many, history, changes or why)",
         first.span, "where is " + std::string(text_));
  }

  // ---- time ----
  std::optional<double> amount_ahead(std::size_t ahead) const {
    const Token& token = peek(ahead);
    if (token.kind == TokenKind::kNumber) return token.number;
    if (token.kind == TokenKind::kWord) return number_word(token.text);
    return std::nullopt;
  }
  bool ago_ahead(std::size_t ahead = 0) const {
    return amount_ahead(ahead) && peek(ahead + 1).kind == TokenKind::kWord &&
           find_unit(kTimeUnits, peek(ahead + 1).text) && peek_word("ago", ahead + 2);
  }
  //! Whether a time clause starts here; phrases end before one.
  //! After "list/show changes": the changes form only if what follows reads as its clause
  //! ("list changes nail" lists objects; its canonical text must read back the same).
  //! Words the canonical text drops or moves are looked past ("list changes a between ..." and
  //! "list changes rooms since ..." are no lists: their canonical texts would read as changes).
  bool changes_clause_ahead(std::size_t ahead) {
    ahead = past_movable(ahead);
    if (peek_word_in({"since", "after", "from", "between"}, ahead)) return true;
    const std::size_t saved = position_;
    position_ = std::min(position_ + ahead, tokens_.size() - 1);
    const bool time = time_clause_ahead();
    position_ = saved;
    return time;
  }

  //! Whether a phrase's canonical text drops the word (a filler) or moves it behind the words
  //! (a class word), so that the word after it may come forward.
  bool dropped_or_moved_back(std::size_t ahead) const {
    const Token& token = peek(ahead);
    return token.kind == TokenKind::kWord &&
           (one_of(token.text, kFillers) || class_word(token.text));
  }
  //! The same, or a state word (the canonical text puts it first): the next word may follow the
  //! form word there.
  bool movable(std::size_t ahead) const {
    return dropped_or_moved_back(ahead) ||
           (peek(ahead).kind == TokenKind::kWord && state_word(peek(ahead).text));
  }
  std::size_t past_movable(std::size_t ahead) const {
    while (movable(ahead)) ++ahead;
    return ahead;
  }
  //! Whether one of `words` comes `ahead` tokens on, past movable words before it.
  bool word_past_movable(Words words, std::size_t ahead) const {
    for (;; ++ahead) {
      if (peek_word_in(words, ahead)) return true;
      if (!movable(ahead)) return false;
    }
  }

  bool time_clause_ahead(std::size_t ahead = 0) const {
    if (peek_word("at", ahead) || (peek_word("as", ahead) && peek_word("of", ahead + 1)))
      return true;
    if (peek_word_in(kDuring, ahead)) {
      // "in the seq 3" is a time as "in seq 3" is: the canonical text drops the filler, so a
      // place's anchor never starts with a time word (found by the fuzzer).
      std::size_t next = ahead + 1;
      while (peek_word_in(kFillers, next)) ++next;
      if ((peek_word_in(kRevisionWords, next) || peek_word_in(kSeqWords, next)) &&
          peek(next + 1).kind == TokenKind::kNumber)
        return true;
    }
    if (peek(ahead).kind == TokenKind::kTimestamp) return true;
    if (peek_word("now", ahead) || peek_word("currently", ahead)) return true;
    return ago_ahead(ahead);
  }

  std::int64_t expect_integer(std::string_view what) {
    const Token& token = peek();
    if (token.kind != TokenKind::kNumber)
      fail("expected a " + std::string(what) + " number here, found " + describe(token),
           token.span);
    if (!token.is_integer)
      fail("a " + std::string(what) + " is a whole number" +
               (token.text.find('.') == std::string::npos ? " (this one is too large)" : ""),
           token.span);
    advance();
    return token.integer;
  }

  TimeRef parse_reference(std::string_view after) {
    TimeRef time;
    const Token& token = peek();
    time.span = token.span;
    if (token.kind == TokenKind::kTimestamp) {
      time.kind = TimeRef::Kind::kStamp;
      time.seconds = token.number;
      time.text = token.text;
      advance();
    } else if (ago_ahead()) {
      time.kind = TimeRef::Kind::kAgo;
      const double amount = *amount_ahead(0);
      advance();
      time.seconds = amount * find_unit(kTimeUnits, peek().text)->factor;
      advance(), advance();
    } else if (peek_word_in(kRevisionWords)) {
      advance();
      time.kind = TimeRef::Kind::kRevision;
      time.number = expect_integer("revision");
    } else if (peek_word_in(kSeqWords)) {
      advance();
      time.kind = TimeRef::Kind::kSeq;
      time.number = expect_integer("seq");
    } else if (peek_word("time")) {
      advance();
      const Token& value = peek();
      if (value.kind != TokenKind::kTimestamp && value.kind != TokenKind::kNumber) {
        fail("expected Unix seconds or 2026-12-13T10:00:00Z after 'time'", value.span);
      }
      time.seconds = value.number;
      time.kind = TimeRef::Kind::kStamp;
      time.text = value.text;
      advance();
    } else if (peek_word_in(kHeadWords)) {
      advance();
      time.kind = TimeRef::Kind::kHead;
    } else {
      const std::string_view fix =
          token.kind == TokenKind::kWord
              ? nearest(token.text, {"revision", "rev", "seq", "sequence", "time", "head"})
              : std::string_view();
      std::string message = "expected revision N, seq N, a time (2026-12-13T10:00:00Z) or " +
                            std::string("N minutes ago after '") + std::string(after) + "'";
      if (token.kind == TokenKind::kNumber) {
        fail(message, token.span, replace(Span{token.span.offset, 0}, "revision"));
      }
      fail(message, token.span, fix.empty() ? std::string() : replace(token.span, fix));
    }
    time.span.length = end_of_previous() - time.span.offset;
    return time;
  }

  TimeRef parse_time_clause() {
    const std::size_t start = peek().span.offset;
    TimeRef time;
    if (peek_word("at")) {
      const Span at = peek().span;
      advance();
      const Token& next = peek();
      const bool time_word = next.kind != TokenKind::kWord || peek_word_in(kRevisionWords) ||
                             peek_word_in(kSeqWords) || peek_word_in(kHeadWords) ||
                             peek_word("time") || ago_ahead();
      if (!time_word &&
          nearest(next.text, {"revision", "rev", "seq", "sequence", "time", "head"}).empty())
        fail(
            "'at' starts a time (at revision N, at seq N, at 2026-12-13T10:00:00Z); for a place "
            "say on, in or near",
            at, replace(at, "near"));
      time = parse_reference("at");
    } else if (peek_word("as")) {
      advance(), advance();
      time = parse_reference("as of");
    } else if (peek_word_in(kDuring)) {
      advance();
      while (peek_word_in(kFillers)) advance();
      time = parse_reference("in");
    } else if (accept("now") || accept("currently")) {
      time.kind = TimeRef::Kind::kHead;
    } else {
      time = parse_reference("the query");
    }
    time.span = Span{start, end_of_previous() - start};
    return time;
  }

  void parse_time_clauses(Query& query) {
    while (time_clause_ahead()) {
      TimeRef time = parse_time_clause();
      if (query.at)
        fail("only one time clause per query ('" +
                 std::string(text_.substr(query.at->span.offset, query.at->span.length)) +
                 "' came first)",
             time.span);
      query.at = time;
    }
  }

  // ---- phrases ----
  bool relation_ahead(std::size_t ahead = 0) const {
    if (peek_word_in(
            {"on", "onto", "upon", "in", "inside", "into", "within", "near", "nearby", "beside",
             "by", "under", "below", "beneath", "underneath", "above", "over", "atop"},
            ahead))
      return true;
    return peek_word_in({"next", "close"}, ahead) && peek_word("to", ahead + 1);
  }

  //! Whether a place, not a time clause ("in seq 2"), starts here.
  bool place_ahead() const { return relation_ahead() && !time_clause_ahead(); }

  //! Whether the relation word here names a part of the thing ("on the bottom", "near the
  //! top", "inside" ending the phrase, "in" before the thing's place as in "with cables in under
  //! the desk"): in a details clause it is a detail.
  bool part_ahead(Stops stops) const {
    std::size_t ahead = 1;
    if (peek_word("next") || peek_word("close") || (peek_word("on") && peek_word("top", 1)))
      ++ahead;
    if (peek_word("of", ahead) || peek_word("to", ahead)) ++ahead;
    while (peek_word_in(kFillers, ahead) || peek_word_in({"one", "two"}, ahead)) ++ahead;
    const Token& next = peek(ahead);
    // A relation word that ends the query is a detail ("with a crack inside", "with tion near
    // to"): whatever fillers stood between, which the canonical text drops (found by the fuzzer).
    if (next.kind == TokenKind::kEnd) return true;
    // So is one before the word that ends the phrase: the canonical text of a count writes its
    // details before "are there" ("how many mugs with on are there", found by the fuzzer).
    if (next.kind == TokenKind::kWord && stops(next.text)) return true;
    // ... or before a time clause, which the canonical text writes as "at ..." ("with in inside
    // seq 2" is the detail "in" at seq 2, found by the fuzzer).
    if (time_clause_ahead(ahead)) return true;
    // A relation word right before another is a detail too: the canonical text writes "inside"
    // as "in", which is no part, so "with in inside the box" must read as "with in in the box"
    // does (found by the fuzzer).
    // So is one before "next" or "close" without their "to": the canonical text drops that "to"
    // when "next to" is itself a detail ("with in next to" prints "with in next", found by the
    // fuzzer).
    if (relation_ahead(ahead) || peek_word_in({"next", "close"}, ahead)) return true;
    return peek_word_in(kParts, ahead) || (next.kind == TokenKind::kWord && colour_word(next.text));
  }

  double parse_distance() {
    const Token& token = peek();
    const std::optional<double> amount = amount_ahead(0);
    if (!amount) fail("expected a distance after 'within', e.g. within 1 m of", token.span);
    advance();
    double factor = 1;
    if (peek().kind == TokenKind::kWord) {
      if (const Unit* unit = find_unit(kLengthUnits, peek().text)) {
        factor = unit->factor;
        advance();
      }
    }
    return *amount * factor;
  }

  //! An anchor of "in" whose canonical text starts with "seq N" or "revision N" would read back
  //! as a time: "in object seq 3" prints as "in seq 3 object", "inside seq the 2" as "in seq 2"
  //! (found by the fuzzer). Refused, as no place is named so. The test is on the words the
  //! canonical text prints (query/ast.cpp: state, words, class, details), lexed again.
  void refuse_time_as_anchor(const Place& place, std::string_view relation) const {
    const Phrase& anchor = place.anchor;
    if (place.relation != Relation::kIn || anchor.state != StateFilter::kAny ||
        anchor.detail_begin < 2 || anchor.words.size() < 2)
      return;
    const Word& time = anchor.words[0];
    const Word& number = anchor.words[1];
    if (!one_of(time.text, kRevisionWords) && !one_of(time.text, kSeqWords)) return;
    const std::vector<Token> relexed = tokenize(number.text);
    if (relexed.empty() || relexed.front().kind != TokenKind::kNumber) return;
    const std::string said = time.text + " " + number.text;
    fail("'" + said + "' after '" + std::string(relation) + "' is a time: say 'at " + said + "'",
         Span{time.span.offset, number.span.offset + number.span.length - time.span.offset});
  }

  Place parse_place(Stops stops, int depth) {
    if (depth >= kMaxPlaceDepth)
      fail("too many places in one phrase (at most " + std::to_string(kMaxPlaceDepth) + ")",
           peek().span);
    Place place;
    const Token relation = peek();
    const std::string word = relation.text;
    advance();
    if (one_of(word, {"on", "onto", "upon"})) {
      place.relation = Relation::kOn;
      if (peek_word("top") && peek_word("of", 1)) advance(), advance();
    } else if (one_of(word, {"in", "inside", "into"})) {
      place.relation = Relation::kIn;
    } else if (word == "within") {
      // "within 1 m of" is a distance; "within the kitchen" means in it ("within a metre of"
      // needs the unit to tell the article from the number).
      const bool article = peek_word_in({"a", "an"});
      const bool distance = article ? peek(1).kind == TokenKind::kWord &&
                                          find_unit(kLengthUnits, peek(1).text) != nullptr
                                    : amount_ahead(0).has_value();
      if (distance) {
        place.relation = Relation::kWithin;
        place.distance = parse_distance();
        if (!accept("of") && !accept("from"))
          fail("expected 'of' after the distance", peek().span,
               replace(Span{peek().span.offset, 0}, "of"));
      } else {
        place.relation = Relation::kIn;
      }
    } else if (one_of(word, {"near", "nearby", "beside", "by"})) {
      place.relation = Relation::kNear;
      accept("to");
    } else if (word == "next" || word == "close") {
      advance();  // "to"
      place.relation = Relation::kNear;
    } else if (one_of(word, {"under", "below", "beneath", "underneath"})) {
      place.relation = Relation::kUnder;
    } else {
      place.relation = Relation::kAbove;
    }
    place.anchor = parse_phrase(stops, depth + 1);
    refuse_time_as_anchor(place, word);
    if (place.anchor.empty())
      fail("expected what it is " + word + " after '" + word + "'", Span{peek().span.offset, 0},
           peek().kind == TokenKind::kEnd ? replace(Span{peek().span.offset, 0}, "the table")
                                          : std::string());
    return place;
  }

  Phrase parse_phrase(Stops stops, int depth = 0) {
    Phrase phrase;
    const std::size_t start = peek().span.offset;
    bool in_details = false;
    // A number inside a phrase is a word of it ("the stapler with the LAB 3 label"); only a
    // time clause ("at seq 3", "5 minutes ago") or a distance ("within 1 m of") is not.
    while (peek().kind == TokenKind::kWord || peek().kind == TokenKind::kNumber) {
      if (time_clause_ahead()) break;
      if (peek().kind == TokenKind::kNumber) {
        phrase.words.push_back({peek().text, peek().span});
        advance();
        continue;
      }
      if (relation_ahead() && !(in_details && part_ahead(stops))) {
        phrase.place = std::make_unique<Place>(parse_place(stops, depth));
        break;
      }
      const Token& token = peek();
      const std::string& word = token.text;
      if (stops(word)) break;
      // "ago" only ends a time: as a word of a phrase, the canonical text, which moves a phrase's
      // kind word last ("1 minute thing ago" -> "1 minute ago thing"), could read as a time.
      if (word == "ago") fail("'ago' ends a time, as in '5 minutes ago'", token.span);
      if (one_of(word, kFillers)) {
        advance();
        continue;
      }
      if (one_of(word, kWith)) {
        if (!in_details) phrase.detail_begin = phrase.words.size();
        in_details = true;
        advance();
        continue;
      }
      if (!in_details) {
        if (const std::optional<NodeClass> node_class = class_word(word)) {
          if (phrase.node_class != NodeClass::kUnspecified && phrase.node_class != *node_class)
            fail("a phrase names one kind of node ('" + std::string(to_string(phrase.node_class)) +
                     "' and '" + word + "')",
                 token.span);
          phrase.node_class = *node_class;
          advance();
          continue;
        }
        if (const std::optional<StateFilter> state = state_word(word)) {
          if (phrase.state != StateFilter::kAny && phrase.state != *state)
            fail("a phrase names one state ('" + std::string(to_string(phrase.state)) + "' and '" +
                     word + "')",
                 token.span);
          phrase.state = *state;
          advance();
          continue;
        }
      }
      phrase.words.push_back({word, token.span});
      advance();
    }
    if (!in_details) phrase.detail_begin = phrase.words.size();
    phrase.span = Span{start, std::max(start, end_of_previous()) - start};
    return phrase;
  }

  //! The subject phrase of a form; it must name something.
  Phrase parse_subject(Stops stops, std::string_view after, std::string_view example) {
    Phrase phrase = parse_phrase(stops);
    if (phrase.empty()) {
      const Token& token = peek();
      fail("expected what to look for after '" + std::string(after) + "', found " + describe(token),
           Span{token.span.offset, token.span.length}, std::string(example));
    }
    return phrase;
  }

  //! Parses a place that follows the subject's own words ("how many mugs are there on the
  //! table") and appends it at the innermost end of the subject's chain of places.
  void parse_trailing_place(Phrase& subject, Stops stops) {
    Phrase* end = &subject;
    int depth = 0;
    while (end->place) end = &end->place->anchor, ++depth;
    // The canonical text writes this place right after the phrase's details, where a relation
    // that names a part ("in it", "on the bottom") reads as one more detail ("what with a dent
    // is in it", found by the fuzzer): refused, as it names no place.
    if (end->detail_begin < end->words.size() && part_ahead(stops))
      fail("'" + peek().text + "' here would read as a detail of the thing; name a place (" +
               peek().text + " the box)",
           peek().span);
    end->place = std::make_unique<Place>(parse_place(stops, depth));
  }

  // ---- forms ----
  void parse_what(Query& query, bool contracted) {
    if (!contracted) {
      if (accept("happened")) {
        if (!accept("to")) fail("expected 'to' after 'what happened'", peek().span);
        query.form = Form::kHistory;
        query.subject = parse_subject(no_stops, "what happened to", "what happened to the mug");
        return;
      }
      if (accept("has") || accept("have")) {
        if (!accept("changed"))
          fail("expected 'changed' after 'what has'", peek().span,
               "what has changed since revision <n>");
        parse_changes(query);
        return;
      }
      if (accept("changed") || accept("changes")) {
        parse_changes(query);
        return;
      }
    } else if (accept("changed")) {
      parse_changes(query);
      return;
    }
    query.form = Form::kLocate;
    if (!contracted) {
      if (!peek_word_in(kBe)) {
        // "what red things are on the table": the phrase before the verb names the candidates.
        query.subject = parse_phrase(be_stops);
        if (query.subject.place)
          fail("expected 'is' or 'are' before the place", query.subject.place->anchor.span);
      }
      expect_be("what is on <thing>");
    }
    accept("there");
    if (!relation_ahead()) {
      const Token& token = peek();
      const std::string_view fix = token.kind == TokenKind::kWord
                                       ? nearest(token.text, {"on", "in", "inside", "near", "under",
                                                              "above", "below", "within"})
                                       : std::string_view();
      std::string suggestion = "what is on the table";
      if (!fix.empty()) {
        suggestion = replace(token.span, fix);
      } else if (token.kind == TokenKind::kWord) {
        suggestion = "where is " + std::string(text_.substr(token.span.offset));
      }
      fail(
          "expected on, in, near, under, above or within after 'what is', found " + describe(token),
          token.span, suggestion);
    }
    parse_trailing_place(query.subject, no_stops);
  }

  //! "is there a hammer", "are there any mugs in the kitchen", "is the banana still on the
  //! shelf": does a node fit the phrase, its place included.
  void parse_ask(Query& query) {
    advance();  // "is" / "are"
    accept("there");
    query.form = Form::kAsk;
    query.subject = parse_subject(still_stops, "is there", "is there a hammer");
    // "still" is no word of a phrase in this form: the canonical text drops it, so a place's
    // anchor must not take it ("is the mug still in the box still", found by the fuzzer).
    if (accept("still") && place_ahead()) parse_trailing_place(query.subject, still_stops);
  }

  //! "where did the mug go", "where did I leave the keys": where it is now.
  void parse_where_did(Query& query) {
    advance();  // "did"
    if (peek_word_in({"i", "you", "we", "they", "someone"}) &&
        peek_word_in({"leave", "put", "last", "see", "place", "drop"}, 1)) {
      advance(), advance();
      accept("see");
    }
    query.subject = parse_subject(went_stops, "where did", "where did the mug go");
    if (!accept("go") && !accept("end")) accept("went");
    accept("up");
  }

  void parse_count(Query& query) {
    query.form = Form::kCount;
    query.subject = parse_subject(count_stops, "how many", "how many mugs are there");
    if (peek_word_in(kBe)) {
      advance();
      accept("there");
    } else if (peek_word_in({"exist", "exists"})) {
      advance();
    } else if (peek_word_in({"do", "does"}) && peek_word("you", 1) &&
               peek_word_in({"see", "know"}, 2)) {
      advance(), advance(), advance();
    }
    if (place_ahead()) parse_trailing_place(query.subject, count_stops);
  }

  void parse_history(Query& query) {
    advance();  // "history"
    while (!peek_word_in({"of", "for"}) && peek_word_in(kFillers)) advance();
    if (!accept("of")) accept("for");
    query.form = Form::kHistory;
    query.subject = parse_subject(no_stops, "history of", "history of the hammer");
  }

  void parse_changes(Query& query) {
    query.form = Form::kChanges;
    while (peek_word_in(kFillers)) advance();
    if (accept("since") || accept("after") || accept("from")) {
      query.since = parse_reference("since");
      if (accept("until") || accept("to") || accept("till") || accept("and"))
        query.at = parse_reference("until");
    } else if (accept("between")) {
      query.since = parse_reference("between");
      if (!accept("and"))
        fail("expected 'and' in 'changes between A and B'", peek().span,
             replace(Span{peek().span.offset, 0}, "and"));
      query.at = parse_reference("and");
    } else if (!time_clause_ahead()) {
      const Token& token = peek();
      const std::string_view fix = token.kind == TokenKind::kWord
                                       ? nearest(token.text, {"since", "between", "at"})
                                       : std::string_view();
      fail("expected since, between or at after 'changes', found " + describe(token), token.span,
           fix.empty() ? std::string("changes since revision <n>") : replace(token.span, fix));
    }
  }

  void parse_why(Query& query) {
    if (!peek_word_in({"is", "are", "was", "were", "did", "does", "has", "had", "have"}))
      fail("expected 'was' or 'is' after 'why'", peek().span,
           replace(Span{peek().span.offset, 0}, "was"));
    advance();
    query.form = Form::kWhy;
    query.subject = parse_subject(why_stops, "why was", "why was the tape removed");
    while (peek_word_in(kWhyAuxiliaries)) advance();
    const Token& token = peek();
    const std::optional<WhyKind> kind =
        token.kind == TokenKind::kWord ? why_kind(token.text) : std::nullopt;
    if (!kind) {
      // The phrase swallowed every word: the last one should have said what happened.
      const Word* last = query.subject.place           ? nullptr
                         : query.subject.words.empty() ? nullptr
                                                       : &query.subject.words.back();
      std::string suggestion = replace(Span{token.span.offset, 0}, "removed");
      Span span{token.span.offset, 0};
      if (last != nullptr && query.subject.words.size() > 1) {
        span = last->span;
        suggestion = replace(last->span, "removed");
        static const std::vector<std::string_view> kinds = [] {
          std::vector<std::string_view> words;
          words.reserve(std::size(kWhyKinds));
          for (const KindWord& entry : kWhyKinds) words.push_back(entry.word);
          return words;
        }();
        const std::string_view fix = nearest_in(last->text, kinds);
        if (!fix.empty()) suggestion = replace(last->span, fix);
      }
      fail(
          "expected what happened at the end of a why question: removed, moved, uncertain, "
          "updated, spawned or recovered",
          span, suggestion);
    }
    query.why = *kind;
    advance();
  }

  std::string_view text_;
  std::vector<Token> tokens_;
  std::size_t position_ = 0;
};

}  // namespace

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // Optimal string alignment: insertions, deletions, substitutions and adjacent transpositions.
  const std::size_t width = b.size() + 1;
  std::vector<std::size_t> d((a.size() + 1) * width);
  const auto at = [&](std::size_t i, std::size_t j) -> std::size_t& { return d[i * width + j]; };
  for (std::size_t i = 0; i <= a.size(); ++i) at(i, 0) = i;
  for (std::size_t j = 0; j <= b.size(); ++j) at(0, j) = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      at(i, j) = std::min({at(i - 1, j) + 1, at(i, j - 1) + 1, at(i - 1, j - 1) + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        at(i, j) = std::min(at(i, j), at(i - 2, j - 2) + 1);
    }
  }
  return at(a.size(), b.size());
}

// The canonical text must read back as the same query: `.explain` and the answers show it, and a
// planner may send it again. Each way of breaking that found so far has its own rule above, with
// a test; a query that still reads back otherwise (more of the fuzzer's word salads) is refused
// rather than answered one way and shown another.
Query parse(std::string_view text) {
  Query query = Parser(text).parse_query();
  const std::string canonical = to_string(query);
  std::string again;
  try {
    again = to_string(Parser(canonical).parse_query());
  } catch (const QueryError&) {
    // `again` stays empty: the canonical text does not parse.
  }
  if (again != canonical) {
    throw QueryError("this query reads two ways: as '" + canonical + "', which reads back as " +
                         (again.empty() ? std::string("no query") : "'" + again + "'") +
                         "; reword it",
                     Span{0, text.size()});
  }
  return query;
}

TimeRef parse_time_reference(std::string_view text) { return Parser(text).parse_bare_time(); }

const std::vector<std::string_view>& example_queries() {
  static const std::vector<std::string_view> examples = {
      "where is the red hammer",
      "where is the mug with the blue logo",
      "where is the wooden thing",
      "find metal objects",
      "where is the mug on the desk",
      "what is on the kitchen table",
      "what is in the kitchen",
      "what is near the laptop",
      "what is within 1 m of the laptop",
      "what is under the shelf",
      "list objects",
      "list surfaces",
      "list rooms",
      "list uncertain objects",
      "how many mugs are there",
      "where was the mug at revision 12",
      "list objects at seq 40",
      "what is on the table at 2026-12-13T10:00:00Z",
      "where is the hammer 5 minutes ago",
      "history of the hammer",
      "changes since revision 10",
      "changes between revision 10 and revision 20",
      "why was the tape removed",
      "why is the hammer uncertain",
  };
  return examples;
}

}  // namespace lost3dsg::query
