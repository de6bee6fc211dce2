import { test } from 'node:test';
import assert from 'node:assert/strict';
import { ellipsePoints, eigen2x2, marginal2, mahalanobis2 } from '../js/lib/ellipse.js';

const close = (a, b, tol = 1e-9) => assert.ok(Math.abs(a - b) <= tol, `${a} != ${b}`);

test('eigen-decomposition of a 2×2 covariance', () => {
  const { values, angle } = eigen2x2([[2, 1], [1, 2]]);
  close(values[0], 3); close(values[1], 1); close(angle, Math.PI / 4);
  const diag = eigen2x2([[1, 0], [0, 4]]);
  close(diag.values[0], 4); close(Math.abs(diag.angle), Math.PI / 2);
});

test('ellipse points lie on the k-σ contour and close', () => {
  for (const cov of [[[1, 0], [0, 1]], [[4, 0], [0, 0.25]], [[2, 1.2], [1.2, 1]], [[0.001, -0.0005], [-0.0005, 0.002]]]) {
    for (const k of [1, 2]) {
      const mean = [3, -2];
      const pts = ellipsePoints(mean, cov, k, 48);
      assert.equal(pts.length, 49);
      assert.deepEqual(pts[0], pts[48]);
      for (const p of pts) close(mahalanobis2(p, mean, cov), k * k, 1e-8);
    }
  }
});

test('axis-aligned ellipse reaches μ ± kσ on its axes', () => {
  const pts = ellipsePoints([0, 0], [[4, 0], [0, 1]], 2, 4);
  close(pts[0].x, 4); close(pts[0].y, 0);
  close(pts[1].x, 0); close(Math.abs(pts[1].y), 2);
});

test('degenerate covariance gives a segment, not NaN', () => {
  const pts = ellipsePoints([0, 0], [[1, 1], [1, 1 - 1e-17]], 1, 8);
  for (const p of pts) assert.ok(Number.isFinite(p.x) && Number.isFinite(p.y));
});

test('marginal picks the two inputs', () => {
  const m = marginal2([1, 2, 3], [[1, 0.1, 0.2], [0.1, 2, 0.3], [0.2, 0.3, 3]], 2, 0);
  assert.deepEqual(m.mean, [3, 1]);
  assert.deepEqual(m.cov, [[3, 0.2], [0.2, 1]]);
});
