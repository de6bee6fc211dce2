// Chart.js set-up shared by every chart: loading the vendored bundle, the
// palette, common options, the day-boundary plugin and in-place updates.

let chartPromise = null;

/**
 * Loads Chart.js from frontend/vendor/ (produced by `npm run vendor`, served
 * at /vendor/chart.umd.js). Resolves to the Chart constructor; rejects when
 * the bundle is missing, so the dashboard can say so and work without charts.
 */
export function loadChart() {
  if (!chartPromise) {
    chartPromise = import('../../vendor/chart.umd.js').then(() => {
      const Chart = globalThis.Chart;
      if (!Chart) throw new Error('vendor/chart.umd.js did not define Chart');
      applyDefaults(Chart);
      return Chart;
    });
  }
  return chartPromise;
}

export const INK = '#1d2433';
export const MUTED = '#5b6577';
export const GRID = '#e6e9ef';
export const ACCENT = '#2563eb';
export const DANGER = '#d92d20';

// Ten well separated hues (Tableau 10, slightly darkened for contrast on white),
// then golden-angle hues for larger models.
const BASE = ['#1f77b4', '#e8710a', '#2ca02c', '#d62728', '#7b4fbf', '#8c564b', '#d0459f', '#5f6b7a', '#9a9a12', '#0f9fb8'];

/** The colour of expert (or run) k. */
export function colour(k) {
  if (k < BASE.length) return BASE[k];
  const hue = (k * 137.508) % 360;
  return `hsl(${hue.toFixed(1)} 62% 42%)`;
}

/** A colour with opacity (hex or hsl input). */
export function withAlpha(c, alpha) {
  if (c.startsWith('#')) {
    const n = parseInt(c.slice(1), 16);
    return `rgba(${(n >> 16) & 255}, ${(n >> 8) & 255}, ${n & 255}, ${alpha})`;
  }
  return c.replace(/\)$/, ` / ${alpha})`);
}

function applyDefaults(Chart) {
  const d = Chart.defaults;
  d.font.family = 'system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif';
  d.font.size = 12;
  d.color = MUTED;
  d.borderColor = GRID;
  d.animation = false;
  d.responsive = true;
  d.maintainAspectRatio = false;
  d.plugins.legend.labels.boxWidth = 12;
  d.plugins.legend.labels.boxHeight = 12;
  d.plugins.tooltip.backgroundColor = 'rgba(29, 36, 51, 0.92)';
  d.elements.point.radius = 0;
  d.elements.line.borderWidth = 1.5;
}

/**
 * Draws dashed vertical lines (day boundaries) with small labels:
 * options.plugins.dayLines = {lines: [{x, label}], color}.
 */
export const dayLines = {
  id: 'dayLines',
  afterDatasetsDraw(chart, _args, options) {
    const lines = options?.lines ?? [];
    if (lines.length === 0 || !chart.scales.x) return;
    const { ctx, chartArea } = chart;
    const x = chart.scales.x;
    ctx.save();
    ctx.strokeStyle = options.color ?? '#98a2b3';
    ctx.fillStyle = MUTED;
    ctx.lineWidth = 1;
    ctx.setLineDash([4, 3]);
    ctx.font = '11px system-ui, sans-serif';
    let lastLabel = -Infinity;
    for (const line of lines) {
      const px = x.getPixelForValue(line.x);
      if (!Number.isFinite(px) || px < chartArea.left || px > chartArea.right) continue;
      ctx.beginPath();
      ctx.moveTo(px, chartArea.top);
      ctx.lineTo(px, chartArea.bottom);
      ctx.stroke();
      if (line.label && px - lastLabel > 34) {
        ctx.fillText(line.label, px + 3, chartArea.top + 11);
        lastLabel = px;
      }
    }
    ctx.restore();
  },
};

/** Linear axis options with a title. */
export function axis(title, extra = {}) {
  return { type: 'linear', title: { display: Boolean(title), text: title, color: MUTED }, grid: { color: GRID }, ...extra };
}

/**
 * Makes `chart.data.datasets` have exactly `n` entries, reusing the existing
 * objects (so Chart.js keeps their elements) and creating new ones with make(i).
 */
export function resizeDatasets(chart, n, make, from = 0) {
  const list = chart.data.datasets;
  while (list.length - from > n) list.pop();
  while (list.length - from < n) list.push(make(list.length - from));
}

/** Counts the data points a chart shows and records it on its canvas (data-points) for tests and scripts. */
export function recordPoints(chart) {
  let n = 0;
  for (const ds of chart.data.datasets) n += ds.data.length;
  chart.canvas.dataset.points = String(n);
  return n;
}

/** Shows or hides a chart card's "no data" note. */
export function setEmpty(canvas, text) {
  const note = canvas.closest('.chart-card')?.querySelector('.chart-empty');
  if (!note) return;
  note.hidden = !text;
  if (text) note.textContent = text;
}

/** Spaces points of a long series evenly so at most `max` are drawn (keeps first and last). */
export function thin(points, max = 4000) {
  if (points.length <= max) return points;
  const step = (points.length - 1) / (max - 1);
  return Array.from({ length: max }, (_, i) => points[Math.round(i * step)]);
}
