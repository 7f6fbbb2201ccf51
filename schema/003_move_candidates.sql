-- 003: a node's open question "did it move there?". When a detection far from a node matched
-- it but could not claim a move (a look-alike as similar, or descriptions that disagree), the
-- detection became a new node and the old one points at it here. If the old node's place is
-- then seen empty, the two are one object that moved: the old node takes the new one's place
-- and keeps its id. Seen at its own place again, the question is closed (NULL).
ALTER TABLE nodes ADD COLUMN moved_to INTEGER REFERENCES nodes (id);
-- On a node removed by such a merge, moved_to names the node it became; it never comes back.
