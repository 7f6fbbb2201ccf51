#include "engine/store/integrity.h"

#include <string_view>

namespace lost3dsg {

namespace {

// Appends one problem per row of `sql` (its first column, as text), at most `max` of them.
// A check that cannot read its table (a damaged page) reports that as its problem.
void collect(Database& db, std::string_view check, const std::string& sql, std::size_t max,
             std::vector<IntegrityProblem>& problems) {
  try {
    auto stmt = db.prepare(sql);
    for (std::size_t found = 0; found < max && stmt.step(); ++found) {
      problems.push_back({std::string(check), stmt.column_text(0)});
    }
  } catch (const SqliteError& error) {
    problems.push_back({std::string(check), error.what()});
  }
}

// The current version's rev_to (schema/001: 2^63-1 while the version is current).
constexpr std::string_view kCurrent = "9223372036854775807";

}  // namespace

std::vector<IntegrityProblem> check_integrity(Store& store, std::size_t max_per_check) {
  Database& db = store.db();
  std::vector<IntegrityProblem> problems;
  const std::string max = std::to_string(max_per_check);
  collect(db, "integrity_check",
          "SELECT integrity_check FROM pragma_integrity_check(" + max +
              ") WHERE integrity_check != 'ok'",
          max_per_check, problems);
  collect(db, "foreign_keys",
          "SELECT 'table ' || \"table\" || ' row ' || coalesce(rowid, '?') || ' refers to a "
          "missing row of ' || parent FROM pragma_foreign_key_check",
          max_per_check, problems);
  collect(db, "revisions",
          "SELECT 'source ' || quote(source) || ' seq ' || seq || ': ' || count(*) || "
          "' revisions' FROM revisions WHERE kind = 'frame' GROUP BY source, seq "
          "HAVING count(*) > 1",
          max_per_check, problems);
  collect(db, "versions",
          "SELECT 'node ' || node_id || ': versions from ' || previous_from || ' to ' || "
          "previous_to || ' and from ' || rev_from || ' overlap' FROM (SELECT node_id, rev_from, "
          "lag(rev_from) OVER (PARTITION BY node_id ORDER BY rev_from) AS previous_from, "
          "lag(rev_to) OVER (PARTITION BY node_id ORDER BY rev_from) AS previous_to "
          "FROM node_versions) WHERE previous_to > rev_from",
          max_per_check, problems);
  collect(db, "versions",
          "SELECT 'node ' || n.id || ' is ' || n.state || ' with ' || count(v.node_id) || "
          "' current versions' FROM nodes n LEFT JOIN node_versions v ON v.node_id = n.id AND "
          "v.rev_to = " +
              std::string(kCurrent) +
              " GROUP BY n.id HAVING count(v.node_id) != (n.state != 'removed')",
          max_per_check, problems);
  // Every change is recorded with its reason: a version starts, and ends, at a revision with an
  // event of its node; and no event comes before its node was created.
  collect(db, "events",
          "SELECT 'node ' || v.node_id || ': a version from revision ' || v.rev_from || "
          "' without an event then' FROM node_versions v WHERE NOT EXISTS (SELECT 1 FROM events "
          "e WHERE e.node_id = v.node_id AND e.rev = v.rev_from)",
          max_per_check, problems);
  collect(db, "events",
          "SELECT 'node ' || v.node_id || ': a version ending at revision ' || v.rev_to || "
          "' without an event then' FROM node_versions v WHERE v.rev_to != " +
              std::string(kCurrent) +
              " AND NOT EXISTS (SELECT 1 FROM events e WHERE e.node_id = v.node_id AND e.rev = "
              "v.rev_to)",
          max_per_check, problems);
  collect(db, "events",
          "SELECT 'event ' || e.id || ' (' || e.kind || ' at revision ' || e.rev || ') comes "
          "before node ' || n.id || ' was created (revision ' || n.created_rev || ')' FROM "
          "events e JOIN nodes n ON n.id = e.node_id WHERE e.rev < n.created_rev",
          max_per_check, problems);
  return problems;
}

}  // namespace lost3dsg
