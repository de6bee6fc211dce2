// api.js against canned answers: each route takes exactly the shape the server sends (docs/api.md)
// and throws a ContractError naming the route for anything else.
import { test, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { api, ApiError } from '../js/api.js';
import { ContractError } from '../js/lib/contract.js';

const realFetch = globalThis.fetch;
afterEach(() => { globalThis.fetch = realFetch; });

/** Answers every request with `body` as JSON (status 200), recording the paths asked for. */
function answer(body, status = 200) {
  const paths = [];
  globalThis.fetch = async (path) => {
    paths.push(path);
    return new Response(JSON.stringify(body), { status, headers: { 'Content-Type': 'application/json' } });
  };
  return paths;
}

const run = { id: 1, status: 'finished', config: { seed: 1, trials: 2 }, progress: { fraction: 1, trials: [] } };

test('lists come as the server sends them: arrays, or {runs} and {sweeps} pages', async () => {
  answer([{ name: 'table-6.1-1e-50' }]);
  assert.deepEqual(await api.presets(), [{ name: 'table-6.1-1e-50' }]);
  answer([{ name: 'sine', builtin: true }]);
  assert.deepEqual(await api.datasets(), [{ name: 'sine', builtin: true }]);
  const paths = answer({ runs: [run], total: 1, limit: 100, offset: 0 });
  assert.deepEqual(await api.runs({ sweep: 'none' }), [run]);
  assert.equal(paths[0], '/api/runs?limit=100&offset=0&sweep=none');
  answer({ sweeps: [], total: 0, limit: 50, offset: 0 });
  assert.deepEqual(await api.sweeps({ limit: 50 }), []);
  // Shapes the server never sends fail loudly, naming the route.
  answer({ items: [run] });
  await assert.rejects(api.runs(), /GET \/api\/runs\.runs: expected an array, got nothing/);
  answer({ data: [] });
  await assert.rejects(api.presets(), (e) => e instanceof ContractError && /GET \/api\/presets: expected an array, got an object/.test(e.message));
  answer({ datasets: [] });
  await assert.rejects(api.datasets(), ContractError);
  answer({ runs: [{ id: 1, status: 'finished' }] });
  await assert.rejects(api.runs(), /GET \/api\/runs runs\[0\] config: expected an object/);
});

test('a run, its curves, model and predictions', async () => {
  answer(run);
  assert.deepEqual(await api.run(1), run);
  answer({ id: '1', status: 'finished', config: {} });
  await assert.rejects(api.run(1), /GET \/api\/runs\/1 id: expected an integer, got "1"/);

  answer({ id: 1, status: 'finished', points: [{ seq: 1 }], last_seq: 1, more: false });
  assert.deepEqual(await api.curves(1, 0), { points: [{ seq: 1 }], more: false });
  answer({ id: 1, status: 'finished', curves: [] });
  await assert.rejects(api.curves(1, 0), /GET \/api\/runs\/1\/curves\.points: expected an array/);
  answer({ id: 1, status: 'finished', points: [], last_seq: 0 });
  await assert.rejects(api.curves(1, 0), /GET \/api\/runs\/1\/curves more: expected true or false, got nothing/);

  const model = { input_dim: 1, output_dim: 1, gates: [], experts: [] };
  answer(model);
  assert.deepEqual(await api.model(1, 0), model);
  answer({ model });
  await assert.rejects(api.model(1, 0), /GET \/api\/runs\/1\/model\.gates: expected an array/);

  answer({ y: [[0.5]] });
  assert.deepEqual(await api.predict(1, 0, [[1]]), [[0.5]]);
  answer({ predictions: [[0.5]] });
  await assert.rejects(api.predict(1, 0, [[1]]), /POST \/api\/runs\/1\/predict\.y: expected an array/);
});

test('dataset points come in the charts\u2019 shape', async () => {
  const paths = answer({ name: 'sine', builtin: true, seed: 3, input_names: ['x'], output_names: ['y'],
    train: { inputs: [[0]], targets: [[1]], rows: 1, truncated: false }, test: { inputs: [[0]], targets: [[1]], rows: 1, truncated: false } });
  const points = await api.datasetPoints('sine', 3);
  assert.equal(paths[0], '/api/datasets/sine?seed=3');
  assert.deepEqual(points.train, { inputs: [[0]], targets: [[1]] });
});

test('created runs and sweeps answer with their id', async () => {
  answer({ id: 4, status: 'queued' }, 202);
  assert.equal((await api.createRun({})).id, 4);
  answer({ id: 5, retry_of: 3, status: 'queued' }, 202);
  assert.equal((await api.retryRun(3)).id, 5);
  answer({ id: 2, status: 'queued', cells: 6 }, 202);
  assert.equal((await api.createSweep({ grid: { days: [1, 2] } })).cells, 6);
  answer({ status: 'queued' }, 202);
  await assert.rejects(api.createRun({}), /POST \/api\/runs id: expected an integer, got nothing/);
});

test('an error status is an ApiError with the server\u2019s message and field', async () => {
  answer({ error: 'online.window must be at least 1 (got 0)', field: 'online.window' }, 400);
  await assert.rejects(api.createRun({ online: { window: 0 } }), (e) => e instanceof ApiError && e.status === 400
    && e.message === 'online.window must be at least 1 (got 0)' && e.field === 'online.window');
});
