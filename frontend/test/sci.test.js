import { test } from 'node:test';
import assert from 'node:assert/strict';
import { parseNumber, parseInteger, formatNumber, formatMetric, valueToSlider, sliderToValue, toNumber } from '../js/lib/sci.js';

test('parseNumber reads decimal and scientific notation', () => {
  assert.equal(parseNumber('1e-60'), 1e-60);
  assert.equal(parseNumber('1E-60'), 1e-60);
  assert.equal(parseNumber(' 2.5e-3 '), 0.0025);
  assert.equal(parseNumber('0.95'), 0.95);
  assert.equal(parseNumber('.5'), 0.5);
  assert.equal(parseNumber('-3'), -3);
  assert.equal(parseNumber('+1e+2'), 100);
  assert.equal(parseNumber('1e-400'), 0); // underflow reads as 0, as strtod
  assert.equal(parseNumber(25), 25);
});

test('parseNumber rejects what is not a finite number', () => {
  for (const bad of ['abc', '', ' ', '1e', 'e5', 'inf', 'NaN', '0x10', '1,5', '1e-60x', '--1', '1e999']) {
    assert.ok(Number.isNaN(parseNumber(bad)), bad);
  }
  assert.ok(Number.isNaN(parseNumber(null)));
  assert.ok(Number.isNaN(parseNumber(Infinity)));
});

test('parseInteger accepts whole numbers only', () => {
  assert.equal(parseInteger('25'), 25);
  assert.equal(parseInteger(' +3 '), 3);
  assert.equal(parseInteger('0'), 0);
  for (const bad of ['2.0', '1e3', 'abc', '', '9007199254740993']) assert.ok(Number.isNaN(parseInteger(bad)), bad);
});

test('formatNumber gives the shortest text that reads back', () => {
  assert.equal(formatNumber(1e-60), '1e-60');
  assert.equal(formatNumber(1e-100), '1e-100');
  assert.equal(formatNumber(1e-6), '1e-6');
  assert.equal(formatNumber(0.001), '0.001');
  assert.equal(formatNumber(0.95), '0.95');
  assert.equal(formatNumber(25), '25');
  assert.equal(formatNumber(1000000), '1e6');
  assert.equal(formatNumber(2.5e-7), '2.5e-7');
  assert.equal(formatNumber(0), '0');
  assert.equal(formatNumber(1e21), '1e21');
  for (const v of [1e-60, 3.14159e-45, 0.123456789, 123456789.123, 5e-324]) assert.equal(parseNumber(formatNumber(v)), v);
});

test('formatMetric rounds to significant digits', () => {
  assert.equal(formatMetric(0.012345), '0.01235');
  assert.equal(formatMetric(80.8512), '80.85');
  assert.equal(formatMetric(-5.06e7), '-5.06e7');
  assert.equal(formatMetric(25), '25');
  assert.equal(formatMetric(24.4), '24.4');
  assert.equal(formatMetric(null), '—');
  assert.equal(formatMetric(12345.6), '12346');
});

test('log slider maps exponents and values both ways', () => {
  assert.equal(sliderToValue(-60), 1e-60);
  assert.equal(sliderToValue('-100'), 1e-100);
  assert.equal(sliderToValue(0), 1);
  assert.equal(valueToSlider(1e-60, -200, 2), -60);
  assert.equal(valueToSlider(1e-300, -200, 2), -200); // clamped
  assert.equal(valueToSlider(1e5, -200, 2), 2);
  assert.equal(valueToSlider(0, -30, 0), -30); // 0 sits at the left end
  assert.ok(Math.abs(valueToSlider(3e-60, -200, 2) - Math.log10(3e-60)) < 1e-12);
  assert.equal(sliderToValue(-59.5), 3.16e-60);
  for (let e = -200; e <= 2; e++) assert.equal(valueToSlider(sliderToValue(e), -200, 2), e);
});

test('numbers that are not finite arrive as the text the server writes, in JSON as in CSV', () => {
  assert.ok(Number.isNaN(toNumber('nan')));
  assert.equal(toNumber('inf'), Infinity);
  assert.equal(toNumber('-inf'), -Infinity);
  assert.equal(toNumber('0.25'), 0.25);
  assert.equal(toNumber(''), null);
  assert.equal(formatMetric('inf'), 'inf');
  assert.equal(formatMetric('-inf'), '−inf');
  assert.equal(formatMetric('nan'), 'nan');
  assert.equal(formatMetric(-Infinity), '−inf');
});
