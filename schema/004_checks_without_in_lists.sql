-- 004: the same CHECK constraints, written as comparisons. SQLite codes `x IN (a, b, c)` with
-- three or more constants as a temporary b-tree built for every row it checks: a third of the
-- instructions of a tracking frame's writes. `x = a OR x = b OR x = c` admits exactly the same
-- values and costs a few comparisons.
-- Only the text of the constraints changes, and every stored row satisfies the new text, so this
-- is SQLite's documented writable_schema procedure for constraint changes, not a table rebuild;
-- migrate() then bumps schema_version so that every connection reads the new schema.
PRAGMA writable_schema = ON;
UPDATE sqlite_schema
SET sql = replace(replace(sql,
  'CHECK (layer IN (''room'', ''support'', ''object''))',
  'CHECK (layer = ''room'' OR layer = ''support'' OR layer = ''object'')'),
  'CHECK (state IN (''persistent'', ''uncertain'', ''removed''))',
  'CHECK (state = ''persistent'' OR state = ''uncertain'' OR state = ''removed'')')
WHERE type = 'table' AND name = 'nodes';
UPDATE sqlite_schema
SET sql = replace(sql,
  'CHECK (kind IN (''spawn'', ''update'', ''move'', ''uncertain'', ''recover'',
                                               ''remove'', ''reparent'', ''map''))',
  'CHECK (kind = ''spawn'' OR kind = ''update'' OR kind = ''move'' OR kind = ''uncertain'' OR
                                kind = ''recover'' OR kind = ''remove'' OR kind = ''reparent'' OR
                                kind = ''map'')')
WHERE type = 'table' AND name = 'events';
UPDATE sqlite_schema
SET sql = replace(sql,
  'CHECK (attribute IN (''label'', ''color'', ''material''))',
  'CHECK (attribute = ''label'' OR attribute = ''color'' OR attribute = ''material'')')
WHERE type = 'table' AND name = 'node_attribute_votes';
PRAGMA writable_schema = OFF;
