// The per-configuration summary laid out like the thesis' Tables 6.1–6.5:
// one row per configuration with model size, LL avg/best, RMSE avg/best/std
// and MSE. Each number cell keeps the exact value in data-value (the text is
// rounded), so tests and scripts can compare it with GET /api/runs/{id}.

import { el, clear } from './dom.js';
import { formatMetric } from './lib/sci.js';

export const COLUMNS = [
  { key: 'model_size_avg', label: 'Size', title: 'Mean number of experts at the end' },
  { key: 'll_avg', label: 'avg', group: 'LL', title: 'Mean test log likelihood over trials' },
  { key: 'll_best', label: 'best', group: 'LL', title: 'Best (highest) test log likelihood' },
  { key: 'll_std', label: 'std', group: 'LL', title: 'Standard deviation over trials' },
  { key: 'rmse_avg', label: 'avg', group: 'RMSE', title: 'Mean test RMSE over trials' },
  { key: 'rmse_best', label: 'best', group: 'RMSE', title: 'Best (lowest) test RMSE' },
  { key: 'rmse_std', label: 'std', group: 'RMSE', title: 'Standard deviation over trials' },
  { key: 'mse_avg', label: 'avg', group: 'MSE', title: 'Mean test MSE (the thesis’ “RMSE” column behaves like it)' },
  { key: 'mse_best', label: 'best', group: 'MSE', title: 'Best (lowest) test MSE' },
];

const PUBLISHED = { model_size_avg: 'size', ll_avg: 'll_avg', ll_best: 'll_best', rmse_avg: 'rmse_avg', rmse_best: 'rmse_best' };

/**
 * Fills `table` (a <table data-testid="summary-table">).
 * rows: [{label, sublabel?, summary, trials?, published?, runId?}] — published are the
 * thesis' figures ({size, ll_avg, ll_best, rmse_avg, rmse_best}), shown in a row beneath,
 * the thesis' "RMSE" column beside our MSE (see docs/design.md §7).
 */
export function renderSummary(table, rows, { caption } = {}) {
  clear(table);
  if (caption) table.append(el('caption', {}, caption));
  const groups = el('tr', {}, el('th', { rowspan: '2', scope: 'col', class: 'config-col' }, 'Configuration'),
    el('th', { rowspan: '2', scope: 'col' }, 'Trials'),
    el('th', { rowspan: '2', scope: 'col', title: COLUMNS[0].title }, 'Size'),
    el('th', { colspan: '3', scope: 'colgroup' }, 'Test log likelihood'),
    el('th', { colspan: '3', scope: 'colgroup' }, 'RMSE'),
    el('th', { colspan: '2', scope: 'colgroup' }, 'MSE'));
  const names = el('tr', {}, ...COLUMNS.slice(1).map((c) => el('th', { scope: 'col', title: c.title }, c.label)));
  table.append(el('thead', {}, groups, names));
  const body = el('tbody');
  if (rows.length === 0) {
    body.append(el('tr', {}, el('td', { colspan: String(COLUMNS.length + 2), class: 'empty' }, 'The summary appears when the run has finished.')));
  }
  for (const row of rows) {
    const s = row.summary ?? {};
    const tr = el('tr', { 'data-run-id': row.runId ?? '' },
      el('th', { scope: 'row', class: 'config-col' }, row.label, row.sublabel ? el('span', { class: 'sub' }, row.sublabel) : null),
      el('td', { 'data-key': 'trials', 'data-value': s.trials ?? row.trials ?? '' }, String(s.trials ?? row.trials ?? '—')));
    for (const c of COLUMNS) {
      const value = s[c.key];
      tr.append(el('td', { 'data-key': c.key, 'data-value': value === null || value === undefined ? '' : String(value), title: value === null || value === undefined ? '' : String(value) },
        formatMetric(value, c.key === 'model_size_avg' ? 3 : 4)));
    }
    body.append(tr);
    if (row.published) {
      const p = row.published;
      const thesis = el('tr', { class: 'thesis-row' },
        el('th', { scope: 'row', class: 'config-col' }, 'Thesis', el('span', { class: 'sub' }, row.publishedLabel ?? 'as printed')),
        el('td', {}, ''));
      for (const c of COLUMNS) {
        const key = PUBLISHED[c.key];
        const v = key ? p[key] : undefined;
        thesis.append(el('td', { title: c.key.startsWith('rmse') ? 'The thesis’ “RMSE” column as printed; for Tables 6.1–6.4 it behaves like an MSE' : '' },
          v === undefined || v === null || (key === 'size' && v === 0) ? '' : formatMetric(v, 4)));
      }
      body.append(thesis);
    }
  }
  table.append(body);
}
