// The runs list: status, a progress bar per run, cancel / retry / delete, and
// selection of one run (to inspect) or several (to compare); a sweep is one
// group among them, unfolding into its cells (each opens as a run). Rows are
// keyed by run id (sweeps by "sweep-<id>") and updated in place.

import { summaryFields } from './api.js';
import { el, clear } from './dom.js';
import { describeConfig } from './lib/config.js';
import { describeSweep, describeCell, cellMetric, metricLabel } from './lib/sweep.js';
import { formatFigure } from './lib/figures.js';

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

/** How far along its life a status is: a run only moves forward (a retry is a new run). */
const STAGE = { queued: 0, running: 1 };
const stage = (status) => STAGE[status] ?? 2;

/**
 * The later of two views of one run: `incoming` unless it is older than `known`, which a poll answered
 * after a live update can be (its status earlier in the run's life, or the same status with less
 * progress). Either may be absent.
 */
export function laterRunState(known, incoming) {
  if (!known || !incoming || known.id !== incoming.id) return incoming ?? known;
  if (stage(incoming.status) < stage(known.status)) return { ...incoming, status: known.status, progress: known.progress, error: known.error };
  if (incoming.status === known.status && progressFraction(incoming) < progressFraction(known))
    return { ...incoming, progress: known.progress };
  return incoming;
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

/** A row's progress bar with its percentage and detail beneath. */
function progressCell(label, testid) {
  const bar = el('span', { class: 'bar' });
  const progress = el('div', {
    class: 'progress', role: 'progressbar', 'aria-valuemin': '0', 'aria-valuemax': '100', 'aria-label': label, 'data-testid': testid,
  }, bar);
  const percent = el('span', { class: 'percent' });
  const detail = el('span', { class: 'progress-detail' });
  const cell = el('div', { class: 'progress-cell' }, progress, el('div', { class: 'progress-text' }, percent, detail));
  return { cell, progress, bar, percent, detail };
}

export class RunList {
  /**
   * @param {HTMLElement} root  the <ul data-testid="run-list">
   * @param {{onSelect(id), onCompareChange(ids), onCancel(id), onRetry(id), onDelete(id),
   *          onSelectSweep(id), onToggleSweep(id, open), onCancelSweep(id), onDeleteSweep(id)}} hooks
   */
  constructor(root, hooks) {
    this.root = root;
    this.hooks = hooks;
    this.rows = new Map();
    this.selectedId = null;
    this.checked = new Set();
    this.empty = el('li', { class: 'empty' }, 'No runs yet. Pick a preset or set the form up, then start a run.');
  }

  /** The runs outside any sweep and the sweeps, shown newest first together. */
  update(runs, sweeps = []) {
    const entries = [
      ...runs.map((run) => ({ key: run.id, run })),
      ...sweeps.map((sweep) => ({ key: `sweep-${sweep.id}`, sweep })),
    ].sort((a, b) => String((b.run ?? b.sweep).created ?? '').localeCompare(String((a.run ?? a.sweep).created ?? '')));
    const keys = new Set(entries.map((e) => e.key));
    for (const [key, row] of this.rows) {
      if (!keys.has(key)) {
        row.li.remove();
        this.rows.delete(key);
        if (this.checked.delete(key)) this.hooks.onCompareChange?.([...this.checked]);
      }
    }
    if (entries.length === 0) {
      clear(this.root);
      this.root.append(this.empty);
      return;
    }
    this.empty.remove();
    let previous = null;
    for (const entry of entries) {
      let row = this.rows.get(entry.key);
      if (!row) {
        row = entry.run ? this.createRow(entry.run.id) : this.createSweepRow(entry.sweep.id);
        this.rows.set(entry.key, row);
      }
      if (entry.run) this.fill(row, entry.run);
      else this.fillSweep(row, entry.sweep);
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
    const { cell, progress, bar, percent, detail } = progressCell(`Progress of run ${id}`, 'run-progress');
    const cancel = el('button', { type: 'button', class: 'small', 'data-testid': 'cancel-run' }, 'Cancel');
    const retry = el('button', { type: 'button', class: 'small', 'data-testid': 'retry-run' }, 'Retry');
    const remove = el('button', { type: 'button', class: 'small danger', 'data-testid': 'delete-run' }, 'Delete');
    const li = el('li', { class: 'run', 'data-run-id': String(id) },
      check, select, status, cell, el('div', { class: 'actions' }, cancel, retry, remove));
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

  createSweepRow(id) {
    const toggle = el('button', { type: 'button', class: 'ghost small sweep-toggle', 'aria-expanded': 'false',
      'aria-label': `Show the cells of sweep ${id}`, 'data-testid': 'sweep-toggle' }, '▸');
    const title = el('span', { class: 'run-title' });
    const meta = el('span', { class: 'run-meta' });
    const select = el('button', { type: 'button', class: 'run-select', 'data-testid': 'sweep-select' }, title, meta);
    const status = el('span', { class: 'badge' });
    const { cell, progress, bar, percent, detail } = progressCell(`Progress of sweep ${id}`, 'sweep-progress');
    const cancel = el('button', { type: 'button', class: 'small', 'data-testid': 'cancel-sweep' }, 'Cancel');
    const remove = el('button', { type: 'button', class: 'small danger', 'data-testid': 'delete-sweep' }, 'Delete');
    const cells = el('ul', { class: 'sweep-cells', 'aria-label': `Cells of sweep ${id}`, 'data-testid': 'sweep-cells', hidden: true });
    const li = el('li', { class: 'run sweep-group', 'data-sweep-id': String(id) },
      toggle, select, status, cell, el('div', { class: 'actions' }, cancel, remove), cells);
    toggle.addEventListener('click', () => {
      const open = toggle.getAttribute('aria-expanded') !== 'true';
      toggle.setAttribute('aria-expanded', String(open));
      toggle.textContent = open ? '▾' : '▸';
      cells.hidden = !open;
      this.hooks.onToggleSweep?.(id, open);
    });
    select.addEventListener('click', () => this.hooks.onSelectSweep?.(id));
    cancel.addEventListener('click', () => this.hooks.onCancelSweep?.(id));
    remove.addEventListener('click', () => this.hooks.onDeleteSweep?.(id));
    return { li, toggle, select, title, meta, status, bar, progress, percent, detail, cancel, remove, cells, sweep: true };
  }

  fillSweep(row, sweep) {
    const fraction = Math.min(1, Math.max(0, sweep.progress?.fraction ?? 0));
    const percent = Math.round(fraction * 100);
    row.title.textContent = `Sweep #${sweep.id} ${describeSweep(sweep)}`;
    const best = sweep.best ? `best: cell ${sweep.best.cell}, ${sweep.rank} ${formatFigure(sweep.rank, sweep.best.value)}` : '';
    const failed = sweep.progress?.failed ? `${sweep.progress.failed} failed` : '';
    row.meta.textContent = [formatTime(sweep.created), best, failed].filter(Boolean).join(' · ');
    row.status.textContent = sweep.status;
    row.status.className = `badge status-${sweep.status}`;
    row.li.dataset.status = sweep.status;
    row.bar.style.width = `${fraction * 100}%`;
    row.progress.setAttribute('aria-valuenow', String(percent));
    row.progress.dataset.fraction = String(fraction);
    row.percent.textContent = `${percent}%`;
    const p = sweep.progress ?? {};
    row.detail.textContent = ACTIVE.has(sweep.status) ? `${p.finished + p.failed} of ${p.cells} cells done` : '';
    row.cancel.hidden = !ACTIVE.has(sweep.status);
    row.li.classList.toggle('selected', row.li.dataset.sweepId === String(this.selectedSweep));
  }

  /** The cells of an unfolded sweep, from GET /api/sweeps/{id}: each opens its run. */
  async setSweepCells(id, sweep) {
    const fields = await summaryFields().catch(() => []); // without them, the metric by its name
    const row = this.rows.get(`sweep-${id}`);
    if (!row) return;
    clear(row.cells);
    for (const cell of sweep.cells ?? []) {
      const metric = cellMetric(cell, sweep.rank);
      const open = el('button', { type: 'button', class: 'run-select', 'data-testid': 'sweep-cell', 'data-run-id': String(cell.run) },
        el('span', { class: 'run-title' }, `cell ${cell.cell} · ${describeCell(cell, sweep.keys ?? [])}`),
        el('span', { class: 'run-meta' }, `run #${cell.run}${metric === null ? '' : ` · ${metricLabel(sweep.rank, fields)} ${formatFigure(sweep.rank, metric)}`}`));
      open.addEventListener('click', () => this.hooks.onSelect?.(cell.run));
      row.cells.append(el('li', { class: `sweep-cell${cell.run === this.selectedId ? ' selected' : ''}`, 'data-status': cell.status },
        open, el('span', { class: `badge status-${cell.status}` }, cell.status)));
    }
  }

  /** The sweep ids whose cells are unfolded. */
  openSweeps() {
    return [...this.rows.values()].filter((r) => r.sweep && !r.cells.hidden).map((r) => Number(r.li.dataset.sweepId));
  }

  setSelectedSweep(id) {
    this.selectedSweep = id;
    for (const row of this.rows.values())
      if (row.sweep) row.li.classList.toggle('selected', row.li.dataset.sweepId === String(id));
  }

  setSelected(id) {
    this.selectedId = id;
    for (const [rid, row] of this.rows) {
      if (row.sweep) continue;
      row.li.classList.toggle('selected', rid === id);
      row.select.setAttribute('aria-pressed', String(rid === id));
    }
    for (const cell of this.root.querySelectorAll('.sweep-cell'))
      cell.classList.toggle('selected', cell.querySelector('[data-run-id]')?.dataset.runId === String(id));
  }

  /** The ids ticked for comparison, in list order. */
  comparedIds() {
    return [...this.rows.keys()].filter((id) => this.checked.has(id));
  }

  clearChecks() {
    this.checked.clear();
    for (const row of this.rows.values()) {
      if (row.sweep) continue;
      row.check.checked = false;
      row.li.classList.remove('checked');
    }
    this.hooks.onCompareChange?.([]);
  }
}
