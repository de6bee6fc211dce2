// The run form's fields from the config schema the server serves (GET /api/config/schema, the
// table of the experiment layer), the browser's checks of the values typed (a number, in range, one
// of the allowed names, as the server would say it), and the conversions between form values and a
// config document. No default, range, label or option is written here: they all come from the
// schema. Pure (unit tested); form.js builds the DOM from the field list.

import { parseNumber, parseInteger, formatNumber } from './sci.js';
import { expectObject, expectArray, expectString, expectBoolean, expectNumber, mismatch } from './contract.js';

const WHERE = 'GET /api/config/schema';

/** The schema types each form control shows. */
const CONTROL_TYPES = {
  bool: 'boolean', int: 'integer', column: 'integer', number: 'number', sci: 'number', number_or_rule: 'number',
  enum: 'enum', dataset: 'dataset', dataset_test: 'string', init_model: 'init_model',
};
const TYPES = new Set(['boolean', 'integer', 'number', 'enum', 'string', 'dataset', 'init_model']);

/** The keys whose value the form spreads over several controls (see configToValues). */
const DATASET_PARTS = new Set(['dataset', 'dataset.test', 'dataset.test_fraction', 'dataset.outputs']);
const isPart = (key) => DATASET_PARTS.has(key) || key === 'init_model';

const optional = (value, check, where) => (value === undefined ? undefined : check(value, where));
const strings = (value, where) => expectArray(value, where).map((s, i) => expectString(s, `${where}[${i}]`));

/**
 * The form's field list from the served schema (format: the schema's own documentation):
 * {profiles: [{name, title, untested_holdout}], profile (the one a config without "profile" uses), groups: [{id,
 * title, open, methods}], fields, byKey}. Each field: {key, type (the control), valueType, label,
 * group, testid, help, methods, slider, values, options: [[value, label]], alternatives, defaults:
 * {profile: value} | undefined, initial, min, minOpen, max, maxOpen}; only keys the form shows
 * (with `ui`), in the schema's order. Throws a ContractError naming the entry that is malformed.
 */
export function fieldsFromSchema(schema) {
  expectObject(schema, WHERE);
  const profiles = expectArray(schema.profiles, `${WHERE} profiles`).map((p, i) => ({
    name: expectString(expectObject(p, `${WHERE} profiles[${i}]`).name, `${WHERE} profiles[${i}].name`),
    title: expectString(p.title, `${WHERE} profiles[${i}].title`),
    untestedHoldout: expectNumber(p.untested_holdout, `${WHERE} profiles[${i}].untested_holdout`),
  }));
  const names = profiles.map((p) => p.name);
  const profile = expectString(schema.profile, `${WHERE} profile`);
  if (!names.includes(profile)) mismatch(`${WHERE} profile`, `one of ${names.join(', ')}`, profile);
  const groups = expectArray(schema.groups, `${WHERE} groups`).map((g, i) => {
    const where = `${WHERE} groups[${i}]`;
    return {
      id: expectString(expectObject(g, where).id, `${where}.id`),
      title: expectString(g.title, `${where}.title`),
      open: optional(g.open, expectBoolean, `${where}.open`) ?? false,
      methods: optional(g.methods, strings, `${where}.methods`),
    };
  });
  const groupIds = new Set(groups.map((g) => g.id));
  const fields = [];
  expectArray(schema.keys, `${WHERE} keys`).forEach((entry, i) => {
    const field = fieldOf(entry, `${WHERE} keys[${i}]`, names, groupIds, profiles);
    if (field) fields.push(field);
  });
  return { profiles, profile, groups, fields, byKey: new Map(fields.map((f) => [f.key, f])) };
}

/** One entry of the schema's keys as a form field; null for a key the form does not show. */
function fieldOf(entry, at, profileNames, groupIds, profiles) {
  expectObject(entry, at);
  const key = expectString(entry.key, `${at}.key`);
  const where = `${at} (${key})`;
  const valueType = expectString(entry.type, `${where}.type`);
  if (!TYPES.has(valueType)) mismatch(`${where}.type`, [...TYPES].join(' | '), valueType);
  expectString(entry.meaning, `${where}.meaning`);
  if (entry.ui === undefined) return null;
  const ui = expectObject(entry.ui, `${where}.ui`);
  const type = expectString(ui.control, `${where}.ui.control`);
  if (CONTROL_TYPES[type] === undefined) mismatch(`${where}.ui.control`, Object.keys(CONTROL_TYPES).join(' | '), type);
  if (CONTROL_TYPES[type] !== valueType) mismatch(`${where}.ui.control`, `a control for a ${valueType}`, type);
  const group = expectString(ui.group, `${where}.ui.group`);
  if (!groupIds.has(group)) mismatch(`${where}.ui.group`, `one of the groups ${[...groupIds].join(', ')}`, group);
  const values = valueType === 'enum' ? strings(entry.values, `${where}.values`) : undefined;
  const alternatives = optional(entry.alternatives, strings, `${where}.alternatives`);
  const labels = optional(ui.value_labels, expectObject, `${where}.ui.value_labels`) ?? {};
  // The profile key's options are the profiles, titled as the schema titles them.
  const titles = key === 'profile' ? Object.fromEntries(profiles.map((p) => [p.name, p.title])) : {};
  const label = (v) => labels[v] ?? titles[v] ?? v;
  let defaults;
  if (entry.defaults !== undefined) {
    defaults = expectObject(entry.defaults, `${where}.defaults`);
    for (const name of profileNames) {
      if (!(name in defaults)) mismatch(`${where}.defaults.${name}`, 'a default for every profile', undefined);
      if (values && !values.includes(defaults[name])) mismatch(`${where}.defaults.${name}`, `one of ${values.join(', ')}`, defaults[name]);
    }
  }
  let slider;
  if (type === 'sci') {
    const s = expectObject(ui.slider, `${where}.ui.slider`);
    slider = { min: expectNumber(s.min, `${where}.ui.slider.min`), max: expectNumber(s.max, `${where}.ui.slider.max`) };
  }
  return {
    key, type, valueType, group, slider, values, alternatives, defaults,
    label: expectString(ui.label, `${where}.ui.label`),
    testid: optional(ui.testid, expectString, `${where}.ui.testid`),
    help: optional(ui.help, expectString, `${where}.ui.help`),
    methods: optional(ui.methods, strings, `${where}.ui.methods`),
    options: (values ?? alternatives)?.map((v) => [v, label(v)]),
    initial: ui.initial,
    min: optional(entry.min, expectNumber, `${where}.min`),
    minOpen: optional(entry.min_open, expectBoolean, `${where}.min_open`) ?? false,
    max: optional(entry.max, expectNumber, `${where}.max`),
    maxOpen: optional(entry.max_open, expectBoolean, `${where}.max_open`) ?? false,
  };
}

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

/** The profile whose defaults a config takes: its "profile" when the schema knows it, else the schema's. */
function profileOf(fields, config) {
  return fields.profiles.some((p) => p.name === config.profile) ? config.profile : fields.profile;
}

/** What the form shows for a key the config leaves out: the profile's default, else the schema's initial value. */
function defaultOf(field, profile) {
  return field.defaults ? field.defaults[profile] : field.initial;
}

/** The value `config` gives the field's key, else the default of the config's profile. */
export function configValue(fields, config, field) {
  const given = getPath(config, field.key);
  return given === undefined ? defaultOf(field, profileOf(fields, config)) : given;
}

const asText = (field, value) => (field.type === 'bool' ? Boolean(value)
  : typeof value === 'number' ? formatNumber(value) : value === null || value === undefined ? '' : String(value));

/**
 * Form values for every field from a config document, absent keys taking the defaults of its
 * profile: {key: text | boolean}. Numbers become text in the shortest form; the dataset spec is
 * spread over dataset, dataset.test ("default", "train", "fraction" or "named:<name>"), dataset.test_fraction
 * and dataset.outputs; init_model over init_model (the run id) and init_model.trial.
 */
export function configToValues(fields, config = {}) {
  const profile = profileOf(fields, config);
  const values = {};
  for (const field of fields.fields) {
    values[field.key] = asText(field, isPart(field.key) ? defaultOf(field, profile) : configValue(fields, config, field));
  }
  const dataset = config.dataset;
  values['dataset.test'] = 'default';
  if (typeof dataset === 'string') {
    values.dataset = dataset;
  } else if (dataset !== null && typeof dataset === 'object') {
    if (dataset.name !== undefined) values.dataset = dataset.name;
    if (dataset.test !== undefined) values['dataset.test'] = `named:${dataset.test}`;
    if (dataset.test_fraction === 0) {
      values['dataset.test'] = 'train';
    } else if (dataset.test_fraction !== undefined) {
      values['dataset.test'] = 'fraction';
      values['dataset.test_fraction'] = formatNumber(dataset.test_fraction);
    }
    if (dataset.outputs !== undefined) values['dataset.outputs'] = String(dataset.outputs);
  }
  const init = config.init_model;
  const ref = init !== null && typeof init === 'object' ? init : {};
  values.init_model = ref.run === undefined ? '' : String(ref.run);
  values['init_model.trial'] = ref.trial === undefined ? '' : String(ref.trial);
  return values;
}

/** The field keys whose value configToValues takes from `config` rather than from the defaults. */
export function givenKeys(fields, config) {
  const given = new Set();
  const dataset = config.dataset;
  for (const field of fields.fields) {
    const { key } = field;
    if (key === 'dataset') {
      if (dataset !== undefined) given.add(key);
    } else if (DATASET_PARTS.has(key)) {
      const part = key.slice('dataset.'.length);
      if (dataset !== null && typeof dataset === 'object' && dataset[part] !== undefined) given.add(key);
    } else if (key === 'init_model') {
      if (config.init_model !== undefined) given.add(key).add('init_model.trial');
    } else if (getPath(config, key) !== undefined) {
      given.add(key);
    }
  }
  if (dataset?.test_fraction !== undefined) given.add('dataset.test');
  return given;
}

const numberText = (x) => (Number.isSafeInteger(x) ? String(x) : formatNumber(x));
const quoteNames = (names) => names.map((n) => `"${n}"`).join(', ').replace(/, ([^,]*)$/, ' or $1');

/** How the server words a key's range: "at least 1", "greater than 0", "in (0, 1]", "between 1 and 1000". */
export function rangeText(field) {
  const { min, max, minOpen, maxOpen } = field;
  if (min === undefined && max === undefined) return '';
  if (field.valueType === 'integer' && !minOpen && !maxOpen) {
    if (max === undefined) return `at least ${numberText(min)}`;
    if (min === undefined) return `at most ${numberText(max)}`;
    return `between ${numberText(min)} and ${numberText(max)}`;
  }
  if (max === undefined) return `${minOpen ? 'greater than' : 'at least'} ${numberText(min)}`;
  if (min === undefined) return `${maxOpen ? 'less than' : 'at most'} ${numberText(max)}`;
  return `in ${minOpen ? '(' : '['}${numberText(min)}, ${numberText(max)}${maxOpen ? ')' : ']'}`;
}

function inRange(field, n) {
  const { min, max, minOpen, maxOpen } = field;
  return (min === undefined || (minOpen ? n > min : n >= min)) && (max === undefined || (maxOpen ? n < max : n <= max));
}

/** A number read for `field`: {value} when in its range, else {error} worded as the server words it. */
function ranged(field, n) {
  return inRange(field, n) ? { value: n } : { error: `${field.label} must be ${rangeText(field)} (got ${numberText(n)})` };
}

/** The menu entry of a number_or_rule control that shows its typed number (its other entries are the rules). */
export const NUMBER_MODE = 'number';

/**
 * What a number_or_rule control shows for a form value: {mode: the rule} for one of the field's
 * alternatives ("auto"), else {mode: NUMBER_MODE, number: the text}.
 */
export function ruleControlState(field, text) {
  return field.alternatives.includes(text) ? { mode: text } : { mode: NUMBER_MODE, number: text };
}

/** What a number_or_rule key takes, in words: "auto, per_input or a number". */
export const ruleOrNumberText = (field) => `${field.alternatives.join(', ')} or a number`;

/** The form value of a number_or_rule control: its rule, or the number typed when it shows one. */
export function ruleControlValue({ mode, number }) {
  return mode === NUMBER_MODE ? number : mode;
}

/** One control's value as the config holds it: {value} or {error} (a message naming the field by its label). */
function readField(field, raw) {
  switch (field.type) {
    case 'bool':
      return { value: Boolean(raw) };
    case 'enum':
      return field.values.includes(raw) ? { value: raw } : { error: `${field.label} must be ${quoteNames(field.values)} (got "${raw}")` };
    case 'int':
    case 'column': {
      const n = parseInteger(String(raw ?? ''));
      return Number.isNaN(n) ? { error: `${field.label} must be a whole number (got “${raw}”)` } : ranged(field, n);
    }
    case 'number':
    case 'sci': {
      const n = parseNumber(String(raw ?? ''));
      return Number.isNaN(n) ? { error: `${field.label} must be a number such as 1e-60 or 0.5 (got “${raw}”)` } : ranged(field, n);
    }
    case 'number_or_rule': {
      const text = String(raw ?? '').trim();
      if (field.alternatives.includes(text)) return { value: text };
      const n = parseNumber(text);
      return Number.isNaN(n) ? { error: `${field.label} must be ${ruleOrNumberText(field)} (got “${raw}”)` } : ranged(field, n);
    }
    default:
      throw new Error(`readField: ${field.key} is read with its dataset or init_model`);
  }
}

/** The split whose days the data's day column gives (docs/config.md): `days` is then left to the server. */
export const DAYS_FROM_DATA = 'column';

/**
 * A config document from form values, with every key the form shows spelled out in the schema's
 * order (but `days` under `split: column`, which the data gives), plus what the browser can tell is
 * wrong — not a number, out of the key's range, not one of its names: {config, errors: [{field,
 * message}]}. What only the data can tell (days beyond the samples, …) is left to the server, which
 * names the field.
 */
export function valuesToConfig(fields, values) {
  const errors = [];
  const read = (key) => {
    const field = fields.byKey.get(key);
    const { value, error } = readField(field, values[key]);
    if (error) errors.push({ field: key, message: error });
    return value;
  };
  const profile = fields.byKey.has('profile') ? values.profile : fields.profile;
  const parts = { dataset: datasetSpec(fields, values, read, errors, profile), init_model: initModel(values, errors) };
  const config = {};
  for (const field of fields.fields) {
    if (field.key === 'dataset' || field.key === 'init_model') config[field.key] = parts[field.key];
    else if (field.key === 'days' && values.split === DAYS_FROM_DATA) continue;  // the day column gives them
    else if (!isPart(field.key)) {
      const value = read(field.key);
      if (value !== undefined) setPath(config, field.key, value);
    }
  }
  return { config, errors };
}

/** The dataset: a bare name unless a test set or other outputs than the default are asked for. */
function datasetSpec(fields, values, read, errors, profile) {
  const name = values.dataset;
  if (!name) errors.push({ field: 'dataset', message: `${fields.byKey.get('dataset').label}: choose a dataset` });
  const spec = { name };
  const test = values['dataset.test'];
  if (test === 'fraction') {
    const fraction = read('dataset.test_fraction');
    if (fraction !== undefined) spec.test_fraction = fraction;
  } else if (test === 'train') {
    spec.test_fraction = 0;
  } else if (test.startsWith('named:')) {
    spec.test = test.slice('named:'.length);
  }
  const outputs = read('dataset.outputs');
  if (outputs !== undefined && outputs !== defaultOf(fields.byKey.get('dataset.outputs'), profile)) spec.outputs = outputs;
  return Object.keys(spec).length === 1 ? name : spec;
}

/** init_model: {run, trial} (trial left to the server when empty), or null. */
function initModel(values, errors) {
  const run = String(values.init_model ?? '').trim();
  if (run === '') return null;
  const ref = { run: parseInteger(run) };
  if (Number.isNaN(ref.run)) errors.push({ field: 'init_model.run', message: `Run must be a run id (got “${run}”)` });
  const trial = String(values['init_model.trial'] ?? '').trim();
  if (trial !== '') {
    ref.trial = parseInteger(trial);
    if (Number.isNaN(ref.trial)) errors.push({ field: 'init_model.trial', message: `Trial must be a whole number (got “${trial}”)` });
  }
  return ref;
}

/**
 * The form field that shows a server error for `field` (a dotted config path,
 * possibly with an index: "dataset.name", "init_model.run", "online.window"):
 * the field itself, else its nearest parent that is a field, else null.
 */
export function fieldForError(fields, field) {
  if (!field) return null;
  const aliases = { 'dataset.name': 'dataset', 'init_model.run': 'init_model', 'init_model.trial': 'init_model.trial' };
  if (aliases[field]) return aliases[field];
  const parts = field.replace(/\[\d+\]/g, '').split('.');
  while (parts.length > 0) {
    const key = parts.join('.');
    if (fields.byKey.has(key)) return key;
    parts.pop();
  }
  return null;
}

/** A one-line description of a run's resolved config for the runs list: "wake-sleep · sine · 4 days · 1e-60". */
export function describeConfig(config) {
  if (!config) return '';
  const { method, dataset, days } = config;
  const parts = [String(method).replace('_', '-'), typeof dataset === 'string' ? dataset : dataset?.name ?? dataset?.path ?? '?'];
  if (method !== 'em') {
    if (days !== undefined) parts.push(`${days} ${days === 1 ? 'day' : 'days'}`);
    const threshold = getPath(config, 'online.splitting_threshold');
    if (threshold !== undefined) parts.push(formatNumber(threshold));
  } else {
    const k = getPath(config, 'em.experts');
    if (k !== undefined) parts.push(`K=${k}`);
  }
  if (method === 'wake_sleep' && getPath(config, 'optimization.bounds') === false) parts.push('bounds off');
  return parts.join(' · ');
}
