// The selected run's charts (index.html's chart cards), created once Chart.js has loaded and
// updated in place by RunView.

import { CurveStore } from './lib/curves.js';
import { ModelChart } from './charts/model.js';
import { GatesChart } from './charts/gates.js';
import { PredictedChart } from './charts/predicted.js';
import { LikelihoodChart } from './charts/ll.js';
import { RmseChart } from './charts/rmse.js';
import { SizeChart } from './charts/size.js';
import { RetentionChart } from './charts/retention.js';

const $ = (id) => document.getElementById(id);

export class RunCharts {
  constructor(Chart) {
    this.modelChart = new ModelChart($('chart-model'), Chart);
    this.gatesChart = new GatesChart($('chart-gates'), Chart);
    this.predictedChart = new PredictedChart($('chart-predicted'), Chart);
    this.llChart = new LikelihoodChart($('chart-ll'), Chart);
    this.rmseChart = new RmseChart($('chart-rmse'), Chart);
    this.sizeChart = new SizeChart($('chart-size'), Chart);
    this.retentionChart = new RetentionChart($('chart-retention'), Chart);
  }

  /** Every chart empty (no run selected). */
  clear() {
    this.curves(new CurveStore(), 0, { rmseLog: false });
    this.model(null, null, { dims: [0, 1], output: 0, gatesLog: false });
    this.predicted([], []);
    this.retention(null, 0, undefined);
  }

  /** The curves of `trial`: log likelihood, RMSE (optionally on a log scale) and model size. */
  curves(store, trial, { rmseLog }) {
    this.llChart.update(store, trial);
    this.rmseChart.update(store, trial, { logScale: rmseLog });
    this.sizeChart.update(store, trial);
  }

  /** A model (in original units, or null) over the dataset points `data` (or null), on inputs `dims`. */
  model(model, data, { dims, output, gatesLog }) {
    const view = { train: data?.train, names: data ? { inputs: data.inputNames, outputs: data.outputNames } : undefined, dims, output };
    this.modelChart.update(model, view);
    this.gatesChart.update(model, { ...view, range: this.modelChart.range, logScale: gatesLog });
  }

  predicted(actual, predicted, name) {
    this.predictedChart.update(actual, predicted, name);
  }

  retention(rows, trial, status) {
    this.retentionChart.update(rows, trial, { status });
  }
}
