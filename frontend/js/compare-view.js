// The compare view (index.html #compare-view): the runs ticked in the list, their summaries in one
// table and the curves of one trial overlaid.

import { api } from './api.js';
import { renderSummary } from './summary.js';
import { el, clear } from './dom.js';
import { CurveStore } from './lib/curves.js';
import { describeConfig } from './lib/config.js';
import { summaryRow } from './lib/presets.js';
import { CompareChart } from './charts/compare.js';

const $ = (id) => document.getElementById(id);

/** Every stored curve point of run `id`, page by page. */
async function allCurves(id) {
  const store = new CurveStore();
  for (let guard = 0; guard < 1000; guard++) {
    const { points, more } = await api.curves(id, Math.max(0, store.lastSeq));
    if (store.add(points) === 0 || !more) break;
  }
  return store;
}

export class CompareView {
  /** @param {{notify(text, kind), presets(): object[]}} hooks */
  constructor(hooks) {
    this.hooks = hooks;
    this.runs = []; // [{id, run, store}]
    this.charts = null;
    $('compare-close').addEventListener('click', () => {
      $('compare-view').hidden = true;
    });
    $('compare-trial').addEventListener('change', () => this.render());
  }

  setChart(Chart) {
    this.charts = {
      ll: new CompareChart($('compare-ll'), Chart, 'll', 'test log likelihood'),
      rmse: new CompareChart($('compare-rmse'), Chart, 'rmse', 'test RMSE'),
    };
    if (this.runs.length > 0) this.render();
  }

  async open(ids) {
    if (ids.length < 2) return;
    const section = $('compare-view');
    section.hidden = false;
    section.scrollIntoView({ block: 'start' });
    try {
      this.runs = await Promise.all(ids.map(async (id) => ({ id, run: await api.run(id), store: await allCurves(id) })));
    } catch (error) {
      this.hooks.notify(`Compare: ${error.message}`);
      return;
    }
    const trials = Math.min(...this.runs.map((r) => r.run.config.trials));
    const select = $('compare-trial');
    const current = Number(select.value) || 0;
    clear(select);
    for (let t = 0; t < trials; t++) select.append(el('option', { value: String(t) }, String(t)));
    select.value = String(Math.min(current, trials - 1));
    this.render();
  }

  render() {
    const trial = Number($('compare-trial').value) || 0;
    const presets = this.hooks.presets();
    renderSummary($('compare-table'), this.runs.map((r) => summaryRow(r.run, presets)), { caption: `${this.runs.length} runs; curves of trial ${trial}` });
    if (!this.charts) return;
    const series = this.runs.map((r) => ({ id: r.id, label: `#${r.id} ${describeConfig(r.run.config)}`, store: r.store, trial }));
    this.charts.ll.update(series);
    this.charts.rmse.update(series);
  }
}
