#include "query/command.h"

#include "engine/store/store.h"
#include "query/executor.h"
#include "query/format.h"
#include "query/parser.h"

namespace lost3dsg::query {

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
  query_options.limit = options.limit;
  if (options.at_seq || options.at_revision) {
    if (query.at) {
      err << "lost3dsg: query: the text says when ('"
          << text.substr(query.at->span.offset, query.at->span.length)
          << "'): leave out --at-seq / --at-revision\n";
      return 2;
    }
    query_options.at = options.at_seq
                           ? TimeRef{TimeRef::Kind::kSeq, *options.at_seq, 0, {}, {}}
                           : TimeRef{TimeRef::Kind::kRevision, *options.at_revision, 0, {}, {}};
  }
  std::string fallback;
  const std::unique_ptr<PhraseScorer> scorer = make_scorer(options.scorer, &fallback);
  if (!fallback.empty())
    err << "lost3dsg: note: matching words lexically, the similarity models are not installed ("
        << fallback << ")\n";
  Store store = Store::open(db, OpenMode::kReadOnly);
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
