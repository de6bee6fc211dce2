// The run config of docs/config.md as a list of form fields,
// and the conversions between form values and a config document.
// Pure (unit tested); form.js builds the DOM from FIELDS.

import { parseNumber, parseInteger, formatNumber } from './sci.js';

const bool = (key, label, def, extra = {}) => ({ key, label, type: 'bool', default: def, ...extra });
const int = (key, label, def, min, max, extra = {}) => ({ key, label, type: 'int', default: def, min, max, ...extra });
const num = (key, label, def, extra = {}) => ({ key, label, type: 'number', default: def, ...extra });
const sci = (key, label, def, slider, extra = {}) => ({ key, label, type: 'sci', default: def, slider, ...extra });
const choice = (key, label, def, options, extra = {}) => ({ key, label, type: 'enum', default: def, options, ...extra });

/** The groups of the form, in order; `open` groups are shown unfolded. */
export const GROUPS = [
  { id: 'common', title: 'Run', open: true },
  { id: 'data', title: 'Dataset & schedule' },
  { id: 'online', title: 'Online learning (day)' }, // expert_variance is EM's too
  { id: 'pruning', title: 'Pruning (night)', methods: ['wake_sleep'] },
  { id: 'optimization', title: 'Optimization (night)', methods: ['wake_sleep'] },
  { id: 'sleep', title: 'Sleep & validation (night)', methods: ['wake_sleep'] },
  { id: 'em', title: 'EM method', methods: ['em'] },
  { id: 'init', title: 'Start from a model' },
];

/**
 * Every config key. `key` is the dotted config path (also the server's error
 * `field`); `testid` the stable data-testid; `help` a one-line hint; `methods`
 * the methods that use it (absent: all), so the form can dim the others.
 * Types: bool, int, number, sci (number with a log10 slider), enum,
 * plus the special dataset, dataset_test, em_gate_variance and init_model.
 */
export const FIELDS = [
  // Up front.
  { key: 'dataset', label: 'Dataset', type: 'dataset', default: 'sine', group: 'common', testid: 'dataset',
    help: 'Built-in sine and Nelson, or an uploaded CSV' },
  choice('method', 'Method', 'wake_sleep', [
    ['wake_sleep', 'Wake-sleep'], ['online', 'Online only'], ['em', 'EM (batch)'],
  ], { group: 'common', testid: 'method' }),
  int('days', 'Days', 1, 1, 100000, { group: 'common', testid: 'days', help: 'Day-night cycles', methods: ['online', 'wake_sleep'] }),
  sci('online.splitting_threshold', 'Splitting threshold', 1e-60, { min: -200, max: 2 },
    { group: 'common', testid: 'splitting-threshold', positive: true, methods: ['online', 'wake_sleep'],
      help: 'A new expert where no gate’s density reaches it' }),
  sci('pruning.threshold', 'Pruning threshold', 1e-6, { min: -30, max: 0 },
    { group: 'common', testid: 'pruning-threshold', nonNegative: true, methods: ['wake_sleep'], help: 'Prune experts whose slow wave activity is below it' }),
  bool('optimization.bounds', 'KL bounds', true, { group: 'common', testid: 'bounds', methods: ['wake_sleep'],
    help: 'Trust regions; off: plain EM' }),
  num('optimization.max_bound', 'Max bound', 1.0, { group: 'common', testid: 'max-bound', min: 0, methods: ['wake_sleep'], help: 'ε_k = max_bound·ζ_k' }),
  choice('split', 'Split into days', 'contiguous', [['contiguous', 'Contiguous'], ['random', 'Random']],
    { group: 'common', testid: 'split', methods: ['online', 'wake_sleep'] }),
  { key: 'split_column', label: 'Split column', type: 'column', default: 0, group: 'common', testid: 'split-column',
    help: 'For contiguous days' },
  int('trials', 'Trials', 10, 1, 1000, { group: 'common', testid: 'trials', help: 'Seeds seed, seed+1, …' }),
  int('seed', 'Seed', 1, 0, Number.MAX_SAFE_INTEGER, { group: 'common', testid: 'seed', help: 'Of the first trial' }),

  // Dataset & schedule.
  { key: 'dataset.test', label: 'Test set', type: 'dataset_test', default: 'default', group: 'data',
    help: 'The dataset’s own test set (sine), its training points, a fraction held out, or an uploaded CSV' },
  num('dataset.test_fraction', 'Test fraction', 0.25, { group: 'data', min: 0, max: 1, help: 'In (0, 1), held out when chosen above' }),
  int('dataset.outputs', 'Outputs', 1, 1, 1000, { group: 'data', help: 'Target columns: the last ones of the CSV' }),
  int('epochs', 'Epochs', 1, 1, 10000, { group: 'data', help: 'Passes over each day’s data' }),
  choice('order', 'Order', 'shuffled', [['shuffled', 'Shuffled each epoch'], ['sorted', 'Sorted along the split column']], { group: 'data' }),
  bool('standardize', 'Standardize (z-scores)', false, { group: 'data', help: 'Inputs and outputs from training statistics; metrics in original units' }),
  bool('archiving', 'Archiving', false, { group: 'data', help: 'Keep all days’ data and sleep on all of it' }),
  int('threads', 'Threads', 0, 0, 1024, { group: 'data', help: '0 = all cores; results do not depend on it' }),

  // online
  bool('online.enabled', 'Wake phase enabled', true, { group: 'online' }),
  choice('online.split_test', 'Split test', 'density', [['density', 'Density (thesis)'], ['mahalanobis', 'Mahalanobis (χ² tail)']], { group: 'online' }),
  choice('online.split_covariance', 'Split covariance', 'initial', [['initial', 'Initial (gate_variance·I)'], ['gate', 'Gate’s current Σ (literal)']], { group: 'online' }),
  num('online.forgetting_factor', 'Forgetting factor λ', 0.95, { group: 'online', help: 'In (0, 1]' }),
  num('online.window', 'Window L', 25, { group: 'online', help: 'At least 1' }),
  num('online.p_init', 'P init', 200, { group: 'online', help: 'P = p_init·I for a new expert' }),
  sci('online.gate_variance', 'Gate variance', 0.001, { min: -8, max: 4 }, { group: 'online', positive: true, help: 'Σ = gate_variance·I for a new expert' }),
  num('online.expert_variance', 'Expert variance σ²', 0.1, { group: 'online', help: 'Every expert’s (also EM’s)' }),
  int('online.init_experts', 'Initial experts', 1, 0, 10000, { group: 'online', help: 'The first n samples each create an expert' }),
  choice('online.gate_adaptation', 'Gate adaptation', 'fixed', [['fixed', 'Fixed'], ['mean', 'Mean only'], ['full', 'Full (literal 4.2–4.3)']], { group: 'online' }),
  choice('online.new_expert', 'New expert β', 'own_point', [['own_point', 'Own point'], ['nearest', 'Copy nearest'], ['random', 'Random (literal)']], { group: 'online' }),
  choice('online.forgetting', 'RLS forgetting', 'weighted', [['weighted', 'Weighted by h_j'], ['literal', 'Literal λ']], { group: 'online' }),
  sci('online.active_threshold', 'Active threshold', 1e-10, { min: -30, max: 0 }, { group: 'online', nonNegative: true, help: 'Experts with h_j below it skip the μ, Σ and RLS updates' }),

  // pruning
  bool('pruning.enabled', 'Pruning enabled', true, { group: 'pruning' }),
  choice('pruning.rule', 'Rule', 'protected', [['protected', 'Protected'], ['swa', 'ζ/t² (thesis)']], { group: 'pruning' }),

  // optimization
  bool('optimization.enabled', 'Optimization enabled', true, { group: 'optimization' }),
  int('optimization.iterations', 'EM iterations per cycle', 40, 0, 100000, { group: 'optimization' }),
  bool('optimization.time_consolidation', 'Time consolidation (ε/t²)', true, { group: 'optimization' }),
  bool('optimization.learn_expert_variance', 'Learn expert variance', false, { group: 'optimization', help: 'Unbounded EM and method em only' }),

  // sleep & validation
  int('sleep.max_cycles', 'Max sleep cycles', 3, 1, 1000, { group: 'sleep', help: 'Prune → optimise → validate cycles per night' }),
  bool('validation.enabled', 'Validation enabled', true, { group: 'sleep' }),
  num('validation.tolerance', 'Tolerance', 0.05, { group: 'sleep', help: 'At least 0' }),
  choice('validation.rule', 'Rule', 'relative', [['relative', 'Relative'], ['per_point', 'Per point']], { group: 'sleep' }),
  choice('validation.data', 'Validate on', 'test', [['test', 'Test set (thesis)'], ['day', 'Today’s data']], { group: 'sleep' }),

  // em
  int('em.experts', 'Experts K', 20, 1, 10000, { group: 'em' }),
  int('em.iterations', 'Iterations', 40, 0, 100000, { group: 'em' }),
  choice('em.init', 'Initialisation', 'even', [['even', 'Even'], ['kmeans++', 'k-means++'], ['random', 'Random inputs']], { group: 'em' }),
  { key: 'em.gate_variance', label: 'Gate variance', type: 'em_gate_variance', default: 'auto', group: 'em',
    help: 'auto: variance/K, per_input: variance/D, or a number' },
  num('em.expert_init_range', 'Expert init range', 1.0, { group: 'em', help: 'β uniform in [−r, r]' }),
  choice('em.first_step', 'First E-step', 'gating', [['gating', 'Gating'], ['joint', 'Joint (literal 2.12)']], { group: 'em' }),

  // init_model
  { key: 'init_model', label: 'Initial model', type: 'init_model', default: null, group: 'init',
    help: 'A finished run’s model; its days, ages and slow wave state carry on' },
];

export const FIELD_BY_KEY = new Map(FIELDS.map((f) => [f.key, f]));

/** The value at a dotted path of a config document (undefined when absent). */
export function getPath(object, path) {
  let node = object;
  for (const part of path.split('.')) {
    if (node === null || typeof node !== 'object' || !(part in node)) return undefined;
    node = node[part];
  }
  return node;
}

/** Sets the value at a dotted path, creating objects on the way. */
export function setPath(object, path, value) {
  const parts = path.split('.');
  let node = object;
  for (const part of parts.slice(0, -1)) {
    if (node[part] === null || typeof node[part] !== 'object') node[part] = {};
    node = node[part];
  }
  node[parts[parts.length - 1]] = value;
}

/**
 * Form values for every field from a config document (absent keys take their
 * defaults): {key: text | boolean}. Numbers become text in the shortest form;
 * the dataset spec is spread over dataset, dataset.test, dataset.test_fraction
 * and dataset.outputs; init_model over init_model (run id text) and init_model.trial.
 */
export function configToValues(config = {}) {
  const values = {};
  for (const field of FIELDS) {
    const given = field.key === 'dataset' || field.key.startsWith('dataset.') || field.key === 'init_model'
      ? undefined : getPath(config, field.key);
    const value = given === undefined ? field.default : given;
    values[field.key] = field.type === 'bool' ? Boolean(value)
      : typeof value === 'number' ? formatNumber(value) : value === null ? '' : String(value);
  }
  const dataset = config.dataset ?? 'sine';
  if (typeof dataset === 'string') {
    values.dataset = dataset;
  } else {
    values.dataset = dataset.name ?? 'sine';
    if (dataset.test !== undefined) values['dataset.test'] = `named:${dataset.test}`;
    if (dataset.test_fraction !== undefined) {
      values['dataset.test'] = 'fraction';
      values['dataset.test_fraction'] = formatNumber(dataset.test_fraction);
    }
    if (dataset.outputs !== undefined) values['dataset.outputs'] = String(dataset.outputs);
  }
  const init = config.init_model;
  values.init_model = init && typeof init === 'object' && init.run !== undefined ? String(init.run) : '';
  values['init_model.trial'] = init && typeof init === 'object' && init.trial !== undefined ? String(init.trial) : '0';
  return values;
}

/**
 * A config document from form values, with every key spelled out, plus the
 * fields the browser can already tell are not numbers: {config, errors:
 * [{field, message}]}. Ranges are left to the server, which names the field.
 */
export function valuesToConfig(values) {
  const config = {};
  const errors = [];
  for (const field of FIELDS) {
    const raw = values[field.key];
    switch (field.type) {
      case 'bool':
        setPath(config, field.key, Boolean(raw));
        break;
      case 'enum':
        setPath(config, field.key, raw ?? field.default);
        break;
      case 'int':
      case 'column': {
        const n = parseInteger(String(raw ?? ''));
        if (Number.isNaN(n)) errors.push({ field: field.key, message: `${field.label} must be a whole number (got “${raw}”)` });
        else setPath(config, field.key, n);
        break;
      }
      case 'number':
      case 'sci': {
        const n = parseNumber(String(raw ?? ''));
        if (Number.isNaN(n)) {
          errors.push({ field: field.key, message: `${field.label} must be a number such as 1e-60 or 0.5 (got “${raw}”)` });
        } else {
          setPath(config, field.key, n);
        }
        break;
      }
      case 'em_gate_variance': {
        const text = String(raw ?? 'auto').trim();
        if (text === 'auto' || text === 'per_input') setPath(config, field.key, text);
        else {
          const n = parseNumber(text);
          if (Number.isNaN(n)) errors.push({ field: field.key, message: `${field.label} must be auto, per_input or a number (got “${raw}”)` });
          else setPath(config, field.key, n);
        }
        break;
      }
      default:
        break; // dataset, dataset_test, init_model: below
    }
  }
  // The dataset: a bare name unless a test set or several outputs are asked for.
  const name = values.dataset || 'sine';
  const test = values['dataset.test'] || 'default';
  const outputs = config.dataset?.outputs ?? 1;
  delete config.dataset;
  const spec = { name };
  if (test === 'fraction') {
    const f = parseNumber(String(values['dataset.test_fraction'] ?? ''));
    if (Number.isNaN(f)) errors.push({ field: 'dataset.test_fraction', message: `Test fraction must be a number in (0, 1) (got “${values['dataset.test_fraction']}”)` });
    else spec.test_fraction = f;
  } else if (test.startsWith('named:')) {
    spec.test = test.slice('named:'.length);
  }
  if (outputs !== 1) spec.outputs = outputs;
  config.dataset = Object.keys(spec).length === 1 ? name : spec;
  // init_model: {run, trial} or null.
  const run = String(values.init_model ?? '').trim();
  if (run === '') {
    config.init_model = null;
  } else {
    const id = parseInteger(run);
    const trial = parseInteger(String(values['init_model.trial'] ?? '0'));
    if (Number.isNaN(id)) errors.push({ field: 'init_model.run', message: `Run must be a run id (got “${run}”)` });
    if (Number.isNaN(trial)) errors.push({ field: 'init_model.trial', message: `Trial must be a whole number (got “${values['init_model.trial']}”)` });
    config.init_model = { run: id, trial };
  }
  return { config: orderKeys(config), errors };
}

/** The config's keys in the order of docs/config.md (dataset first), so what is sent reads like the docs. */
function orderKeys(config) {
  const order = ['dataset', 'method', 'trials', 'seed', 'threads', 'days', 'split', 'split_column', 'epochs', 'order',
    'standardize', 'archiving', 'init_model', 'online', 'pruning', 'optimization', 'sleep', 'validation', 'em'];
  const out = {};
  for (const key of order) if (key in config) out[key] = config[key];
  for (const key of Object.keys(config)) if (!(key in out)) out[key] = config[key];
  return out;
}

/**
 * The form field that shows a server error for `field` (a dotted config path,
 * possibly with an index: "dataset.name", "init_model.run", "online.window"):
 * the field itself, else its nearest parent that is a field, else null.
 */
export function fieldForError(field) {
  if (!field) return null;
  const aliases = { 'dataset.name': 'dataset', 'dataset.test_fraction': 'dataset.test_fraction', 'init_model.run': 'init_model' };
  if (aliases[field]) return aliases[field];
  if (FIELD_BY_KEY.has(field)) return field;
  if (field === 'init_model.trial') return 'init_model.trial';
  const parts = field.replace(/\[\d+\]/g, '').split('.');
  while (parts.length > 0) {
    const key = parts.join('.');
    if (FIELD_BY_KEY.has(key)) return key;
    parts.pop();
  }
  return null;
}

/** A one-line description of a config for the runs list: "wake_sleep · sine · 4 days · 1e-60". */
export function describeConfig(config) {
  if (!config) return '';
  const dataset = typeof config.dataset === 'string' ? config.dataset : config.dataset?.name ?? config.dataset?.path ?? '?';
  const method = config.method ?? 'wake_sleep';
  const parts = [method.replace('_', '-'), dataset];
  if (method !== 'em') {
    const days = config.days ?? 1;
    parts.push(`${days} ${days === 1 ? 'day' : 'days'}`);
    const threshold = getPath(config, 'online.splitting_threshold');
    if (threshold !== undefined) parts.push(formatNumber(threshold));
  } else {
    const k = getPath(config, 'em.experts');
    if (k !== undefined) parts.push(`K=${k}`);
  }
  if (method === 'wake_sleep' && getPath(config, 'optimization.bounds') === false) parts.push('bounds off');
  return parts.join(' · ');
}
