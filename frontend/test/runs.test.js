import { test } from 'node:test';
import assert from 'node:assert/strict';
import { progressFraction, progressDetail, laterRunState } from '../js/runs.js';

test('progress fraction from the run record', () => {
  assert.equal(progressFraction({ status: 'running', progress: { fraction: 0.25, trials: [] } }), 0.25);
  assert.equal(progressFraction({ status: 'finished', progress: { fraction: 0.9 } }), 1);
  assert.equal(progressFraction({ status: 'queued', progress: 0.5 }), 0.5);
  assert.equal(progressFraction({ status: 'running', progress: { fraction: 1.5 } }), 1);
  assert.equal(progressFraction({ status: 'queued' }), 0);
  assert.equal(progressFraction(null), 0);
});

test('progress detail groups the running trials by day and phase', () => {
  assert.equal(progressDetail({ progress: { trials: [{ trial: 0, day: 2, phase: 'optimize' }] } }), 'day 2 · optimize');
  assert.equal(progressDetail({ progress: { trials: [
    { trial: 0, day: 2, phase: 'optimize' }, { trial: 1, day: 2, phase: 'optimize' }, { trial: 2, day: 1, phase: 'wake' },
  ] } }), '2× day 2 · optimize, 1× day 1 · wake');
  assert.equal(progressDetail({ progress: { fraction: 0 } }), '');
});

test('a poll answered after a live update never moves a run back', () => {
  const live = { id: 4, status: 'running', progress: { fraction: 0.5 } };
  // An older answer: less progress, or an earlier status, keeps what the live update said.
  assert.deepEqual(laterRunState(live, { id: 4, status: 'running', progress: { fraction: 0.4 }, created: 't' }),
    { id: 4, status: 'running', progress: { fraction: 0.5 }, created: 't' });
  const finished = { id: 4, status: 'finished', progress: { fraction: 1 }, error: null };
  assert.deepEqual(laterRunState(finished, { id: 4, status: 'running', progress: { fraction: 0.9 } }),
    { id: 4, status: 'finished', progress: { fraction: 1 }, error: null });
  assert.equal(laterRunState(live, { id: 4, status: 'queued', progress: { fraction: 0 } }).status, 'running');
  // A newer one wins: more progress, a later status, or another run.
  const ahead = { id: 4, status: 'running', progress: { fraction: 0.6 } };
  assert.equal(laterRunState(live, ahead), ahead);
  const failed = { id: 4, status: 'failed', progress: { fraction: 0.5 }, error: 'boom' };
  assert.equal(laterRunState(live, failed), failed);
  const other = { id: 5, status: 'queued', progress: { fraction: 0 } };
  assert.equal(laterRunState(live, other), other);
  assert.equal(laterRunState(undefined, live), live);
});
