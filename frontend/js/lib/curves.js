// Shaping curve points (the rows of curves.csv, the `curve` events and
// GET /api/runs/{id}/curves) and retention rows into chart series.
// Pure functions (unit tested).
//
// A curve point: {seq?, trial, step, day, phase, iteration, model_size, ll, rmse, accepted, val_points,
// val_mean_ll_before, val_mean_ll_after, val_rmse_before, val_rmse_after, reason} with phase
// wake|prune|optimize|validate; accepted 1|0 and the validation figures (what the rule compared, on the
// validation points, and the reason accepted|ll|rmse|ll_rmse) on validate rows, null elsewhere and on
// the rows of runs recorded before they existed.

import { toNumber } from './sci.js';

export { toNumber };

const NUMERIC = ['seq', 'trial', 'step', 'day', 'iteration', 'model_size', 'll', 'rmse',
  'val_points', 'val_mean_ll_before', 'val_mean_ll_after', 'val_rmse_before', 'val_rmse_after'];


/** A curve point with numeric fields, accepted as 1, 0 or null and reason as its code or null. */
export function normalizePoint(raw) {
  const point = { ...raw };
  for (const key of NUMERIC) if (key in point) point[key] = toNumber(point[key]);
  point.reason = typeof raw.reason === 'string' && raw.reason !== '' ? raw.reason : null;
  const accepted = raw.accepted;
  point.accepted =
    accepted === true || accepted === 1 || accepted === '1' ? 1
      : accepted === false || accepted === 0 || accepted === '0' ? 0
        : null;
  return point;
}

/**
 * Parses a CSV with a header row (the files of docs/experiments.md: no quoting is
 * needed, but quoted cells are handled). Returns {header, rows} with each row
 * an object keyed by the header; cells are kept as strings.
 */
export function parseCsv(text) {
  const lines = splitCsvRows(text);
  if (lines.length === 0) return { header: [], rows: [] };
  const header = lines[0];
  const rows = lines.slice(1).filter((cells) => !(cells.length === 1 && cells[0] === ''))
    .map((cells) => Object.fromEntries(header.map((name, i) => [name, cells[i] ?? ''])));
  return { header, rows };
}

function splitCsvRows(text) {
  const rows = [];
  let row = [];
  let cell = '';
  let quoted = false;
  for (let i = 0; i < text.length; i++) {
    const ch = text[i];
    if (quoted) {
      if (ch === '"' && text[i + 1] === '"') { cell += '"'; i++; }
      else if (ch === '"') quoted = false;
      else cell += ch;
    } else if (ch === '"') quoted = true;
    else if (ch === ',') { row.push(cell); cell = ''; }
    else if (ch === '\n' || ch === '\r') {
      if (ch === '\r' && text[i + 1] === '\n') i++;
      row.push(cell); rows.push(row); row = []; cell = '';
    } else cell += ch;
  }
  if (cell !== '' || row.length > 0) { row.push(cell); rows.push(row); }
  return rows;
}

/**
 * Curve points of a run, kept per trial in step order. Adding the same point
 * twice (a replayed event after a reconnect, or polling after streaming) is a
 * no-op: points are keyed by seq when they carry one, else by (trial, step).
 */
export class CurveStore {
  constructor() {
    this.byTrial = new Map();
    this.keys = new Set();
    this.lastSeq = -1;
    this.version = 0;
  }

  /** Adds points; returns how many were new. */
  add(points) {
    let added = 0;
    const touched = new Set();
    for (const raw of points) {
      const p = normalizePoint(raw);
      const key = `${p.trial}:${p.step}`;
      if (this.keys.has(key)) continue;
      this.keys.add(key);
      if (p.seq !== null && p.seq !== undefined && p.seq > this.lastSeq) this.lastSeq = p.seq;
      if (!this.byTrial.has(p.trial)) this.byTrial.set(p.trial, []);
      const list = this.byTrial.get(p.trial);
      if (list.length > 0 && list[list.length - 1].step > p.step) touched.add(p.trial);
      list.push(p);
      added++;
    }
    for (const trial of touched) this.byTrial.get(trial).sort((a, b) => a.step - b.step);
    if (added > 0) this.version++;
    return added;
  }

  trials() {
    return [...this.byTrial.keys()].sort((a, b) => a - b);
  }

  points(trial) {
    return this.byTrial.get(trial) ?? [];
  }

  get size() {
    return this.keys.size;
  }
}

/** {x: step, y: point[metric]} for each point with a finite value. */
export function metricSeries(points, metric) {
  const out = [];
  for (const p of points) {
    const y = p[metric];
    if (y === null || y === undefined || !Number.isFinite(y)) continue;
    out.push({ x: p.step, y });
  }
  return out;
}

/**
 * Where a new day starts in a trial's points: [{x, day}] with x half a step
 * before the day's first point (so the line sits between two days' points).
 * The first day gets no boundary.
 */
export function dayBoundaries(points) {
  const out = [];
  for (let i = 1; i < points.length; i++) {
    if (points[i].day !== points[i - 1].day) out.push({ x: points[i].step - 0.5, day: points[i].day });
  }
  return out;
}

/** Rejected night cycles: validate rows with accepted 0, as {x: step, y: point[metric], day, cycle}. */
export function rejectedNights(points, metric) {
  return points
    .filter((p) => p.phase === 'validate' && p.accepted === 0)
    .map((p) => ({ x: p.step, y: Number.isFinite(p[metric]) ? p[metric] : null, day: p.day, cycle: p.iteration }));
}

/** What each reason code of a validate row means (curves.csv's `reason`, docs/experiments.md). */
const REASONS = {
  accepted: 'kept',
  ll: 'rolled back: the LL fell too far',
  rmse: 'rolled back: the RMSE rose too far',
  ll_rmse: 'rolled back: the LL fell and the RMSE rose too far',
};

const figure = (value) => (Number.isFinite(value) ? value.toPrecision(4) : String(value));

/**
 * A curve chart's tooltip for a point: its value and where it is, then, on a validate row that has them,
 * what the validation rule compared and why it decided as it did.
 * @returns {string[]} one entry per line
 */
export function curveTooltip(label, value, point) {
  if (!point) return [`${label}: ${value.toPrecision(5)}`];
  const lines = [`${label}: ${value.toPrecision(5)} (day ${point.day} ${point.phase} ${point.iteration})`];
  if (point.phase !== 'validate' || point.reason === null || point.reason === undefined) return lines;
  lines.push(
    `${REASONS[point.reason] ?? point.reason} (${point.reason}), on ${point.val_points} validation points:`,
    `  mean LL per point ${figure(point.val_mean_ll_before)} → ${figure(point.val_mean_ll_after)}`,
    `  RMSE ${figure(point.val_rmse_before)} → ${figure(point.val_rmse_after)}`,
  );
  return lines;
}

/** Model size at the end of each day: [{x: day, y: model_size}] from a trial's points. */
export function sizeByDay(points) {
  const last = new Map();
  for (const p of points) if (Number.isFinite(p.model_size)) last.set(p.day, p.model_size);
  return [...last.entries()].sort((a, b) => a[0] - b[0]).map(([day, size]) => ({ x: day, y: size }));
}

/** The mean over trials of per-day series ([{x, y}] lists): [{x, y}] for every x present in any. */
export function meanSeries(seriesList) {
  const sums = new Map();
  for (const series of seriesList) {
    for (const { x, y } of series) {
      if (!Number.isFinite(y)) continue;
      const entry = sums.get(x) ?? { sum: 0, n: 0 };
      entry.sum += y;
      entry.n++;
      sums.set(x, entry);
    }
  }
  return [...sums.entries()].sort((a, b) => a[0] - b[0]).map(([x, { sum, n }]) => ({ x, y: sum / n }));
}

/**
 * Retention rows ({trial, after_day, region_day, rmse}) of one trial (or of
 * every trial, averaged, when trial is null) as one series per region day:
 * [{region, points: [{x: after_day, y: rmse}]}] sorted by region.
 */
export function retentionSeries(rows, trial = null) {
  const byRegion = new Map();
  for (const raw of rows) {
    const r = {
      trial: toNumber(raw.trial), after_day: toNumber(raw.after_day),
      region_day: toNumber(raw.region_day), rmse: toNumber(raw.rmse),
    };
    if (trial !== null && r.trial !== trial) continue;
    if (!byRegion.has(r.region_day)) byRegion.set(r.region_day, new Map());
    const perTrial = byRegion.get(r.region_day);
    if (!perTrial.has(r.trial)) perTrial.set(r.trial, []);
    perTrial.get(r.trial).push({ x: r.after_day, y: r.rmse });
  }
  return [...byRegion.entries()].sort((a, b) => a[0] - b[0]).map(([region, perTrial]) => ({
    region,
    points: meanSeries([...perTrial.values()]),
  }));
}

/**
 * The after-day axis of retention series (retentionSeries): half a day either side of the days drawn,
 * so a one-day run's single point R[1][1] sits in the middle; null when there is none.
 * @returns {{min: number, max: number, days: number} | null} days: how many after-days the rows hold
 */
export function retentionAxis(series) {
  const days = [...new Set(series.flatMap((s) => s.points.map((p) => p.x)))].filter(Number.isFinite);
  if (days.length === 0) return null;
  return { min: Math.min(...days) - 0.5, max: Math.max(...days) + 0.5, days: days.length };
}

/** Splits curve points by phase: {wake: [...], prune: [...], optimize: [...], validate: [...]}. */
export function byPhase(points) {
  const out = { wake: [], prune: [], optimize: [], validate: [] };
  for (const p of points) (out[p.phase] ??= []).push(p);
  return out;
}
