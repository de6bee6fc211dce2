// The form's sweep section: values for one or more keys make the form start a sweep (a grid: every
// combination a configuration of its own, with the form's other values as the base config) instead
// of a run, ranked by the chosen metric. The server's errors about a row show next to it.

import { el } from './dom.js';
import { SWEEPABLE, METRICS, gridFromRows } from './lib/sweep.js';
import { GROUPS } from './lib/config.js';

const EXAMPLES = { sci: '1e-50, 1e-60, 1e-100', int: '1, 4, 10', number: '0.5, 1, 2', bool: 'true, false' };

export class SweepFields {
  /** @param {() => void} onChange called when the grid's size may have changed */
  constructor(onChange) {
    this.onChange = onChange;
    this.list = el('div', { class: 'sweep-rows' });
    this.add = el('button', { type: 'button', class: 'secondary small', 'data-testid': 'sweep-add' }, 'Add a key');
    this.rank = el('select', { id: 'f-sweep-rank', 'data-testid': 'sweep-rank' },
      ...METRICS.map((m) => el('option', { value: m.name }, `${m.label} (${m.name})`)));
    this.count = el('p', { class: 'hint', 'data-testid': 'sweep-cells-count', role: 'status' });
    this.element = el('details', { class: 'group sweep-fields', 'data-group': 'sweep' },
      el('summary', {}, el('span', {}, 'Sweep (grid over keys)')),
      el('div', { class: 'sweep-body' },
        el('p', { class: 'hint' }, 'Give values for one or more keys: every combination runs as a configuration of its own (a cell), with the form above as the base config; the last key varies fastest.'),
        this.list, this.add,
        el('div', { class: 'field' }, el('label', { for: 'f-sweep-rank' }, 'Rank the cells by'), this.rank),
        this.count));
    this.add.addEventListener('click', () => {
      this.addRow();
      this.list.lastElementChild.querySelector('select').focus();
    });
    this.element.addEventListener('input', () => this.changed());
    this.element.addEventListener('change', () => this.changed());
    this.changed();
  }

  addRow(key = '', text = '') {
    const options = [el('option', { value: '' }, 'Choose a key…')];
    for (const group of GROUPS) {
      const fields = SWEEPABLE.filter((f) => f.group === group.id);
      if (fields.length) options.push(el('optgroup', { label: group.title }, ...fields.map((f) => el('option', { value: f.key }, `${f.label} (${f.key})`))));
    }
    const select = el('select', { 'aria-label': 'Key to vary', 'data-testid': 'sweep-key' }, ...options);
    const values = el('input', { type: 'text', 'aria-label': 'Its values', 'data-testid': 'sweep-values', autocomplete: 'off', spellcheck: 'false' });
    const remove = el('button', { type: 'button', class: 'ghost small', 'aria-label': 'Remove this key', 'data-testid': 'sweep-remove' }, '×');
    const row = el('div', { class: 'sweep-row' }, el('div', { class: 'inline-pair' }, select, values, remove));
    select.value = key;
    values.value = text;
    const placeholder = () => {
      const field = SWEEPABLE.find((f) => f.key === select.value);
      values.placeholder = field ? EXAMPLES[field.type] ?? field.options?.map(([o]) => o).join(', ') ?? '' : 'values, comma separated';
    };
    placeholder();
    select.addEventListener('change', placeholder);
    remove.addEventListener('click', () => {
      row.remove();
      this.changed();
    });
    this.list.append(row);
    this.changed();
    return row;
  }

  rows() {
    return [...this.list.children].map((row) => ({ key: row.querySelector('select').value, text: row.querySelector('input').value, row }));
  }

  /** Whether the form starts a sweep: a row has a key. */
  active() {
    return this.rows().some((r) => r.key);
  }

  /** {grid, cells, errors: [{key, message}], rank}. */
  spec() {
    return { ...gridFromRows(this.rows()), rank: this.rank.value };
  }

  changed() {
    this.clearErrors();
    const { cells } = this.spec();
    this.count.textContent = this.active() ? `${cells} ${cells === 1 ? 'configuration' : 'configurations'}, each with the form’s trials` : 'No key varied: the form starts a single run';
    if (this.active()) this.element.open = true;
    this.onChange();
  }

  clearErrors() {
    for (const e of this.element.querySelectorAll('.field-error')) e.remove();
    for (const c of this.element.querySelectorAll('[aria-invalid]')) c.removeAttribute('aria-invalid');
  }

  /** Shows an error at the row of `key` (the rank menu for 'rank'); false when no row has that key. */
  showError(key, message) {
    this.element.open = true;
    const target = key === 'rank' ? { row: this.rank.closest('.field'), control: this.rank }
      : this.rows().filter((r) => r.key === key).map((r) => ({ row: r.row, control: r.row.querySelector('input') }))[0];
    if (!target) return false;
    target.control.setAttribute('aria-invalid', 'true');
    target.row.append(el('p', { class: 'field-error', 'data-testid': 'field-error', 'data-field': key === 'rank' ? 'rank' : `grid.${key}` }, message));
    return true;
  }
}
