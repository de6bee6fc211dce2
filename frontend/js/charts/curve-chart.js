// The per-step curve charts (test log likelihood, RMSE): the selected trial's
// curve over its steps (wake epochs, prune, every EM iteration, validation),
// the other trials faint behind it, day boundaries as dashed lines,
// rejected nights (validate rows with accepted 0) as red triangles and kept
// ones as small rings; hovering a night shows what its validation compared.

import { axis, dayLines, recordPoints, setEmpty, thin, ACCENT, DANGER } from './base.js';
import { metricSeries, dayBoundaries, rejectedNights, curveTooltip } from '../lib/curves.js';

const MAX_OTHER_TRIALS = 24;
const OWN_DATASETS = 3;  // the selected trial, rejected nights, kept nights; the other trials follow

export class CurveChart {
  /** @param {'ll'|'rmse'} metric */
  constructor(canvas, Chart, metric, title) {
    this.metric = metric;
    this.chart = new Chart(canvas, {
      type: 'scatter',
      data: {
        datasets: [
          { label: 'Selected trial', data: [], showLine: true, borderColor: ACCENT, borderWidth: 2, pointRadius: 0, pointHitRadius: 4, order: 1 },
          { label: 'Rejected night', data: [], pointStyle: 'triangle', pointRadius: 6, pointHoverRadius: 7, backgroundColor: DANGER, borderColor: '#fff', borderWidth: 1, order: 0 },
          { label: 'Kept night', data: [], pointRadius: 3, pointHoverRadius: 5, backgroundColor: '#fff', borderColor: ACCENT, borderWidth: 1.5, order: 0 },
        ],
      },
      plugins: [dayLines],
      options: {
        parsing: false,
        scales: { x: axis('step (wake epochs, prune, EM iterations, validation)'), y: axis(title) },
        interaction: { mode: 'nearest', intersect: false },
        plugins: {
          dayLines: { lines: [] },
          legend: { labels: { filter: (item, data) => item.datasetIndex < OWN_DATASETS && data.datasets[item.datasetIndex].data.length > 0 } },
          tooltip: {
            filter: (item) => item.datasetIndex < OWN_DATASETS,
            callbacks: { label: (ctx) => curveTooltip(ctx.dataset.label, ctx.parsed.y, ctx.raw.point) },
          },
        },
      },
    });
  }

  /**
   * @param {import('../lib/curves.js').CurveStore} store
   * @param {number} trial the selected trial
   */
  update(store, trial, { logScale = false } = {}) {
    const chart = this.chart;
    const metric = this.metric;
    const points = store.points(trial);
    const [main, rejected, kept] = chart.data.datasets;
    main.label = `Trial ${trial}`;
    main.data = thin(points.filter((p) => Number.isFinite(p[metric])).map((p) => ({ x: p.step, y: p[metric], point: p })));
    rejected.data = rejectedNights(points, metric).filter((r) => r.y !== null)
      .map((r) => ({ x: r.x, y: r.y, point: points.find((p) => p.step === r.x) }));
    kept.data = points.filter((p) => p.phase === 'validate' && p.accepted === 1 && Number.isFinite(p[metric]))
      .map((p) => ({ x: p.step, y: p[metric], point: p }));
    const others = store.trials().filter((t) => t !== trial).slice(0, MAX_OTHER_TRIALS);
    while (chart.data.datasets.length > OWN_DATASETS + others.length) chart.data.datasets.pop();
    others.forEach((t, k) => {
      let ds = chart.data.datasets[OWN_DATASETS + k];
      if (!ds) {
        ds = { data: [], showLine: true, borderColor: 'rgba(91, 101, 119, 0.22)', borderWidth: 1, pointRadius: 0, order: 5 };
        chart.data.datasets.push(ds);
      }
      ds.label = `Trial ${t}`;
      ds.data = thin(metricSeries(store.points(t), metric), 1500);
    });
    chart.options.plugins.dayLines.lines = dayBoundaries(points).map((b) => ({ x: b.x, label: `day ${b.day}` }));
    const wantLog = logScale && main.data.every((p) => p.y > 0);
    chart.options.scales.y.type = wantLog ? 'logarithmic' : 'linear';
    const n = recordPoints(chart);
    setEmpty(chart.canvas, n === 0 ? 'Waiting for curve points…' : '');
    chart.update('none');
  }
}
