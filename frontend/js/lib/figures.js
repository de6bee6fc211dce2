// How a figure of a summary or a trial is shown wherever the dashboard prints one (the summary table,
// the results view, a sweep's ranking): an undefined figure (null: the bwt of a one-day run, a summary
// stored before the figure existed) as "—", never "null" or "NaN"; a ratio as a signed percentage.
// Pure (unit tested).

import { formatMetric, toNumber } from './sci.js';

/**
 * The figures that are ratios, shown as percentages: bwt_rel (docs/continual.md: "+50 % means the
 * earlier days ended half as bad again"). GET /api/summary/fields gives no unit, so they are named here.
 */
const RATIOS = new Set(['bwt_rel', 'bwt_rel_avg']);

/** Whether figure `name` is a ratio shown as a percentage. */
export const isRatio = (name) => RATIOS.has(name);

/**
 * The text of figure `name`'s value with `digits` significant digits: "—" for null/undefined/"", a
 * ratio as "+12.35%" (the sign says forgotten or recovered), anything else as formatMetric does.
 */
export function formatFigure(name, value, digits = 4) {
  const number = toNumber(value);
  if (number === null) return '—';
  if (!isRatio(name) || !Number.isFinite(number)) return formatMetric(number, digits);
  return `${number > 0 ? '+' : ''}${formatMetric(100 * number, digits)}%`;
}
