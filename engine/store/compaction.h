// engine/store/compaction.h: what `lost3dsg compact` keeps and drops (docs/schema.md,
// "Compaction"), for a robot that runs for months.
// An observation row is one detection: when (rev), which one of its frame (det_index), which node
// it went to and why (decision, score and LSF components), its box, and what the detector said
// (label, colour, material, description) and, from the simulator, its true object. Compaction of
// the observations older than a retention keeps every row and every column the scene at any
// revision is read from (a node's sightings counted within a version, its last seen seq, the
// provenance [seq, index], the figures of history and why) and drops what the detector said
// beyond the label: colour, material, description and truth become NULL. Revisions, versions,
// events, votes and node embeddings are not touched, so `export --at-revision R` of every R gives
// the same result before and after, provenance included; only the detections' texts of old
// sightings are gone. Detections still waiting for a second sighting are kept whole.
// The embedding cache (table embeddings) then keeps only the texts still needed: every node's
// current description and those of the observations kept whole; a text dropped and seen again
// is embedded again (the model is deterministic: the same vector).
#pragma once

#include <cstdint>
#include <optional>

#include "engine/store/store.h"

namespace lost3dsg {

struct Compaction {
  //! The last revision compacted: the newest frame older than the retention; none when no frame
  //! is that old.
  std::optional<std::int64_t> through_revision;
  std::optional<std::int64_t> through_seq;
  std::optional<double> through_stamp;
  std::int64_t observations = 0;  //!< rows stripped now (rows stripped before are not counted)
  std::int64_t cached_texts = 0;  //!< embedding cache entries dropped
};

//! Strips the observations of every frame whose stamp is more than `keep_seconds` before the
//! newest frame's stamp (the stream's clock, not the computer's: a database replayed later
//! keeps the same span), in one transaction. The file keeps its size until vacuum_file().
//! Throws std::invalid_argument for a negative or non-finite `keep_seconds`.
Compaction compact_observations(Store& store, double keep_seconds);

//! Rewrites the file without its free pages (SQLite's VACUUM): the space compaction freed goes
//! back to the file system. Needs room for a second copy of the database while it runs.
void vacuum_file(Store& store);

}  // namespace lost3dsg
