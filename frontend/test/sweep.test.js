import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { fieldsFromSchema } from '../js/lib/config.js';
import {
  sweepable, parseGridValues, gridFromRows, sweepErrorTarget, spansDecades, parameterAxis, sweepPoints,
  rankCells, describeSweep, describeCell, valueText, isDescending, cellMetric, metricChoices, metricLabel,
  rangeKindsFor, parseRange, parseSamples, randomFromRows, MAX_SWEEP_CELLS, logScaled,
} from '../js/lib/sweep.js';

// The form's field list from the served config schema (a copy kept equal to the binary's).
const fields = fieldsFromSchema(JSON.parse(readFileSync(new URL('./fixtures/config-schema.json', import.meta.url), 'utf8')));

/** GET /api/summary/fields as the server sends it (tests/server/test_summary_fields.cpp keeps it so). */
const SUMMARY_FIELDS = JSON.parse(readFileSync(new URL('./fixtures/summary-fields.json', import.meta.url), 'utf8'));

test('grid values are read as the field reads them', () => {
  assert.deepEqual(parseGridValues(fields, 'online.splitting_threshold', '1e-50, 1e-60 1e-100'), { values: [1e-50, 1e-60, 1e-100] });
  assert.deepEqual(parseGridValues(fields, 'days', '1;4,10'), { values: [1, 4, 10] });
  assert.deepEqual(parseGridValues(fields, 'optimization.bounds', 'true, off'), { values: [true, false] });
  assert.deepEqual(parseGridValues(fields, 'method', 'online wake_sleep'), { values: ['online', 'wake_sleep'] });
  assert.match(parseGridValues(fields, 'days', '1, 2.5').error, /2\.5.*whole number/);
  assert.match(parseGridValues(fields, 'online.splitting_threshold', '1e-50, abc').error, /abc.*number/);
  assert.match(parseGridValues(fields, 'method', 'fast').error, /one of wake_sleep, online, em/);
  assert.match(parseGridValues(fields, 'optimization.bounds', 'maybe').error, /true or false/);
  assert.match(parseGridValues(fields, 'days', '  ').error, /at least one value/);
  assert.match(parseGridValues(fields, 'dataset', 'sine').error, /not a key the form can vary/);
  // A number that may name a rule takes either: "auto, 25".
  assert.deepEqual(parseGridValues(fields, 'online.window', 'auto, 25 1e3'), { values: ['auto', 25, 1000] });
  assert.deepEqual(parseGridValues(fields, 'em.gate_variance', 'per_input auto 0.5'), { values: ['per_input', 'auto', 0.5] });
  assert.match(parseGridValues(fields, 'online.window', 'auto, per_input').error, /per_input.*auto or a number/);
  // Only plain values can be varied from the form: not the dataset or init_model.
  const keys = sweepable(fields).map((f) => f.key);
  assert.ok(keys.includes('online.splitting_threshold') && keys.includes('days') && keys.includes('method'));
  assert.ok(keys.includes('online.window') && keys.includes('em.gate_variance'));
  assert.ok(!keys.includes('dataset') && !keys.includes('init_model'));
});

test('the grid keeps the rows\u2019 order and counts the cells', () => {
  const { grid, cells, errors } = gridFromRows(fields, [
    { key: 'online.splitting_threshold', text: '1e-50 1e-60 1e-100' },
    { key: '', text: 'ignored' },
    { key: 'days', text: '1 4' },
  ]);
  assert.deepEqual(errors, []);
  assert.deepEqual(Object.keys(grid), ['online.splitting_threshold', 'days']);
  assert.equal(cells, 6);
  assert.equal(gridFromRows(fields, []).cells, 0);
  const twice = gridFromRows(fields, [{ key: 'days', text: '1' }, { key: 'days', text: '2' }]);
  assert.equal(twice.errors.length, 1);
  assert.equal(twice.errors[0].key, 'days');
  assert.match(twice.errors[0].message, /twice/);
  const bad = gridFromRows(fields, [{ key: 'days', text: 'x' }]);
  assert.equal(bad.cells, 0);
  assert.equal(bad.errors[0].key, 'days');
});

test('each key offers the ranges the sweep module accepts for it, its default first', () => {
  assert.deepEqual(rangeKindsFor(fields, 'online.splitting_threshold'), ['log_uniform', 'uniform', 'choice']);
  assert.deepEqual(rangeKindsFor(fields, 'optimization.max_bound'), ['uniform', 'log_uniform', 'choice']);
  assert.deepEqual(rangeKindsFor(fields, 'days'), ['int_uniform', 'choice']); // a real-valued draw is no day count
  assert.deepEqual(rangeKindsFor(fields, 'optimization.bounds'), ['choice']);
  assert.deepEqual(rangeKindsFor(fields, 'online.split_test'), ['choice']);
  assert.deepEqual(rangeKindsFor(fields, 'online.window'), ['uniform', 'log_uniform', 'choice']); // a number, or a choice with "auto"
  assert.deepEqual(parseRange(fields, 'online.window', 'choice', 'auto 25'), { range: { choice: ['auto', 25] } });
  assert.deepEqual(rangeKindsFor(fields, 'dataset'), []);
});

test('a range is read from its text as the module takes it', () => {
  assert.deepEqual(parseRange(fields, 'online.splitting_threshold', 'log_uniform', '1e-100, 1e-40'), { range: { log_uniform: [1e-100, 1e-40] } });
  assert.deepEqual(parseRange(fields, 'optimization.max_bound', 'uniform', '0.1 2'), { range: { uniform: [0.1, 2] } });
  assert.deepEqual(parseRange(fields, 'days', 'int_uniform', '1;10'), { range: { int_uniform: [1, 10] } });
  assert.deepEqual(parseRange(fields, 'days', 'int_uniform', '3, 3'), { range: { int_uniform: [3, 3] } }); // a ≤ b
  assert.deepEqual(parseRange(fields, 'online.split_test', 'choice', 'density, mahalanobis'), { range: { choice: ['density', 'mahalanobis'] } });
  assert.deepEqual(parseRange(fields, 'optimization.bounds', 'choice', 'true false'), { range: { choice: [true, false] } });
  assert.match(parseRange(fields, 'online.splitting_threshold', 'log_uniform', '0, 1e-40').error, /0 < low/);
  assert.match(parseRange(fields, 'online.splitting_threshold', 'log_uniform', '-1, 1').error, /0 < low/);
  assert.match(parseRange(fields, 'optimization.max_bound', 'uniform', '2, 2').error, /low end must be below/);
  assert.match(parseRange(fields, 'days', 'int_uniform', '5, 2').error, /at most/);
  assert.match(parseRange(fields, 'days', 'int_uniform', '1, 2.5').error, /2\.5.*whole number/);
  assert.match(parseRange(fields, 'optimization.max_bound', 'uniform', '0.1').error, /low and the high end/);
  assert.match(parseRange(fields, 'optimization.max_bound', 'uniform', '0.1, 1, 2').error, /low and the high end/);
  assert.match(parseRange(fields, 'optimization.max_bound', 'uniform', '0.1, x').error, /“x” is not a number/);
  assert.match(parseRange(fields, 'days', 'uniform', '1, 3').error, /does not fit.*int_uniform or choice/);
  assert.match(parseRange(fields, 'online.split_test', 'choice', 'fast').error, /one of density, mahalanobis/);
  assert.match(parseRange(fields, 'dataset', 'choice', 'sine').error, /not a key the form can vary/);
});

test('a random search keeps the rows\u2019 order; its cells are its samples', () => {
  assert.deepEqual(parseSamples('50'), { samples: 50 });
  assert.deepEqual(parseSamples(String(MAX_SWEEP_CELLS)), { samples: MAX_SWEEP_CELLS });
  for (const bad of ['0', '-3', '2.5', '', 'x', String(MAX_SWEEP_CELLS + 1)]) assert.match(parseSamples(bad).error, /Samples/, bad);
  const { random, cells, errors } = randomFromRows(fields, [
    { key: 'online.splitting_threshold', kind: 'log_uniform', text: '1e-100 1e-40' },
    { key: '', kind: '', text: 'ignored' },
    { key: 'days', kind: 'int_uniform', text: '1, 4' },
  ], '20');
  assert.deepEqual(errors, []);
  assert.equal(cells, 20);
  assert.deepEqual(random, { samples: 20, ranges: { 'online.splitting_threshold': { log_uniform: [1e-100, 1e-40] }, days: { int_uniform: [1, 4] } } });
  assert.deepEqual(Object.keys(random.ranges), ['online.splitting_threshold', 'days']);
  const bad = randomFromRows(fields, [{ key: 'days', kind: 'int_uniform', text: '1' }, { key: 'days', kind: 'choice', text: '1' }], '0');
  assert.deepEqual(bad.errors.map((e) => e.key), ['samples', 'days', 'days']);
  assert.match(bad.errors[2].message, /twice/);
  assert.equal(bad.cells, 0);
});

test('server errors about a sweep go to the config field, the grid row, the rank or the sweep', () => {
  assert.deepEqual(sweepErrorTarget('config.online.window'), { target: 'config', field: 'online.window' });
  assert.deepEqual(sweepErrorTarget('grid.days[1]'), { target: 'grid', key: 'days', index: 1 });
  assert.deepEqual(sweepErrorTarget('grid.online.splitting_threshold[12]'), { target: 'grid', key: 'online.splitting_threshold', index: 12 });
  assert.deepEqual(sweepErrorTarget('grid.online.windw'), { target: 'grid', key: 'online.windw', index: null });
  assert.deepEqual(sweepErrorTarget('rank'), { target: 'rank' });
  assert.deepEqual(sweepErrorTarget('grid'), { target: 'sweep' });
  assert.deepEqual(sweepErrorTarget(null), { target: 'sweep' });
  assert.deepEqual(sweepErrorTarget('body'), { target: 'sweep' });
  // A random search's: the samples, or the row of the range's key (with or without the kind and index).
  assert.deepEqual(sweepErrorTarget('random.samples'), { target: 'samples' });
  assert.deepEqual(sweepErrorTarget('random.ranges.online.splitting_threshold.log_uniform'), { target: 'range', key: 'online.splitting_threshold' });
  assert.deepEqual(sweepErrorTarget('random.ranges.days.int_uniform[1]'), { target: 'range', key: 'days' });
  assert.deepEqual(sweepErrorTarget('random.ranges.online.windw'), { target: 'range', key: 'online.windw' });
  assert.deepEqual(sweepErrorTarget('random.ranges'), { target: 'sweep' });
  assert.deepEqual(sweepErrorTarget('random'), { target: 'sweep' });
});

test('thresholds spanning more than two decades get a log axis', () => {
  assert.equal(spansDecades([1e-50, 1e-60, 1e-100]), true);
  assert.equal(spansDecades([1, 100]), false); // exactly two decades
  assert.equal(spansDecades([1, 101]), true);
  assert.equal(spansDecades([0.5, 1, 2]), false);
  assert.equal(spansDecades([0, 1e-10, 1]), false); // not all positive
  assert.equal(spansDecades([1e-5]), false);
  assert.equal(parameterAxis([1e-50, 1e-100, 1e-50]).type, 'logarithmic');
  assert.equal(parameterAxis([1, 4, 10]).type, 'linear');
  assert.deepEqual(parameterAxis([true, false, true]), { type: 'category', labels: ['true', 'false'] });
  assert.deepEqual(parameterAxis(['online', 'em']), { type: 'category', labels: ['online', 'em'] });
  // A key on a log scale gets a log axis whatever its values span (if they are all positive).
  assert.equal(parameterAxis([1e-6, 1e-5, 1e-4], true).type, 'logarithmic');
  assert.equal(parameterAxis([1e-6, 1e-5, 1e-4]).type, 'linear');
  assert.equal(parameterAxis([0, 1e-5], true).type, 'linear');
  // Thresholds and log-uniform draws are on a log scale; other keys and ranges go by their values.
  assert.equal(logScaled(fields, {}, 'pruning.threshold'), true);
  assert.equal(logScaled(fields, {}, 'online.splitting_threshold'), true);
  assert.equal(logScaled(fields, {}, 'days'), false);
  assert.equal(logScaled(fields, { parameters: [{ key: 'optimization.max_bound', range: { log_uniform: [0.1, 2] } }] }, 'optimization.max_bound'), true);
  assert.equal(logScaled(fields, { parameters: [{ key: 'optimization.max_bound', range: { uniform: [0.1, 2] } }] }, 'optimization.max_bound'), false);
  assert.equal(logScaled(fields, { parameters: [{ key: 'optimization.max_bound', values: [0.1, 2] }] }, 'optimization.max_bound'), false);
});

test('a pruning threshold grid within two decades still charts on a log axis', () => {
  const grid = { kind: 'grid', keys: ['pruning.threshold'], cells: [1e-6, 1e-5, 1e-4].map((v, i) => (
    { cell: i + 1, run: i + 1, values: { 'pruning.threshold': v }, summary: { rmse_avg: 0.1 } })) };
  assert.equal(sweepPoints(fields, grid, 'pruning.threshold', 'rmse_avg').axis.type, 'logarithmic');
});

test('a random search\u2019s chart takes its axis from the key\u2019s range', () => {
  const random = {
    kind: 'random', keys: ['optimization.max_bound'],
    parameters: [{ key: 'optimization.max_bound', range: { log_uniform: [0.1, 2] } }],
    cells: [
      { cell: 1, run: 4, values: { 'optimization.max_bound': 0.2 }, summary: { rmse_avg: 0.1 } },
      { cell: 2, run: 5, values: { 'optimization.max_bound': 1.5 }, summary: { rmse_avg: 0.2 } },
    ],
  };
  const { axis, points } = sweepPoints(fields, random, 'optimization.max_bound', 'rmse_avg');
  assert.equal(axis.type, 'logarithmic');
  assert.deepEqual(points.map((p) => [p.x, p.y]), [[0.2, 0.1], [1.5, 0.2]]);
  random.parameters[0].range = { uniform: [0.1, 2] };
  assert.equal(sweepPoints(fields, random, 'optimization.max_bound', 'rmse_avg').axis.type, 'linear');
});

const sweep = {
  id: 3,
  kind: 'grid',
  keys: ['online.splitting_threshold', 'days'],
  progress: { cells: 4 },
  cells: [
    { cell: 1, run: 10, status: 'finished', values: { 'online.splitting_threshold': 1e-50, days: 1 }, summary: { rmse_avg: 0.08, ll_avg: 40 } },
    { cell: 2, run: 11, status: 'failed', values: { 'online.splitting_threshold': 1e-50, days: 4 }, summary: null },
    { cell: 3, run: 12, status: 'finished', values: { 'online.splitting_threshold': 1e-100, days: 1 }, summary: { rmse_avg: 0.06, ll_avg: 42 } },
    { cell: 4, run: 13, status: 'finished', values: { 'online.splitting_threshold': 1e-100, days: 4 }, summary: { rmse_avg: null, ll_avg: 38 } },
  ],
};

test('a parameter\u2019s chart has one point per finished cell with a finite metric', () => {
  const threshold = sweepPoints(fields, sweep, 'online.splitting_threshold', 'rmse_avg');
  assert.equal(threshold.axis.type, 'logarithmic');
  assert.deepEqual(threshold.points, [
    { x: 1e-50, y: 0.08, cell: 1, run: 10 },
    { x: 1e-100, y: 0.06, cell: 3, run: 12 },
  ]);
  const days = sweepPoints(fields, sweep, 'days', 'll_avg');
  assert.equal(days.axis.type, 'linear');
  assert.deepEqual(days.points.map((p) => [p.x, p.y]), [[1, 40], [1, 42], [4, 38]]);
  assert.deepEqual(sweepPoints(fields, { cells: [] }, 'days', 'rmse_avg').points, []);
});

test('cells rank best first by the metric, ascending for errors and descending for log likelihoods', () => {
  assert.equal(isDescending('ll_avg', SUMMARY_FIELDS), true);
  assert.equal(isDescending('rmse_avg', SUMMARY_FIELDS), false);
  assert.deepEqual(rankCells(sweep.cells, 'rmse_avg', SUMMARY_FIELDS).map((c) => c.cell), [3, 1, 2, 4]);
  assert.deepEqual(rankCells(sweep.cells, 'll_avg', SUMMARY_FIELDS).map((c) => c.cell), [3, 1, 4, 2]);
  assert.equal(cellMetric(sweep.cells[1], 'rmse_avg'), null);
  assert.equal(cellMetric(sweep.cells[3], 'rmse_avg'), null);
});

test('sweeps and cells are described in a line', () => {
  assert.equal(describeSweep(sweep), 'grid over online.splitting_threshold × days · 4 cells');
  assert.equal(describeSweep({ kind: 'random', keys: ['days'], progress: { cells: 1 } }), 'random search over days · 1 cell');
  assert.equal(describeCell(sweep.cells[2], sweep.keys), 'online.splitting_threshold=1e-100, days=1');
  assert.equal(valueText(true), 'true');
  assert.equal(valueText('em'), 'em');
  assert.equal(valueText({ name: 'sine' }), '{"name":"sine"}');
});

test('the metric menus list the summary fields that have a better, in their order, with their labels', () => {
  assert.deepEqual(metricChoices(SUMMARY_FIELDS).map((m) => [m.name, m.label]), [
    ['rmse_avg', 'RMSE, mean over trials'],
    ['rmse_best', 'RMSE, best trial'],
    ['ll_avg', 'test log likelihood, mean'],
    ['ll_best', 'test log likelihood, best trial'],
    ['mse_avg', 'MSE, mean over trials'],
    ['mse_best', 'MSE, best trial'],
    ['model_size_avg', 'experts, mean over trials'],
    ['rmse_std', 'RMSE, standard deviation'],
    ['ll_std', 'test log likelihood, standard deviation'],
    ['mse_std', 'MSE, standard deviation'],
    ['seconds', 'seconds'],
    ['bwt_avg', 'backward transfer, mean'],
    ['bwt_rel_avg', 'relative backward transfer, mean'],
    ['learning_avg', 'learning RMSE, mean'],
    ['nmse_avg', 'normalised MSE, mean'],
    ['nmse_max_avg', "worst output's normalised MSE, mean"],
  ]);
  assert.equal(isDescending('ll_best', SUMMARY_FIELDS), true);
  assert.equal(isDescending('seconds', SUMMARY_FIELDS), false);
  assert.equal(metricLabel('ll_best', SUMMARY_FIELDS), 'test log likelihood, best trial');
  assert.equal(metricLabel('fwt', SUMMARY_FIELDS), 'fwt', 'a metric the list lacks goes by its name');
  assert.equal(metricLabel('rmse_avg', []), 'rmse_avg');
});
