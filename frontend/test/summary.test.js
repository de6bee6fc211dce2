import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { summaryLayout, testedOn } from '../js/summary.js';
import { summaryFields } from '../js/api.js';

/** GET /api/summary/fields as the server sends it (tests/server/test_summary_fields.cpp keeps it so). */
const FIELDS = JSON.parse(readFileSync(new URL('./fixtures/summary-fields.json', import.meta.url), 'utf8'));

test('the summary table is built from the served fields: the thesis’ columns, avg before best', () => {
  const { columns, headings } = summaryLayout(FIELDS);
  assert.deepEqual(columns.map((c) => [c.name, c.heading, c.digits]), [
    ['model_size_avg', 'Size', 3],
    ['ll_avg', 'avg', 4], ['ll_best', 'best', 4], ['ll_std', 'std', 4],
    ['rmse_avg', 'avg', 4], ['rmse_best', 'best', 4], ['rmse_std', 'std', 4],
    ['mse_avg', 'avg', 4], ['mse_best', 'best', 4],
    ['bwt_avg', 'bwt', 4], ['bwt_rel_avg', 'bwt rel', 4], ['learning_avg', 'learning', 4],
    ['nmse_avg', 'avg', 4], ['nmse_max_avg', 'worst', 4],
  ]);
  assert.deepEqual(headings.map((h) => (h.field ? h.field.heading : [h.group, h.span])),
    ['Size', ['Test log likelihood', 3], ['RMSE', 3], ['MSE', 2], ['Forgetting', 3], ['nMSE', 2]]);
  assert.deepEqual(columns.map((c) => c.title), [
    'Mean number of experts at the end',
    'Mean test log likelihood over trials', 'Best (highest) test log likelihood', 'Standard deviation over trials',
    'Mean test RMSE over trials', 'Best (lowest) test RMSE', 'Standard deviation over trials',
    'Mean test MSE (the thesis’ “RMSE” column behaves like it)', 'Best (lowest) test MSE',
    ...FIELDS.filter((f) => f.column >= 10).map((f) => f.title),
  ]);
  // Beneath, the thesis' printed figures: which one sits under which column, and the RMSE columns' note.
  const none = [null, null, null, null, null];  // the continual-learning columns have no thesis figure
  assert.deepEqual(columns.map((c) => c.published),
    ['size', 'll_avg', 'll_best', null, 'rmse_avg', 'rmse_best', null, null, null, ...none]);
  const note = 'The thesis’ “RMSE” column as printed; for Tables 6.1–6.4 it behaves like an MSE';
  assert.deepEqual(columns.map((c) => c.published_title), [null, null, null, null, note, note, note, null, null, ...none]);
});

test('a field appended to the table shows where its column says, a new group after the others', () => {
  const last = Math.max(...FIELDS.map((f) => f.column ?? 0));
  const fwt = { ...FIELDS[6], name: 'fwt', heading: 'FWT', group: null, column: last + 1, title: 'Forward transfer' };
  const extra = { ...FIELDS[6], name: 'fwt_std', heading: 'std', group: 'Transfer', column: last + 2 };
  const { columns, headings } = summaryLayout([...FIELDS, fwt, extra]);
  assert.deepEqual(columns.slice(-2).map((c) => c.name), ['fwt', 'fwt_std']);
  assert.deepEqual(headings.slice(-2).map((h) => (h.field ? h.field.name : [h.group, h.span])), ['fwt', ['Transfer', 1]]);
  assert.deepEqual(summaryLayout([]).columns, []);
});

test('the fields are asked of the server once per page, and again after a failure', async () => {
  const realFetch = globalThis.fetch;
  const asked = [];
  let fail = true;
  globalThis.fetch = async (path) => {
    asked.push(path);
    if (fail) return new Response(JSON.stringify({ error: 'down', field: null }), { status: 500 });
    return new Response(JSON.stringify(FIELDS), { status: 200, headers: { 'Content-Type': 'application/json' } });
  };
  try {
    await assert.rejects(summaryFields(), /down/);
    fail = false;
    const [first, second] = await Promise.all([summaryFields(), summaryFields()]);
    assert.deepEqual(first, FIELDS);
    assert.equal(second, first);
    assert.equal(await summaryFields(), first);
    assert.deepEqual(asked, ['/api/summary/fields', '/api/summary/fields']);
  } finally {
    globalThis.fetch = realFetch;
  }
});

test('the caption says which points the metrics are on, and an older run says the test set', () => {
  assert.equal(testedOn({ test_set: 'holdout' }), 'a holdout of its training rows');
  assert.equal(testedOn({ test_set: 'train' }), 'its training points');
  assert.equal(testedOn({ test_set: 'given' }), 'its test set');
  assert.equal(testedOn({}), 'the test set');
});
