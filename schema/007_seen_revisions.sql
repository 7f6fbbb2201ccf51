-- 007: the revisions of a node's first and last sightings, the scene update's evidence. Seqs are
-- per source, so two robots' seqs cannot be compared; revisions are the database's one order of
-- applied frames. Re-identification compares these: a removed node and a new one were never seen
-- together when the first's last sighting is before the second's first (docs/scene-update.md).
-- NULL: never detected (map nodes). A database made before 007 takes them from its observations.
ALTER TABLE nodes ADD COLUMN first_seen_rev INTEGER;
ALTER TABLE nodes ADD COLUMN last_seen_rev INTEGER;
UPDATE nodes SET
  first_seen_rev = (SELECT MIN(rev) FROM observations WHERE node_id = nodes.id),
  last_seen_rev = (SELECT MAX(rev) FROM observations WHERE node_id = nodes.id);
