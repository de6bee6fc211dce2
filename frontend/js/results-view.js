// The results view (index.html #results-view): for the runs ticked in the list (or, with none ticked,
// every finished one) grouped bars of the test log likelihood and of RMSE and MSE per configuration, as
// the thesis' Figures 6.1, 6.3 and 6.4 draw them (std whiskers on ours, the thesis' printed figures
// beside them for its presets), and the continual-learning suite's task × method table of those that
// are suite runs.

import { api, summaryFields } from './api.js';
import { el, clear } from './dom.js';
import { summaryRow } from './lib/presets.js';
import { resultBars, suiteTable, RESULT_CHARTS, SUITE_CELL_FIGURES } from './lib/results.js';
import { formatFigure } from './lib/figures.js';
import { ResultChart } from './charts/results.js';

const $ = (id) => document.getElementById(id);

export class ResultsView {
  /** @param {{notify(text, kind), presets(): object[], finishedRuns(): object[], openRun(id)}} hooks */
  constructor(hooks) {
    this.hooks = hooks;
    this.runs = [];
    this.charts = null;
    $('results-close').addEventListener('click', () => {
      $('results-view').hidden = true;
    });
  }

  setChart(Chart) {
    this.charts = new Map(RESULT_CHARTS.map((c) => {
      const canvas = $(`results-${c.id}`);
      return [c.id, new ResultChart(canvas, Chart, canvas.dataset.axis)];
    }));
    if (this.runs.length > 0) this.render();
  }

  /** Shows runs `ids` (every finished run of the list when empty). */
  async open(ids) {
    const section = $('results-view');
    section.hidden = false;
    section.scrollIntoView({ block: 'start' });
    const wanted = ids.length > 0 ? ids : this.hooks.finishedRuns().map((r) => r.id);
    try {
      this.runs = await Promise.all(wanted.map((id) => api.run(id)));
    } catch (error) {
      this.hooks.notify(`Results: ${error.message}`);
      return;
    }
    const pending = this.runs.filter((r) => !r.summary).length;
    $('results-sub').textContent = `${ids.length > 0 ? 'The ticked runs' : 'Every finished run in the list'}: ${this.runs.length}`
      + (pending > 0 ? ` (${pending} without a summary yet, left out)` : '');
    await this.render();
  }

  async render() {
    let fields;
    try {
      fields = await summaryFields();
    } catch (error) {
      this.hooks.notify(`Results: the summary’s fields did not load: ${error.message}`);
      return;
    }
    const presets = this.hooks.presets();
    const rows = this.runs.filter((r) => r.summary).map((r) => summaryRow(r, presets));
    for (const c of RESULT_CHARTS) {
      const bars = resultBars(rows, fields, c.figures);
      this.charts?.get(c.id).update(bars);
      const note = $(`results-${c.id}-note`);
      note.textContent = [...new Set(bars.datasets.map((d) => d.note).filter(Boolean))].join(' ');
      note.hidden = !note.textContent;
    }
    this.renderSuite(suiteTable(this.runs, presets), fields);
  }

  renderSuite({ tasks, methods, cells }, fields) {
    const table = $('results-suite');
    clear(table);
    table.closest('.table-wrap').hidden = tasks.length === 0;
    if (tasks.length === 0) return;
    const [headline, ...beneath] = SUITE_CELL_FIGURES.map((name) => fields.find((f) => f.name === name)).filter(Boolean);
    table.append(el('caption', {}, `The continual-learning suite (docs/continual.md), the newest finished run of each task and method row. Each cell: ${headline.label}`
      + `${beneath.length ? `; beneath it: ${beneath.map((f) => f.label).join('; ')}` : ''}.`));
    table.append(el('thead', {}, el('tr', {}, el('th', { scope: 'col', class: 'config-col' }, 'task'),
      ...methods.map((m) => el('th', { scope: 'col', title: m.title, 'data-method': m.name }, m.name)))));
    const body = el('tbody');
    tasks.forEach((task, t) => {
      const tr = el('tr', { 'data-task': task.name }, el('th', { scope: 'row', class: 'config-col', title: task.title }, task.name));
      cells[t].forEach((cell, m) => {
        if (!cell) {
          tr.append(el('td', { class: 'empty', 'data-method': methods[m].name }, '—'));
          return;
        }
        const open = el('button', { type: 'button', class: 'small ghost', 'data-testid': 'results-open-run' }, `#${cell.runId}`);
        open.addEventListener('click', () => this.hooks.openRun(cell.runId));
        const value = (field) => cell.summary[field.name] ?? null;
        tr.append(el('td', { 'data-method': methods[m].name, 'data-run-id': String(cell.runId), 'data-key': headline.name,
          'data-value': value(headline) === null ? '' : String(value(headline)), title: `${cell.trials} trials` },
        el('span', { class: 'cell-main' }, formatFigure(headline.name, value(headline), headline.digits)),
        ...beneath.map((f) => el('span', { class: 'sub', 'data-key': f.name, 'data-value': value(f) === null ? '' : String(value(f)), title: f.title },
          `${f.heading} ${formatFigure(f.name, value(f), f.digits)}`)),
        open));
      });
      body.append(tr);
    });
    table.append(body);
  }
}
