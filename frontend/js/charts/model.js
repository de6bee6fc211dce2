// Chart 1 (and the input view of chart 2): the data and the model.
// D = 1: training points, the mixture's prediction, and each expert's local
// line over the region its gate covers (μ ± 2σ), one colour per expert.
// D ≥ 2: the inputs on two chosen dimensions with each gate's 1σ and 2σ ellipses.

import { axis, colour, withAlpha, resizeDatasets, recordPoints, setEmpty, thin } from './base.js';
import { linspace, expertSegments, predictionCurve, extent, niceRange } from '../lib/gaussian.js';
import { ellipsePoints, marginal2 } from '../lib/ellipse.js';

const FIXED = 2; // datasets before the per-expert ones: data, prediction (1-D) / inputs, (unused)

export class ModelChart {
  constructor(canvas, Chart) {
    this.chart = new Chart(canvas, {
      type: 'scatter',
      data: {
        datasets: [
          { label: 'Training data', data: [], pointRadius: 2, pointHoverRadius: 3, backgroundColor: 'rgba(91, 101, 119, 0.45)', borderWidth: 0, order: 3 },
          { label: 'Mixture prediction', data: [], showLine: true, borderColor: 'rgba(29, 36, 51, 0.75)', borderWidth: 1.5, pointRadius: 0, order: 2 },
        ],
      },
      options: {
        parsing: false,
        scales: { x: axis('x'), y: axis('y') },
        plugins: {
          legend: { labels: { filter: (item) => item.datasetIndex < FIXED && item.text !== '' } },
          tooltip: { filter: (item) => item.datasetIndex >= FIXED || item.datasetIndex === 0,
            callbacks: { label: (ctx) => `${ctx.dataset.label}: (${ctx.parsed.x.toPrecision(4)}, ${ctx.parsed.y.toPrecision(4)})` } },
        },
      },
    });
  }

  /**
   * @param {object|null} model  in original units (toOriginalUnits)
   * @param {{train?: {inputs, targets}, names?: {inputs, outputs}, dims: [i, j], output: number}} view
   */
  update(model, view) {
    const chart = this.chart;
    const D = model?.input_dim ?? view.train?.inputs?.[0]?.length ?? 1;
    const [i, j] = view.dims;
    const m = view.output ?? 0;
    const inputs = view.train?.inputs ?? [];
    const targets = view.train?.targets ?? [];
    const inputNames = view.names?.inputs ?? [];
    const outputNames = view.names?.outputs ?? [];
    const data = chart.data.datasets[0];
    const second = chart.data.datasets[1];

    if (D === 1) {
      chart.options.scales.x.title.text = inputNames[0] ?? 'x';
      chart.options.scales.y.title.text = outputNames[m] ?? 'y';
      data.label = 'Training data';
      data.data = thin(inputs.map((x, n) => ({ x: x[0], y: targets[n]?.[m] })).filter((p) => Number.isFinite(p.y)));
      second.label = 'Mixture prediction';
      // The y range of the data: a prediction extrapolated far outside every gate would squash it.
      if (data.data.length > 0) {
        const [ylo, yhi] = niceRange(extent(data.data.map((p) => p.y), 0.1));
        chart.options.scales.y.min = ylo;
        chart.options.scales.y.max = yhi;
      } else {
        chart.options.scales.y.min = undefined;
        chart.options.scales.y.max = undefined;
      }
      if (model) {
        const xs = inputs.map((x) => x[0]);
        for (const g of model.gates) xs.push(g.mean[0] - 2 * Math.sqrt(g.covariance[0][0]), g.mean[0] + 2 * Math.sqrt(g.covariance[0][0]));
        const [lo, hi] = extent(inputs.length ? inputs.map((x) => x[0]) : xs, 0.02);
        this.range = [lo, hi];
        second.data = predictionCurve(model, linspace(lo, hi, 400), { output: m });
        const segments = expertSegments(model, { k: 2, output: m });
        resizeDatasets(chart, segments.length, (k) => this.expertDataset(k), FIXED);
        segments.forEach((seg, k) => {
          const ds = chart.data.datasets[FIXED + k];
          ds.data = seg;
          ds.label = `Expert ${k + 1}`;
          ds.borderDash = [];
          ds.borderWidth = 3.5;
        });
        chart.options.scales.x.min = lo;
        chart.options.scales.x.max = hi;
      } else {
        second.data = [];
        resizeDatasets(chart, 0, () => ({}), FIXED);
        const [lo, hi] = extent(inputs.map((x) => x[0]), 0.02);
        this.range = [lo, hi];
        chart.options.scales.x.min = undefined;
        chart.options.scales.x.max = undefined;
      }
    } else {
      chart.options.scales.x.title.text = inputNames[i] ?? `input ${i}`;
      chart.options.scales.y.title.text = inputNames[j] ?? `input ${j}`;
      chart.options.scales.x.min = undefined;
      chart.options.scales.x.max = undefined;
      chart.options.scales.y.min = undefined;
      chart.options.scales.y.max = undefined;
      data.label = 'Inputs';
      data.data = thin(inputs.map((x) => ({ x: x[i], y: x[j] })));
      second.label = '';
      second.data = [];
      const gates = model?.gates ?? [];
      resizeDatasets(chart, 2 * gates.length, (k) => this.expertDataset(Math.floor(k / 2)), FIXED);
      gates.forEach((g, k) => {
        const { mean, cov } = marginal2(g.mean, g.covariance, i, j);
        const one = chart.data.datasets[FIXED + 2 * k];
        const two = chart.data.datasets[FIXED + 2 * k + 1];
        Object.assign(one, { label: `Gate ${k + 1} (1σ)`, data: ellipsePoints(mean, cov, 1, 72), borderDash: [] });
        Object.assign(two, { label: `Gate ${k + 1} (2σ)`, data: ellipsePoints(mean, cov, 2, 72), borderDash: [5, 4] });
        for (const ds of [one, two]) {
          ds.borderColor = colour(k);
          ds.borderWidth = 1.25;
        }
      });
    }
    const n = recordPoints(chart);
    setEmpty(chart.canvas, n === 0 ? 'Waiting for data…' : '');
    chart.update('none');
  }

  expertDataset(k) {
    return { label: `Expert ${k + 1}`, data: [], showLine: true, borderColor: colour(k), backgroundColor: withAlpha(colour(k), 0.8),
      borderWidth: 3.5, borderCapStyle: 'round', pointRadius: 0, order: 0 };
  }
}
