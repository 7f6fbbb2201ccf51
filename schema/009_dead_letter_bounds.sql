-- 009: a dead letter keeps at most the first 1 MiB of its line (line_bytes: the whole line's
-- length), and a line rejected again (a file replayed) is not stored twice: line_hash (FNV-1a of
-- what is kept and the length, hex) with input and line_no identifies it. Letters recorded before
-- this migration have no hash; each is recorded once more if its file is replayed.
ALTER TABLE dead_letters ADD COLUMN line_bytes INTEGER;
ALTER TABLE dead_letters ADD COLUMN line_hash TEXT;
UPDATE dead_letters SET line_bytes = length(CAST(line AS BLOB));
CREATE UNIQUE INDEX dead_letters_once ON dead_letters (input, line_no, line_hash);
