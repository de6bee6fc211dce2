// The presets of GET /api/presets (the thesis' tables, then the continual-learning suite's (task, method)
// pairs) beside a run: the preset menu's groups, which preset a run's config is, a suite preset's task and
// method, and the summary table's row of a run with that preset's published figures beneath. Pure (unit
// tested).

import { describeConfig } from './config.js';

/** Whether every key `partial` (a preset's config) sets has the same value in `full` (a run's resolved config). */
function matches(partial, full) {
  return Object.entries(partial).every(([key, value]) => {
    const other = full?.[key];
    // A dataset given by name matches the same name in the {name, …} form.
    if (key === 'dataset' && (typeof value === 'string' || typeof other === 'string')) return datasetNameOf(value) === datasetNameOf(other);
    if (value !== null && typeof value === 'object') return other !== null && typeof other === 'object' && matches(value, other);
    return other === value;
  });
}

const datasetNameOf = (dataset) => (dataset !== null && typeof dataset === 'object' ? dataset.name : dataset);

/** The number of values a config sets (nested objects counted by their keys). */
function size(config) {
  return Object.values(config).reduce((n, x) => n + (x !== null && typeof x === 'object' ? size(x) : 1), 0);
}

/** The table of the continual-learning suite's presets (docs/continual.md). */
export const SUITE_TABLE = 'suite';

/** The preset menu's group of the suite's presets. */
export const SUITE_GROUP = 'Suite: task × method';

/**
 * The preset menu's groups, in the order the server lists the presets: one per thesis table
 * ("Table 6.1", …), the suite's apart ("Suite: task × method"), presets without a table as "Other".
 * @returns {{label: string, presets: object[]}[]}
 */
export function presetGroups(presets) {
  const groups = new Map();
  for (const p of presets) {
    const label = p.table === SUITE_TABLE ? SUITE_GROUP : p.table ? `Table ${p.table}` : 'Other';
    if (!groups.has(label)) groups.set(label, { label, presets: [] });
    groups.get(label).presets.push(p);
  }
  return [...groups.values()];
}

/**
 * The task and method row of a suite preset, as the server names them (its `suite`); null for any
 * other preset.
 * @returns {{task, method, taskTitle, methodTitle} | null}
 */
export function suitePair(preset) {
  const pair = preset?.table === SUITE_TABLE ? preset.suite : null;
  if (!pair) return null;
  return { task: pair.task, method: pair.method, taskTitle: pair.task_title, methodTitle: pair.method_title };
}

/**
 * The preset a run's config is: of those whose every key matches, the most specific (most keys), a
 * thesis table's before the suite's (a suite row spells out keys a thesis preset leaves at their
 * defaults, so the same run matches both); null for none.
 */
export function presetFor(presets, config) {
  const candidates = presets.filter((p) => matches(p.config, config));
  const suite = (p) => (p.table === SUITE_TABLE ? 1 : 0);
  candidates.sort((a, b) => suite(a) - suite(b) || size(b.config) - size(a.config));
  return candidates[0] ?? null;
}

/**
 * The suite's (task, method) pairs a run's config is (suitePair of each): the most specific suite presets
 * whose every key matches — several when their configs are one, as a one-day method row's (`iid`,
 * `em_all`) on each slab task of the same data. A thesis preset does not hide them: a Table 6.4 run is
 * also the suite's `wake_sleep_thesis` row of its task. Empty for none.
 */
export function suitePairsFor(presets, config) {
  const candidates = presets.filter((p) => p.table === SUITE_TABLE && matches(p.config, config));
  const most = Math.max(0, ...candidates.map((p) => size(p.config)));
  return candidates.filter((p) => size(p.config) === most).map(suitePair).filter(Boolean);
}

/**
 * The summary table's row of a run (summary.js): its summary, labelled with its config and, when
 * it is a preset, the preset's title and the thesis' figures of its table.
 */
export function summaryRow(run, presets) {
  const preset = presetFor(presets, run.config);
  return {
    runId: run.id,
    label: `#${run.id} ${describeConfig(run.config)}`,
    sublabel: preset ? preset.title : '',
    summary: run.summary,
    trials: run.config.trials,
    published: preset?.published ?? null,
    publishedLabel: preset && preset.table !== SUITE_TABLE ? `Table ${preset.table}` : '',
  };
}
