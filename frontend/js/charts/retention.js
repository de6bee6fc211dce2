// Chart 6: retention — R[t][i], the RMSE on day i's test rows after day t (after its night when the
// method sleeps; retention.csv, once the run has finished): one line per day i over t, its first point
// R[i][i] (the day when it was new, what `learning` averages) drawn as a diamond, so a line's rise is
// what `bwt` measures.

import { axis, colour, resizeDatasets, recordPoints, setEmpty } from './base.js';
import { retentionSeries, retentionAxis } from '../lib/curves.js';

const NOTE = 'One line per day i: its RMSE R[t][i] after each later day t; the diamond is R[i][i], the day when it was new. A rising line is forgetting (bwt).';
const ONE_DAY_NOTE = 'One day: only R[1][1], the day’s RMSE when it was learned (bwt needs two days).';

export class RetentionChart {
  constructor(canvas, Chart) {
    this.note = canvas.closest('.chart-card')?.querySelector('.legend-note') ?? null;
    this.chart = new Chart(canvas, {
      type: 'scatter',
      data: { datasets: [] },
      options: {
        parsing: false,
        scales: {
          x: axis('after day t', { ticks: { stepSize: 1, precision: 0 } }),
          y: axis('RMSE on day i’s test rows', { beginAtZero: true }),
        },
        plugins: { tooltip: { callbacks: { label: (ctx) => `${ctx.dataset.label}: RMSE ${ctx.parsed.y.toPrecision(4)} after day ${ctx.parsed.x}` } } },
      },
    });
  }

  /** @param {object[]|null} rows retention.csv rows, null while the run has not finished */
  update(rows, trial, { status } = {}) {
    const chart = this.chart;
    const series = rows ? retentionSeries(rows, trial) : [];
    resizeDatasets(chart, series.length, () => ({ data: [], showLine: true, borderWidth: 2 }));
    series.forEach((s, k) => {
      const ds = chart.data.datasets[k];
      const learned = s.points.map((p) => p.x === s.region);
      ds.label = `day ${s.region}`;
      ds.data = s.points;
      ds.borderColor = colour(k);
      ds.backgroundColor = colour(k);
      ds.pointStyle = learned.map((first) => (first ? 'rectRot' : 'circle'));
      ds.pointRadius = learned.map((first) => (first ? 5 : 3));
    });
    const range = retentionAxis(series) ?? { min: 0.5, max: 1.5, days: 0 };
    chart.options.scales.x.min = range.min;
    chart.options.scales.x.max = range.max;
    if (this.note) {
      this.note.hidden = range.days === 0;
      this.note.textContent = range.days === 1 ? ONE_DAY_NOTE : NOTE;
    }
    const n = recordPoints(chart);
    setEmpty(chart.canvas, n > 0 ? ''
      : rows ? 'No retention rows (no day had test rows of its own)'
        : status === 'finished' ? 'Loading…' : 'Available when the run has finished');
    chart.update('none');
  }
}
