#include "engine/store/compaction.h"

#include <cmath>
#include <stdexcept>

namespace lost3dsg {

Compaction compact_observations(Store& store, double keep_seconds) {
  if (!std::isfinite(keep_seconds) || keep_seconds < 0)
    throw std::invalid_argument("the retention must be a duration of at least 0 seconds");
  Compaction result;
  store.in_transaction([&] {
    Database& db = store.db();
    auto newest = db.prepare("SELECT max(stamp) FROM revisions WHERE kind = 'frame'");
    newest.step();
    if (newest.is_null(0)) return;
    auto through = db.prepare(
        "SELECT rev, seq, stamp FROM revisions WHERE kind = 'frame' AND stamp < ?1 "
        "ORDER BY stamp DESC, rev DESC LIMIT 1");
    through.bind(1, newest.column_double(0) - keep_seconds);
    if (!through.step()) return;
    result.through_revision = through.column_int(0);
    result.through_seq = through.column_optional_int(1);
    result.through_stamp = through.column_optional_double(2);
    // Frames are applied in stamp order per source, not across sources: a revision is compacted
    // when its own frame is older than the retention, whatever its number.
    auto strip = db.prepare(
        "UPDATE observations SET color = NULL, material = NULL, description = NULL, truth = NULL "
        "WHERE rev IN (SELECT rev FROM revisions WHERE kind = 'frame' AND stamp < ?1) "
        "AND decision <> 'pending' AND (color IS NOT NULL OR material IS NOT NULL OR "
        "description IS NOT NULL OR truth IS NOT NULL)");
    strip.bind(1, newest.column_double(0) - keep_seconds).run();
    result.observations = db.changes();
    // The cache needs the texts the scene update may compare again: each node's current
    // description (choose_description) and those of the detections kept whole (a pending one
    // confirmed after a restart). A text seen again later is embedded again, to the same vector.
    db.exec(
        "DELETE FROM embeddings WHERE text NOT IN (SELECT description FROM nodes WHERE "
        "description IS NOT NULL) AND text NOT IN (SELECT description FROM observations WHERE "
        "description IS NOT NULL)");
    result.cached_texts = db.changes();
  });
  return result;
}

void vacuum_file(Store& store) { store.db().exec("VACUUM"); }

}  // namespace lost3dsg
