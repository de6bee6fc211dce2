// Sweeps (docs/api.md, "Sweeps"): the grid the form describes, where the server's errors about a
// sweep belong, and what a sweep's charts and table show. Pure (unit tested).

import { FIELDS } from './config.js';
import { parseNumber, parseInteger, formatNumber } from './sci.js';

/** The keys the form can vary in a grid: every field holding a plain value. */
export const SWEEPABLE = FIELDS.filter((f) => ['bool', 'int', 'number', 'sci', 'enum'].includes(f.type));
const SWEEPABLE_BY_KEY = new Map(SWEEPABLE.map((f) => [f.key, f]));

/** The summary columns a sweep is ranked and charted by; log likelihoods are better higher. */
export const METRICS = [
  { name: 'rmse_avg', label: 'RMSE, mean over trials' },
  { name: 'rmse_best', label: 'RMSE, best trial' },
  { name: 'll_avg', label: 'test log likelihood, mean' },
  { name: 'll_best', label: 'test log likelihood, best trial' },
  { name: 'mse_avg', label: 'MSE, mean over trials' },
  { name: 'mse_best', label: 'MSE, best trial' },
  { name: 'model_size_avg', label: 'experts, mean over trials' },
  { name: 'rmse_std', label: 'RMSE, standard deviation' },
  { name: 'll_std', label: 'test log likelihood, standard deviation' },
  { name: 'mse_std', label: 'MSE, standard deviation' },
  { name: 'seconds', label: 'seconds' },
];

/** Whether a higher value of the metric is better (as the server ranks: ll_avg and ll_best). */
export function isDescending(metric) {
  return metric === 'll_avg' || metric === 'll_best';
}

/** The label of a metric. */
export function metricLabel(metric) {
  return METRICS.find((m) => m.name === metric)?.label ?? metric;
}

/**
 * The values typed for a grid key, separated by commas, semicolons or spaces:
 * "1e-50, 1e-60 1e-100" → {values: [1e-50, 1e-60, 1e-100]}. Each is read as the field's
 * type reads it (numbers, whole numbers, true/false, the menu's values); {error} otherwise.
 */
export function parseGridValues(key, text) {
  const field = SWEEPABLE_BY_KEY.get(key);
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
        value = field.options.some(([option]) => option === word) ? word : undefined;
        break;
      default:
        value = parseNumber(word);
    }
    if (value === undefined || Number.isNaN(value)) {
      const expected = field.type === 'bool' ? 'true or false' : field.type === 'int' ? 'a whole number'
        : field.type === 'enum' ? `one of ${field.options.map(([o]) => o).join(', ')}` : 'a number such as 1e-60';
      return { error: `${field.label}: “${word}” is not ${expected}` };
    }
    values.push(value);
  }
  return { values };
}

/**
 * The grid of the form's sweep rows [{key, text}] (rows without a key are skipped):
 * {grid: {key: values} in row order, cells: the number of configurations, errors: [{key, message}]}.
 */
export function gridFromRows(rows) {
  const grid = {};
  const errors = [];
  for (const { key, text } of rows) {
    if (!key) continue;
    if (key in grid) {
      errors.push({ key, message: `${SWEEPABLE_BY_KEY.get(key)?.label ?? key} is in the sweep twice` });
      continue;
    }
    const { values, error } = parseGridValues(key, text);
    if (error) errors.push({ key, message: error });
    else grid[key] = values;
  }
  const keys = Object.keys(grid);
  const cells = keys.length === 0 ? 0 : keys.reduce((n, key) => n * grid[key].length, 1);
  return { grid, cells, errors };
}

/**
 * Where the server's error about a sweep belongs, from its `field`:
 * "config.online.window" → {target: 'config', field: 'online.window'}; "grid.days[1]" →
 * {target: 'grid', key: 'days', index: 1}; "rank" → {target: 'rank'}; anything else → {target: 'sweep'}.
 */
export function sweepErrorTarget(field) {
  if (typeof field !== 'string') return { target: 'sweep' };
  if (field.startsWith('config.')) return { target: 'config', field: field.slice('config.'.length) };
  if (field === 'rank') return { target: 'rank' };
  const grid = /^grid\.(.+?)(?:\[(\d+)\])?$/.exec(field);
  if (grid) return { target: 'grid', key: grid[1], index: grid[2] === undefined ? null : Number(grid[2]) };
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
 * The x axis of a parameter's chart from its values: 'logarithmic' for thresholds (positive numbers
 * spanning more than two decades), 'linear' for other numbers, 'category' for anything else
 * (with the distinct values as labels, in first-seen order).
 */
export function parameterAxis(values) {
  if (values.length > 0 && values.every((v) => typeof v === 'number' && Number.isFinite(v))) {
    return { type: spansDecades(values) ? 'logarithmic' : 'linear', labels: [] };
  }
  const labels = [];
  for (const v of values) if (!labels.includes(valueText(v))) labels.push(valueText(v));
  return { type: 'category', labels };
}

/**
 * The points of a parameter's chart: one per finished cell with a finite metric,
 * {x (the value, or its text on a category axis), y, cell, run}.
 */
export function sweepPoints(sweep, key, metric) {
  const cells = sweep?.cells ?? [];
  const axis = parameterAxis(cells.map((c) => c.values?.[key]).filter((v) => v !== undefined));
  const points = [];
  for (const cell of cells) {
    const y = cellMetric(cell, metric);
    const value = cell.values?.[key];
    if (y === null || value === undefined) continue;
    points.push({ x: axis.type === 'category' ? valueText(value) : value, y, cell: cell.cell, run: cell.run });
  }
  return { axis, points };
}

/** The cells best first by `metric` (finished ones with a finite value), then the others in cell order. */
export function rankCells(cells, metric) {
  const descending = isDescending(metric);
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
