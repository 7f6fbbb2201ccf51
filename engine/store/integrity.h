// engine/store/integrity.h: what `lost3dsg check DB` verifies (docs/schema.md, "Integrity"):
// SQLite's own checks of the file, and the invariants of the history the store promises.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "engine/store/store.h"

namespace lost3dsg {

//! One thing found wrong: which check found it and what it is, in words.
struct IntegrityProblem {
  std::string check;   //!< "integrity_check", "foreign_keys", "revisions", "versions", "events"
  std::string detail;  //!< e.g. "node 12: versions [5, 9) and [7, 12) overlap"
};

//! Runs every check, each reporting at most `max_per_check` problems; none: the file is sound.
//! integrity_check: every page and index (SQLite). foreign_keys: every reference points at a row.
//! revisions: one frame revision per (source, seq). versions: a node's versions never overlap, a
//! live node has one current version and a removed node none. events: every change is recorded
//! with its reason (a version starts and ends at revisions with an event of its node), and no
//! event comes before its node was created. Reads only.
std::vector<IntegrityProblem> check_integrity(Store& store, std::size_t max_per_check = 20);

}  // namespace lost3dsg
