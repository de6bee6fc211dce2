import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import {
  fieldsFromSchema, configToValues, valuesToConfig, givenKeys, fieldForError, describeConfig, getPath, rangeText,
  configValue, ruleControlState, ruleControlValue, NUMBER_MODE,
} from '../js/lib/config.js';
import { ContractError } from '../js/lib/contract.js';

// The schema GET /api/config/schema serves (a copy kept equal to the binary's).
const schema = JSON.parse(readFileSync(new URL('./fixtures/config-schema.json', import.meta.url), 'utf8'));
const fields = fieldsFromSchema(schema);
const copy = () => JSON.parse(JSON.stringify(schema));

test('the field list is the schema\u2019s keys that the form shows, in its order', () => {
  const shown = schema.keys.filter((k) => k.ui).map((k) => k.key);
  assert.deepEqual(fields.fields.map((f) => f.key), shown);
  assert.equal(new Set(shown).size, shown.length);
  assert.ok(!fields.byKey.has('dataset.path') && !fields.byKey.has('dataset.test_path'), 'CLI-only keys are not shown');
  assert.deepEqual(fields.groups.map((g) => g.id), schema.groups.map((g) => g.id));
  assert.equal(fields.profile, 'default');
  const window = fields.byKey.get('online.window');
  // A number that may also be "auto" (its default profile's default is the backend's to choose).
  assert.deepEqual({ ...window, defaults: { ...window.defaults, default: undefined } }, {
    key: 'online.window', type: 'number_or_rule', valueType: 'number', group: 'online', label: 'Window L', help: 'At least 1',
    testid: undefined, methods: undefined, slider: undefined, values: undefined, alternatives: ['auto'],
    options: [['auto', 'auto (from the data)']],
    defaults: { default: undefined, thesis: 25 }, initial: undefined, min: 1, minOpen: false, max: undefined, maxOpen: false,
  });
  for (const key of ['online.gate_variance', 'online.expert_variance', 'online.p_init']) {
    assert.equal(fields.byKey.get(key).type, 'number_or_rule', key);
    assert.deepEqual(fields.byKey.get(key).options, [['auto', 'auto (from the data)']], key);
  }
  assert.deepEqual(fields.byKey.get('method').options, [['wake_sleep', 'Wake-sleep'], ['online', 'Online only'], ['em', 'EM (batch)']]);
  assert.deepEqual(fields.byKey.get('online.splitting_threshold').slider, { min: -200, max: 2 });
  // The profile menu offers the profiles by their served labels.
  assert.deepEqual(fields.byKey.get('profile').options, [['default', 'Default'], ['thesis', 'Thesis (frozen)']]);
  assert.equal(fields.byKey.get('profile').group, 'common');
  assert.deepEqual(fields.byKey.get('em.gate_variance').options,
    [['auto', 'auto (input variance / K)'], ['per_input', 'per_input (input variance / D)']]);
});

test('a malformed schema is refused, naming the entry', () => {
  const broken = (change) => { const s = copy(); change(s); return () => fieldsFromSchema(s); };
  const at = (key) => schema.keys.findIndex((k) => k.key === key);
  const [dataset, method, threshold, days] = ['dataset', 'method', 'online.splitting_threshold', 'days'].map(at);
  assert.throws(broken((s) => { delete s.keys; }), /GET \/api\/config\/schema keys: expected an array, got nothing/);
  assert.throws(broken((s) => { s.profile = 'fast'; }), /profile: expected one of default, thesis, got "fast"/);
  assert.throws(broken((s) => { s.keys[dataset].ui.control = 'slider'; }), ContractError);
  assert.throws(broken((s) => { s.keys[dataset].ui.control = 'int'; }),
    new RegExp(`keys\\[${dataset}\\] \\(dataset\\)\\.ui\\.control: expected a control for a dataset, got "int"`));
  assert.throws(broken((s) => { s.keys[method].ui.group = 'nowhere'; }),
    new RegExp(`keys\\[${method}\\] \\(method\\)\\.ui\\.group: expected one of the groups`));
  assert.throws(broken((s) => { delete s.keys[method].defaults.thesis; }), /\(method\)\.defaults\.thesis: expected a default for every profile/);
  assert.throws(broken((s) => { s.keys[method].defaults.thesis = 'fast'; }), /\(method\)\.defaults\.thesis: expected one of wake_sleep, online, em/);
  assert.throws(broken((s) => { delete s.keys[threshold].ui.slider; }), /\(online\.splitting_threshold\)\.ui\.slider: expected an object/);
  assert.throws(broken((s) => { s.keys[days].min = '1'; }), /\(days\)\.min: expected a finite number, got "1"/);
  assert.throws(broken((s) => { delete s.keys[days].meaning; }), /\(days\)\.meaning: expected a string/);
});

test('under split: column the days are the data\u2019s: the form does not send its days', () => {
  const values = { ...configToValues(fields, {}), split: 'column', days: '1' };
  const { config, errors } = valuesToConfig(fields, values);
  assert.deepEqual(errors, []);
  assert.equal(config.split, 'column');
  assert.equal('days' in config, false);
  assert.equal(valuesToConfig(fields, { ...values, split: 'contiguous' }).config.days, 1);
});

test('defaults become the profile\u2019s config with every key spelled out, in the schema\u2019s order', () => {
  const { config, errors } = valuesToConfig(fields, configToValues(fields, {}));
  assert.deepEqual(errors, []);
  assert.equal(config.profile, 'default');
  assert.equal(config.dataset, 'sine');
  assert.equal(config.method, 'wake_sleep');
  assert.equal(valuesToConfig(fields, configToValues(fields, { profile: 'thesis' })).config.online.splitting_threshold, 1e-60);
  assert.equal(config.pruning.threshold, 1e-6);
  assert.equal(config.optimization.bounds, true);
  assert.equal(config.em.gate_variance, 'auto');
  assert.equal(config.init_model, null);
  assert.equal(config.trials, 10);
  const order = [...new Set(fields.fields.map((f) => f.key.split('.')[0]))];
  assert.deepEqual(Object.keys(config), order);
  // Every key of the schema that the form shows has its default.
  for (const entry of schema.keys) {
    if (!entry.ui || ['dataset.test', 'dataset.test_fraction', 'dataset.outputs'].includes(entry.key)) continue;
    assert.deepEqual(getPath(config, entry.key), entry.defaults.default, entry.key);
  }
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
});

test('the form shows each profile\u2019s defaults', () => {
  const s = copy();
  const window = s.keys.find((k) => k.key === 'online.window');
  window.defaults.default = 30;
  const changed = fieldsFromSchema(s);
  assert.equal(configToValues(changed, {})['online.window'], '30');
  assert.equal(configToValues(changed, { profile: 'thesis' })['online.window'], '25');
  assert.equal(configToValues(changed, { profile: 'thesis' }).profile, 'thesis');
  assert.equal(valuesToConfig(changed, configToValues(changed, { profile: 'thesis' })).config.online.window, 25);
  // A profile the schema does not know keeps its name (the check below refuses it) but takes the schema's defaults.
  const unknown = configToValues(changed, { profile: 'fast' });
  assert.equal(unknown['online.window'], '30');
  assert.match(valuesToConfig(changed, unknown).errors[0].message, /^Profile must be "default" or "thesis" \(got "fast"\)$/);
});

test('the keys a config sets, as the form spreads them', () => {
  assert.deepEqual([...givenKeys(fields, {})], []);
  assert.deepEqual([...givenKeys(fields, { dataset: 'nelson', days: 2, online: { splitting_threshold: 1e-45 }, profile: 'thesis' })].sort(),
    ['dataset', 'days', 'online.splitting_threshold', 'profile']);
  assert.deepEqual([...givenKeys(fields, { dataset: { name: 'a', test_fraction: 0.2, outputs: 2 }, init_model: { run: 1 } })].sort(),
    ['dataset', 'dataset.outputs', 'dataset.test', 'dataset.test_fraction', 'init_model', 'init_model.trial']);
});

test('a preset fills the form and comes back unchanged', () => {
  const preset = { dataset: 'nelson', method: 'wake_sleep', days: 2,
    online: { splitting_threshold: 1e-45, expert_variance: 1, gate_variance: 10 }, pruning: { threshold: 1e-6 } };
  const values = configToValues(fields, preset);
  assert.equal(values['online.splitting_threshold'], '1e-45');
  assert.equal(values['online.window'], configToValues(fields, {})['online.window'], 'a key the preset leaves out: the profile\u2019s default');
  assert.equal(configToValues(fields, { ...preset, profile: 'thesis' })['online.window'], '25');
  assert.equal(values.days, '2');
  const { config } = valuesToConfig(fields, values);
  assert.equal(config.dataset, 'nelson');
  assert.equal(config.online.splitting_threshold, 1e-45);
  assert.equal(config.online.gate_variance, 10);
});

test('a preset or profile that leaves a value "auto" loads it as the rule, a number as a number', () => {
  const preset = { profile: 'thesis', online: { window: 'auto', p_init: 50 } };
  const values = configToValues(fields, preset);
  assert.equal(values['online.window'], 'auto');
  assert.equal(values['online.p_init'], '50');
  assert.equal(values['online.gate_variance'], '0.001', 'the thesis profile\u2019s number');
  const { config, errors } = valuesToConfig(fields, values);
  assert.deepEqual(errors, []);
  assert.deepEqual(
    ['window', 'p_init', 'gate_variance', 'expert_variance'].map((k) => config.online[k]), ['auto', 50, 0.001, 0.1]);
  // A profile whose default is "auto" fills the rule (the schema decides which: here every one).
  const s = copy();
  for (const entry of s.keys) if (entry.ui?.control === 'number_or_rule') entry.defaults.default = 'auto';
  const auto = fieldsFromSchema(s);
  const defaults = valuesToConfig(auto, configToValues(auto, {})).config;
  assert.deepEqual(['window', 'p_init', 'gate_variance', 'expert_variance'].map((k) => defaults.online[k]), ['auto', 'auto', 'auto', 'auto']);
  assert.equal(configValue(auto, { online: { window: 7 } }, auto.byKey.get('online.window')), 7);
  assert.equal(configValue(auto, {}, auto.byKey.get('online.window')), 'auto');
  assert.equal(configValue(auto, { profile: 'thesis' }, auto.byKey.get('online.window')), 25);
});

test('a number_or_rule control shows a rule in its menu and a number typed beside it', () => {
  const window = fields.byKey.get('online.window');
  const gate = fields.byKey.get('em.gate_variance');
  assert.deepEqual(ruleControlState(window, 'auto'), { mode: 'auto' });
  assert.deepEqual(ruleControlState(window, '25'), { mode: NUMBER_MODE, number: '25' });
  assert.deepEqual(ruleControlState(window, 'per_input'), { mode: NUMBER_MODE, number: 'per_input' }, 'not one of its rules');
  assert.deepEqual(ruleControlState(gate, 'per_input'), { mode: 'per_input' });
  assert.equal(ruleControlValue({ mode: 'auto', number: '25' }), 'auto', 'a rule chosen: the number behind it is not sent');
  assert.equal(ruleControlValue({ mode: NUMBER_MODE, number: '25' }), '25', 'choosing a number overrides auto');
  // What the control holds is read as the config holds it.
  const read = (key, mode, number) => {
    const values = configToValues(fields, {});
    values[key] = ruleControlValue({ mode, number });
    return valuesToConfig(fields, values);
  };
  assert.equal(read('online.window', 'auto', '').config.online.window, 'auto');
  assert.equal(read('online.window', NUMBER_MODE, '40').config.online.window, 40);
  assert.equal(read('online.p_init', NUMBER_MODE, '2e2').config.online.p_init, 200);
  assert.deepEqual(read('online.window', NUMBER_MODE, '0.5').errors, [{ field: 'online.window', message: 'Window L must be at least 1 (got 0.5)' }]);
  assert.deepEqual(read('online.p_init', NUMBER_MODE, '').errors, [{ field: 'online.p_init', message: 'P init must be auto or a number (got “”)' }]);
  assert.deepEqual(read('online.gate_variance', NUMBER_MODE, 'per_input').errors,
    [{ field: 'online.gate_variance', message: 'Gate variance must be auto or a number (got “per_input”)' }]);
});

test('dataset objects and init_model round trip', () => {
  const values = configToValues(fields, { dataset: { name: 'mine', test_fraction: 0.2, outputs: 2 }, init_model: { run: 7, trial: 3 } });
  const { config, errors } = valuesToConfig(fields, values);
  assert.deepEqual(errors, []);
  assert.deepEqual(config.dataset, { name: 'mine', test_fraction: 0.2, outputs: 2 });
  assert.deepEqual(config.init_model, { run: 7, trial: 3 });
  // test_fraction 0 is the choice "its training points", and back.
  const own = configToValues(fields, { dataset: { name: 'mine', test_fraction: 0 } });
  assert.equal(own['dataset.test'], 'train');
  assert.deepEqual(valuesToConfig(fields, own).config.dataset, { name: 'mine', test_fraction: 0 });
  assert.equal(configToValues(fields, { dataset: 'mine' })['dataset.test'], 'default');
  assert.deepEqual(fields.profiles.map((p) => [p.name, p.untestedHoldout]), [['default', 0.2], ['thesis', 0]]);
  const named = valuesToConfig(fields, configToValues(fields, { dataset: { name: 'a', test: 'b' } })).config;
  assert.deepEqual(named.dataset, { name: 'a', test: 'b' });
  // Without a trial, init_model names the run and the server takes its trial 0 (its default).
  const runOnly = configToValues(fields, {});
  runOnly.init_model = '7';
  assert.deepEqual(valuesToConfig(fields, runOnly).config.init_model, { run: 7 });
});

test('unparsable numbers are field errors, and so are values out of the schema\u2019s ranges', () => {
  const values = configToValues(fields, {});
  values['online.splitting_threshold'] = 'abc';
  values.trials = '2.5';
  values['online.window'] = '0';
  values['em.gate_variance'] = '0.5';
  const { config, errors } = valuesToConfig(fields, values);
  // In the schema's (config.json's) key order.
  assert.deepEqual(errors.map((e) => e.field), ['trials', 'online.splitting_threshold', 'online.window']);
  assert.equal(errors[2].message, 'Window L must be at least 1 (got 0)');
  assert.equal(config.online.window, undefined);
  assert.equal(config.em.gate_variance, 0.5);
});

test('the range checks word each range as the server does, naming the field by its label', () => {
  const check = (key, text) => {
    const values = configToValues(fields, {});
    values[key] = text;
    return valuesToConfig(fields, values).errors.map((e) => `${e.field}: ${e.message}`);
  };
  assert.deepEqual(check('days', '0'), ['days: Days must be between 1 and 100000 (got 0)']);
  assert.deepEqual(check('days', '100001'), ['days: Days must be between 1 and 100000 (got 100001)']);
  assert.deepEqual(check('days', '100000'), []);
  assert.deepEqual(check('online.forgetting_factor', '0'), ['online.forgetting_factor: Forgetting factor λ must be in (0, 1] (got 0)']);
  assert.deepEqual(check('online.forgetting_factor', '1'), []);
  assert.deepEqual(check('online.splitting_threshold', '0'), ['online.splitting_threshold: Splitting threshold must be greater than 0 (got 0)']);
  assert.deepEqual(check('pruning.threshold', '0'), []);
  assert.deepEqual(check('pruning.threshold', '-1e-6'), ['pruning.threshold: Pruning threshold must be at least 0 (got -1e-6)']);
  assert.deepEqual(check('split_column', '-1'), ['split_column: Split column must be at least 0 (got -1)']);
  assert.deepEqual(check('em.gate_variance', '-1'), ['em.gate_variance: Gate variance must be greater than 0 (got -1)']);
  assert.deepEqual(check('em.gate_variance', 'per_input'), []);
  assert.deepEqual(check('em.gate_variance', 'x'), ['em.gate_variance: Gate variance must be auto, per_input or a number (got “x”)']);
  assert.deepEqual(check('seed', '0'), []);
  assert.deepEqual(check('method', 'fast'), ['method: Method must be "wake_sleep", "online" or "em" (got "fast")']);
  assert.deepEqual(check('online.split_test', 'nope'), ['online.split_test: Split test must be "density" or "mahalanobis" (got "nope")']);
  // The test fraction counts only when it is the chosen test set.
  assert.deepEqual(check('dataset.test_fraction', '1'), []);
  const fraction = configToValues(fields, { dataset: { name: 'sine', test_fraction: 0.2 } });
  fraction['dataset.test_fraction'] = '1';
  assert.deepEqual(valuesToConfig(fields, fraction).errors, [{ field: 'dataset.test_fraction', message: 'Test fraction must be in [0, 1) (got 1)' }]);
  assert.equal(rangeText(fields.byKey.get('online.window')), 'at least 1');
  assert.equal(rangeText(fields.byKey.get('optimization.bounds')), '');
});

test('server error fields map to form fields', () => {
  assert.equal(fieldForError(fields, 'online.window'), 'online.window');
  assert.equal(fieldForError(fields, 'dataset.name'), 'dataset');
  assert.equal(fieldForError(fields, 'dataset'), 'dataset');
  assert.equal(fieldForError(fields, 'init_model.run'), 'init_model');
  assert.equal(fieldForError(fields, 'online.nonsense'), null);
  assert.equal(fieldForError(fields, 'em.gate_variance'), 'em.gate_variance');
  assert.equal(fieldForError(fields, ''), null);
});

test('describeConfig', () => {
  assert.equal(describeConfig({ dataset: 'sine', method: 'wake_sleep', days: 4, online: { splitting_threshold: 1e-60 },
    optimization: { bounds: false } }), 'wake-sleep · sine · 4 days · 1e-60 · bounds off');
  assert.equal(describeConfig({ dataset: { name: 'nelson' }, method: 'em', em: { experts: 10 } }), 'em · nelson · K=10');
});
