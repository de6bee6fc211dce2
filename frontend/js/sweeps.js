// The selected sweep: its status and progress, a chart of each varied hyperparameter against the
// chosen metric, the cells ranked by it (each opens as a run), and sweep.csv. Polls
// GET /api/sweeps/{id} while the sweep is queued or running.

import { api, downloadSweepCsv, summaryFields } from './api.js';
import { el, clear } from './dom.js';
import { loadChart } from './charts/base.js';
import { SweepChart } from './charts/sweep.js';
import { metricChoices, metricLabel, rankCells, cellMetric, describeSweep, valueText } from './lib/sweep.js';
import { formatFigure } from './lib/figures.js';

const POLL_MS = 1500;
const ACTIVE = new Set(['queued', 'running']);
const $ = (id) => document.getElementById(id);

export class SweepPanel {
  /** @param {{onOpenRun(run), onEnded(id), notify(text, kind)}} hooks */
  constructor(hooks) {
    this.hooks = hooks;
    this.fields = null; // the form's field list, once the config schema has loaded (setFields)
    this.section = $('sweep-view');
    this.metric = $('sweep-metric');
    this.charts = new Map(); // key → SweepChart
    this.sweep = null;
    this.id = null;
    this.summaryFields = null; // GET /api/summary/fields, once loaded (loadSummaryFields)
    this.summaryFieldsLoaded = null;
    this.metric.addEventListener('change', () => this.render());
    $('sweep-close').addEventListener('click', () => this.close());
    $('sweep-download').addEventListener('click', async () => {
      try {
        await downloadSweepCsv(this.id);
      } catch (error) {
        this.hooks.notify(`Download sweep.csv: ${error.message}`);
      }
    });
  }

  /** The form's field list (lib/config.js fieldsFromSchema): the charts put thresholds on a log axis. */
  setFields(fields) {
    this.fields = fields;
  }

  async open(id) {
    if (this.id !== id) {
      this.close();
      this.id = id;
      this.metricChosen = false;
    }
    this.section.hidden = false;
    $('sweep-title').textContent = `Sweep #${id}`;
    $('sweep-sub').textContent = 'Loading…';
    this.section.scrollIntoView({ block: 'start' });
    await this.refresh();
  }

  close() {
    clearTimeout(this.timer);
    this.id = null;
    this.sweep = null;
    this.section.hidden = true;
    for (const chart of this.charts.values()) chart.chart.destroy();
    this.charts.clear();
    clear($('sweep-charts'));
  }

  async refresh() {
    clearTimeout(this.timer);
    const id = this.id;
    if (id === null) return;
    try {
      await this.loadSummaryFields();
      const sweep = await api.sweep(id);
      if (this.id !== id) return;
      const ended = this.sweep && ACTIVE.has(this.sweep.status) && !ACTIVE.has(sweep.status);
      this.sweep = sweep;
      if (ended) this.hooks.onEnded(id);
      if (!this.metricChosen) {
        this.metric.value = sweep.rank;
        this.metricChosen = true;
      }
      await this.render();
    } catch (error) {
      if (this.id === id) $('sweep-sub').textContent = `Could not load sweep #${id}: ${error.message}`;
      return;
    }
    if (this.id === id && ACTIVE.has(this.sweep.status)) this.timer = setTimeout(() => this.refresh(), POLL_MS);
  }

  /** The summary's fields, and the metric menu made of them, once (again after a failure). */
  loadSummaryFields() {
    this.summaryFieldsLoaded ??= summaryFields().then((fields) => {
      this.summaryFields = fields;
      for (const m of metricChoices(fields)) this.metric.append(el('option', { value: m.name }, m.label));
    }, (error) => {
      this.summaryFieldsLoaded = null;
      throw error;
    });
    return this.summaryFieldsLoaded;
  }

  async render() {
    const sweep = this.sweep;
    if (!sweep) return;
    const metric = this.metric.value;
    $('sweep-sub').textContent = describeSweep(sweep);
    const status = $('sweep-status');
    status.textContent = sweep.status;
    status.className = `badge status-${sweep.status}`;
    const p = sweep.progress ?? {};
    const bar = $('sweep-progress-bar');
    bar.querySelector('.bar').style.width = `${(p.fraction ?? 0) * 100}%`;
    bar.setAttribute('aria-valuenow', String(Math.round((p.fraction ?? 0) * 100)));
    bar.dataset.fraction = String(p.fraction ?? 0);
    $('sweep-progress-text').textContent = `${Math.round((p.fraction ?? 0) * 100)}% · ${p.finished ?? 0} finished, `
      + `${p.failed ?? 0} failed, ${p.running ?? 0} running, ${p.queued ?? 0} queued of ${p.cells ?? 0} cells`;
    await this.renderCharts(sweep, metric);
    this.renderTable(sweep, metric);
  }

  async renderCharts(sweep, metric) {
    const Chart = await loadChart().catch(() => null);
    if (!Chart || this.sweep !== sweep) return;
    const container = $('sweep-charts');
    for (const key of sweep.keys ?? []) {
      if (!this.charts.has(key)) {
        const canvas = el('canvas', { 'data-testid': 'sweep-chart', 'data-key': key, role: 'img',
          'aria-label': `${key} against the chosen metric, one point per cell` });
        container.append(el('figure', { class: 'chart-card' },
          el('figcaption', {}, key),
          el('div', { class: 'chart-box' }, canvas, el('p', { class: 'chart-empty', hidden: true }))));
        this.charts.set(key, new SweepChart(canvas, Chart, key, this.fields, (run) => this.hooks.onOpenRun(run)));
      }
      this.charts.get(key).update(sweep, metric, this.summaryFields);
    }
  }

  renderTable(sweep, metric) {
    const table = $('sweep-table');
    clear(table);
    const keys = sweep.keys ?? [];
    table.append(el('caption', {}, `Cells ranked by ${metricLabel(metric, this.summaryFields)} (${metric}), best first; open any as a run`));
    table.append(el('thead', {}, el('tr', {},
      el('th', { scope: 'col' }, 'rank'), el('th', { scope: 'col' }, 'cell'),
      ...keys.map((k) => el('th', { scope: 'col' }, k)),
      el('th', { scope: 'col' }, metric), el('th', { scope: 'col' }, 'status'), el('th', { scope: 'col' }, 'run'))));
    const body = el('tbody');
    let rank = 0;
    for (const cell of rankCells(sweep.cells ?? [], metric, this.summaryFields)) {
      const value = cellMetric(cell, metric);
      if (value !== null) rank += 1;
      const open = el('button', { type: 'button', class: 'small', 'data-testid': 'sweep-open-cell', 'data-run-id': String(cell.run) }, `#${cell.run}`);
      open.addEventListener('click', () => this.hooks.onOpenRun(cell.run));
      body.append(el('tr', { 'data-cell': String(cell.cell), 'data-status': cell.status },
        el('td', {}, value === null ? '—' : String(rank)), el('td', {}, String(cell.cell)),
        ...keys.map((k) => el('td', {}, valueText(cell.values?.[k]))),
        el('td', { 'data-value': value === null ? '' : String(value) }, formatFigure(metric, value)),
        el('td', { title: cell.error ?? '' }, cell.status), el('td', {}, open)));
    }
    table.append(body);
  }
}
