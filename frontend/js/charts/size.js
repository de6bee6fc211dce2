// Chart 5: model size (number of experts) at the end of each day, the
// selected trial against the mean over trials.

import { axis, recordPoints, setEmpty, ACCENT, MUTED } from './base.js';
import { sizeByDay, meanSeries } from '../lib/curves.js';

export class SizeChart {
  constructor(canvas, Chart) {
    this.chart = new Chart(canvas, {
      type: 'scatter',
      data: {
        datasets: [
          { label: 'Selected trial', data: [], showLine: true, borderColor: ACCENT, backgroundColor: ACCENT, pointRadius: 3.5, borderWidth: 2 },
          { label: 'Mean over trials', data: [], showLine: true, borderColor: MUTED, backgroundColor: MUTED, borderDash: [5, 4], pointRadius: 2, borderWidth: 1.5 },
        ],
      },
      options: {
        parsing: false,
        scales: {
          x: axis('day', { ticks: { stepSize: 1, precision: 0 } }),
          y: axis('experts', { beginAtZero: true, ticks: { precision: 0 } }),
        },
        plugins: { tooltip: { callbacks: { label: (ctx) => `${ctx.dataset.label}: ${ctx.parsed.y.toFixed(ctx.datasetIndex === 1 ? 1 : 0)} experts after day ${ctx.parsed.x}` } } },
      },
    });
  }

  update(store, trial) {
    const chart = this.chart;
    const [main, mean] = chart.data.datasets;
    main.label = `Trial ${trial}`;
    main.data = sizeByDay(store.points(trial));
    const trials = store.trials();
    mean.data = trials.length > 1 ? meanSeries(trials.map((t) => sizeByDay(store.points(t)))) : [];
    const days = Math.max(1, ...main.data.map((p) => p.x), ...mean.data.map((p) => p.x));
    chart.options.scales.x.min = 0.5;
    chart.options.scales.x.max = days + 0.5;
    const n = recordPoints(chart);
    setEmpty(chart.canvas, n === 0 ? 'Waiting for the first day…' : '');
    chart.update('none');
  }
}
