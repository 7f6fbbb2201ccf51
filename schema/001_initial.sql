-- 001: the scene graph, its history and its provenance.
-- Contract: every applied input line that changes the scene is one transaction and one row of
-- `revisions`; every node state that ever held is one row of `node_versions` with the half-open
-- revision interval [rev_from, rev_to) in which it held. See docs/schema.md.

-- One row per applied change of the scene (a frame, or a map line that changed rooms/surfaces).
CREATE TABLE revisions (
  rev          INTEGER PRIMARY KEY,            -- 1, 2, 3, ...
  kind         TEXT NOT NULL CHECK (kind IN ('frame', 'map')),
  source       TEXT,                           -- the frame's source; NULL for map lines
  seq          INTEGER,                        -- the frame's seq; NULL for map lines
  stamp        REAL,                           -- the frame's stamp (Unix seconds); NULL for map lines
  mode         TEXT CHECK (mode IN ('exploration', 'tracking')),  -- mode the frame ran in
  camera       TEXT,                           -- the frame's camera as JSON, NULL if it had none
  applied_at   REAL NOT NULL,                  -- wall clock (Unix seconds) of the commit
  n_detections INTEGER NOT NULL DEFAULT 0,
  n_spawned    INTEGER NOT NULL DEFAULT 0,
  n_updated    INTEGER NOT NULL DEFAULT 0,
  n_moved      INTEGER NOT NULL DEFAULT 0,
  n_uncertain  INTEGER NOT NULL DEFAULT 0,
  n_recovered  INTEGER NOT NULL DEFAULT 0,
  n_removed    INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX revisions_by_seq ON revisions (seq, rev) WHERE seq IS NOT NULL;
CREATE INDEX revisions_by_stamp ON revisions (stamp, rev) WHERE stamp IS NOT NULL;

-- Per perception source: the last applied seq (duplicates and old frames are skipped) and the
-- mode at the head of its stream (set by mode lines and frames' mode fields).
CREATE TABLE sources (
  source   TEXT PRIMARY KEY,
  last_seq INTEGER,
  mode     TEXT NOT NULL CHECK (mode IN ('exploration', 'tracking'))
);

-- Identity and current state of every node that ever existed. Rows are never deleted: a removed
-- node keeps its row (state 'removed') so that history and provenance keep pointing at it.
CREATE TABLE nodes (
  id             INTEGER PRIMARY KEY,
  layer          TEXT NOT NULL CHECK (layer IN ('room', 'support', 'object')),
  name           TEXT,                         -- rooms and map surfaces: their map name
  state          TEXT NOT NULL CHECK (state IN ('persistent', 'uncertain', 'removed')),
  parent_id      INTEGER REFERENCES nodes (id),
  label          TEXT NOT NULL,
  color          TEXT,                         -- NULL: unknown (never a value to match on)
  material       TEXT,
  description    TEXT,
  min_x REAL NOT NULL, min_y REAL NOT NULL, min_z REAL NOT NULL,
  max_x REAL NOT NULL, max_y REAL NOT NULL, max_z REAL NOT NULL,
  first_seen_seq INTEGER,                      -- NULL for map nodes
  last_seen_seq  INTEGER,
  observations   INTEGER NOT NULL DEFAULT 0,   -- detections associated so far
  created_rev    INTEGER NOT NULL REFERENCES revisions (rev),
  updated_rev    INTEGER NOT NULL REFERENCES revisions (rev)
);
CREATE UNIQUE INDEX nodes_by_name ON nodes (layer, name) WHERE name IS NOT NULL;
CREATE INDEX nodes_by_state ON nodes (state, layer);
CREATE INDEX nodes_by_parent ON nodes (parent_id);

-- Every state a node was in, for time travel: the node as of revision R is the row with
-- rev_from <= R < rev_to. rev_to is 2^63-1 while the version is current. A removed node has no
-- version after its removal.
CREATE TABLE node_versions (
  node_id        INTEGER NOT NULL REFERENCES nodes (id),
  rev_from       INTEGER NOT NULL REFERENCES revisions (rev),
  rev_to         INTEGER NOT NULL DEFAULT 9223372036854775807,
  state          TEXT NOT NULL CHECK (state IN ('persistent', 'uncertain')),
  parent_id      INTEGER REFERENCES nodes (id),
  label          TEXT NOT NULL,
  color          TEXT,
  material       TEXT,
  description    TEXT,
  min_x REAL NOT NULL, min_y REAL NOT NULL, min_z REAL NOT NULL,
  max_x REAL NOT NULL, max_y REAL NOT NULL, max_z REAL NOT NULL,
  first_seen_seq INTEGER,
  last_seen_seq  INTEGER,
  observations   INTEGER NOT NULL,
  PRIMARY KEY (node_id, rev_from),
  CHECK (rev_from < rev_to)
) WITHOUT ROWID;
-- Versions alive at R: rev_to > R (few, for recent R) and rev_from <= R.
CREATE INDEX node_versions_alive ON node_versions (rev_to, rev_from);

-- Embedding vectors, stored once per (model, text): a text is embedded once, ever, and vectors of
-- different models are never compared. vector: dim little-endian float32.
CREATE TABLE embeddings (
  id     INTEGER PRIMARY KEY,
  model  TEXT NOT NULL,
  text   TEXT NOT NULL,
  dim    INTEGER NOT NULL,
  vector BLOB NOT NULL,
  UNIQUE (model, text)
);

-- Provenance: every detection of every applied frame, the node it was associated with, and the
-- similarity that decided it.
CREATE TABLE observations (
  id            INTEGER PRIMARY KEY,
  rev           INTEGER NOT NULL REFERENCES revisions (rev),
  det_index     INTEGER NOT NULL,               -- index in the frame's detections array
  node_id       INTEGER REFERENCES nodes (id),  -- NULL: the detection was dropped
  decision      TEXT NOT NULL,                  -- spawn, update, move, recover, dropped
  label         TEXT NOT NULL,
  color         TEXT,
  material      TEXT,
  description   TEXT,
  min_x REAL NOT NULL, min_y REAL NOT NULL, min_z REAL NOT NULL,
  max_x REAL NOT NULL, max_y REAL NOT NULL, max_z REAL NOT NULL,
  confidence    REAL,
  layer         TEXT,
  truth         TEXT,                           -- ground truth id, kept for evaluation only
  score         REAL,                           -- association score (LSF) against node_id
  s_label       REAL,                           -- its components; NULL where missing
  s_colour      REAL,
  s_material    REAL,
  s_description REAL,
  UNIQUE (rev, det_index)
);
CREATE INDEX observations_by_node ON observations (node_id, rev);

-- Audit: every change of a node with its reason in words and the figures that decided it.
CREATE TABLE events (
  id             INTEGER PRIMARY KEY,
  rev            INTEGER NOT NULL REFERENCES revisions (rev),
  node_id        INTEGER NOT NULL REFERENCES nodes (id),
  kind           TEXT NOT NULL CHECK (kind IN ('spawn', 'update', 'move', 'uncertain', 'recover',
                                               'remove', 'reparent', 'map')),
  reason         TEXT NOT NULL,
  observation_id INTEGER REFERENCES observations (id),
  details        TEXT                            -- JSON: LSF components, distances, counts
);
CREATE INDEX events_by_node ON events (node_id, rev);
CREATE INDEX events_by_rev ON events (rev);

-- Current boxes of live (persistent or uncertain) nodes, for spatial predicates and gating.
-- The R*Tree stores 32-bit floats rounded outwards: a candidate filter, never the exact box.
CREATE VIRTUAL TABLE node_boxes USING rtree (node_id, min_x, max_x, min_y, max_y, min_z, max_z);

-- Rejected input, with the reason, so that nothing sent is lost silently.
CREATE TABLE dead_letters (
  id          INTEGER PRIMARY KEY,
  received_at REAL NOT NULL,   -- wall clock (Unix seconds)
  input       TEXT NOT NULL,   -- file path, '-' or the daemon's input
  line_no     INTEGER,
  line        TEXT NOT NULL,   -- the line as received (lossless: invalid UTF-8 is kept as bytes)
  field       TEXT,            -- the offending field, when one is to blame
  error       TEXT NOT NULL
);

-- Marks the file as a lost3dsg database ('L3DS'): a foreign SQLite file is refused, not migrated.
PRAGMA application_id = 1278428243;
