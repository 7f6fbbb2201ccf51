-- 002: what the scene update accumulates per node between frames. This is the current belief,
-- not history: time travel reads node_versions; these tables let a restarted engine continue
-- exactly where it stopped.

-- Consecutive frames in which the node was in view (not occluded) and not detected.
ALTER TABLE nodes ADD COLUMN misses INTEGER NOT NULL DEFAULT 0;

-- The node's description embedding: the running mean of its detections' sentence embeddings
-- (unit vectors; the mean is renormalised), with the model that made them.
CREATE TABLE node_embeddings (
  node_id INTEGER PRIMARY KEY REFERENCES nodes (id),
  model   TEXT NOT NULL,
  count   INTEGER NOT NULL,         -- embeddings averaged so far
  vector  BLOB NOT NULL             -- little-endian float32, unit length
);

-- Votes for a node's label, colour and material: the majority is the node's value, so that one
-- noisy VLM answer does not decide.
CREATE TABLE node_attribute_votes (
  node_id   INTEGER NOT NULL REFERENCES nodes (id),
  attribute TEXT NOT NULL CHECK (attribute IN ('label', 'color', 'material')),
  value     TEXT NOT NULL,
  votes     INTEGER NOT NULL,
  last_rev  INTEGER NOT NULL,       -- breaks ties: the most recent value wins
  PRIMARY KEY (node_id, attribute, value)
) WITHOUT ROWID;
