-- 005: a node's running mean box at its place. The scene update's estimate, not history: the
-- node's box (nodes, node_versions) follows it once it drifts by more than box_tolerance, so a
-- detector's jitter neither moves the node nor writes a version per frame (docs/scene-update.md).
-- NULL: no estimate yet (the next sighting starts one).
ALTER TABLE nodes ADD COLUMN mean_min_x REAL;
ALTER TABLE nodes ADD COLUMN mean_min_y REAL;
ALTER TABLE nodes ADD COLUMN mean_min_z REAL;
ALTER TABLE nodes ADD COLUMN mean_max_x REAL;
ALTER TABLE nodes ADD COLUMN mean_max_y REAL;
ALTER TABLE nodes ADD COLUMN mean_max_z REAL;
-- Detections in the mean so far, at most box_window.
ALTER TABLE nodes ADD COLUMN mean_samples INTEGER NOT NULL DEFAULT 0;
