-- aex blackboard, schema version 1.
--
-- Every table that records a change has a `seq` column drawn from one monotonic counter, so
-- the view `events` lists every change in the order it happened. Descriptors are never
-- updated: a new estimate is a new row that supersedes the old one, and a status change is a
-- row of descriptor_status. Times: *_at columns are wall-clock Unix seconds, *_s columns are
-- robot time in seconds. Lengths in metres, angles in radians.

CREATE TABLE sessions (
  id          INTEGER PRIMARY KEY,
  seq         INTEGER NOT NULL UNIQUE,
  name        TEXT    NOT NULL,
  started_at  REAL    NOT NULL,
  config_json TEXT    NOT NULL DEFAULT '{}'
);

CREATE TABLE actions (
  id               INTEGER PRIMARY KEY,
  seq              INTEGER NOT NULL UNIQUE,
  session_id       INTEGER REFERENCES sessions(id),
  knowledge_source TEXT    NOT NULL,
  sensor           TEXT    NOT NULL,
  target_id        INTEGER REFERENCES entities(id),
  state            TEXT    NOT NULL
                   CHECK (state IN ('running', 'succeeded', 'failed', 'interrupted')),
  reason           TEXT    NOT NULL DEFAULT '',
  started_at       REAL    NOT NULL,
  finished_at      REAL,
  finished_seq     INTEGER UNIQUE,
  robot_time_s     REAL    NOT NULL DEFAULT 0,
  descriptor_count INTEGER NOT NULL DEFAULT 0
);

CREATE TABLE entities (
  id        INTEGER PRIMARY KEY,
  seq       INTEGER NOT NULL UNIQUE,
  kind      TEXT    NOT NULL
            CHECK (kind IN ('workspace', 'object', 'surface', 'edge', 'vertex')),
  parent_id INTEGER REFERENCES entities(id),
  label     TEXT    NOT NULL,
  action_id INTEGER REFERENCES actions(id)
);
CREATE INDEX entities_by_parent ON entities(parent_id);

CREATE TABLE observations (
  id               INTEGER PRIMARY KEY,
  seq              INTEGER NOT NULL UNIQUE,
  action_id        INTEGER NOT NULL REFERENCES actions(id),
  kind             TEXT    NOT NULL,
  sensor           TEXT    NOT NULL,
  sensor_pose_json TEXT,
  encoding         TEXT    NOT NULL,
  meta_json        TEXT    NOT NULL DEFAULT '{}',
  data             BLOB    NOT NULL
);
CREATE INDEX observations_by_action ON observations(action_id);

CREATE TABLE descriptors (
  id               INTEGER PRIMARY KEY,
  seq              INTEGER NOT NULL UNIQUE,
  entity_id        INTEGER NOT NULL REFERENCES entities(id),
  name             TEXT    NOT NULL,
  value_type       TEXT    NOT NULL,
  value_json       TEXT    NOT NULL,
  status           TEXT    NOT NULL
                   CHECK (status IN ('hypothesized', 'verified', 'rejected', 'superseded')),
  confidence       REAL,
  covariance_json  TEXT,
  knowledge_source TEXT    NOT NULL,
  sensor           TEXT    NOT NULL,
  action_id        INTEGER NOT NULL REFERENCES actions(id),
  supersedes_id    INTEGER REFERENCES descriptors(id),
  time_s           REAL    NOT NULL,
  recorded_at      REAL    NOT NULL
);
CREATE INDEX descriptors_by_entity ON descriptors(entity_id, name);
CREATE INDEX descriptors_by_action ON descriptors(action_id);

CREATE TABLE descriptor_status (
  seq           INTEGER PRIMARY KEY,
  descriptor_id INTEGER NOT NULL REFERENCES descriptors(id),
  status        TEXT    NOT NULL
                CHECK (status IN ('hypothesized', 'verified', 'rejected', 'superseded')),
  action_id     INTEGER REFERENCES actions(id),
  reason        TEXT    NOT NULL DEFAULT ''
);
CREATE INDEX descriptor_status_by_descriptor ON descriptor_status(descriptor_id, seq);

CREATE TABLE decisions (
  id               INTEGER PRIMARY KEY,
  seq              INTEGER NOT NULL UNIQUE,
  session_id       INTEGER REFERENCES sessions(id),
  decided_at       REAL    NOT NULL,
  chooser          TEXT    NOT NULL CHECK (chooser IN ('rules', 'operator')),
  knowledge_source TEXT    NOT NULL,
  target_id        INTEGER REFERENCES entities(id),
  action_id        INTEGER REFERENCES actions(id),
  explanation_json TEXT    NOT NULL DEFAULT '{}'
);

-- ---------------------------------------------------------------------------------------
-- Views for people.

-- Each descriptor with the status it has now (its latest status row, else the one it was
-- posted with).
CREATE VIEW descriptor_now AS
SELECT d.*,
       COALESCE((SELECT s.status FROM descriptor_status s
                 WHERE s.descriptor_id = d.id ORDER BY s.seq DESC LIMIT 1),
                d.status) AS status_now
FROM descriptors d;

-- The descriptors that hold now (hypothesized or verified), per entity.
CREATE VIEW current_descriptors AS
SELECT e.id AS entity_id, e.kind AS entity_kind, e.label AS entity_label,
       d.name, d.value_json AS value, d.status_now AS status, d.confidence,
       d.knowledge_source, d.sensor, d.action_id, d.id AS descriptor_id, d.seq
FROM descriptor_now d JOIN entities e ON e.id = d.entity_id
WHERE d.status_now IN ('hypothesized', 'verified');

-- Objects with their latest position and bounding box (metres, robot frame).
CREATE VIEW objects_summary AS
SELECT o.id AS object_id, o.label,
       (SELECT json_extract(c.value, '$[0]') FROM current_descriptors c
          WHERE c.entity_id = o.id AND c.name = 'object.position' ORDER BY c.seq DESC LIMIT 1) AS x,
       (SELECT json_extract(c.value, '$[1]') FROM current_descriptors c
          WHERE c.entity_id = o.id AND c.name = 'object.position' ORDER BY c.seq DESC LIMIT 1) AS y,
       (SELECT json_extract(c.value, '$[2]') FROM current_descriptors c
          WHERE c.entity_id = o.id AND c.name = 'object.position' ORDER BY c.seq DESC LIMIT 1) AS z,
       (SELECT json_extract(c.value, '$.min') FROM current_descriptors c
          WHERE c.entity_id = o.id AND c.name = 'object.bbox' ORDER BY c.seq DESC LIMIT 1) AS bbox_min,
       (SELECT json_extract(c.value, '$.max') FROM current_descriptors c
          WHERE c.entity_id = o.id AND c.name = 'object.bbox' ORDER BY c.seq DESC LIMIT 1) AS bbox_max,
       (SELECT COUNT(*) FROM entities s WHERE s.parent_id = o.id AND s.kind = 'surface') AS surfaces
FROM entities o
WHERE o.kind = 'object';

-- Surfaces with their current plane n·x = offset (outward unit normal).
CREATE VIEW surfaces_planes AS
SELECT s.id AS surface_id, s.parent_id AS object_id, s.label,
       json_extract(c.value, '$.normal[0]') AS nx,
       json_extract(c.value, '$.normal[1]') AS ny,
       json_extract(c.value, '$.normal[2]') AS nz,
       json_extract(c.value, '$.offset') AS offset,
       c.status, c.knowledge_source, c.sensor, c.action_id
FROM entities s
LEFT JOIN current_descriptors c
  ON c.entity_id = s.id AND c.name = 'surface.plane'
 AND c.seq = (SELECT MAX(c2.seq) FROM current_descriptors c2
              WHERE c2.entity_id = s.id AND c2.name = 'surface.plane')
WHERE s.kind = 'surface';

-- Actions with their outcomes.
CREATE VIEW actions_outcomes AS
SELECT a.id AS action_id, a.session_id, a.knowledge_source, a.sensor,
       a.target_id, t.kind AS target_kind, t.label AS target_label,
       a.state, a.reason,
       strftime('%Y-%m-%d %H:%M:%f', a.started_at, 'unixepoch') AS started,
       ROUND(a.finished_at - a.started_at, 3) AS wall_s,
       a.robot_time_s, a.descriptor_count,
       (SELECT COUNT(*) FROM observations o WHERE o.action_id = a.id) AS observations
FROM actions a LEFT JOIN entities t ON t.id = a.target_id;

-- Scheduling decisions, with what came of the chosen action.
CREATE VIEW decisions_log AS
SELECT d.id AS decision_id, d.session_id,
       strftime('%Y-%m-%d %H:%M:%f', d.decided_at, 'unixepoch') AS decided,
       d.chooser, d.knowledge_source, d.target_id, t.label AS target_label,
       d.action_id, a.state AS action_state, a.reason AS action_reason,
       d.explanation_json AS explanation
FROM decisions d
LEFT JOIN entities t ON t.id = d.target_id
LEFT JOIN actions a ON a.id = d.action_id;

-- Every change, in order.
CREATE VIEW events AS
SELECT seq, 'session_started' AS kind, id AS subject_id, NULL AS action_id, name AS detail
  FROM sessions
UNION ALL
SELECT seq, 'action_started', id, id, knowledge_source || ' (' || sensor || ')' FROM actions
UNION ALL
SELECT finished_seq, 'action_' || state, id, id, reason FROM actions WHERE finished_seq IS NOT NULL
UNION ALL
SELECT seq, 'entity_created', id, action_id, kind || ' ' || label FROM entities
UNION ALL
SELECT seq, 'observation_stored', id, action_id, kind || ' from ' || sensor FROM observations
UNION ALL
SELECT seq, 'descriptor_posted', id, action_id, name || ' on entity ' || entity_id FROM descriptors
UNION ALL
SELECT seq, 'status_changed', descriptor_id, action_id, status || COALESCE(': ' || NULLIF(reason, ''), '')
  FROM descriptor_status
UNION ALL
SELECT seq, 'decision_recorded', id, action_id, chooser || ' chose ' || knowledge_source FROM decisions
ORDER BY seq;
