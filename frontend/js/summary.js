// The per-configuration summary laid out like the thesis' Tables 6.1–6.5:
// one row per configuration with model size, LL avg/best, RMSE avg/best/std
// and MSE. Each number cell keeps the exact value in data-value (the text is
// rounded), so tests and scripts can compare it with GET /api/runs/{id}.
// The columns, their headings and tooltips are the server's summary fields
// (GET /api/summary/fields).

import { summaryFields } from './api.js';
import { el, clear } from './dom.js';
import { formatMetric } from './lib/sci.js';
import { formatFigure } from './lib/figures.js';

/**
 * The table's columns out of the summary fields: the fields it shows, left to right, and the first
 * header row's cells after Configuration and Trials: a field of its own spans both rows
 * ({field}), a group spans its fields' columns ({group, span}).
 */
export function summaryLayout(fields) {
  const columns = fields.filter((f) => f.column !== null).sort((a, b) => a.column - b.column);
  const headings = [];
  for (const field of columns) {
    const last = headings.at(-1);
    if (field.group === null) headings.push({ field });
    else if (last?.group === field.group) last.span += 1;
    else headings.push({ group: field.group, span: 1 });
  }
  return { columns, headings };
}

/**
 * Fills `table` (a <table data-testid="summary-table">) once the summary fields have loaded.
 * rows: [{label, sublabel?, summary, trials?, published?, runId?}] — published are the
 * thesis' figures (a preset's `published`), shown in a row beneath, the thesis' "RMSE"
 * column beside our MSE (see docs/design.md §7).
 */
/** The points a run's metrics are on, from its summary's `test_set` (docs/config.md); a run from before the
 * field says "the test set". */
const TESTED_ON = { given: 'its test set', holdout: 'a holdout of its training rows', train: 'its training points' };
export function testedOn(summary) {
  return TESTED_ON[summary?.test_set] ?? 'the test set';
}

export async function renderSummary(table, rows, { caption } = {}) {
  let fields;
  try {
    fields = await summaryFields();
  } catch (error) {
    clear(table);
    table.append(el('tbody', {}, el('tr', {}, el('td', { class: 'empty' }, `The summary’s columns did not load: ${error.message}`))));
    return;
  }
  const { columns, headings } = summaryLayout(fields);
  clear(table);
  if (caption) table.append(el('caption', {}, caption));
  const groups = el('tr', {}, el('th', { rowspan: '2', scope: 'col', class: 'config-col' }, 'Configuration'),
    el('th', { rowspan: '2', scope: 'col' }, 'Trials'),
    ...headings.map((h) => (h.field
      ? el('th', { rowspan: '2', scope: 'col', title: h.field.title }, h.field.heading)
      : el('th', { colspan: String(h.span), scope: 'colgroup' }, h.group))));
  const names = el('tr', {}, ...columns.filter((c) => c.group !== null).map((c) => el('th', { scope: 'col', title: c.title }, c.heading)));
  table.append(el('thead', {}, groups, names));
  const body = el('tbody');
  if (rows.length === 0) {
    body.append(el('tr', {}, el('td', { colspan: String(columns.length + 2), class: 'empty' }, 'The summary appears when the run has finished.')));
  }
  for (const row of rows) {
    const s = row.summary ?? {};
    const tr = el('tr', { 'data-run-id': row.runId ?? '' },
      el('th', { scope: 'row', class: 'config-col' }, row.label, row.sublabel ? el('span', { class: 'sub' }, row.sublabel) : null),
      el('td', { 'data-key': 'trials', 'data-value': s.trials ?? row.trials ?? '' }, String(s.trials ?? row.trials ?? '—')));
    for (const c of columns) {
      const value = s[c.name];
      tr.append(el('td', { 'data-key': c.name, 'data-value': value === null || value === undefined ? '' : String(value), title: value === null || value === undefined ? '' : String(value) },
        formatFigure(c.name, value, c.digits)));
    }
    body.append(tr);
    if (row.published) {
      const p = row.published;
      const thesis = el('tr', { class: 'thesis-row' },
        el('th', { scope: 'row', class: 'config-col' }, 'Thesis', el('span', { class: 'sub' }, row.publishedLabel ?? 'as printed')),
        el('td', {}, ''));
      for (const c of columns) {
        const key = c.published;
        const v = key ? p[key] : undefined;
        thesis.append(el('td', { title: c.published_title ?? '' },
          v === undefined || v === null || (key === 'size' && v === 0) ? '' : formatMetric(v, 4)));
      }
      body.append(thesis);
    }
  }
  table.append(body);
}
