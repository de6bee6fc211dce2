import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { fieldsFromSchema } from '../js/lib/config.js';
import { learnedValues } from '../js/lib/learned.js';

// The form's field list from the served config schema (a copy kept equal to the binary's).
const fields = fieldsFromSchema(JSON.parse(readFileSync(new URL('./fixtures/config-schema.json', import.meta.url), 'utf8')));

/** Trial rows as GET /api/runs/{id} sends them (the columns of trials.csv), with the values learned with. */
const rows = [
  { trial: 0, seed: 1, model_size: 9, ll: 40.1, rmse: 0.08, mse: 0.0064, seconds: 0.1,
    gate_variance: 0.0123456, expert_variance: 0.1, p_init: 81.0005, window: 1600 },
  { trial: 1, seed: 2, model_size: 8, ll: 39.5, rmse: 0.09, mse: 0.0081, seconds: 0.1,
    gate_variance: 0.0119, expert_variance: 0.1, p_init: 84.03, window: 1600 },
];
const run = (online, trials = rows, profile = 'default') => ({ id: 3, status: 'finished', config: { profile, online }, trials });

test('each rule-or-number key of the online section: the value trial 0 learned with, the range over the trials, auto or set', () => {
  const learned = learnedValues(fields, run({ window: 'auto', p_init: 'auto', gate_variance: 'auto', expert_variance: 0.1 }));
  // In the schema's order, labelled as the schema labels them.
  const order = fields.fields.map((f) => f.key).filter((k) => learned.some((r) => r.key === k));
  assert.deepEqual(learned.map((r) => r.key), order);
  assert.deepEqual(learned.map((r) => r.key).sort(), ['online.expert_variance', 'online.gate_variance', 'online.p_init', 'online.window']);
  const byKey = Object.fromEntries(learned.map((r) => [r.key, r]));
  assert.deepEqual(byKey['online.gate_variance'], {
    key: 'online.gate_variance', label: fields.byKey.get('online.gate_variance').label, rule: 'auto',
    first: 0.0123456, min: 0.0119, max: 0.0123456, firstText: '0.01235', rangeText: '0.0119 … 0.01235',
  });
  assert.equal(byKey['online.expert_variance'].rule, null, 'set to a number');
  assert.equal(byKey['online.expert_variance'].rangeText, null, 'the same in every trial');
  assert.equal(byKey['online.window'].firstText, '1600');
  assert.equal(byKey['online.p_init'].rangeText, '81 … 84.03');
  // Trial 0's value even when the rows come in another order.
  assert.equal(learnedValues(fields, run({}, [rows[1], rows[0]]))[0].first, rows[0][learned[0].key.slice('online.'.length)]);
});

test('a key the config leaves out is auto or set as its profile\u2019s default is', () => {
  const rule = (profile) => Object.fromEntries(learnedValues(fields, run({}, rows, profile)).map((r) => [r.key, r.rule]));
  for (const [key, value] of Object.entries(rule('thesis'))) assert.equal(value, null, `${key}: the thesis sets numbers`);
  for (const [key, value] of Object.entries(rule('default'))) {
    const d = fields.byKey.get(key).defaults.default;
    assert.equal(value, d === 'auto' ? 'auto' : null, key);
  }
});

test('a run from before the trial rows carried the values learned with shows none', () => {
  const old = rows.map(({ gate_variance, expert_variance, p_init, window, ...rest }) => rest);
  assert.deepEqual(learnedValues(fields, run({ window: 25 }, old)), []);
  assert.deepEqual(learnedValues(fields, { status: 'running', config: {} }), [], 'no trial rows yet');
  assert.deepEqual(learnedValues(null, run({})), [], 'the schema not loaded yet');
  // A row without one of them (or with a non-number) leaves that key out, not the others.
  const partial = learnedValues(fields, run({}, [{ ...rows[0], window: null }, rows[1]]));
  assert.deepEqual(partial.map((r) => r.key).sort(), ['online.expert_variance', 'online.gate_variance', 'online.p_init']);
});
