// The results view's data (results-view.js): grouped bars per configuration as the thesis' Figures 6.1,
// 6.3 and 6.4 draw them — our mean over the trials with a standard-deviation whisker, and for a thesis
// preset the published figure beside it — and the continual-learning suite's task × method table of
// finished runs. Every heading, label and tooltip comes from the served summary fields and presets.
// Pure (unit tested).

import { suitePair, suitePairsFor, SUITE_TABLE } from './presets.js';
import { toNumber } from './sci.js';

/** The figures the results view draws: one chart each, our bars of `figures` side by side per configuration. */
export const RESULT_CHARTS = [
  { id: 'll', figures: ['ll_avg'] },
  // The thesis' "RMSE" sits beside our MSE (its thesis bars come after ours): in Tables 6.1–6.4 it behaves like one.
  { id: 'rmse', figures: ['rmse_avg', 'mse_avg'] },
];

/** The figures of a suite table cell: the first large, the others beneath. */
export const SUITE_CELL_FIGURES = ['rmse_avg', 'bwt_avg', 'bwt_rel_avg'];

const finite = (value) => {
  const n = toNumber(value);
  return n !== null && Number.isFinite(n) ? n : null;
};

/** The standard deviation field of an average (`ll_avg` → `ll_std`), when the summary has one. */
function spreadOf(field, fields) {
  const name = field.name.replace(/_avg$/, '_std');
  return name !== field.name ? fields.find((f) => f.name === name) ?? null : null;
}

/**
 * The bars of one results chart: a group per row (summaryRow of lib/presets.js), in it a bar per
 * figure (our average, its whisker ± the summary's std) and then, when any row is a thesis preset, a
 * bar per figure the thesis printed (the field's `published` key of the row's `published`).
 * @param {object[]} rows summaryRow(run, presets) of each run
 * @param {object[]} fields GET /api/summary/fields
 * @param {string[]} figures summary field names (RESULT_CHARTS' figures)
 * @returns {{labels: string[], titles: string[], datasets: {name, label, thesis: boolean, values: (number|null)[],
 *            errors: (number|null)[] | null, note: string}[], range: {min, max} | null}}
 *   a missing or non-finite figure is null (no bar); range: the value axis (barRange).
 */
export function resultBars(rows, fields, figures) {
  const chosen = figures.map((name) => fields.find((f) => f.name === name)).filter(Boolean);
  const ours = chosen.map((field) => {
    const spread = spreadOf(field, fields);
    return {
      name: field.name,
      label: spread ? `${field.label} ± std` : field.label,
      thesis: false,
      values: rows.map((r) => finite(r.summary?.[field.name])),
      errors: spread ? rows.map((r) => finite(r.summary?.[spread.name])) : null,
      note: '',
    };
  });
  const thesis = chosen.filter((field) => field.published).map((field) => ({
    name: field.published,
    label: `thesis: ${field.label}, as printed`,
    thesis: true,
    values: rows.map((r) => finite(r.published?.[field.published])),
    errors: null,
    note: field.published_title ?? '',
  })).filter((d) => d.values.some((v) => v !== null));
  const datasets = [...ours, ...thesis];
  return {
    labels: rows.map((r) => r.label),
    titles: rows.map((r) => [r.sublabel, r.publishedLabel].filter(Boolean).join(' · ')),
    datasets,
    range: barRange(datasets),
  };
}

/** The value axis: the span of the bars from 0 and of their whiskers; null without a bar. */
function barRange(datasets) {
  const ends = datasets.flatMap((d) => d.values.flatMap((v, i) => {
    if (v === null) return [];
    const e = d.errors?.[i] ?? null;
    return e === null ? [v] : [v - e, v + e];
  }));
  if (ends.length === 0) return null;
  return { min: Math.min(0, ...ends), max: Math.max(0, ...ends) };
}

/**
 * The suite's task × method table of the finished runs that are suite presets (suitePairsFor): rows the
 * tasks, columns the method rows, both in the order the server lists the presets and only those with a
 * run; a cell the newest such run (highest id) of its pair, null where none ran.
 * @returns {{tasks: {name, title}[], methods: {name, title}[], cells: ({runId, summary, trials}|null)[][]}}
 */
export function suiteTable(runs, presets) {
  const suite = presets.filter((p) => p.table === SUITE_TABLE);
  const byPair = new Map();
  const key = (task, method) => `${task}\u0000${method}`;
  for (const run of runs) {
    if (run.status !== 'finished' || !run.summary) continue;
    for (const { task, method } of suitePairsFor(suite, run.config)) {
      const held = byPair.get(key(task, method));
      if (!held || held.runId < run.id) byPair.set(key(task, method), { runId: run.id, summary: run.summary, trials: run.summary.trials ?? run.config.trials });
    }
  }
  const tasks = new Map();
  const methods = new Map();
  for (const pair of suite.map(suitePair).filter(Boolean)) {
    if (!byPair.has(key(pair.task, pair.method))) continue;
    if (!tasks.has(pair.task)) tasks.set(pair.task, { name: pair.task, title: pair.taskTitle });
    if (!methods.has(pair.method)) methods.set(pair.method, { name: pair.method, title: pair.methodTitle });
  }
  const methodList = [...methods.values()];
  return {
    tasks: [...tasks.values()],
    methods: methodList,
    cells: [...tasks.keys()].map((task) => methodList.map((m) => byPair.get(key(task, m.name)) ?? null)),
  };
}
