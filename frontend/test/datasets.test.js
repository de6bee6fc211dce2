import { test } from 'node:test';
import assert from 'node:assert/strict';
import { datasetName, trialSeed, datasetPoints, PointsCache, inputColumns } from '../js/lib/datasets.js';
import { ContractError } from '../js/lib/contract.js';

test('a run config names its dataset as a name or {name, …}', () => {
  assert.equal(datasetName({ dataset: 'sine' }), 'sine');
  assert.equal(datasetName({ dataset: { name: 'plane', outputs: 2 } }), 'plane');
  assert.throws(() => datasetName({ dataset: { path: 'x.csv' } }), ContractError);
  assert.throws(() => datasetName({}), /config\.dataset: expected a name or \{"name": …\}, got nothing/);
});

test('a trial\u2019s seed: the server\u2019s for a finished run, else seed + trial (experiment/runner.cpp)', () => {
  const running = { id: 3, status: 'running', config: { seed: 7, trials: 3 } };
  assert.deepEqual([0, 1, 2].map((t) => trialSeed(running, t)), [7, 8, 9]);
  const finished = { id: 4, status: 'finished', config: { seed: 7, trials: 2 }, trials: [{ trial: 0, seed: 70 }, { trial: 1, seed: 71 }] };
  assert.deepEqual([0, 1].map((t) => trialSeed(finished, t)), [70, 71]);
  assert.throws(() => trialSeed({ id: 5, config: {} }, 0), /GET \/api\/runs\/5 config\.seed: expected a finite number/);
});

const sine = {
  name: 'sine', builtin: true, seed: 3, input_names: ['x'], output_names: ['y'],
  train: { inputs: [[0], [1]], targets: [[0.1], [0.9]], rows: 2, truncated: false },
  test: { inputs: [[0.5]], targets: [[0.5]], rows: 1, truncated: false },
};

test('dataset points are taken exactly as GET /api/datasets/{name} sends them', () => {
  assert.deepEqual(datasetPoints(sine), {
    train: { inputs: [[0], [1]], targets: [[0.1], [0.9]] },
    test: { inputs: [[0.5]], targets: [[0.5]] },
    inputNames: ['x'],
    outputNames: ['y'],
  });
  // Shapes the server never sends are refused, naming the part.
  assert.throws(() => datasetPoints({ ...sine, train: { x: [[0]], y: [[1]] } }), /GET \/api\/datasets\/sine train\.inputs: expected an array, got nothing/);
  assert.throws(() => datasetPoints({ ...sine, test: undefined }), /sine test: expected an object/);
  assert.throws(() => datasetPoints({ ...sine, input_names: undefined }), /input_names: expected an array/);
  assert.throws(() => datasetPoints({ ...sine, train: { ...sine.train, inputs: [[0], [1, 2]] } }), /train\.inputs\[1\]: expected 1 finite numbers, got an array/);
  assert.throws(() => datasetPoints({ ...sine, test: { ...sine.test, targets: [0.5] } }), /test\.targets\[0\]: expected 1 finite numbers, got 0\.5/);
  assert.throws(() => datasetPoints(null), ContractError);
});

test('the points of a dataset and seed load once; a failure is tried again', async () => {
  const calls = [];
  let fail = true;
  const cache = new PointsCache(async (name, seed) => {
    calls.push(`${name}@${seed}`);
    if (fail) throw new Error('offline');
    return { name, seed };
  });
  await assert.rejects(cache.get('sine', 1), /offline/);
  fail = false;
  assert.deepEqual(await cache.get('sine', 1), { name: 'sine', seed: 1 });
  await cache.get('sine', 1);
  await cache.get('sine', 2);
  assert.deepEqual(calls, ['sine@1', 'sine@1', 'sine@2']);
});

test('a listed dataset\u2019s input columns are its columns but the outputs', () => {
  const list = [
    { name: 'sine', builtin: true, outputs: 1, rows: 560, test_rows: 200, columns: ['x', 'y'] },
    { name: 'nelson', builtin: true, outputs: 1, error: 'no datasets folder' },
    { name: 'two', builtin: false, outputs: 2, rows: 4, columns: ['a', 'b', 'c', 'd'], bytes: 20, created: '…' },
  ];
  assert.deepEqual(inputColumns(list, 'sine'), ['x']);
  assert.deepEqual(inputColumns(list, 'two'), ['a', 'b']);
  assert.equal(inputColumns(list, 'nelson'), null);
  assert.equal(inputColumns(list, 'gone'), null);
  assert.throws(() => inputColumns([{ name: 'bad', outputs: 2, columns: ['a', 'b'] }], 'bad'), /outputs 2 does not fit its 2 columns/);
  assert.throws(() => inputColumns([{ name: 'bad', outputs: 1, columns: 'a,b' }], 'bad'), /bad\.columns: expected an array/);
});
