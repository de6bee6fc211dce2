// The runs list: status, a progress bar per run, cancel / retry / delete, and
// selection of one run (to inspect) or several (to compare). Rows are keyed by
// run id and updated in place.

import { el, clear } from './dom.js';
import { describeConfig } from './lib/config.js';

const ACTIVE = new Set(['queued', 'running']);
const RETRYABLE = new Set(['failed', 'cancelled', 'interrupted']);

/** A run's progress as a fraction in [0, 1]. */
export function progressFraction(run) {
  if (!run) return 0;
  if (run.status === 'finished') return 1;
  const p = run.progress;
  const f = typeof p === 'number' ? p : p?.fraction;
  return Number.isFinite(f) ? Math.min(1, Math.max(0, f)) : 0;
}

/** "day 2 · optimize" style text of the running trials. */
export function progressDetail(run) {
  const trials = run?.progress?.trials;
  if (!Array.isArray(trials) || trials.length === 0) return '';
  const phases = new Map();
  for (const t of trials) {
    const key = `day ${t.day} · ${t.phase}`;
    phases.set(key, (phases.get(key) ?? 0) + 1);
  }
  return [...phases].map(([k, n]) => (trials.length > 1 ? `${n}× ${k}` : k)).join(', ');
}

export function formatTime(value) {
  if (!value) return '';
  const date = new Date(typeof value === 'number' && value < 1e12 ? value * 1000 : value);
  if (Number.isNaN(date.getTime())) return String(value);
  const today = new Date();
  const sameDay = date.toDateString() === today.toDateString();
  return sameDay ? date.toLocaleTimeString([], { hour: '2-digit', minute: '2-digit', second: '2-digit' })
    : date.toLocaleString([], { month: 'short', day: 'numeric', hour: '2-digit', minute: '2-digit' });
}

export class RunList {
  /**
   * @param {HTMLElement} root  the <ul data-testid="run-list">
   * @param {{onSelect(id), onCompareChange(ids), onCancel(id), onRetry(id), onDelete(id)}} hooks
   */
  constructor(root, hooks) {
    this.root = root;
    this.hooks = hooks;
    this.rows = new Map();
    this.selectedId = null;
    this.checked = new Set();
    this.empty = el('li', { class: 'empty' }, 'No runs yet. Pick a preset or set the form up, then start a run.');
  }

  update(runs) {
    const ids = new Set(runs.map((r) => r.id));
    for (const [id, row] of this.rows) {
      if (!ids.has(id)) {
        row.li.remove();
        this.rows.delete(id);
        if (this.checked.delete(id)) this.hooks.onCompareChange?.([...this.checked]);
      }
    }
    if (runs.length === 0) {
      clear(this.root);
      this.root.append(this.empty);
      return;
    }
    this.empty.remove();
    let previous = null;
    for (const run of runs) {
      let row = this.rows.get(run.id);
      if (!row) {
        row = this.createRow(run.id);
        this.rows.set(run.id, row);
      }
      this.fill(row, run);
      const next = previous ? previous.nextSibling : this.root.firstChild;
      if (next !== row.li) this.root.insertBefore(row.li, next);
      previous = row.li;
    }
  }

  createRow(id) {
    const check = el('input', { type: 'checkbox', class: 'compare-check', 'aria-label': `Compare run ${id}`, 'data-testid': 'compare-check' });
    const title = el('span', { class: 'run-title' });
    const meta = el('span', { class: 'run-meta' });
    const select = el('button', { type: 'button', class: 'run-select', 'data-testid': 'run-select' }, title, meta);
    const status = el('span', { class: 'badge' });
    const bar = el('span', { class: 'bar' });
    const progress = el('div', {
      class: 'progress', role: 'progressbar', 'aria-valuemin': '0', 'aria-valuemax': '100',
      'aria-label': `Progress of run ${id}`, 'data-testid': 'run-progress',
    }, bar);
    const percent = el('span', { class: 'percent' });
    const detail = el('span', { class: 'progress-detail' });
    const cancel = el('button', { type: 'button', class: 'small', 'data-testid': 'cancel-run' }, 'Cancel');
    const retry = el('button', { type: 'button', class: 'small', 'data-testid': 'retry-run' }, 'Retry');
    const remove = el('button', { type: 'button', class: 'small danger', 'data-testid': 'delete-run' }, 'Delete');
    const li = el('li', { class: 'run', 'data-run-id': String(id) },
      check, select, status,
      el('div', { class: 'progress-cell' }, progress, el('div', { class: 'progress-text' }, percent, detail)),
      el('div', { class: 'actions' }, cancel, retry, remove));
    check.addEventListener('change', () => {
      if (check.checked) this.checked.add(id);
      else this.checked.delete(id);
      li.classList.toggle('checked', check.checked);
      this.hooks.onCompareChange?.([...this.checked]);
    });
    select.addEventListener('click', () => this.hooks.onSelect?.(id));
    cancel.addEventListener('click', () => this.hooks.onCancel?.(id));
    retry.addEventListener('click', () => this.hooks.onRetry?.(id));
    remove.addEventListener('click', () => this.hooks.onDelete?.(id));
    return { li, check, select, title, meta, status, bar, progress, percent, detail, cancel, retry, remove };
  }

  fill(row, run) {
    const fraction = progressFraction(run);
    const percent = Math.round(fraction * 100);
    row.title.textContent = `#${run.id} ${describeConfig(run.config)}`;
    const trials = run.config?.trials;
    row.meta.textContent = [formatTime(run.created), trials ? `${trials} ${trials === 1 ? 'trial' : 'trials'}` : '',
      run.retry_of ? `retry of #${run.retry_of}` : ''].filter(Boolean).join(' · ');
    row.status.textContent = run.status;
    row.status.className = `badge status-${run.status}`;
    row.li.dataset.status = run.status;
    row.bar.style.width = `${fraction * 100}%`;
    row.progress.setAttribute('aria-valuenow', String(percent));
    row.progress.dataset.fraction = String(fraction);
    row.percent.textContent = `${percent}%`;
    row.detail.textContent = run.status === 'running' ? progressDetail(run) : run.status === 'failed' ? (run.error ?? '') : '';
    row.detail.title = row.detail.textContent;
    row.cancel.hidden = !ACTIVE.has(run.status);
    row.retry.hidden = !RETRYABLE.has(run.status);
    row.select.setAttribute('aria-pressed', String(run.id === this.selectedId));
    row.li.classList.toggle('selected', run.id === this.selectedId);
  }

  setSelected(id) {
    this.selectedId = id;
    for (const [rid, row] of this.rows) {
      row.li.classList.toggle('selected', rid === id);
      row.select.setAttribute('aria-pressed', String(rid === id));
    }
  }

  /** The ids ticked for comparison, in list order. */
  comparedIds() {
    return [...this.rows.keys()].filter((id) => this.checked.has(id));
  }

  clearChecks() {
    this.checked.clear();
    for (const row of this.rows.values()) {
      row.check.checked = false;
      row.li.classList.remove('checked');
    }
    this.hooks.onCompareChange?.([]);
  }
}
