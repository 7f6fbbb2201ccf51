-- 008: where the daemon stopped in each file it follows, so that a restart reads on from there
-- instead of from the start (docs/running-on-a-robot.md). A frame read again would be skipped as a
-- duplicate anyway; a rejected line would be recorded in dead_letters twice. inode: the file's
-- identity; another file at the same path (rotated while the daemon was down) starts at 0.
CREATE TABLE input_positions (
  input   TEXT PRIMARY KEY,     -- the path as given to --input
  device  INTEGER NOT NULL,
  inode   INTEGER NOT NULL,
  offset  INTEGER NOT NULL,     -- bytes of whole lines consumed
  line_no INTEGER NOT NULL      -- lines consumed
) WITHOUT ROWID;
