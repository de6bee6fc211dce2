// The form's sweep section: values for one or more keys make the form start a sweep instead of a run,
// with the form's other values as the base config, ranked by the chosen metric — a grid (every
// combination of the values a configuration of its own) or a random search (that many points, each
// key drawn from its range with the base seed). The server's errors about a row show next to it.

import { el } from './dom.js';
import { summaryFields } from './api.js';
import { sweepable, RANGE_KINDS, gridFromRows, randomFromRows, rangeKindsFor, metricChoices } from './lib/sweep.js';

const EXAMPLES = { sci: '1e-50, 1e-60, 1e-100', int: '1, 4, 10', number: '0.5, 1, 2', bool: 'true, false' };
/** A key that takes a number or a rule: its rules, then numbers. */
const ruleExample = (field) => `${field.alternatives.join(', ')}, 0.5, 1`;
const RANGE_EXAMPLES = { log_uniform: 'low, high: 1e-100, 1e-40', uniform: 'low, high: 0.1, 2', int_uniform: 'low, high: 1, 10' };
const RANGE_KIND = new Map(RANGE_KINDS.map((r) => [r.kind, r]));
const HINTS = {
  grid: 'Give values for one or more keys: every combination runs as a configuration of its own (a cell), with the form above as the base config; the last key varies fastest.',
  random: 'Give a range for one or more keys: each of the samples draws one value per key (from the form’s seed, the same points every time) and runs as a configuration of its own, with the form above as the base config.',
};

export class SweepFields {
  /**
   * @param {object} fields the form's field list (lib/config.js fieldsFromSchema): the keys a sweep can vary
   * @param {() => void} onChange called when the grid's size may have changed
   */
  constructor(fields, onChange) {
    this.fields = fields;
    this.onChange = onChange;
    this.list = el('div', { class: 'sweep-rows' });
    this.add = el('button', { type: 'button', class: 'secondary small', 'data-testid': 'sweep-add' }, 'Add a key');
    this.rank = el('select', { id: 'f-sweep-rank', 'data-testid': 'sweep-rank' });
    this.loadMetrics();
    this.count = el('p', { class: 'hint', 'data-testid': 'sweep-cells-count', role: 'status' });
    this.kind = el('select', { id: 'f-sweep-kind', 'data-testid': 'sweep-kind' },
      el('option', { value: 'grid' }, 'Grid (every combination)'),
      el('option', { value: 'random' }, 'Random search (ranges)'));
    this.samples = el('input', { id: 'f-sweep-samples', type: 'text', inputmode: 'numeric', value: '10',
      autocomplete: 'off', 'data-testid': 'sweep-samples' });
    this.samplesField = el('div', { class: 'field', hidden: true },
      el('label', { for: 'f-sweep-samples' }, 'Samples (configurations)'), this.samples);
    this.hint = el('p', { class: 'hint' });
    this.element = el('details', { class: 'group sweep-fields', 'data-group': 'sweep' },
      el('summary', {}, el('span', {}, 'Sweep (grid or random search over keys)')),
      el('div', { class: 'sweep-body' },
        el('div', { class: 'field' }, el('label', { for: 'f-sweep-kind' }, 'Kind'), this.kind),
        this.hint, this.samplesField,
        this.list, this.add,
        el('div', { class: 'field' }, el('label', { for: 'f-sweep-rank' }, 'Rank the cells by'), this.rank),
        this.count));
    this.kind.addEventListener('change', () => this.showKind());
    this.add.addEventListener('click', () => {
      this.addRow();
      this.list.lastElementChild.querySelector('select').focus();
    });
    this.element.addEventListener('toggle', () => this.loadMetrics());
    this.element.addEventListener('input', () => this.changed());
    this.element.addEventListener('change', () => this.changed());
    this.showKind();
  }

  /**
   * Fills the rank menu with the server's metrics (GET /api/summary/fields) unless it has them. Should
   * they fail to load, the menu stays empty until the section is opened again, and the server's default
   * rank applies (spec() leaves rank out).
   */
  loadMetrics() {
    if (this.rank.options.length > 0) return;
    summaryFields().then((fields) => {
      if (this.rank.options.length > 0) return;
      this.rank.append(...metricChoices(fields).map((m) => el('option', { value: m.name }, `${m.label} (${m.name})`)));
    }, () => {});
  }

  /** Shows what the chosen kind takes: the samples and each row's range for a random search. */
  showKind() {
    const random = this.kind.value === 'random';
    this.element.dataset.kind = this.kind.value;
    this.samplesField.hidden = !random;
    this.hint.textContent = HINTS[this.kind.value];
    for (const row of this.list.children) row.syncKind();
    this.changed();
  }

  addRow(key = '', text = '') {
    const options = [el('option', { value: '' }, 'Choose a key…')];
    const keys = sweepable(this.fields);
    for (const group of this.fields.groups) {
      const fields = keys.filter((f) => f.group === group.id);
      if (fields.length) options.push(el('optgroup', { label: group.title }, ...fields.map((f) => el('option', { value: f.key }, `${f.label} (${f.key})`))));
    }
    const select = el('select', { 'aria-label': 'Key to vary', 'data-testid': 'sweep-key' }, ...options);
    const range = el('select', { 'aria-label': 'Its range', 'data-testid': 'sweep-range', class: 'sweep-range' });
    const values = el('input', { type: 'text', 'aria-label': 'Its values', 'data-testid': 'sweep-values', autocomplete: 'off', spellcheck: 'false' });
    const remove = el('button', { type: 'button', class: 'ghost small', 'aria-label': 'Remove this key', 'data-testid': 'sweep-remove' }, '×');
    const row = el('div', { class: 'sweep-row' }, el('div', { class: 'inline-pair' }, select, range, values, remove));
    select.value = key;
    values.value = text;
    // The ranges the key can take (its default first), keeping the chosen one while it fits.
    const ranges = () => {
      const kinds = rangeKindsFor(this.fields, select.value);
      const current = range.value;
      range.replaceChildren(...kinds.map((kind) => el('option', { value: kind, title: RANGE_KIND.get(kind).title }, RANGE_KIND.get(kind).label)));
      if (kinds.includes(current)) range.value = current;
    };
    row.syncKind = () => {
      const random = this.kind.value === 'random';
      range.hidden = !random || range.options.length === 0;
      range.title = RANGE_KIND.get(range.value)?.title ?? '';
      values.setAttribute('aria-label', random ? 'Its range: low, high — or the values to choose from' : 'Its values');
      const field = keys.find((f) => f.key === select.value);
      const choices = !field ? 'values, comma separated'
        : field.type === 'number_or_rule' ? ruleExample(field) : EXAMPLES[field.type] ?? field.values?.join(', ') ?? '';
      values.placeholder = random && field ? RANGE_EXAMPLES[range.value] ?? choices : choices;
    };
    ranges();
    row.syncKind();
    select.addEventListener('change', () => { ranges(); row.syncKind(); });
    range.addEventListener('change', row.syncKind);
    remove.addEventListener('click', () => {
      row.remove();
      this.changed();
    });
    this.list.append(row);
    this.changed();
    return row;
  }

  rows() {
    return [...this.list.children].map((row) => ({
      key: row.querySelector('[data-testid="sweep-key"]').value, kind: row.querySelector('[data-testid="sweep-range"]').value,
      text: row.querySelector('input').value, row,
    }));
  }

  /** Whether the form starts a sweep: a row has a key. */
  active() {
    return this.rows().some((r) => r.key);
  }

  /**
   * {kind: 'grid', grid} or {kind: 'random', random: {samples, ranges}}, with cells (the number of
   * configurations), errors: [{key, message}] (key 'samples' for the samples) and rank (undefined while
   * the menu is empty).
   */
  spec() {
    const kind = this.kind.value;
    const part = kind === 'random' ? randomFromRows(this.fields, this.rows(), this.samples.value) : gridFromRows(this.fields, this.rows());
    return { kind, ...part, rank: this.rank.value || undefined };
  }

  changed() {
    this.clearErrors();
    const { cells, kind } = this.spec();
    const drawn = kind === 'random' ? ' drawn from the form’s seed' : '';
    this.count.textContent = this.active() ? `${cells} ${cells === 1 ? 'configuration' : 'configurations'}${drawn}, each with the form’s trials` : 'No key varied: the form starts a single run';
    if (this.active()) this.element.open = true;
    this.onChange();
  }

  clearErrors() {
    for (const e of this.element.querySelectorAll('.field-error')) e.remove();
    for (const c of this.element.querySelectorAll('[aria-invalid]')) c.removeAttribute('aria-invalid');
  }

  /**
   * Shows an error at the row of `key` (the rank menu for 'rank', the samples for 'samples'); false
   * when no row has that key. Its data-field is the body's path: rank, random.samples, grid.<key>
   * or random.ranges.<key>.
   */
  showError(key, message) {
    this.element.open = true;
    const random = this.kind.value === 'random';
    const special = { rank: { control: this.rank, field: 'rank' }, samples: { control: this.samples, field: 'random.samples' } }[key];
    const target = special ? { row: special.control.closest('.field'), control: special.control, field: special.field }
      : this.rows().filter((r) => r.key === key)
        .map((r) => ({ row: r.row, control: r.row.querySelector('input'), field: random ? `random.ranges.${key}` : `grid.${key}` }))[0];
    if (!target) return false;
    target.control.setAttribute('aria-invalid', 'true');
    target.row.append(el('p', { class: 'field-error', 'data-testid': 'field-error', 'data-field': target.field }, message));
    return true;
  }
}
