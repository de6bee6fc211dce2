// Ellipses of 2-D Gaussians: the k-σ contour {x : (x−μ)ᵀ Σ⁻¹ (x−μ) = k²}.
// Pure functions (unit tested).

/**
 * Eigen-decomposition of a symmetric 2×2 matrix [[a, b], [b, c]]:
 * {values: [λ1 ≥ λ2], angle} where angle is the direction of λ1's eigenvector.
 */
export function eigen2x2(cov) {
  const a = cov[0][0];
  const b = (cov[0][1] + cov[1][0]) / 2;
  const c = cov[1][1];
  const mid = (a + c) / 2;
  const radius = Math.hypot((a - c) / 2, b);
  const angle = 0.5 * Math.atan2(2 * b, a - c);
  return { values: [mid + radius, mid - radius], angle };
}

/**
 * n + 1 points (closed: the last equals the first) on the k-σ ellipse of
 * N(mean, cov) with mean = [mx, my] and cov a 2×2 list of rows.
 * A slightly negative eigenvalue (rounding) is treated as 0.
 */
export function ellipsePoints(mean, cov, k = 1, n = 64) {
  const { values, angle } = eigen2x2(cov);
  const r1 = k * Math.sqrt(Math.max(values[0], 0));
  const r2 = k * Math.sqrt(Math.max(values[1], 0));
  const cos = Math.cos(angle), sin = Math.sin(angle);
  const points = [];
  for (let i = 0; i <= n; i++) {
    const t = i === n ? 0 : (2 * Math.PI * i) / n;
    const u = r1 * Math.cos(t), v = r2 * Math.sin(t);
    points.push({ x: mean[0] + cos * u - sin * v, y: mean[1] + sin * u + cos * v });
  }
  return points;
}

/** The marginal of N(mean, cov) on inputs i and j: {mean: [μi, μj], cov: 2×2}. */
export function marginal2(mean, cov, i, j) {
  return {
    mean: [mean[i], mean[j]],
    cov: [
      [cov[i][i], cov[i][j]],
      [cov[j][i], cov[j][j]],
    ],
  };
}

/** (x−μ)ᵀ Σ⁻¹ (x−μ) for 2-D points (used by tests to check contours). */
export function mahalanobis2(point, mean, cov) {
  const dx = point.x - mean[0], dy = point.y - mean[1];
  const a = cov[0][0], b = cov[0][1], c = cov[1][1];
  const det = a * c - b * b;
  return (c * dx * dx - 2 * b * dx * dy + a * dy * dy) / det;
}
