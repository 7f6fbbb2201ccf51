-- 006: the database's mode. A `mode` line without `source` switches every source: those in
-- `sources` (updated in the same transaction) and those first seen after it, which start in the
-- mode stored here. A new database starts in exploration (docs/ingest-format.md, "mode").
CREATE TABLE database_mode (
  id   INTEGER PRIMARY KEY CHECK (id = 1),  -- one row
  mode TEXT NOT NULL CHECK (mode = 'exploration' OR mode = 'tracking')
);
INSERT INTO database_mode (id, mode) VALUES (1, 'exploration');
