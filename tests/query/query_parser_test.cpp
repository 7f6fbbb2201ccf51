// Lexer and parser of the query language (query/lexer.h, query/parser.h): every form of
// docs/query-language.md parses to the expected tree, errors point at the offending word and
// suggest the nearest form, and the canonical text round-trips.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "query/lexer.h"
#include "query/parser.h"

namespace lost3dsg::query {
namespace {

using ::testing::HasSubstr;

std::vector<std::string> words(const Phrase& phrase) {
  std::vector<std::string> out;
  for (const Word& word : phrase.words) out.push_back(word.text);
  return out;
}

//! The error a query raises (fails the test if it parses).
QueryError error_of(const std::string& text) {
  try {
    const Query query = parse(text);
    ADD_FAILURE() << "parsed: " << text << " as " << to_string(query);
  } catch (const QueryError& error) {
    return error;
  }
  return QueryError("", {});
}

std::string pointed(const std::string& text) {
  const QueryError error = error_of(text);
  return text.substr(error.span().offset, error.span().length);
}

TEST(QueryLexer, SplitsWordsNumbersTimestampsAndEndPunctuation) {
  const std::vector<Token> tokens =
      tokenize("Where's the MUG within 1.5m, at 2026-12-13T10:00:00Z?");
  ASSERT_EQ(tokens.size(), 10u);
  EXPECT_EQ(tokens[0].text, "where's");
  EXPECT_EQ(tokens[2].text, "mug");
  EXPECT_EQ(tokens[4].kind, TokenKind::kNumber);
  EXPECT_DOUBLE_EQ(tokens[4].number, 1.5);
  EXPECT_EQ(tokens[5].text, "m");
  EXPECT_EQ(tokens[7].kind, TokenKind::kTimestamp);
  EXPECT_DOUBLE_EQ(tokens[7].number, 1797156000.0);
  EXPECT_EQ(tokens[8].kind, TokenKind::kEnd);
  EXPECT_EQ(tokens[8].text, "?");
  EXPECT_EQ(tokens[9].text, "");
}

TEST(QueryLexer, ReadsTimestampsWithZonesFractionsAndASpace) {
  double seconds = 0;
  ASSERT_TRUE(parse_iso8601("1970-01-01T00:00:00Z", seconds));
  EXPECT_EQ(seconds, 0);
  ASSERT_TRUE(parse_iso8601("1970-01-01T01:00:00+01:00", seconds));
  EXPECT_EQ(seconds, 0);
  ASSERT_TRUE(parse_iso8601("2026-12-13T10:00:00.25Z", seconds));
  EXPECT_DOUBLE_EQ(seconds, 1797156000.25);
  ASSERT_TRUE(parse_iso8601("2024-02-29", seconds));
  EXPECT_FALSE(parse_iso8601("2026-02-29", seconds));
  EXPECT_FALSE(parse_iso8601("2026-12-13T24:00", seconds));
  const std::vector<Token> tokens = tokenize("at 2026-12-13 10:00");
  ASSERT_EQ(tokens.size(), 3u);
  EXPECT_EQ(tokens[1].kind, TokenKind::kTimestamp);
  EXPECT_DOUBLE_EQ(tokens[1].number, 1797156000.0);
}

TEST(QueryLexer, KeepsDigitWordsAndTypographicApostrophes) {
  const std::vector<Token> tokens = tokenize("the 3d printer what\xE2\x80\x99s");
  ASSERT_EQ(tokens.size(), 5u);
  EXPECT_EQ(tokens[1].kind, TokenKind::kWord);
  EXPECT_EQ(tokens[1].text, "3d");
  EXPECT_EQ(tokens[3].text, "what's");
}

TEST(QueryLexer, RefusesLongBinaryAndForeignInput) {
  EXPECT_THROW(tokenize(std::string(kMaxQueryBytes + 1, 'a')), QueryError);
  EXPECT_NO_THROW(tokenize(std::string(kMaxQueryBytes, 'a')));
  EXPECT_THAT(error_of(std::string("where is \0 the", 14)).what(), HasSubstr("binary input"));
  EXPECT_THAT(error_of("where is \xFF\xFE").what(), HasSubstr("invalid UTF-8"));
  EXPECT_THAT(error_of("where is \xC0\xAF").what(), HasSubstr("invalid UTF-8"));  // overlong
  EXPECT_EQ(pointed("where is the mug; DROP TABLE nodes"), ";");
  EXPECT_EQ(pointed("where is the 'mug'"), "'");
  EXPECT_EQ(pointed("where is the \"mug\""), "\"");
  EXPECT_EQ(pointed("at 2026-13-40"), "2026-13-40");
  EXPECT_EQ(pointed("within 1.2.3 m"), "1.2.3");
}

TEST(QueryParser, LocateForms) {
  Query query = parse("Where is the red hammer?");
  EXPECT_EQ(query.form, Form::kLocate);
  EXPECT_EQ(words(query.subject), (std::vector<std::string>{"red", "hammer"}));
  EXPECT_FALSE(query.at);

  query = parse("where is the mug with the blue logo");
  EXPECT_EQ(words(query.subject), (std::vector<std::string>{"mug", "blue", "logo"}));
  EXPECT_EQ(query.subject.detail_begin, 1u);

  query = parse("where is the wooden thing");
  EXPECT_EQ(words(query.subject), std::vector<std::string>{"wooden"});
  EXPECT_EQ(query.subject.node_class, NodeClass::kThing);

  query = parse("find metal objects");
  EXPECT_EQ(query.form, Form::kLocate);
  EXPECT_EQ(query.subject.node_class, NodeClass::kObject);
  EXPECT_EQ(to_string(query), "where is metal object");

  EXPECT_EQ(to_string(parse("please, where's the hammer please")), "where is hammer");
  EXPECT_EQ(to_string(parse("can you tell me where the hammer is")), "where is hammer");
  EXPECT_EQ(to_string(parse("where are the uncertain mugs")), "where is uncertain mugs");
}

TEST(QueryParser, SpatialForms) {
  Query query = parse("what is on the kitchen table");
  EXPECT_EQ(query.form, Form::kLocate);
  EXPECT_TRUE(query.subject.words.empty());
  ASSERT_TRUE(query.subject.place);
  EXPECT_EQ(query.subject.place->relation, Relation::kOn);
  EXPECT_EQ(words(query.subject.place->anchor), (std::vector<std::string>{"kitchen", "table"}));

  query = parse("what is within 50 cm of the laptop");
  ASSERT_TRUE(query.subject.place);
  EXPECT_EQ(query.subject.place->relation, Relation::kWithin);
  EXPECT_DOUBLE_EQ(query.subject.place->distance, 0.5);
  EXPECT_DOUBLE_EQ(parse("what is within 2m of the sink").subject.place->distance, 2.0);
  EXPECT_DOUBLE_EQ(parse("what is within a metre of the sink").subject.place->distance, 1.0);

  EXPECT_EQ(parse("what is near the laptop").subject.place->relation, Relation::kNear);
  EXPECT_DOUBLE_EQ(parse("what is near the laptop").subject.place->distance, kNearDistance);
  EXPECT_EQ(parse("what's next to the laptop").subject.place->relation, Relation::kNear);
  EXPECT_EQ(parse("what is under the shelf").subject.place->relation, Relation::kUnder);
  EXPECT_EQ(parse("what is beneath the shelf").subject.place->relation, Relation::kUnder);
  EXPECT_EQ(parse("what is in the kitchen").subject.place->relation, Relation::kIn);
  EXPECT_EQ(parse("what is within the kitchen").subject.place->relation, Relation::kIn);
  EXPECT_EQ(parse("what is on top of the fridge").subject.place->relation, Relation::kOn);

  query = parse("what uncertain objects are on the table");
  EXPECT_EQ(query.subject.state, StateFilter::kUncertain);
  EXPECT_EQ(query.subject.node_class, NodeClass::kObject);
  EXPECT_EQ(query.subject.place->relation, Relation::kOn);
}

TEST(QueryParser, PhrasesCarryNestedPlaces) {
  const Query query = parse("where is the mug on the tray on the table in the kitchen");
  EXPECT_EQ(to_string(query), "where is mug on tray on table in kitchen");
  const Place& tray = *query.subject.place;
  EXPECT_EQ(words(tray.anchor), std::vector<std::string>{"tray"});
  const Place& table = *tray.anchor.place;
  EXPECT_EQ(words(table.anchor), std::vector<std::string>{"table"});
  EXPECT_EQ(table.anchor.place->relation, Relation::kIn);
  EXPECT_THAT(error_of("where is the mug" + std::string(200, ' ') +
                       [] {
                         std::string places;
                         for (int i = 0; i <= kMaxPlaceDepth; ++i) places += " on the tray";
                         return places;
                       }())
                  .what(),
              HasSubstr("too many places"));
}

TEST(QueryParser, ListAndCountForms) {
  EXPECT_EQ(parse("list objects").subject.node_class, NodeClass::kObject);
  EXPECT_EQ(parse("list surfaces").subject.node_class, NodeClass::kSurface);
  EXPECT_EQ(parse("list all rooms").subject.node_class, NodeClass::kRoom);
  const Query uncertain = parse("list uncertain objects");
  EXPECT_EQ(uncertain.form, Form::kList);
  EXPECT_EQ(uncertain.subject.state, StateFilter::kUncertain);
  EXPECT_EQ(parse("show me the red mugs").form, Form::kList);

  Query count = parse("how many mugs are there");
  EXPECT_EQ(count.form, Form::kCount);
  EXPECT_EQ(words(count.subject), std::vector<std::string>{"mugs"});
  count = parse("how many mugs are there in the kitchen?");
  ASSERT_TRUE(count.subject.place);
  EXPECT_EQ(count.subject.place->relation, Relation::kIn);
  EXPECT_EQ(to_string(parse("how many objects are on the table")),
            "how many object on table are there");
  EXPECT_EQ(parse("count books on the shelf").form, Form::kCount);
}

TEST(QueryParser, TimeTravelOnAnyForm) {
  Query query = parse("where was the mug at revision 12");
  ASSERT_TRUE(query.at);
  EXPECT_EQ(query.at->kind, TimeRef::Kind::kRevision);
  EXPECT_EQ(query.at->number, 12);
  EXPECT_EQ(query.at->span.offset, 18u);  // "at revision 12" is what errors point at
  EXPECT_EQ(query.at->span.length, 14u);

  query = parse("list objects at seq 40");
  EXPECT_EQ(query.at->kind, TimeRef::Kind::kSeq);
  EXPECT_EQ(query.at->number, 40);

  query = parse("what is on the table at 2026-12-13T10:00:00Z");
  EXPECT_EQ(query.at->kind, TimeRef::Kind::kStamp);
  EXPECT_DOUBLE_EQ(query.at->seconds, 1797156000.0);

  query = parse("where is the hammer 5 minutes ago");
  EXPECT_EQ(query.at->kind, TimeRef::Kind::kAgo);
  EXPECT_DOUBLE_EQ(query.at->seconds, 300);
  EXPECT_DOUBLE_EQ(parse("list rooms an hour ago").at->seconds, 3600);
  EXPECT_DOUBLE_EQ(parse("list rooms 2 days ago").at->seconds, 2 * 86400);

  EXPECT_EQ(parse("how many mugs are there at rev 3").at->number, 3);
  EXPECT_EQ(parse("where is the mug in revision 4").at->number, 4);
  EXPECT_EQ(parse("where is the mug as of seq 5").at->kind, TimeRef::Kind::kSeq);
  EXPECT_EQ(parse("where is the mug now").at->kind, TimeRef::Kind::kHead);
  EXPECT_EQ(parse("list objects at time 1765650000.5").at->seconds, 1765650000.5);
  // The time may sit where the phrase ends, before a place.
  query = parse("where was the mug at revision 3 on the desk");
  EXPECT_EQ(query.at->number, 3);
  ASSERT_TRUE(query.subject.place);
  EXPECT_EQ(to_string(query), "where is mug on desk at revision 3");
}

TEST(QueryParser, HistoryChangesAndWhy) {
  Query query = parse("history of the hammer");
  EXPECT_EQ(query.form, Form::kHistory);
  EXPECT_EQ(words(query.subject), std::vector<std::string>{"hammer"});
  EXPECT_EQ(parse("what happened to the mug").form, Form::kHistory);
  EXPECT_EQ(parse("show history of the mug").form, Form::kHistory);
  EXPECT_EQ(parse("show me the history of the mug").form, Form::kHistory);
  EXPECT_EQ(parse("list all changes since revision 2").form, Form::kChanges);
  // Found by the fuzzer (it once crashed): "changes" without its clause is a phrase word.
  EXPECT_EQ(parse("list please changes u00").form, Form::kList);
  EXPECT_EQ(to_string(parse(to_string(parse("list please changes u00")))),
            to_string(parse("list please changes u00")));
  // Found by the fuzzer: the canonical text of a list whose phrase holds "history" read back as
  // a history query.
  const std::string canonical = to_string(parse("list objects history a under the table"));
  EXPECT_EQ(to_string(parse(canonical)), canonical);
  const std::string changes = to_string(parse("list changes nail in the room"));
  EXPECT_EQ(to_string(parse(changes)), changes);
  EXPECT_EQ(parse("list changes since revision 2").form, Form::kChanges);
  // Found by the CI fuzz run: a phrase drops fillers, so the form's clause is looked for past
  // them, else "list changes a between ..." listed a phrase that read back as changes.
  EXPECT_THROW(parse("list changes ,,a ,,between near t time inqe,,s"), QueryError);
  EXPECT_EQ(parse("list changes the since revision 2").since->number, 2);
  EXPECT_EQ(parse("list history a for the mug").form, Form::kHistory);
  EXPECT_EQ(words(parse("list history a for the mug").subject), std::vector<std::string>{"mug"});
  // Found by a long fuzz run: the class word moves to the phrase's end in the canonical text.
  EXPECT_THROW(parse("list changes rooms since"), QueryError);
  const std::string moved_class = to_string(parse("list history rooms for the mug"));
  EXPECT_EQ(to_string(parse(moved_class)), moved_class);
  EXPECT_THROW(parse("list surfaces history a me a for a r"), QueryError);
  EXPECT_THROW(parse("list rooms changes since revision 2"), QueryError);
  const std::string history_list = to_string(parse("list history a of the mug"));
  EXPECT_EQ(to_string(parse(history_list)), history_list);
  EXPECT_EQ(parse("show changes at revision 2").form, Form::kChanges);
  EXPECT_THROW(parse("where's near to to"), QueryError);  // found by the fuzzer

  query = parse("changes since revision 10");
  EXPECT_EQ(query.form, Form::kChanges);
  EXPECT_EQ(query.since->number, 10);
  EXPECT_FALSE(query.at);
  query = parse("changes between revision 10 and revision 20");
  EXPECT_EQ(query.since->number, 10);
  EXPECT_EQ(query.at->number, 20);
  query = parse("what changed since 5 minutes ago");
  EXPECT_EQ(query.since->kind, TimeRef::Kind::kAgo);
  query = parse("changes at revision 12");
  EXPECT_FALSE(query.since);
  EXPECT_EQ(query.at->number, 12);

  query = parse("why was the tape removed");
  EXPECT_EQ(query.form, Form::kWhy);
  EXPECT_EQ(query.why, WhyKind::kRemove);
  EXPECT_EQ(words(query.subject), std::vector<std::string>{"tape"});
  query = parse("why is the hammer uncertain");
  EXPECT_EQ(query.why, WhyKind::kUncertain);
  EXPECT_EQ(query.subject.state, StateFilter::kAny);
  EXPECT_EQ(parse("why was the mug marked uncertain").why, WhyKind::kUncertain);
  EXPECT_EQ(parse("why did the hammer move").why, WhyKind::kMove);
  EXPECT_EQ(parse("why is the laptop gone at seq 9").at->number, 9);
}

TEST(QueryParser, ErrorsPointAtTheWordAndSuggestTheNearestForm) {
  QueryError error = error_of("wher is the hammer");
  EXPECT_EQ(error.span().offset, 0u);
  EXPECT_EQ(error.span().length, 4u);
  EXPECT_EQ(error.suggestion(), "where is the hammer");
  EXPECT_EQ(error_of("lsit objects").suggestion(), "list objects");
  EXPECT_EQ(error_of("histroy of the mug").suggestion(), "history of the mug");
  EXPECT_EQ(error_of("the red hammer").suggestion(), "where is the red hammer");

  error = error_of("what is onn the table");
  EXPECT_EQ(pointed("what is onn the table"), "onn");
  EXPECT_EQ(error.suggestion(), "what is on the table");
  EXPECT_EQ(error_of("what is the red hammer").suggestion(), "where is the red hammer");
  EXPECT_EQ(error_of("where the hammer").suggestion(), "where is the hammer");
  EXPECT_EQ(error_of("where is the hammer at the desk").suggestion(),
            "where is the hammer near the desk");
  EXPECT_EQ(pointed("why was the tape stolen"), "stolen");
  EXPECT_EQ(error_of("why was the tape stolen").suggestion(), "why was the tape removed");
  EXPECT_EQ(pointed("where is the mug at revision 3 foo"), "foo");
  EXPECT_EQ(pointed("where is the mug at revision 3 at seq 4"), "at seq 4");
  EXPECT_THAT(error_of("where is the hammer at revision 12.5").what(), HasSubstr("whole number"));
  EXPECT_THAT(error_of("where is the hammer at revision 99999999999999999999").what(),
              HasSubstr("too large"));
  EXPECT_THAT(error_of("").what(), HasSubstr("empty query"));
  EXPECT_THAT(error_of("where is").what(), HasSubstr("what to look for"));
  EXPECT_EQ(error_of("changes").suggestion(), "changes since revision <n>");
  EXPECT_EQ(error_of("how many are there").suggestion(), "how many mugs are there");
  EXPECT_EQ(pointed("where is it? list rooms"), "list");
}

TEST(QueryParser, NumbersInsideAPhraseAreWordsOfIt) {
  Query query = parse("where is the stapler with the LAB 3 label");
  EXPECT_EQ(words(query.subject), (std::vector<std::string>{"stapler", "lab", "3", "label"}));
  EXPECT_EQ(query.subject.detail_begin, 1u);
  EXPECT_FALSE(query.at);
  EXPECT_EQ(words(parse("where is the hammer 2").subject),
            (std::vector<std::string>{"hammer", "2"}));
  // Times and distances are still read as such.
  query = parse("where was the mug with the LAB 3 label at seq 27");
  ASSERT_TRUE(query.at);
  EXPECT_EQ(query.at->kind, TimeRef::Kind::kSeq);
  EXPECT_EQ(query.at->number, 27);
  EXPECT_EQ(parse("where is the mug 5 minutes ago").at->kind, TimeRef::Kind::kAgo);
  // Found by the fuzzer: "ago" in a phrase whose kind word the canonical text moves last
  // ("1 minute thing ago" -> "1 minute ago thing") read back as a time. It only ends a time.
  EXPECT_THAT(error_of("where is the haermm 1 minute thing ago").what(),
              HasSubstr("'ago' ends a time"));
  // And a relation word ending a "with" clause is a detail, with or without the fillers after it
  // ("near to"), which the canonical text drops.
  EXPECT_EQ(to_string(parse("list mugs with handles near to")),
            to_string(parse("list mugs with handles near")));
  query = parse("what is within 1 m of the laptop 3");
  ASSERT_TRUE(query.subject.place);
  EXPECT_EQ(query.subject.place->relation, Relation::kWithin);
  EXPECT_EQ(words(query.subject.place->anchor), (std::vector<std::string>{"laptop", "3"}));
  const std::string canonical = to_string(parse("where is the stapler with the LAB 3 label"));
  EXPECT_EQ(to_string(parse(canonical)), canonical);
}

TEST(QueryParser, PartsOfAThingAfterWithAreDetailsNotPlaces) {
  Query query = parse("where is the cereal box with a barcode sticker on the bottom");
  EXPECT_FALSE(query.subject.place);
  EXPECT_EQ(words(query.subject),
            (std::vector<std::string>{"cereal", "box", "barcode", "sticker", "on", "bottom"}));
  EXPECT_FALSE(parse("where is the vase with a crack near the neck").subject.place);
  EXPECT_FALSE(parse("where is the glass with water left inside").subject.place);
  EXPECT_FALSE(parse("where is the sponge with soap foam on it").subject.place);
  EXPECT_FALSE(parse("where is the laptop with a name written in black marker").subject.place);
  // A place after the details is still a place.
  query = parse("where is the mug with the blue logo on the desk");
  ASSERT_TRUE(query.subject.place);
  EXPECT_EQ(words(query.subject.place->anchor), (std::vector<std::string>{"desk"}));
  const std::string canonical = to_string(parse("where is the box with a sticker on the bottom"));
  EXPECT_EQ(to_string(parse(canonical)), canonical);
  // A relation word right before the thing's place is a detail ("in" of "cables in"), whether
  // the place begins with "inside" (a part word) or with "in", which the canonical text writes
  // for both (found by the fuzzer).
  query = parse("where is the box with cables in under the desk");
  ASSERT_TRUE(query.subject.place);
  EXPECT_EQ(query.subject.place->relation, Relation::kUnder);
  EXPECT_EQ(words(query.subject), (std::vector<std::string>{"box", "cables", "in"}));
  EXPECT_EQ(to_string(parse("where is the mug with in x with in inside y")),
            to_string(parse("where is the mug with in x with in in y")));
  const std::string found = to_string(parse("where is the mug with in x with in inside y"));
  EXPECT_EQ(to_string(parse(found)), found);
}

TEST(QueryParser, YesNoQuestionsAskWhetherANodeFits) {
  Query query = parse("is there a hammer");
  EXPECT_EQ(query.form, Form::kAsk);
  EXPECT_EQ(words(query.subject), (std::vector<std::string>{"hammer"}));
  query = parse("are there any mugs in the kitchen?");
  EXPECT_EQ(query.form, Form::kAsk);
  ASSERT_TRUE(query.subject.place);
  EXPECT_EQ(query.subject.place->relation, Relation::kIn);
  query = parse("is the banana still on the shelf");
  EXPECT_EQ(words(query.subject), (std::vector<std::string>{"banana"}));
  ASSERT_TRUE(query.subject.place);
  EXPECT_EQ(words(query.subject.place->anchor), (std::vector<std::string>{"shelf"}));
  EXPECT_EQ(to_string(query), "is there banana on shelf");
  EXPECT_EQ(to_string(parse(to_string(query))), to_string(query));
}

TEST(QueryParser, WhereDidItGoAsksWhereItIs) {
  Query query = parse("where did the mug go");
  EXPECT_EQ(query.form, Form::kLocate);
  EXPECT_EQ(words(query.subject), (std::vector<std::string>{"mug"}));
  query = parse("where did I leave the box of cereal?");
  EXPECT_EQ(words(query.subject), (std::vector<std::string>{"box", "cereal"}));
  EXPECT_EQ(to_string(query), "where is box cereal");
}

TEST(QueryParser, FormattedErrorsShowACaretUnderTheWord) {
  const std::string text = "what is onn the table";
  EXPECT_EQ(format_error(text, error_of(text)),
            "expected on, in, near, under, above or within after 'what is', found word 'onn'\n"
            "  what is onn the table\n"
            "          ^^^\n"
            "did you mean: what is on the table\n");
  // A caret under a multi-byte character counts characters, not bytes.
  const std::string accented = "where is the caf\xC3\xA9 mug; now";
  EXPECT_THAT(format_error(accented, error_of(accented)),
              HasSubstr("\n" + std::string(2 + 21, ' ') + "^\n"));
}

TEST(QueryParser, CanonicalTextRoundTrips) {
  for (std::string_view example : example_queries()) {
    const Query query = parse(example);
    const std::string canonical = to_string(query);
    EXPECT_EQ(to_string(parse(canonical)), canonical) << example;
  }
  for (const char* text :
       {"how many mugs on the table are there in the kitchen",
        "changes since 2026-12-13 10:00 until revision 20", "where is the mug 0.1 minutes ago",
        "list objects at time 12.25", "what is within 0.3 m of the mug on the desk at head",
        // Found by the fuzzer: "in seq 2" after a count is its time, not a place named "seq 2".
        "how many mugs in seq 2", "is the mug still in seq 2",
        // ... and "within seq 1", which the canonical text wrote as the place "in seq 1".
        "is there a mug within seq 1",
        // ... and a count whose details end in a relation word, printed before "are there".
        "how many ve with on", "how many mugs with a crack inside are there",
        // ... or before a time clause, which the canonical text writes as "at seq 2".
        "where is the mug in x with in inside seq 2",
        // ... and "in" before "next to" that is itself a detail: the canonical text drops "to".
        "where is x with in next to", "where is the mug with a crack in next to the box",
        // ... and "in the seq 3", a time as "in seq 3" is: the canonical text drops "the".
        "where is the mug in the seq 3", "list mugs in the box in a revision 4"}) {
    const std::string canonical = to_string(parse(text));
    EXPECT_EQ(to_string(parse(canonical)), canonical) << text;
  }
}

// Found by the fuzzer: "in object seq 3" printed as "in seq 3 object", which reads as a time.
// No place is named "seq 3"; the refusal says how to ask for the time.
TEST(QueryParser, AnAnchorOfInIsNoTime) {
  EXPECT_EQ(to_string(parse("where is the mug in the seq 3")), "where is mug at seq 3");
  try {
    parse("how many mugs in object seq 3 are there");
    ADD_FAILURE() << "an anchor 'seq 3' was accepted";
  } catch (const QueryError& error) {
    EXPECT_NE(std::string(error.what()).find("say 'at seq 3'"), std::string::npos) << error.what();
  }
  EXPECT_THROW(parse("where is the mug in x with in inside seq the 2"), QueryError)
      << "prints 'in seq 2'";
  EXPECT_THROW(parse("where is the mug in seq thing 3"), QueryError) << "prints 'in seq 3 thing'";
  EXPECT_EQ(to_string(parse("where is the mug in seq 3d")), "where is mug in seq 3d");
  EXPECT_EQ(to_string(parse("where is the mug in removed seq 3")), "where is mug in removed seq 3");
}

// Found by the fuzzer: "still" read as a word of the place's anchor, which the canonical text
// then dropped. It is no word of a phrase in "is ... still ...": a second one is refused.
// Found by the fuzzer: a place after "is" that the canonical text writes after the details,
// where "in it" reads as one more detail. It names no place: refused.
TEST(QueryParser, APlaceAfterTheDetailsMustNotReadAsOne) {
  EXPECT_THROW(parse("what with a dent is in it"), QueryError);
  EXPECT_THROW(parse("how many mugs with a crack are there in it"), QueryError);
  EXPECT_EQ(to_string(parse("what mugs with a crack are in the box")),
            "where is mugs with crack in box");
}

// The net under the rules: a query whose canonical text reads back as another is refused
// (found by the fuzzer: the class word "room" moves behind "it", which then reads as a part).
TEST(QueryParser, AQueryWhoseCanonicalTextReadsOtherwiseIsRefused) {
  try {
    parse("is with e in room it with j");
    ADD_FAILURE() << "accepted";
  } catch (const QueryError& error) {
    EXPECT_THAT(std::string(error.what()), HasSubstr("this query reads two ways"));
  }
}

TEST(QueryParser, StillIsNoWordOfAPlace) {
  EXPECT_EQ(to_string(parse("is the mug still in the box at seq 2")),
            "is there mug in box at seq 2");
  EXPECT_THROW(parse("is the mug still in the box still in seq 2"), QueryError);
}

TEST(QueryParser, TimeReferencesForTheShell) {
  EXPECT_EQ(parse_time_reference("12").number, 12);
  EXPECT_EQ(parse_time_reference("revision 12").kind, TimeRef::Kind::kRevision);
  EXPECT_EQ(parse_time_reference("seq 40").kind, TimeRef::Kind::kSeq);
  EXPECT_EQ(parse_time_reference("head").kind, TimeRef::Kind::kHead);
  EXPECT_EQ(parse_time_reference("5 minutes ago").kind, TimeRef::Kind::kAgo);
  EXPECT_THROW(parse_time_reference("12 monkeys"), QueryError);
  EXPECT_THROW(parse_time_reference("soon"), QueryError);
}

TEST(QueryParser, EditDistanceCountsTranspositionsAsOne) {
  EXPECT_EQ(edit_distance("list", "lsit"), 1u);
  EXPECT_EQ(edit_distance("hammer", "hamer"), 1u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

}  // namespace
}  // namespace lost3dsg::query
