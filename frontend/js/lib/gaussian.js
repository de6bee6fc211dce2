// The mixture of docs/design.md §2 evaluated in the browser: Gaussian densities in
// log space, the gating, the mixture's prediction, each expert's local line and
// the gating Gaussians of a 1-D model. Models are model.json documents:
//   {input_dim, output_dim, day, gates: [{alpha, mean, covariance, age, swa}],
//    experts: [{beta, variance}], standardize?: {input_mean, input_std, output_mean, output_std}}
// with beta a (D+1)×M list of rows (inputs, then the bias). Pure functions.

const LOG_2PI = Math.log(2 * Math.PI);

/** n evenly spaced numbers from a to b inclusive (n ≥ 2; n = 1 gives [a]). */
export function linspace(a, b, n) {
  if (n <= 1) return [a];
  const step = (b - a) / (n - 1);
  return Array.from({ length: n }, (_, i) => (i === n - 1 ? b : a + i * step));
}

/** log N(x; mean, variance) for scalars. */
export function logNormal1d(x, mean, variance) {
  const d = x - mean;
  return -0.5 * (LOG_2PI + Math.log(variance) + (d * d) / variance);
}

/** N(x; mean, variance) for scalars. */
export function normal1d(x, mean, variance) {
  return Math.exp(logNormal1d(x, mean, variance));
}

/** log Σ exp(v) without overflow; −Infinity for an empty list or all −Infinity. */
export function logSumExp(values) {
  let max = -Infinity;
  for (const v of values) if (v > max) max = v;
  if (max === -Infinity) return -Infinity;
  let sum = 0;
  for (const v of values) sum += Math.exp(v - max);
  return max + Math.log(sum);
}

/** The lower Cholesky factor of a symmetric positive definite matrix (list of rows); null when it is not. */
export function cholesky(matrix) {
  const n = matrix.length;
  const L = Array.from({ length: n }, () => new Array(n).fill(0));
  for (let i = 0; i < n; i++) {
    for (let j = 0; j <= i; j++) {
      let sum = matrix[i][j];
      for (let k = 0; k < j; k++) sum -= L[i][k] * L[j][k];
      if (i === j) {
        if (!(sum > 0)) return null;
        L[i][i] = Math.sqrt(sum);
      } else {
        L[i][j] = sum / L[j][j];
      }
    }
  }
  return L;
}

/**
 * A Gaussian prepared for repeated log-density evaluation: {logpdf(x)}.
 * A covariance that is not positive definite gets a small ridge, as the backend does.
 */
export function gaussian(mean, covariance) {
  const n = mean.length;
  let L = cholesky(covariance);
  for (let ridge = 1e-12; !L && ridge < 1e6; ridge *= 100) {
    L = cholesky(covariance.map((row, i) => row.map((v, j) => (i === j ? v + ridge : v))));
  }
  if (!L) return { logpdf: () => -Infinity };
  let logDet = 0;
  for (let i = 0; i < n; i++) logDet += 2 * Math.log(L[i][i]);
  const constant = -0.5 * (n * LOG_2PI + logDet);
  const z = new Array(n);
  return {
    logpdf(x) {
      // Solve L z = x − μ by forward substitution; the Mahalanobis distance is |z|².
      let q = 0;
      for (let i = 0; i < n; i++) {
        let s = x[i] - mean[i];
        for (let k = 0; k < i; k++) s -= L[i][k] * z[k];
        z[i] = s / L[i][i];
        q += z[i] * z[i];
      }
      return constant - 0.5 * q;
    },
  };
}

/**
 * The model in the data's original units. A model learnt with `standardize`
 * lives in z units; the gating is unchanged by the affine map, and gates and
 * expert lines are mapped back:
 *   μ' = m + s∘μ,  Σ' = S Σ S,
 *   β'_d = s_y β_d / s_d,  β'_bias = s_y (β_bias − Σ_d β_d m_d / s_d) + m_y,
 *   σ'² = σ² s_y² (per output; the first output's for the scalar `variance`).
 * Returns {input_dim, output_dim, day, gates, experts} (a copy; the input is untouched).
 */
export function toOriginalUnits(model) {
  const D = model.input_dim;
  const M = model.output_dim;
  const st = model.standardize;
  const gates = model.gates.map((g) => ({
    alpha: g.alpha,
    mean: g.mean.slice(),
    covariance: g.covariance.map((row) => row.slice()),
    age: g.age,
    swa: g.swa,
  }));
  const experts = model.experts.map((e) => ({
    beta: e.beta.map((row) => row.slice()),
    variance: e.variance,
    variances: new Array(M).fill(e.variance),
  }));
  const out = { input_dim: D, output_dim: M, day: model.day, gates, experts };
  if (!st) return out;
  const mx = st.input_mean, sx = st.input_std, my = st.output_mean, sy = st.output_std;
  for (const g of gates) {
    g.mean = g.mean.map((v, d) => mx[d] + sx[d] * v);
    g.covariance = g.covariance.map((row, i) => row.map((v, j) => sx[i] * v * sx[j]));
  }
  model.experts.forEach((e, k) => {
    const beta = experts[k].beta;
    for (let m = 0; m < M; m++) {
      let shift = 0;
      for (let d = 0; d < D; d++) {
        beta[d][m] = (sy[m] * e.beta[d][m]) / sx[d];
        shift += (e.beta[d][m] * mx[d]) / sx[d];
      }
      beta[D][m] = sy[m] * (e.beta[D][m] - shift) + my[m];
    }
    experts[k].variances = sy.map((s) => e.variance * s * s);
    experts[k].variance = experts[k].variances[0];
  });
  return out;
}

/** Prepares a model (already in the units of its inputs) for repeated evaluation. */
export function prepareModel(model) {
  const densities = model.gates.map((g) => gaussian(g.mean, g.covariance));
  const logAlpha = model.gates.map((g) => (g.alpha > 0 ? Math.log(g.alpha) : -Infinity));
  return { model, densities, logAlpha };
}

/** Gating weights g_j(x) = α_j p_j(x) / Σ_i α_i p_i(x), computed in log space. */
export function gatingWeights(prepared, x) {
  const logs = prepared.densities.map((p, j) => prepared.logAlpha[j] + p.logpdf(x));
  const total = logSumExp(logs);
  if (total === -Infinity) {
    // No gate has any mass here (far outside every gate): the nearest in Mahalanobis terms would win;
    // fall back to uniform so the prediction stays finite.
    return logs.map(() => 1 / logs.length);
  }
  return logs.map((v) => Math.exp(v - total));
}

/** The local line of expert k at x: β_kᵀ [x; 1] (an array of M outputs). */
export function expertOutput(expert, x) {
  const D = x.length;
  const M = expert.beta[0].length;
  const y = new Array(M).fill(0);
  for (let m = 0; m < M; m++) {
    let s = expert.beta[D][m];
    for (let d = 0; d < D; d++) s += expert.beta[d][m] * x[d];
    y[m] = s;
  }
  return y;
}

/** The mixture's prediction ŷ(x) = Σ_j g_j(x) β_jᵀ x̃ for each row of X (list of input rows). */
export function predict(model, X) {
  const original = model.standardize ? toOriginalUnits(model) : model;
  const prepared = prepareModel(original);
  return X.map((x) => {
    const g = gatingWeights(prepared, x);
    const y = new Array(original.output_dim).fill(0);
    original.experts.forEach((e, j) => {
      if (g[j] === 0) return;
      const out = expertOutput(e, x);
      for (let m = 0; m < y.length; m++) y[m] += g[j] * out[m];
    });
    return y;
  });
}

/**
 * The gating Gaussians of a 1-D model on a grid: for each gate j the points
 * {x, y: α_j N(x; μ_j, Σ_j)}. `dim` picks the input for D > 1 (the marginal).
 */
export function gateCurves(model, xs, dim = 0) {
  return model.gates.map((g) => {
    const mean = g.mean[dim];
    const variance = g.covariance[dim][dim];
    return xs.map((x) => ({ x, y: g.alpha * normal1d(x, mean, variance) }));
  });
}

/**
 * Each expert's local line over the region its gate covers, μ ± k·σ along
 * input `dim` (1-D models; for D > 1 the other inputs are held at the gate's
 * mean): [{x, y}, {x, y}] per expert, for output `output`.
 */
export function expertSegments(model, { k = 2, dim = 0, output = 0 } = {}) {
  return model.gates.map((g, j) => {
    const sd = Math.sqrt(g.covariance[dim][dim]);
    const ends = [g.mean[dim] - k * sd, g.mean[dim] + k * sd];
    return ends.map((xd) => {
      const x = g.mean.slice();
      x[dim] = xd;
      return { x: xd, y: expertOutput(model.experts[j], x)[output] };
    });
  });
}

/** The mixture's prediction along input `dim` on a grid (other inputs at `fixed`, default 0). */
export function predictionCurve(model, xs, { dim = 0, output = 0, fixed } = {}) {
  const D = model.input_dim;
  const base = fixed ? fixed.slice() : new Array(D).fill(0);
  const X = xs.map((v) => {
    const x = base.slice();
    x[dim] = v;
    return x;
  });
  return predict(model, X).map((y, i) => ({ x: xs[i], y: y[output] }));
}

/** [min, max] of a list of numbers, widened by `pad` (a fraction of the span) on both sides. */
export function extent(values, pad = 0) {
  let lo = Infinity, hi = -Infinity;
  for (const v of values) {
    if (!Number.isFinite(v)) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  if (lo === Infinity) return [0, 1];
  if (lo === hi) return [lo - 1, hi + 1];
  const span = hi - lo;
  return [lo - pad * span, hi + pad * span];
}

/** [lo, hi] widened to multiples of a round step (1, 2 or 5 × 10^k) about a tenth of the span. */
export function niceRange([lo, hi], ticks = 10) {
  if (!(hi > lo)) return [lo, hi];
  const raw = (hi - lo) / ticks;
  const power = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * power).find((s) => s >= raw) ?? 10 * power;
  return [Math.floor(lo / step) * step, Math.ceil(hi / step) * step];
}
