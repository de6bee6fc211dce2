// The selected run's "values learned with" table (lib/learned.js learnedValues): each key its config
// may leave to a rule, whether it did ("auto") or set a number, trial 0's value and the range over the
// trials when they differ. Each number cell keeps the exact value in data-value (the text is rounded).

import { el, clear } from './dom.js';

/** Fills `table` with `rows` and shows its wrapper; hides it when there are none (a run from before they were kept). */
export function renderLearned(table, rows) {
  clear(table);
  table.closest('.table-wrap').hidden = rows.length === 0;
  if (rows.length === 0) return;
  table.append(el('caption', {}, 'Values learned with, in the units the model learns in: each trial derives an “auto” one from its first day (a continued run keeps its model’s)'));
  table.append(el('thead', {}, el('tr', {},
    el('th', { scope: 'col', class: 'config-col' }, 'Key'),
    el('th', { scope: 'col' }, 'Config'),
    el('th', { scope: 'col' }, 'Trial 0'),
    el('th', { scope: 'col' }, 'Over the trials'))));
  table.append(el('tbody', {}, ...rows.map((row) => el('tr', { 'data-key': row.key, 'data-rule': row.rule ?? '' },
    el('th', { scope: 'row', class: 'config-col', title: row.key }, row.label),
    el('td', { 'data-testid': 'learned-source' }, row.rule ?? 'set'),
    el('td', { 'data-value': String(row.first), title: String(row.first) }, row.firstText),
    row.rangeText === null ? el('td', { class: 'empty' }, 'the same')
      : el('td', { 'data-min': String(row.min), 'data-max': String(row.max) }, row.rangeText)))));
}
