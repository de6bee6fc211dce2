import { test } from 'node:test';
import assert from 'node:assert/strict';
import { formatFigure, isRatio } from '../js/lib/figures.js';

test('an undefined figure is a dash, never null or NaN', () => {
  for (const name of ['bwt_avg', 'bwt_rel_avg', 'learning_avg', 'nmse_avg', 'nmse_max_avg', 'rmse_avg', 'bwt', 'bwt_rel']) {
    for (const value of [null, undefined, '']) assert.equal(formatFigure(name, value), '\u2014', `${name} ${value}`);
  }
});

test('bwt_rel is a signed percentage, the other figures as formatMetric writes them', () => {
  assert.ok(isRatio('bwt_rel_avg') && isRatio('bwt_rel') && !isRatio('bwt_avg'));
  assert.equal(formatFigure('bwt_rel_avg', 0.123456), '+12.35%');
  assert.equal(formatFigure('bwt_rel', -0.05), '-5%');
  assert.equal(formatFigure('bwt_rel_avg', 0), '0%');
  assert.equal(formatFigure('bwt_rel_avg', 2.5, 3), '+250%');
  assert.equal(formatFigure('bwt_rel_avg', '0.5'), '+50%', 'a CSV cell');
  assert.equal(formatFigure('bwt_rel_avg', 'nan'), 'nan');
  assert.equal(formatFigure('bwt_rel_avg', Infinity), 'inf');
  assert.equal(formatFigure('bwt_avg', 0.012345), '0.01235');
  assert.equal(formatFigure('bwt_avg', -0.5), '-0.5');
  assert.equal(formatFigure('rmse_avg', 0.0801234, 3), '0.0801');
  assert.equal(formatFigure('ll_avg', -5.06e7), '-5.06e7');
});
