// The thesis presets of GET /api/presets beside a run: which preset a run's config is, and the
// summary table's row of a run with that preset's published figures beneath. Pure (unit tested).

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
