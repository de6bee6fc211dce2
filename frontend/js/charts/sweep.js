// A sweep's chart of one varied hyperparameter against the chosen metric: one point per finished
// cell, the best one marked; a log axis for thresholds and log-uniform draws (and any values spanning
// more than two decades), the values themselves for non-numeric keys. Clicking a point opens that cell's run.

import { axis, recordPoints, setEmpty, ACCENT, DANGER, withAlpha } from './base.js';
import { sweepPoints, metricLabel, rankCells, cellMetric } from '../lib/sweep.js';
import { formatNumber } from '../lib/sci.js';
import { formatFigure } from '../lib/figures.js';

export class SweepChart {
  /**
   * @param {object} fields the form's field list (lib/config.js fieldsFromSchema): which keys are thresholds
   * @param {(run: number) => void} onOpen
   */
  constructor(canvas, Chart, key, fields, onOpen) {
    this.key = key;
    this.fields = fields;
    this.labels = [];
    this.chart = new Chart(canvas, {
      type: 'scatter',
      data: {
        datasets: [{ label: 'cells', data: [], pointHoverRadius: 7, borderWidth: 1.5 }],
      },
      options: {
        parsing: false,
        scales: { x: axis(key), y: axis('') },
        plugins: {
          legend: { display: false },
          tooltip: { callbacks: { label: (ctx) => this.tooltip(ctx.raw) } },
        },
        onClick: (_event, elements) => {
          const hit = elements[0];
          const point = hit && this.chart.data.datasets[0].data[hit.index];
          if (point) onOpen(point.run);
        },
        onHover: (event, elements) => {
          if (event.native?.target) event.native.target.style.cursor = elements.length ? 'pointer' : 'default';
        },
      },
    });
  }

  tooltip(point) {
    const x = this.labels.length ? this.labels[point.x] : formatNumber(point.x);
    return `cell ${point.cell}: ${this.key}=${x} → ${this.metric} ${formatFigure(this.metric, point.y)} (click: open run #${point.run})`;
  }

  /**
   * @param {object} sweep GET /api/sweeps/{id} @param {string} metric a summary column
   * @param {object[]} fields GET /api/summary/fields
   */
  update(sweep, metric, fields) {
    this.metric = metric;
    const { axis: kind, points } = sweepPoints(this.fields, sweep, this.key, metric);
    const x = this.chart.options.scales.x;
    this.labels = kind.labels;
    if (kind.type === 'category') {
      // The values as a linear axis of indices, labelled with the values.
      const shown = points.map((p) => ({ ...p, x: kind.labels.indexOf(p.x) }));
      Object.assign(x, { type: 'linear', min: -0.5, max: kind.labels.length - 0.5, ticks: { stepSize: 1, callback: (v) => kind.labels[v] ?? '' } });
      this.setPoints(shown, sweep.cells ?? [], fields);
    } else {
      Object.assign(x, { type: kind.type, min: undefined, max: undefined,
        ticks: { callback: (v) => (kind.type === 'logarithmic' && !Number.isInteger(Math.log10(v)) ? '' : formatNumber(v)) } });
      this.setPoints(points, sweep.cells ?? [], fields);
    }
    x.title.text = `${this.key}${kind.type === 'logarithmic' ? ' (log scale)' : ''}`;
    this.chart.canvas.dataset.scale = kind.type;
    const y = this.chart.options.scales.y;
    y.title.text = metricLabel(metric, fields);
    y.title.display = true;
    const n = recordPoints(this.chart);
    setEmpty(this.chart.canvas, n === 0 ? 'Waiting for the first finished cell…' : '');
    this.chart.update('none');
  }

  /** The points, the best cell by the metric drawn larger in red. */
  setPoints(points, cells, fields) {
    const top = rankCells(cells, this.metric, fields)[0];
    const bestCell = top && cellMetric(top, this.metric) !== null ? top.cell : null;
    const ds = this.chart.data.datasets[0];
    ds.data = points;
    const best = points.map((p) => p.cell === bestCell);
    ds.pointRadius = best.map((b) => (b ? 7 : 4.5));
    ds.pointStyle = best.map((b) => (b ? 'rectRot' : 'circle'));
    ds.borderColor = best.map((b) => (b ? DANGER : ACCENT));
    ds.backgroundColor = best.map((b) => (b ? DANGER : withAlpha(ACCENT, 0.55)));
  }
}
