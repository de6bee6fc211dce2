import { test } from 'node:test';
import assert from 'node:assert/strict';
import { presetFor, summaryRow } from '../js/lib/presets.js';

const presets = [
  { name: 'table-6.1-1e-50', title: 'Online, threshold 1e-50', table: '6.1',
    config: { dataset: 'sine', epochs: 1, method: 'online', online: { splitting_threshold: 1e-50 } },
    published: { size: 27, ll_avg: 72.43, ll_best: 72.77, rmse_avg: 0.0785, rmse_best: 0.0769 } },
  { name: 'table-6.4-4days', title: 'Wake-sleep, 4 days', table: '6.4',
    config: { dataset: 'sine', days: 4, method: 'wake_sleep' }, published: null },
  { name: 'table-6.4-4days-bounds-off', title: 'Wake-sleep, 4 days, bounds off', table: '6.4',
    config: { dataset: 'sine', days: 4, method: 'wake_sleep', optimization: { bounds: false } }, published: null },
  { name: 'table-6.5-nelson', title: 'Nelson', table: '6.5', config: { dataset: 'nelson', method: 'online' }, published: null },
];

const resolved = (overrides) => ({
  dataset: 'sine', method: 'wake_sleep', trials: 10, seed: 1, days: 1, epochs: 1,
  online: { splitting_threshold: 1e-60, window: 25 }, optimization: { bounds: true, iterations: 40 }, ...overrides,
});

test('a run is the preset whose every key it has, the most specific one winning', () => {
  assert.equal(presetFor(presets, resolved({ method: 'online', online: { splitting_threshold: 1e-50, window: 25 } })).name, 'table-6.1-1e-50');
  assert.equal(presetFor(presets, resolved({ days: 4 })).name, 'table-6.4-4days');
  assert.equal(presetFor(presets, resolved({ days: 4, optimization: { bounds: false, iterations: 40 } })).name, 'table-6.4-4days-bounds-off');
  assert.equal(presetFor(presets, resolved({ days: 3 })), null);
  assert.equal(presetFor([], resolved({})), null);
  // A suite row that spells out the split keys matches a Table 6.4 run too: the thesis' preset wins.
  const suiteRow = { name: 'suite-sine-4-wake_sleep_thesis', title: 'sine, 4 days: wake-sleep', table: 'suite',
    config: { dataset: 'sine', days: 4, split: 'contiguous', method: 'wake_sleep' }, published: null };
  assert.equal(presetFor([suiteRow, ...presets], resolved({ days: 4, split: 'contiguous' })).name, 'table-6.4-4days');
  assert.equal(presetFor([suiteRow], resolved({ days: 4, split: 'contiguous' })).name, 'suite-sine-4-wake_sleep_thesis');
  // A dataset named in a preset matches the same name in the {name, …} form of a resolved config.
  assert.equal(presetFor(presets, resolved({ dataset: { name: 'nelson', outputs: 1 }, method: 'online' })).name, 'table-6.5-nelson');
  assert.equal(presetFor(presets, resolved({ dataset: { name: 'plane', outputs: 1 }, method: 'online' })), null);
});

test('a run\u2019s summary row carries its preset\u2019s title and the thesis\u2019 figures', () => {
  const summary = { trials: 10, rmse_avg: 0.08 };
  const run = { id: 5, config: resolved({ method: 'online', online: { splitting_threshold: 1e-50 } }), summary };
  assert.deepEqual(summaryRow(run, presets), {
    runId: 5, label: '#5 online · sine · 1 day · 1e-50', sublabel: 'Online, threshold 1e-50', summary, trials: 10,
    published: presets[0].published, publishedLabel: 'Table 6.1',
  });
  const plain = summaryRow({ id: 6, config: resolved({ days: 3 }), summary }, presets);
  assert.equal(plain.sublabel, '');
  assert.equal(plain.published, null);
  assert.equal(plain.publishedLabel, '');
});
