// Chart 3: test log likelihood per step, with day boundaries and rejected nights.
import { CurveChart } from './curve-chart.js';

export class LikelihoodChart extends CurveChart {
  constructor(canvas, Chart) {
    super(canvas, Chart, 'll', 'test log likelihood');
  }
}
