// Chart 1, beneath the model: the gating Gaussians α_j N(x; μ_j, Σ_j), one
// colour per expert, on the model chart's x range. For D ≥ 2 the marginals
// along the first chosen input.

import { axis, colour, withAlpha, resizeDatasets, recordPoints, setEmpty } from './base.js';
import { linspace, gateCurves, extent } from '../lib/gaussian.js';

export class GatesChart {
  constructor(canvas, Chart) {
    this.chart = new Chart(canvas, {
      type: 'scatter',
      data: { datasets: [] },
      options: {
        parsing: false,
        scales: { x: axis('x'), y: axis('α N(x; μ, Σ)', { beginAtZero: true }) },
        plugins: { legend: { display: false },
          tooltip: { callbacks: { label: (ctx) => `${ctx.dataset.label}: ${ctx.parsed.y.toPrecision(3)}` } } },
      },
    });
  }

  /**
   * @param {object|null} model in original units
   * @param {{dims, range?: [lo, hi], names, logScale?: boolean}} view  logScale shows gates whose α has
   *   decayed to almost nothing (older days' experts), down to 1e-12 of the highest peak
   */
  update(model, view) {
    const chart = this.chart;
    const gates = model?.gates ?? [];
    const dim = view.dims?.[0] ?? 0;
    chart.options.scales.x.title.text = view.names?.inputs?.[dim] ?? 'x';
    let range = model?.input_dim === 1 ? view.range : null;
    if (!range && gates.length > 0) {
      range = extent(gates.flatMap((g) => {
        const sd = Math.sqrt(g.covariance[dim][dim]);
        return [g.mean[dim] - 3 * sd, g.mean[dim] + 3 * sd];
      }));
    }
    resizeDatasets(chart, gates.length, (k) => ({
      label: `Gate ${k + 1}`, data: [], showLine: true, borderColor: colour(k), backgroundColor: withAlpha(colour(k), 0.14),
      fill: 'origin', pointRadius: 0, borderWidth: 1.5,
    }));
    if (gates.length > 0 && range) {
      // A grid fine enough for the narrowest gate to show its peak.
      const narrowest = Math.min(...gates.map((g) => Math.sqrt(g.covariance[dim][dim])));
      const n = Math.min(2000, Math.max(300, Math.ceil(((range[1] - range[0]) / narrowest) * 6)));
      const xs = linspace(range[0], range[1], n);
      for (const g of gates) xs.push(g.mean[dim]);
      xs.sort((a, b) => a - b);
      const curves = gateCurves(model, xs, dim);
      curves.forEach((curve, k) => {
        const ds = chart.data.datasets[k];
        ds.data = curve;
        ds.borderColor = colour(k);
        ds.backgroundColor = withAlpha(colour(k), 0.14);
        ds.label = `Gate ${k + 1} (α = ${gates[k].alpha.toPrecision(3)})`;
      });
      chart.options.scales.x.min = range[0];
      chart.options.scales.x.max = range[1];
    }
    const log = Boolean(view.logScale) && gates.length > 0;
    if (log) {
      let peak = 0;
      for (const ds of chart.data.datasets) for (const p of ds.data) if (p.y > peak) peak = p.y;
      const floor = peak > 0 ? peak * 1e-12 : 1e-300;
      for (const ds of chart.data.datasets) {
        ds.data = ds.data.map((p) => ({ x: p.x, y: Math.max(p.y, floor) }));
        ds.fill = false;
      }
      chart.options.scales.y.min = floor;
    } else {
      for (const ds of chart.data.datasets) ds.fill = 'origin';
      chart.options.scales.y.min = undefined;
    }
    chart.options.scales.y.type = log ? 'logarithmic' : 'linear';
    chart.options.scales.y.beginAtZero = !log;
    const points = recordPoints(chart);
    setEmpty(chart.canvas, points === 0 ? 'No gates yet' : '');
    chart.update('none');
  }
}
