// Chart 4: test RMSE per step, with day boundaries and rejected nights.
import { CurveChart } from './curve-chart.js';

export class RmseChart extends CurveChart {
  constructor(canvas, Chart) {
    super(canvas, Chart, 'rmse', 'test RMSE');
  }
}
