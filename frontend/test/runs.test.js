import { test } from 'node:test';
import assert from 'node:assert/strict';
import { progressFraction, progressDetail } from '../js/runs.js';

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
