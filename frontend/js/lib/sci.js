// Numbers typed and shown in scientific notation, and the log-scale slider
// that sits beside a threshold field. Pure functions (unit tested).

const NUMBER = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;

/**
 * Parses a decimal or scientific number as typed ("1e-60", "2.5E-3", "0.95",
 * " 1e-100 "). Returns NaN for anything else ("abc", "", "1e", "inf", "0x10")
 * and for values that overflow to ±Infinity. Underflow (1e-400) gives 0.
 */
export function parseNumber(text) {
  if (typeof text === 'number') return Number.isFinite(text) ? text : NaN;
  if (typeof text !== 'string') return NaN;
  const trimmed = text.trim();
  if (!NUMBER.test(trimmed)) return NaN;
  const value = Number(trimmed);
  return Number.isFinite(value) ? value : NaN;
}

/** Parses an integer as typed ("25", "+3", "1e3" is not an integer text). NaN otherwise. */
export function parseInteger(text) {
  if (typeof text === 'number') return Number.isSafeInteger(text) ? text : NaN;
  if (typeof text !== 'string') return NaN;
  const trimmed = text.trim();
  if (!/^[+-]?\d+$/.test(trimmed)) return NaN;
  const value = Number(trimmed);
  return Number.isSafeInteger(value) ? value : NaN;
}

/**
 * The shortest text that reads back as `value`: plain between 0.001 and 1e6,
 * else scientific notation when it is shorter: 1e-60 → "1e-60", 1e-6 → "1e-6", 0.95 → "0.95",
 * 25 → "25", 1e21 → "1e21", 0 → "0".
 */
export function formatNumber(value) {
  if (typeof value !== 'number' || Number.isNaN(value)) return '';
  if (!Number.isFinite(value)) return value > 0 ? 'inf' : '-inf';
  if (value === 0) return '0';
  const plain = String(value).replace('e+', 'e');
  const magnitude = Math.abs(value);
  if (magnitude >= 1e-3 && magnitude < 1e6) return plain;
  const exponential = value.toExponential().replace('e+', 'e');
  return exponential.length < plain.length ? exponential : plain;
}

/**
 * A number from a JSON answer or a CSV cell: the text of the numbers that are not finite ("nan", "inf",
 * "-inf", as the server writes them in both) as NaN/±Infinity, "" and null as null.
 */
export function toNumber(value) {
  if (value === null || value === undefined || value === '') return null;
  if (typeof value === 'number') return value;
  const text = String(value).trim().toLowerCase();
  if (text === 'nan') return NaN;
  if (text === 'inf' || text === '+inf') return Infinity;
  if (text === '-inf') return -Infinity;
  const n = Number(text);
  return Number.isNaN(n) ? null : n;
}

/**
 * A compact display of a metric with `digits` significant digits:
 * 0.012345 → "0.01235", 80.8512 → "80.85", -5.06e7 → "-5.06e7", 1234567 → "1.235e6".
 */
export function formatMetric(value, digits = 4) {
  if (value === null || value === undefined || value === '') return '—';
  const number = toNumber(value) ?? NaN;
  if (Number.isNaN(number)) return 'nan';
  if (!Number.isFinite(number)) return number > 0 ? 'inf' : '−inf';
  if (number === 0) return '0';
  const magnitude = Math.abs(number);
  if (magnitude >= 1e5 || magnitude < 1e-4) {
    const [mantissa, exponent] = number.toExponential(digits - 1).split('e');
    return `${trimZeros(mantissa)}e${Number(exponent)}`;
  }
  return trimZeros(number.toPrecision(digits).includes('e') ? number.toFixed(0) : number.toPrecision(digits));
}

function trimZeros(text) {
  if (!text.includes('.')) return text;
  return text.replace(/0+$/, '').replace(/\.$/, '');
}

/**
 * The slider position of a positive value on a log10 scale between 10^min and
 * 10^max exponents: the exponent, clamped. 0 and negative values sit at `min`.
 */
export function valueToSlider(value, min, max) {
  if (!(value > 0) || !Number.isFinite(value)) return min;
  const exponent = Math.log10(value);
  return Math.min(max, Math.max(min, exponent));
}

/**
 * The value at a slider position (a log10 exponent). Whole exponents give
 * exact powers of ten (-60 → 1e-60, not 1.0000000000000001e-60).
 */
export function sliderToValue(position) {
  const p = Number(position);
  if (Number.isInteger(p)) return Number(`1e${p}`);
  const whole = Math.floor(p);
  const mantissa = Number((10 ** (p - whole)).toPrecision(3));
  return Number(`${mantissa}e${whole}`);
}
