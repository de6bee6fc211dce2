// Compare: one curve per selected run (its chosen trial) for a metric, overlaid.

import { axis, colour, resizeDatasets, recordPoints, setEmpty, thin } from './base.js';
import { metricSeries } from '../lib/curves.js';

export class CompareChart {
  constructor(canvas, Chart, metric, title) {
    this.metric = metric;
    this.chart = new Chart(canvas, {
      type: 'scatter',
      data: { datasets: [] },
      options: {
        parsing: false,
        scales: { x: axis('step'), y: axis(title) },
        interaction: { mode: 'nearest', intersect: false },
        plugins: { tooltip: { callbacks: { label: (ctx) => `${ctx.dataset.label}: ${ctx.parsed.y.toPrecision(5)} at step ${ctx.parsed.x}` } } },
      },
    });
  }

  /** @param {{id, label, store, trial}[]} runs */
  update(runs) {
    const chart = this.chart;
    resizeDatasets(chart, runs.length, () => ({ data: [], showLine: true, pointRadius: 0, borderWidth: 2 }));
    runs.forEach((run, k) => {
      const ds = chart.data.datasets[k];
      ds.label = run.label;
      ds.borderColor = colour(k);
      ds.backgroundColor = colour(k);
      ds.data = thin(metricSeries(run.store.points(run.trial), this.metric));
    });
    const n = recordPoints(chart);
    setEmpty(chart.canvas, n === 0 ? 'Tick two or more runs and press Compare' : '');
    chart.update('none');
  }
}
