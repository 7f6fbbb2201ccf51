#include "query/command.h"

#include "engine/store/store.h"
#include "query/executor.h"
#include "query/format.h"
#include "query/parser.h"
#include "query/planner.h"

namespace lost3dsg::query {

namespace {

//! Why the text's time and the option's time disagree, or nullopt when both mean one revision
//! (a time that resolves to none is left for the answer to refuse, with its caret).
std::optional<std::string> time_clash(const Query& query, const QueryOptions& options, Store& store,
                                      std::string_view text) {
  std::int64_t said = 0, asked = 0;
  try {
    ReadTransaction snapshot(store.db());
    said = resolve_time(*query.at, store, options.now);
    asked = resolve_time(*options.at, store, options.now);
  } catch (const QueryError&) {
    return std::nullopt;
  }
  if (said == asked) return std::nullopt;
  const std::string option = options.at->kind == TimeRef::Kind::kSeq
                                 ? "--at-seq " + std::to_string(options.at->number)
                                 : "--at-revision " + std::to_string(options.at->number);
  return "the text says '" +
         std::string(text.substr(query.at->span.offset, query.at->span.length)) + "' (revision " +
         std::to_string(said) + ") but " + option + " means revision " + std::to_string(asked) +
         ": give one time, or two that agree";
}

}  // namespace

int run_command(const std::filesystem::path& db, std::string_view text,
                const CommandOptions& options, std::ostream& out, std::ostream& err) {
  Query query;
  try {
    query = parse(text);
  } catch (const QueryError& error) {
    err << "lost3dsg: query: " << format_error(text, error);
    return 1;
  }
  QueryOptions query_options;
  query_options.now = options.now;
  if (options.limit) query_options.limit = query_options.audit_limit = *options.limit;
  if (options.at_seq || options.at_revision)
    query_options.at = options.at_seq
                           ? TimeRef{TimeRef::Kind::kSeq, *options.at_seq, 0, {}, {}}
                           : TimeRef{TimeRef::Kind::kRevision, *options.at_revision, 0, {}, {}};
  Store store = Store::open(db, OpenMode::kReadOnly);
  if (query.at && query_options.at) {
    // The text and an option both say when: fine if they mean the same revision.
    if (const std::optional<std::string> clash = time_clash(query, query_options, store, text)) {
      err << "lost3dsg: query: " << *clash << "\n";
      return 2;
    }
    query_options.at.reset();
  }
  std::string fallback;
  const std::unique_ptr<PhraseScorer> scorer =
      make_scorer(options.scorer, &fallback, options.config);
  if (!fallback.empty())
    err << "lost3dsg: note: matching words lexically, the similarity models are not installed ("
        << fallback << ")\n";
  QueryEngine engine(store, *scorer);
  try {
    if (options.explain) {
      out << engine.explain(text, query_options);
      return 0;
    }
    const Answer answer = engine.ask(query, text, query_options);
    if (options.json || options.pretty) {
      out << to_json(answer).dump(options.pretty ? 2 : -1) << "\n";
    } else {
      out << to_table(answer);
    }
  } catch (const QueryError& error) {
    // A time from an option has no place in the text to point at.
    if (!query.at && query_options.at) {
      err << "lost3dsg: query: " << error.what() << "\n";
    } else {
      err << "lost3dsg: query: " << format_error(text, error);
    }
    return 1;
  }
  return 0;
}

}  // namespace lost3dsg::query
