// Sweeps (docs/api.md, "Sweeps"; docs/sweeps.md, "The spec"): the grid or random search the form
// describes, where the server's errors about a sweep belong, and what a sweep's charts and table show.
// Pure (unit tested).

import { parseNumber, parseInteger, formatNumber } from './sci.js';
import { ruleOrNumberText } from './config.js';

const PLAIN = new Set(['bool', 'int', 'number', 'number_or_rule', 'sci', 'enum']);

/** The fields the form can vary in a sweep (of the field list of config.js fieldsFromSchema): every one holding a plain value. */
export function sweepable(fields) {
  return fields.fields.filter((f) => PLAIN.has(f.type));
}

/** The sweepable field of `key`, or undefined. */
function sweepField(fields, key) {
  const field = fields.byKey.get(key);
  return field && PLAIN.has(field.type) ? field : undefined;
}

/**
 * The metrics a sweep is ranked and charted by, in the order the menus list them: the summary fields
 * (GET /api/summary/fields) that have a `better`.
 */
export function metricChoices(fields) {
  return fields.filter((f) => f.better !== null).sort((a, b) => a.metric_order - b.metric_order);
}

/** Whether a higher value of the metric is better (as the server ranks it). */
export function isDescending(metric, fields) {
  return fields.find((f) => f.name === metric)?.better === 'higher';
}

/** The label of a metric (its name when `fields` lack it). */
export function metricLabel(metric, fields) {
  return fields.find((f) => f.name === metric)?.label ?? metric;
}

/**
 * The values typed for a grid key, separated by commas, semicolons or spaces:
 * "1e-50, 1e-60 1e-100" → {values: [1e-50, 1e-60, 1e-100]}. Each is read as the field's
 * type reads it (numbers, whole numbers, true/false, the menu's values, a number or one of its
 * rules: "auto, 25"); {error} otherwise.
 */
export function parseGridValues(fields, key, text) {
  const field = sweepField(fields, key);
  if (!field) return { error: `${key} is not a key the form can vary` };
  const words = String(text ?? '').split(/[\s,;]+/).filter(Boolean);
  if (words.length === 0) return { error: `Give ${field.label} at least one value` };
  const values = [];
  for (const word of words) {
    let value;
    switch (field.type) {
      case 'bool':
        value = { true: true, false: false, on: true, off: false }[word.toLowerCase()];
        break;
      case 'int':
        value = parseInteger(word);
        break;
      case 'enum':
        value = field.values.includes(word) ? word : undefined;
        break;
      case 'number_or_rule':
        value = field.alternatives.includes(word) ? word : parseNumber(word);
        break;
      default:
        value = parseNumber(word);
    }
    if (value === undefined || Number.isNaN(value)) {
      const expected = field.type === 'bool' ? 'true or false' : field.type === 'int' ? 'a whole number'
        : field.type === 'enum' ? `one of ${field.values.join(', ')}`
          : field.type === 'number_or_rule' ? ruleOrNumberText(field) : 'a number such as 1e-60';
      return { error: `${field.label}: “${word}” is not ${expected}` };
    }
    values.push(value);
  }
  return { values };
}

/** The most cells (grid) or samples (random search) a sweep may have: kMaxSweepCells of experiment/sweep.hpp. */
export const MAX_SWEEP_CELLS = 10000;

/**
 * The random-search ranges (experiment/sweep.hpp), each with what its text holds:
 * uniform and log_uniform "low, high" (a < b; 0 < a for log_uniform, drawn uniformly in log space),
 * int_uniform "low, high" (whole numbers, a ≤ b), choice "v1, v2, …" (the values, read as the grid's).
 */
export const RANGE_KINDS = [
  { kind: 'log_uniform', label: 'log-uniform', title: 'log-uniform in [low, high]: uniform in log space, for thresholds' },
  { kind: 'uniform', label: 'uniform', title: 'uniform in [low, high]' },
  { kind: 'int_uniform', label: 'integers', title: 'a whole number in low … high, each equally likely' },
  { kind: 'choice', label: 'one of', title: 'one of the values, each equally likely' },
];
const RANGE_KIND_NAMES = RANGE_KINDS.map((r) => r.kind);

/**
 * The ranges a key can take, the first its default: thresholds (sci) log-uniform, other numbers
 * uniform, whole numbers int_uniform (a real-valued draw would not be a valid value), and
 * true/false and menus a choice of values.
 */
export function rangeKindsFor(fields, key) {
  switch (sweepField(fields, key)?.type) {
    case 'sci': return ['log_uniform', 'uniform', 'choice'];
    case 'number':
    case 'number_or_rule': return ['uniform', 'log_uniform', 'choice'];
    case 'int': return ['int_uniform', 'choice'];
    case 'bool':
    case 'enum': return ['choice'];
    default: return [];
  }
}

/**
 * A random-search range from its text: ('online.splitting_threshold', 'log_uniform', '1e-100, 1e-40')
 * → {range: {log_uniform: [1e-100, 1e-40]}}; {error} when the text does not fit the kind or the key.
 */
export function parseRange(fields, key, kind, text) {
  const field = sweepField(fields, key);
  if (!field) return { error: `${key} is not a key the form can vary` };
  const kinds = rangeKindsFor(fields, key);
  if (!kinds.includes(kind)) return { error: `${field.label}: a ${kind} range does not fit it; use ${kinds.join(' or ')}` };
  if (kind === 'choice') {
    const { values, error } = parseGridValues(fields, key, text);
    return error ? { error } : { range: { choice: values } };
  }
  const words = String(text ?? '').split(/[\s,;]+/).filter(Boolean);
  const integers = kind === 'int_uniform';
  if (words.length !== 2) return { error: `${field.label}: give the low and the high end, e.g. ${integers ? '1, 10' : kind === 'log_uniform' ? '1e-100, 1e-40' : '0.1, 2'}` };
  const [low, high] = words.map((w) => (integers ? parseInteger(w) : parseNumber(w)));
  for (const [word, value] of [[words[0], low], [words[1], high]]) {
    if (Number.isNaN(value)) return { error: `${field.label}: “${word}” is not ${integers ? 'a whole number' : 'a number such as 1e-60'}` };
  }
  if (kind === 'log_uniform' && !(low > 0)) return { error: `${field.label}: a log-uniform range needs 0 < low (got ${words[0]})` };
  if (integers ? low > high : !(low < high)) return { error: `${field.label}: the low end must be ${integers ? 'at most' : 'below'} the high end` };
  return { range: { [kind]: [low, high] } };
}

/** The number of samples of a random search as typed: {samples} (1 … MAX_SWEEP_CELLS), or {error}. */
export function parseSamples(text) {
  const samples = parseInteger(String(text ?? ''));
  if (Number.isNaN(samples) || samples < 1 || samples > MAX_SWEEP_CELLS) {
    return { error: `Samples: a whole number from 1 to ${MAX_SWEEP_CELLS}` };
  }
  return { samples };
}

/**
 * The random search of the form's sweep rows [{key, kind, text}] and its samples' text (rows without
 * a key are skipped): {random: {samples, ranges: {key: range}} in row order, cells: the samples,
 * errors: [{key, message}]} — an error about the samples has the key 'samples'.
 */
export function randomFromRows(fields, rows, samplesText) {
  const { samples, error } = parseSamples(samplesText);
  const { parts: ranges, errors } = readRows(fields, rows, ({ key, kind, text }) => {
    const parsed = parseRange(fields, key, kind, text);
    return parsed.error ? parsed : { value: parsed.range };
  });
  if (error) errors.unshift({ key: 'samples', message: error });
  return { random: { samples: samples ?? 0, ranges }, cells: samples ?? 0, errors };
}

/**
 * The rows that have a key, each read by `read(row)` → {value} or {error}: {parts: {key: value} in row
 * order, errors: [{key, message}]}; a key in two rows is an error at the second.
 */
function readRows(fields, rows, read) {
  const parts = {};
  const errors = [];
  const seen = new Set();
  for (const row of rows) {
    const { key } = row;
    if (!key) continue;
    if (seen.has(key)) {
      errors.push({ key, message: `${sweepField(fields, key)?.label ?? key} is in the sweep twice` });
      continue;
    }
    seen.add(key);
    const { value, error } = read(row);
    if (error) errors.push({ key, message: error });
    else parts[key] = value;
  }
  return { parts, errors };
}

/**
 * The grid of the form's sweep rows [{key, text}] (rows without a key are skipped):
 * {grid: {key: values} in row order, cells: the number of configurations, errors: [{key, message}]}.
 */
export function gridFromRows(fields, rows) {
  const { parts: grid, errors } = readRows(fields, rows, ({ key, text }) => {
    const { values, error } = parseGridValues(fields, key, text);
    return error ? { error } : { value: values };
  });
  const keys = Object.keys(grid);
  const cells = keys.length === 0 ? 0 : keys.reduce((n, key) => n * grid[key].length, 1);
  return { grid, cells, errors };
}

/**
 * Where the server's error about a sweep belongs, from its `field`:
 * "config.online.window" → {target: 'config', field: 'online.window'}; "grid.days[1]" →
 * {target: 'grid', key: 'days', index: 1}; "random.ranges.days.int_uniform[0]" (or without the
 * kind or the index) → {target: 'range', key: 'days'}; "random.samples" → {target: 'samples'};
 * "rank" → {target: 'rank'}; anything else → {target: 'sweep'}.
 */
export function sweepErrorTarget(field) {
  if (typeof field !== 'string') return { target: 'sweep' };
  if (field.startsWith('config.')) return { target: 'config', field: field.slice('config.'.length) };
  if (field === 'rank') return { target: 'rank' };
  if (field === 'random.samples') return { target: 'samples' };
  const grid = /^grid\.(.+?)(?:\[(\d+)\])?$/.exec(field);
  if (grid) return { target: 'grid', key: grid[1], index: grid[2] === undefined ? null : Number(grid[2]) };
  const range = new RegExp(`^random\\.ranges\\.(.+?)(?:\\.(?:${RANGE_KIND_NAMES.join('|')})(?:\\[\\d+\\])?)?$`).exec(field);
  if (range) return { target: 'range', key: range[1] };
  return { target: 'sweep' };
}

/** Whether numbers, all positive, span more than `decades` powers of ten (a threshold: a log axis). */
export function spansDecades(values, decades = 2) {
  const numbers = values.filter((v) => typeof v === 'number' && Number.isFinite(v));
  if (numbers.length < 2 || numbers.length !== values.length || numbers.some((v) => v <= 0)) return false;
  return Math.log10(Math.max(...numbers) / Math.min(...numbers)) > decades;
}

/** A varied value as text: numbers in their shortest form, strings as they are, anything else as JSON. */
export function valueText(value) {
  if (typeof value === 'number') return formatNumber(value);
  if (typeof value === 'string') return value;
  return JSON.stringify(value);
}

/** The metric of a cell: a finite number, or null (not finished, or not finite). */
export function cellMetric(cell, metric) {
  const value = cell?.summary?.[metric];
  return typeof value === 'number' && Number.isFinite(value) ? value : null;
}

/**
 * Whether a varied key is on a log scale whatever its values span: a threshold (a key the form sets
 * with a log10 slider: the splitting, pruning and active thresholds) or a key of a
 * random search drawn log-uniformly.
 */
export function logScaled(fields, sweep, key) {
  const range = sweep?.parameters?.find((p) => p.key === key)?.range;
  return sweepField(fields, key)?.type === 'sci' || range?.log_uniform !== undefined;
}

/**
 * The x axis of a parameter's chart from its values: 'logarithmic' for positive numbers spanning more
 * than two decades, or of a key on a log scale (`log`, see logScaled), 'linear' for other numbers,
 * 'category' for anything else (with the distinct values as labels, in first-seen order).
 */
export function parameterAxis(values, log = false) {
  if (values.length > 0 && values.every((v) => typeof v === 'number' && Number.isFinite(v))) {
    const logarithmic = spansDecades(values) || (log && values.every((v) => v > 0));
    return { type: logarithmic ? 'logarithmic' : 'linear', labels: [] };
  }
  const labels = [];
  for (const v of values) if (!labels.includes(valueText(v))) labels.push(valueText(v));
  return { type: 'category', labels };
}

/**
 * The points of a parameter's chart: one per finished cell with a finite metric,
 * {x (the value, or its text on a category axis), y, cell, run}.
 */
export function sweepPoints(fields, sweep, key, metric) {
  const cells = sweep?.cells ?? [];
  const axis = parameterAxis(cells.map((c) => c.values?.[key]).filter((v) => v !== undefined), logScaled(fields, sweep, key));
  const points = [];
  for (const cell of cells) {
    const y = cellMetric(cell, metric);
    const value = cell.values?.[key];
    if (y === null || value === undefined) continue;
    points.push({ x: axis.type === 'category' ? valueText(value) : value, y, cell: cell.cell, run: cell.run });
  }
  return { axis, points };
}

/**
 * The cells best first by `metric` (finished ones with a finite value), then the others in cell order;
 * `fields` (GET /api/summary/fields) say which way is better.
 */
export function rankCells(cells, metric, fields) {
  const descending = isDescending(metric, fields);
  const scored = cells.filter((c) => cellMetric(c, metric) !== null);
  scored.sort((a, b) => {
    const d = cellMetric(a, metric) - cellMetric(b, metric);
    return d !== 0 ? (descending ? -d : d) : a.cell - b.cell;
  });
  const rest = cells.filter((c) => cellMetric(c, metric) === null).sort((a, b) => a.cell - b.cell);
  return [...scored, ...rest];
}

/** "grid over online.splitting_threshold × days · 6 cells" for the runs list. */
export function describeSweep(sweep) {
  const keys = sweep?.keys ?? [];
  const cells = sweep?.progress?.cells ?? sweep?.cells?.length ?? 0;
  const kind = sweep?.kind === 'random' ? 'random search' : 'grid';
  return `${kind} over ${keys.join(' × ') || '—'} · ${cells} ${cells === 1 ? 'cell' : 'cells'}`;
}

/** "online.splitting_threshold=1e-50, days=4": a cell's varied values. */
export function describeCell(cell, keys) {
  return keys.map((key) => `${key}=${valueText(cell.values?.[key])}`).join(', ');
}
