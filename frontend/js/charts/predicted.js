// Chart 2, for every input size: predicted against actual on the test points
// for a chosen output, with the diagonal y = x.

import { axis, recordPoints, setEmpty, thin, ACCENT } from './base.js';
import { extent } from '../lib/gaussian.js';

export class PredictedChart {
  constructor(canvas, Chart) {
    this.chart = new Chart(canvas, {
      type: 'scatter',
      data: {
        datasets: [
          { label: 'y = x', data: [], showLine: true, borderColor: '#98a2b3', borderDash: [4, 4], pointRadius: 0, borderWidth: 1 },
          { label: 'Test points', data: [], pointRadius: 2.5, backgroundColor: 'rgba(37, 99, 235, 0.55)', borderWidth: 0 },
        ],
      },
      options: {
        parsing: false,
        scales: { x: axis('actual'), y: axis('predicted') },
        plugins: { legend: { display: false },
          tooltip: { callbacks: { label: (ctx) => `actual ${ctx.parsed.x.toPrecision(4)}, predicted ${ctx.parsed.y.toPrecision(4)}` } } },
      },
    });
    this.chart.data.datasets[1].backgroundColor = ACCENT;
  }

  /** @param {number[]} actual @param {number[]} predicted @param {string} name the output's name */
  update(actual, predicted, name = 'y') {
    const chart = this.chart;
    const points = [];
    for (let n = 0; n < Math.min(actual.length, predicted.length); n++) {
      if (Number.isFinite(actual[n]) && Number.isFinite(predicted[n])) points.push({ x: actual[n], y: predicted[n] });
    }
    chart.data.datasets[1].data = thin(points, 3000);
    const [lo, hi] = extent([...points.map((p) => p.x), ...points.map((p) => p.y)], 0.03);
    chart.data.datasets[0].data = points.length ? [{ x: lo, y: lo }, { x: hi, y: hi }] : [];
    chart.options.scales.x.title.text = `actual ${name}`;
    chart.options.scales.y.title.text = `predicted ${name}`;
    const n = recordPoints(chart);
    setEmpty(chart.canvas, n === 0 ? 'Waiting for a model…' : '');
    chart.update('none');
  }
}
