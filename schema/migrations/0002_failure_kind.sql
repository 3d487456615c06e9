-- aex blackboard, schema version 2: why an action failed, as a kind the scheduler acts on
-- (actions.reason keeps the words for people). 'none' for an action that did not fail.
ALTER TABLE actions ADD COLUMN failure TEXT NOT NULL DEFAULT 'none'
  CHECK (failure IN ('none', 'sensor_fault', 'unreachable', 'target_gone', 'no_reading',
                     'no_result', 'aborted', 'refused', 'interrupted', 'crashed'));

-- Actions recorded before the kind existed: read it off the words they were written with.
UPDATE actions SET failure = CASE
    WHEN state = 'interrupted' THEN 'interrupted'
    WHEN reason LIKE 'sensor failed%' THEN 'sensor_fault'
    WHEN reason LIKE 'unreachable%' THEN 'unreachable'
    WHEN reason LIKE 'target vanished%' THEN 'target_gone'
    WHEN reason LIKE 'aborted%' THEN 'aborted'
    WHEN reason LIKE 'refused by the blackboard%' THEN 'refused'
    WHEN reason LIKE 'no return%' OR reason LIKE 'no contact%' OR reason LIKE 'no firm contact%'
      THEN 'no_reading'
    ELSE 'no_result' END
  WHERE state IN ('failed', 'interrupted');
