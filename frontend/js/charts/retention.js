// Chart 6: retention — the RMSE on each earlier day's region after each
// night (retention.csv, once the run has finished), one line per region day.

import { axis, colour, resizeDatasets, recordPoints, setEmpty } from './base.js';
import { retentionSeries } from '../lib/curves.js';

export class RetentionChart {
  constructor(canvas, Chart) {
    this.chart = new Chart(canvas, {
      type: 'scatter',
      data: { datasets: [] },
      options: {
        parsing: false,
        scales: {
          x: axis('after night of day', { ticks: { stepSize: 1, precision: 0 } }),
          y: axis('RMSE on the region of day', { beginAtZero: true }),
        },
        plugins: { tooltip: { callbacks: { label: (ctx) => `${ctx.dataset.label}: RMSE ${ctx.parsed.y.toPrecision(4)} after day ${ctx.parsed.x}` } } },
      },
    });
  }

  /** @param {object[]|null} rows retention.csv rows, null while the run has not finished */
  update(rows, trial, { status } = {}) {
    const chart = this.chart;
    const series = rows ? retentionSeries(rows, trial) : [];
    resizeDatasets(chart, series.length, (k) => ({ data: [], showLine: true, pointRadius: 3, borderWidth: 2, borderColor: colour(k), backgroundColor: colour(k) }));
    series.forEach((s, k) => {
      const ds = chart.data.datasets[k];
      ds.label = `day ${s.region}`;
      ds.data = s.points;
      ds.borderColor = colour(k);
      ds.backgroundColor = colour(k);
    });
    const days = Math.max(1, ...series.flatMap((s) => s.points.map((p) => p.x)));
    chart.options.scales.x.min = 0.5;
    chart.options.scales.x.max = days + 0.5;
    const n = recordPoints(chart);
    setEmpty(chart.canvas, n > 0 ? ''
      : rows ? 'No retention rows (one day, or method em)'
        : status === 'finished' ? 'Loading…' : 'Available when the run has finished');
    chart.update('none');
  }
}
