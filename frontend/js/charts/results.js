// The results view's grouped bars (lib/results.js resultBars): a group per configuration, our figures
// with ± one standard deviation whiskers, the thesis' printed ones beside them in grey.

import { axis, colour, withAlpha, resizeDatasets, setEmpty, MUTED, INK } from './base.js';
import { formatFigure } from '../lib/figures.js';

const THESIS = '#98a2b3';
const LABEL_CHARS = 30;

/** Draws dataset.errors[i] as a whisker ± around bar i of each visible dataset that has them. */
const whiskers = {
  id: 'whiskers',
  afterDatasetsDraw(chart) {
    const { ctx } = chart;
    const y = chart.scales.y;
    ctx.save();
    ctx.strokeStyle = INK;
    ctx.lineWidth = 1.25;
    chart.data.datasets.forEach((ds, d) => {
      if (!ds.errors || !chart.isDatasetVisible(d)) return;
      chart.getDatasetMeta(d).data.forEach((bar, i) => {
        const value = ds.data[i];
        const error = ds.errors[i];
        if (value === null || error === null) return;
        const top = y.getPixelForValue(value + error);
        const bottom = y.getPixelForValue(value - error);
        const half = Math.max(2, Math.min(6, bar.width / 4));
        ctx.beginPath();
        ctx.moveTo(bar.x, top);
        ctx.lineTo(bar.x, bottom);
        ctx.moveTo(bar.x - half, top);
        ctx.lineTo(bar.x + half, top);
        ctx.moveTo(bar.x - half, bottom);
        ctx.lineTo(bar.x + half, bottom);
        ctx.stroke();
      });
    });
    ctx.restore();
  },
};

export class ResultChart {
  /** @param {string} title the value axis' title */
  constructor(canvas, Chart, title) {
    this.titles = [];
    this.chart = new Chart(canvas, {
      type: 'bar',
      data: { labels: [], datasets: [] },
      plugins: [whiskers],
      options: {
        scales: {
          x: { grid: { display: false }, ticks: { color: MUTED, autoSkip: false, maxRotation: 50,
            callback(value) {
              const label = this.getLabelForValue(value);
              return label.length > LABEL_CHARS ? `${label.slice(0, LABEL_CHARS - 1)}…` : label;
            } } },
          y: axis(title),
        },
        plugins: {
          tooltip: {
            callbacks: {
              title: (items) => [items[0]?.label, this.titles[items[0]?.dataIndex]].filter(Boolean),
              label: (ctx) => {
                const ds = ctx.dataset;
                const error = ds.errors?.[ctx.dataIndex];
                const spread = error === null || error === undefined ? '' : ` ± ${formatFigure(ds.name, error)}`;
                return `${ds.label}: ${formatFigure(ds.name, ds.data[ctx.dataIndex])}${spread}`;
              },
            },
          },
        },
      },
    });
  }

  /** @param {ReturnType<import('../lib/results.js').resultBars>} bars */
  update(bars) {
    const chart = this.chart;
    chart.data.labels = bars.labels;
    this.titles = bars.titles;
    resizeDatasets(chart, bars.datasets.length, () => ({ data: [], borderWidth: 1 }));
    let ours = 0;
    bars.datasets.forEach((d, k) => {
      const ds = chart.data.datasets[k];
      const fill = d.thesis ? THESIS : colour(ours++);
      Object.assign(ds, { label: d.label, name: d.name, data: d.values, errors: d.errors,
        backgroundColor: withAlpha(fill, d.thesis ? 0.55 : 0.8), borderColor: fill });
    });
    // Suggested, so the axis still ends on round ticks beyond the whiskers.
    chart.options.scales.y.suggestedMin = bars.range?.min;
    chart.options.scales.y.suggestedMax = bars.range?.max;
    const count = (pick) => bars.datasets.reduce((n, d) => n + d.values.filter((v, i) => v !== null && pick(d, i)).length, 0);
    const canvas = chart.canvas;
    canvas.dataset.points = String(count(() => true));
    canvas.dataset.whiskers = String(count((d, i) => d.errors?.[i] !== null && d.errors?.[i] !== undefined));
    canvas.dataset.thesis = String(count((d) => d.thesis));
    setEmpty(canvas, canvas.dataset.points === '0' ? 'No finished run among them' : '');
    chart.update('none');
  }
}
