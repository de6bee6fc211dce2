import { test } from 'node:test';
import assert from 'node:assert/strict';
import { FIELDS, configToValues, valuesToConfig, fieldForError, describeConfig, getPath } from '../js/lib/config.js';

test('defaults become the thesis config with every key spelled out', () => {
  const { config, errors } = valuesToConfig(configToValues({}));
  assert.deepEqual(errors, []);
  assert.equal(config.dataset, 'sine');
  assert.equal(config.method, 'wake_sleep');
  assert.equal(config.online.splitting_threshold, 1e-60);
  assert.equal(config.pruning.threshold, 1e-6);
  assert.equal(config.optimization.bounds, true);
  assert.equal(config.em.gate_variance, 'auto');
  assert.equal(config.init_model, null);
  assert.equal(config.trials, 10);
  assert.deepEqual(Object.keys(config).slice(0, 3), ['dataset', 'method', 'trials']);
  // Every config key of docs/config.md is a field.
  for (const key of ['threads', 'epochs', 'order', 'standardize', 'archiving', 'split_column',
    'online.enabled', 'online.split_test', 'online.split_covariance', 'online.forgetting_factor', 'online.window',
    'online.p_init', 'online.gate_variance', 'online.expert_variance', 'online.init_experts',
    'online.gate_adaptation', 'online.new_expert', 'online.forgetting', 'online.active_threshold',
    'pruning.enabled', 'pruning.rule', 'optimization.enabled', 'optimization.max_bound', 'optimization.iterations',
    'optimization.time_consolidation', 'optimization.learn_expert_variance', 'sleep.max_cycles',
    'validation.enabled', 'validation.tolerance', 'validation.rule', 'validation.data', 'em.experts',
    'em.iterations', 'em.init', 'em.expert_init_range', 'em.first_step']) {
    assert.notEqual(getPath(config, key), undefined, key);
  }
  assert.equal(new Set(FIELDS.map((f) => f.key)).size, FIELDS.length);
});

test('a preset fills the form and comes back unchanged', () => {
  const preset = { dataset: 'nelson', method: 'wake_sleep', days: 2,
    online: { splitting_threshold: 1e-45, expert_variance: 1, gate_variance: 10 }, pruning: { threshold: 1e-6 } };
  const values = configToValues(preset);
  assert.equal(values['online.splitting_threshold'], '1e-45');
  assert.equal(values['online.window'], '25');
  assert.equal(values.days, '2');
  const { config } = valuesToConfig(values);
  assert.equal(config.dataset, 'nelson');
  assert.equal(config.online.splitting_threshold, 1e-45);
  assert.equal(config.online.gate_variance, 10);
});

test('dataset objects and init_model round trip', () => {
  const values = configToValues({ dataset: { name: 'mine', test_fraction: 0.2, outputs: 2 }, init_model: { run: 7, trial: 3 } });
  const { config, errors } = valuesToConfig(values);
  assert.deepEqual(errors, []);
  assert.deepEqual(config.dataset, { name: 'mine', test_fraction: 0.2, outputs: 2 });
  assert.deepEqual(config.init_model, { run: 7, trial: 3 });
  const named = valuesToConfig(configToValues({ dataset: { name: 'a', test: 'b' } })).config;
  assert.deepEqual(named.dataset, { name: 'a', test: 'b' });
});

test('unparsable numbers are field errors, ranges are left to the server', () => {
  const values = configToValues({});
  values['online.splitting_threshold'] = 'abc';
  values.trials = '2.5';
  values['online.window'] = '0';
  values['em.gate_variance'] = '0.5';
  const { config, errors } = valuesToConfig(values);
  assert.deepEqual(errors.map((e) => e.field), ['online.splitting_threshold', 'trials']);
  assert.equal(config.online.window, 0);
  assert.equal(config.em.gate_variance, 0.5);
});

test('server error fields map to form fields', () => {
  assert.equal(fieldForError('online.window'), 'online.window');
  assert.equal(fieldForError('dataset.name'), 'dataset');
  assert.equal(fieldForError('dataset'), 'dataset');
  assert.equal(fieldForError('init_model.run'), 'init_model');
  assert.equal(fieldForError('online.nonsense'), null);
  assert.equal(fieldForError('em.gate_variance'), 'em.gate_variance');
  assert.equal(fieldForError(''), null);
});

test('describeConfig', () => {
  assert.equal(describeConfig({ dataset: 'sine', method: 'wake_sleep', days: 4, online: { splitting_threshold: 1e-60 },
    optimization: { bounds: false } }), 'wake-sleep · sine · 4 days · 1e-60 · bounds off');
  assert.equal(describeConfig({ dataset: { name: 'nelson' }, method: 'em', em: { experts: 10 } }), 'em · nelson · K=10');
});
