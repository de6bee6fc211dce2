import { test } from 'node:test';
import assert from 'node:assert/strict';
import { presetFor, summaryRow, presetGroups, suitePair, suitePairsFor, SUITE_GROUP } from '../js/lib/presets.js';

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

/** Suite presets as GET /api/presets serves them (backend/experiment/suite.cpp): task-major, no published. */
const suite = (task, taskTitle, data, method, methodTitle, keys) => ({
  name: `suite-${task}-${method}`, title: `${taskTitle}: ${methodTitle}`, table: 'suite', config: { ...data, ...keys }, published: null,
  suite: { task, task_title: taskTitle, method, method_title: methodTitle },
});
const SINE4 = { dataset: 'sine', days: 4, split: 'contiguous', split_column: 0 };
const SINE10 = { dataset: 'sine', days: 10, split: 'contiguous', split_column: 0 };
const SUITE = [
  suite('sine-4', 'sine, 4 contiguous days along x', SINE4, 'online', 'online learning only, days in order (default profile)', { profile: 'default', method: 'online' }),
  suite('sine-4', 'sine, 4 contiguous days along x', SINE4, 'archiving', 'wake-sleep keeping every day\u2019s data (Table 6.4\u2019s keys, thesis profile): a ceiling with storage',
    { profile: 'thesis', method: 'wake_sleep', archiving: true }),
  suite('sine-4', 'sine, 4 contiguous days along x', { dataset: 'sine' }, 'iid', 'online learning over all days\u2019 points shuffled together as one day (no shift)',
    { profile: 'default', method: 'online', order: 'shuffled' }),
  suite('sine-10', 'sine, 10 contiguous days along x', SINE10, 'online', 'online learning only, days in order (default profile)', { profile: 'default', method: 'online' }),
  suite('sine-10', 'sine, 10 contiguous days along x', { dataset: 'sine' }, 'iid', 'online learning over all days\u2019 points shuffled together as one day (no shift)',
    { profile: 'default', method: 'online', order: 'shuffled' }),
];

test('the preset menu groups the thesis\u2019 tables and the suite apart, in the served order', () => {
  const groups = presetGroups([...presets, ...SUITE, { name: 'loose', title: 'Loose' }]);
  assert.deepEqual(groups.map((g) => [g.label, g.presets.map((p) => p.name)]), [
    ['Table 6.1', ['table-6.1-1e-50']],
    ['Table 6.4', ['table-6.4-4days', 'table-6.4-4days-bounds-off']],
    ['Table 6.5', ['table-6.5-nelson']],
    [SUITE_GROUP, SUITE.map((p) => p.name)],
    ['Other', ['loose']],
  ]);
  assert.equal(SUITE_GROUP, 'Suite: task \u00d7 method');
  assert.deepEqual(presetGroups([]), []);
});

test('a suite preset\u2019s task and method are the ones the server names', () => {
  assert.deepEqual(suitePair(SUITE[1]), {
    task: 'sine-4', method: 'archiving', taskTitle: 'sine, 4 contiguous days along x',
    methodTitle: 'wake-sleep keeping every day\u2019s data (Table 6.4\u2019s keys, thesis profile): a ceiling with storage',
  });
  // A task's name may hold a hyphen and a title a colon: nothing is read out of the name or the title.
  const arm = { ...SUITE[0], name: 'suite-x', title: 'a: b: c',
    suite: { task: 'arm-2', task_title: 'arm: 2 links', method: 'wake_sleep', method_title: 'ws' } };
  assert.deepEqual(suitePair(arm), { task: 'arm-2', method: 'wake_sleep', taskTitle: 'arm: 2 links', methodTitle: 'ws' });
  assert.equal(suitePair(presets[0]), null);
  assert.equal(suitePair({ ...SUITE[0], suite: undefined }), null);
  assert.equal(suitePair(null), null);
});

test('a run is every suite pair whose config it is, thesis presets aside', () => {
  const pairs = (config) => suitePairsFor([...presets, ...SUITE], config).map((p) => `${p.task}/${p.method}`);
  assert.deepEqual(pairs(resolved({ method: 'online', days: 4, split: 'contiguous', split_column: 0, profile: 'default' })), ['sine-4/online']);
  // archiving is wake-sleep plus a key: the more specific row.
  assert.deepEqual(pairs(resolved({ days: 4, split: 'contiguous', split_column: 0, profile: 'thesis', archiving: true })), ['sine-4/archiving']);
  // A one-day row is the same config on every slab task of its data.
  assert.deepEqual(pairs(resolved({ method: 'online', order: 'shuffled', profile: 'default' })), ['sine-4/iid', 'sine-10/iid']);
  assert.deepEqual(pairs(resolved({ method: 'online', days: 3, split: 'contiguous', split_column: 0, profile: 'default' })), []);
});
