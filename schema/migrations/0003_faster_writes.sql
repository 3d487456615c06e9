-- aex blackboard, schema version 3: the same data, written with fewer pages and less work.
--
-- 1. CHECK constraints as comparisons joined by OR instead of IN lists. SQLite evaluates an IN
--    list of more than two values by building a temporary table each time a statement runs:
--    for every descriptor, status change, entity and action the store writes, an allocation, a
--    B-tree and its release (1.5 µs a row, a third of a small action's commit). Both forms
--    accept and refuse exactly the same values (a NULL passes both; the columns are NOT NULL).
--    Only the text of a constraint changes, not a row or an index, so these tables are edited
--    in place, as SQLite's documentation allows for a CHECK constraint
--    (https://www.sqlite.org/lang_altertable.html, "writable_schema").
--
-- 2. The actions table without its two UNIQUE indexes on seq and finished_seq. An action's row
--    is written twice (its start, then its outcome), and each index was a page more in the log
--    both times: 3 of the 9 pages a one-descriptor action wrote. The one writer draws every
--    seq from one counter, and loading a database checks that the actions' seqs rise with their
--    ids, so nothing the indexes caught can go unnoticed. The table is made again (SQLite
--    cannot drop a constraint): copied, the old one dropped, the copy renamed; the store runs
--    migrations with foreign keys off and checks them all before it commits.

PRAGMA writable_schema = ON;

UPDATE sqlite_schema
   SET sql = replace(sql,
     'CHECK (kind IN (''workspace'', ''object'', ''surface'', ''edge'', ''vertex''))',
     'CHECK (kind = ''workspace'' OR kind = ''object'' OR kind = ''surface'' OR kind = ''edge'''
       || ' OR kind = ''vertex'')')
 WHERE type = 'table' AND name = 'entities';

UPDATE sqlite_schema
   SET sql = replace(sql,
     'CHECK (status IN (''hypothesized'', ''verified'', ''rejected'', ''superseded''))',
     'CHECK (status = ''hypothesized'' OR status = ''verified'' OR status = ''rejected'''
       || ' OR status = ''superseded'')')
 WHERE type = 'table' AND name IN ('descriptors', 'descriptor_status');

-- Off again, and this connection's copy of the schema read anew from the edited text. The
-- table made below is an ordinary schema change, which raises the schema's version number and
-- so tells every other connection to read the schema again too.
PRAGMA writable_schema = RESET;

CREATE TABLE actions_v3 (
  id               INTEGER PRIMARY KEY,
  seq              INTEGER NOT NULL,
  session_id       INTEGER REFERENCES sessions(id),
  knowledge_source TEXT    NOT NULL,
  sensor           TEXT    NOT NULL,
  target_id        INTEGER REFERENCES entities(id),
  state            TEXT    NOT NULL
                   CHECK (state = 'running' OR state = 'succeeded' OR state = 'failed'
                          OR state = 'interrupted'),
  reason           TEXT    NOT NULL DEFAULT '',
  started_at       REAL    NOT NULL,
  finished_at      REAL,
  finished_seq     INTEGER,
  robot_time_s     REAL    NOT NULL DEFAULT 0,
  descriptor_count INTEGER NOT NULL DEFAULT 0,
  failure          TEXT    NOT NULL DEFAULT 'none'
                   CHECK (failure = 'none' OR failure = 'sensor_fault' OR failure = 'unreachable'
                          OR failure = 'target_gone' OR failure = 'no_reading'
                          OR failure = 'no_result' OR failure = 'aborted' OR failure = 'refused'
                          OR failure = 'interrupted' OR failure = 'crashed')
);
INSERT INTO actions_v3 (id, seq, session_id, knowledge_source, sensor, target_id, state, reason,
                        started_at, finished_at, finished_seq, robot_time_s, descriptor_count,
                        failure)
SELECT id, seq, session_id, knowledge_source, sensor, target_id, state, reason, started_at,
       finished_at, finished_seq, robot_time_s, descriptor_count, failure
  FROM actions;
DROP TABLE actions;
-- The views and the other tables' references name "actions" and find the new table under it;
-- with the legacy rename they are left as they are (the modern rename would try to rewrite the
-- views while no table of that name exists).
PRAGMA legacy_alter_table = ON;
ALTER TABLE actions_v3 RENAME TO actions;
PRAGMA legacy_alter_table = OFF;
