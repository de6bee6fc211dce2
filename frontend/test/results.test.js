import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { resultBars, suiteTable, RESULT_CHARTS, SUITE_CELL_FIGURES } from '../js/lib/results.js';
import { summaryRow } from '../js/lib/presets.js';

/** GET /api/summary/fields as the server sends it (tests/server/test_summary_fields.cpp keeps it so). */
const FIELDS = JSON.parse(readFileSync(new URL('./fixtures/summary-fields.json', import.meta.url), 'utf8'));

const THESIS = {
  name: 'table-6.1-1e-50', title: 'Online, 1 epoch, threshold 1e-50', table: '6.1',
  config: { dataset: 'sine', epochs: 1, method: 'online', online: { splitting_threshold: 1e-50 }, profile: 'thesis' },
  published: { size: 27, ll_avg: 72.43, ll_best: 72.77, rmse_avg: 0.0785, rmse_best: 0.0769 },
};
const suite = (task, taskTitle, data, method, methodTitle, keys) => ({
  name: `suite-${task}-${method}`, title: `${taskTitle}: ${methodTitle}`, table: 'suite', config: { ...data, ...keys }, published: null,
  suite: { task, task_title: taskTitle, method, method_title: methodTitle },
});
const slabs = (days) => ({ dataset: 'sine', days, split: 'contiguous', split_column: 0 });
const ONLINE = ['online', 'online learning only (default profile)', { profile: 'default', method: 'online' }];
const WAKE_SLEEP = ['wake_sleep', 'wake-sleep (default profile)', { profile: 'default', method: 'wake_sleep' }];
const IID = ['iid', 'online, all days shuffled as one (no shift)', { profile: 'default', method: 'online', order: 'shuffled' }];
const PRESETS = [THESIS,
  suite('sine-4', 'sine, 4 days', slabs(4), ...ONLINE), suite('sine-4', 'sine, 4 days', slabs(4), ...WAKE_SLEEP),
  suite('sine-4', 'sine, 4 days', { dataset: 'sine' }, ...IID),
  suite('sine-10', 'sine, 10 days', slabs(10), ...ONLINE), suite('sine-10', 'sine, 10 days', slabs(10), ...WAKE_SLEEP),
  suite('sine-10', 'sine, 10 days', { dataset: 'sine' }, ...IID),
];

/** A finished run as GET /api/runs/{id} sends it: the resolved config, the summary. */
const run = (id, config, summary, status = 'finished') => ({
  id, status,
  config: { dataset: 'sine', method: 'online', days: 1, epochs: 1, trials: 2, seed: 1, profile: 'default', online: { splitting_threshold: 1e-60 }, ...config },
  summary: status === 'finished' ? { trials: 2, ...summary } : null,
});
const SUMMARY = {
  ll_avg: 40, ll_std: 2, rmse_avg: 0.1, rmse_std: 0.01, mse_avg: 0.01, mse_std: 0.002, bwt_avg: null, bwt_rel_avg: null,
};

test('the results charts draw the log likelihood, and RMSE beside MSE', () => {
  assert.deepEqual(RESULT_CHARTS.map((c) => [c.id, c.figures]), [['ll', ['ll_avg']], ['rmse', ['rmse_avg', 'mse_avg']]]);
  assert.deepEqual(SUITE_CELL_FIGURES, ['rmse_avg', 'bwt_avg', 'bwt_rel_avg']);
});

test('bars per configuration: ours with std whiskers, the thesis\u2019 printed figure beside our MSE', () => {
  const runs = [
    run(1, { profile: 'thesis', online: { splitting_threshold: 1e-50 } }, SUMMARY),
    run(2, { days: 4, split: 'contiguous', split_column: 0 }, { ...SUMMARY, ll_avg: -10, ll_std: 4, rmse_avg: 0.3, rmse_std: null, mse_avg: 'nan' }),
  ];
  const rows = runs.map((r) => summaryRow(r, PRESETS));
  const ll = resultBars(rows, FIELDS, ['ll_avg']);
  assert.deepEqual(ll.labels, ['#1 online · sine · 1 day · 1e-50', '#2 online · sine · 4 days · 1e-60']);
  assert.deepEqual(ll.titles, ['Online, 1 epoch, threshold 1e-50 · Table 6.1', 'sine, 4 days: online learning only (default profile)']);
  assert.deepEqual(ll.datasets, [
    { name: 'll_avg', label: 'test log likelihood, mean ± std', thesis: false,
      values: [40, -10], errors: [2, 4], note: '' },
    { name: 'll_avg', label: 'thesis: test log likelihood, mean, as printed', thesis: true, values: [72.43, null], errors: null, note: '' },
  ]);
  // From the lowest whisker's end to the thesis' bar.
  assert.deepEqual(ll.range, { min: -14, max: 72.43 });

  const rmse = resultBars(rows, FIELDS, ['rmse_avg', 'mse_avg']);
  assert.deepEqual(rmse.datasets.map((d) => [d.name, d.thesis, d.values, d.errors]), [
    ['rmse_avg', false, [0.1, 0.3], [0.01, null]],
    ['mse_avg', false, [0.01, null], [0.002, 0.002]], // a "nan" figure draws no bar
    ['rmse_avg', true, [0.0785, null], null],
  ]);
  const mse = FIELDS.find((f) => f.name === 'mse_avg');
  assert.equal(rmse.datasets[1].label, `${mse.label} ± std`);
  // The thesis' "RMSE" bar carries the served note that it behaves like an MSE.
  assert.equal(rmse.datasets[2].note, FIELDS.find((f) => f.name === 'rmse_avg').published_title);
  assert.deepEqual(rmse.range, { min: 0, max: 0.3 });
});

test('without a thesis preset there are no thesis bars; without a summary figure no bar, no range', () => {
  const rows = [run(3, {}, SUMMARY)].map((r) => summaryRow(r, PRESETS));
  assert.deepEqual(resultBars(rows, FIELDS, ['rmse_avg', 'mse_avg']).datasets.map((d) => d.thesis), [false, false]);
  const bare = resultBars([summaryRow(run(4, {}, { ll_avg: null }), PRESETS)], FIELDS, ['ll_avg']);
  assert.deepEqual(bare.datasets.map((d) => d.values), [[null]]);
  assert.equal(bare.range, null);
  assert.deepEqual(resultBars([], FIELDS, ['ll_avg', 'unknown']).datasets.map((d) => d.name), ['ll_avg']);
  // A figure without a std field has no whiskers.
  assert.equal(resultBars(rows, FIELDS, ['model_size_avg']).datasets[0].errors, null);
});

test('the suite table: tasks × method rows of the finished suite runs, the newest run of a pair', () => {
  const online4 = { days: 4, split: 'contiguous', split_column: 0 };
  const runs = [
    run(5, online4, { rmse_avg: 0.5, bwt_avg: 0.2, bwt_rel_avg: 0.4 }),
    run(7, online4, { rmse_avg: 0.4, bwt_avg: 0.1, bwt_rel_avg: 0.3 }), // newer: wins
    run(6, { ...online4, method: 'wake_sleep' }, { rmse_avg: 0.2, bwt_avg: 0.01, bwt_rel_avg: 0.05 }),
    run(8, { days: 10, split: 'contiguous', split_column: 0 }, {}, 'running'), // not finished: left out
    run(9, { order: 'shuffled' }, { rmse_avg: 0.1, bwt_avg: null, bwt_rel_avg: null }), // iid: every sine task
    run(10, { profile: 'thesis', online: { splitting_threshold: 1e-50 } }, SUMMARY), // a thesis preset only
  ];
  const table = suiteTable(runs, PRESETS);
  assert.deepEqual(table.tasks, [{ name: 'sine-4', title: 'sine, 4 days' }, { name: 'sine-10', title: 'sine, 10 days' }]);
  assert.deepEqual(table.methods.map((m) => [m.name, m.title]), [
    ['online', 'online learning only (default profile)'], ['wake_sleep', 'wake-sleep (default profile)'],
    ['iid', 'online, all days shuffled as one (no shift)']]);
  assert.deepEqual(table.cells.map((row) => row.map((c) => c && [c.runId, c.summary.rmse_avg, c.trials])), [
    [[7, 0.4, 2], [6, 0.2, 2], [9, 0.1, 2]],
    [null, null, [9, 0.1, 2]],
  ]);
  assert.deepEqual(suiteTable([runs[5]], PRESETS), { tasks: [], methods: [], cells: [] });
  assert.deepEqual(suiteTable(runs, [THESIS]), { tasks: [], methods: [], cells: [] });
});
