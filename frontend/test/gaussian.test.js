import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  linspace, normal1d, logNormal1d, logSumExp, cholesky, gaussian, gatingWeights, prepareModel, predict,
  gateCurves, expertSegments, predictionCurve, toOriginalUnits, extent, niceRange,
} from '../js/lib/gaussian.js';

const close = (a, b, tol = 1e-9) => assert.ok(Math.abs(a - b) <= tol * Math.max(1, Math.abs(b)), `${a} != ${b}`);

const twoExperts = {
  input_dim: 1, output_dim: 1, day: 1,
  gates: [
    { alpha: 0.25, mean: [-1], covariance: [[0.04]], age: 1, swa: 0 },
    { alpha: 0.75, mean: [2], covariance: [[0.25]], age: 1, swa: 0 },
  ],
  experts: [
    { beta: [[1], [0.5]], variance: 0.1 },
    { beta: [[-2], [3]], variance: 0.1 },
  ],
};

test('linspace includes both ends', () => {
  assert.deepEqual(linspace(0, 1, 5), [0, 0.25, 0.5, 0.75, 1]);
  assert.deepEqual(linspace(2, 2, 1), [2]);
});

test('normal density and log-sum-exp', () => {
  close(normal1d(0, 0, 1), 1 / Math.sqrt(2 * Math.PI));
  close(normal1d(1, 1, 4), 1 / Math.sqrt(2 * Math.PI * 4));
  close(logNormal1d(3, 1, 2), -0.5 * (Math.log(2 * Math.PI * 2) + 4 / 2));
  close(logSumExp([-1000, -1000]), -1000 + Math.log(2));
  assert.equal(logSumExp([]), -Infinity);
  // The far tail stays finite in log space where the density underflows.
  assert.equal(normal1d(100, 0, 0.001), 0);
  assert.ok(Number.isFinite(logNormal1d(100, 0, 0.001)));
});

test('Cholesky and the multivariate log density', () => {
  const cov = [[4, 2], [2, 3]];
  const L = cholesky(cov);
  close(L[0][0], 2); close(L[1][0], 1); close(L[1][1], Math.sqrt(2)); assert.equal(L[0][1], 0);
  assert.equal(cholesky([[1, 2], [2, 1]]), null);
  const g = gaussian([1, -1], cov);
  // Closed form: det = 8, Σ⁻¹ = [[3, −2], [−2, 4]] / 8.
  const d = [0.5, 0.25];
  const q = (3 * d[0] * d[0] - 4 * d[0] * d[1] + 4 * d[1] * d[1]) / 8;
  close(g.logpdf([1.5, -0.75]), -Math.log(2 * Math.PI) - 0.5 * Math.log(8) - 0.5 * q);
  // 1-D agrees with the scalar density.
  close(gaussian([2], [[0.25]]).logpdf([2.3]), logNormal1d(2.3, 2, 0.25));
});

test('gating weights sum to one and follow α p(x)', () => {
  const prepared = prepareModel(twoExperts);
  for (const x of [-3, -1, 0.3, 2, 50]) {
    const g = gatingWeights(prepared, [x]);
    close(g[0] + g[1], 1);
  }
  const x = 0.5;
  const a = 0.25 * normal1d(x, -1, 0.04), b = 0.75 * normal1d(x, 2, 0.25);
  close(gatingWeights(prepared, [x])[0], a / (a + b));
  // Far away the ratio still comes out of log space (no 0/0).
  const far = gatingWeights(prepared, [1000]);
  assert.ok(far.every(Number.isFinite));
});

test('predict mixes the local lines by the gating', () => {
  const [y] = predict(twoExperts, [[-1]]);
  close(y[0], 1 * -1 + 0.5, 1e-6); // gate 0 dominates at its mean
  const x = 0.5;
  const g = gatingWeights(prepareModel(twoExperts), [x]);
  close(predict(twoExperts, [[x]])[0][0], g[0] * (x + 0.5) + g[1] * (-2 * x + 3));
  const curve = predictionCurve(twoExperts, [0, 0.5]);
  close(curve[1].y, g[0] * (x + 0.5) + g[1] * (-2 * x + 3));
});

test('gating Gaussians are α N(x; μ, Σ) on the grid', () => {
  const xs = [-1, 0, 2];
  const curves = gateCurves(twoExperts, xs);
  assert.equal(curves.length, 2);
  close(curves[0][0].y, 0.25 * normal1d(-1, -1, 0.04));
  close(curves[1][2].y, 0.75 * normal1d(2, 2, 0.25));
  assert.deepEqual(curves[1].map((p) => p.x), xs);
  // Each curve integrates to its α.
  const grid = linspace(-6, 8, 4001);
  const h = grid[1] - grid[0];
  const [c0, c1] = gateCurves(twoExperts, grid);
  close(c0.reduce((s, p) => s + p.y, 0) * h, 0.25, 1e-6);
  close(c1.reduce((s, p) => s + p.y, 0) * h, 0.75, 1e-6);
});

test('expert segments cover μ ± 2σ', () => {
  const [s0, s1] = expertSegments(twoExperts);
  close(s0[0].x, -1.4); close(s0[1].x, -0.6);
  close(s0[0].y, -1.4 + 0.5); close(s0[1].y, -0.6 + 0.5);
  close(s1[0].x, 1); close(s1[1].x, 3);
  close(s1[1].y, -2 * 3 + 3);
  const [w] = expertSegments(twoExperts, { k: 1 });
  close(w[1].x, -0.8);
});

test('standardized models are mapped back to original units', () => {
  const z = {
    input_dim: 1, output_dim: 1, day: 1,
    gates: [{ alpha: 1, mean: [0.5], covariance: [[0.09]], age: 1, swa: 0 }],
    experts: [{ beta: [[2], [0.1]], variance: 0.01 }],
    standardize: { input_mean: [10], input_std: [4], output_mean: [-3], output_std: [5] },
  };
  const o = toOriginalUnits(z);
  close(o.gates[0].mean[0], 12);
  close(o.gates[0].covariance[0][0], 0.09 * 16);
  // y = 5 (2 (x − 10)/4 + 0.1) − 3 = 2.5 x − 25 + 0.5 − 3
  close(o.experts[0].beta[0][0], 2.5);
  close(o.experts[0].beta[1][0], -27.5);
  close(o.experts[0].variance, 0.25);
  close(predict(z, [[14]])[0][0], 2.5 * 14 - 27.5);
  assert.equal(z.gates[0].mean[0], 0.5, 'the input is untouched');
});

test('extent pads and survives degenerate input', () => {
  assert.deepEqual(extent([1, 3], 0.5), [0, 4]);
  assert.deepEqual(extent([2, 2]), [1, 3]);
  assert.deepEqual(extent([]), [0, 1]);
  assert.deepEqual(extent([NaN, 1, Infinity, 5]), [1, 5]);
});

test('niceRange rounds out to a round step', () => {
  assert.deepEqual(niceRange([-2.27, 2.19]), [-2.5, 2.5]);
  assert.deepEqual(niceRange([0.3, 9.6]), [0, 10]);
  assert.deepEqual(niceRange([3, 3]), [3, 3]);
});
