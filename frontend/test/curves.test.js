import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  parseCsv, normalizePoint, CurveStore, metricSeries, dayBoundaries, rejectedNights, sizeByDay, meanSeries,
  retentionSeries, retentionAxis, toNumber, byPhase, curveTooltip,
} from '../js/lib/curves.js';

const CSV = `trial,step,day,phase,iteration,model_size,ll,rmse,accepted
0,0,1,wake,1,20,40.5,0.11,
0,1,1,prune,1,19,40.1,0.12,
0,2,1,optimize,1,19,41.0,0.10,
0,3,1,validate,1,19,41.0,0.10,1
0,4,2,wake,1,25,30.0,0.2,
0,5,2,prune,1,24,30.0,0.2,
0,6,2,optimize,1,24,20.0,0.3,
0,7,2,validate,1,24,20.0,0.3,0
1,0,1,wake,1,18,nan,inf,
`;

test('parseCsv reads the header and rows', () => {
  const { header, rows } = parseCsv(CSV);
  assert.deepEqual(header, ['trial', 'step', 'day', 'phase', 'iteration', 'model_size', 'll', 'rmse', 'accepted']);
  assert.equal(rows.length, 9);
  assert.equal(rows[3].accepted, '1');
  assert.equal(rows[0].accepted, '');
  const quoted = parseCsv('a,b\r\n"x,1","say ""hi"""\r\n');
  assert.deepEqual(quoted.rows, [{ a: 'x,1', b: 'say "hi"' }]);
  assert.deepEqual(parseCsv('').rows, []);
});

test('normalizePoint converts cells', () => {
  const p = normalizePoint(parseCsv(CSV).rows[8]);
  assert.equal(p.trial, 1);
  assert.ok(Number.isNaN(p.ll));
  assert.equal(p.rmse, Infinity);
  assert.equal(p.accepted, null);
  assert.equal(normalizePoint({ accepted: true }).accepted, 1);
  assert.equal(normalizePoint({ accepted: 0 }).accepted, 0);
  assert.equal(toNumber('-inf'), -Infinity);
  assert.equal(toNumber(''), null);
});

test('CurveStore splits per trial, orders by step and ignores repeats', () => {
  const rows = parseCsv(CSV).rows;
  const store = new CurveStore();
  // Out of order arrival, then a replay of what was seen.
  assert.equal(store.add(rows.slice(4, 8).map((r, i) => ({ ...r, seq: 10 + i }))), 4);
  assert.equal(store.add(rows.slice(0, 4)), 4);
  assert.equal(store.add(rows.slice(0, 6)), 0);
  assert.equal(store.add([rows[8]]), 1);
  assert.deepEqual(store.trials(), [0, 1]);
  assert.deepEqual(store.points(0).map((p) => p.step), [0, 1, 2, 3, 4, 5, 6, 7]);
  assert.equal(store.lastSeq, 13);
  assert.equal(store.size, 9);
  assert.deepEqual(store.points(7), []);
});

test('series, day boundaries and rejected nights', () => {
  const store = new CurveStore();
  store.add(parseCsv(CSV).rows);
  const points = store.points(0);
  assert.deepEqual(metricSeries(points, 'll').map((p) => p.y), [40.5, 40.1, 41, 41, 30, 30, 20, 20]);
  assert.deepEqual(dayBoundaries(points), [{ x: 3.5, day: 2 }]);
  assert.deepEqual(rejectedNights(points, 'rmse'), [{ x: 7, y: 0.3, day: 2, cycle: 1 }]);
  // Non-finite values are left out of a series (Chart.js cannot scale them).
  assert.deepEqual(metricSeries(store.points(1), 'll'), []);
  assert.deepEqual(byPhase(points).validate.map((p) => p.step), [3, 7]);
});

test('model size over days takes each day’s last point', () => {
  const store = new CurveStore();
  store.add(parseCsv(CSV).rows);
  assert.deepEqual(sizeByDay(store.points(0)), [{ x: 1, y: 19 }, { x: 2, y: 24 }]);
  assert.deepEqual(meanSeries([[{ x: 1, y: 2 }, { x: 2, y: 4 }], [{ x: 1, y: 4 }]]), [{ x: 1, y: 3 }, { x: 2, y: 4 }]);
});

test('retention rows become one series per region day', () => {
  const { rows } = parseCsv(`trial,after_day,region_day,rmse
0,1,1,0.1
0,2,1,0.2
0,2,2,0.15
1,1,1,0.3
1,2,1,0.4
1,2,2,0.25
`);
  assert.deepEqual(retentionSeries(rows, 0), [
    { region: 1, points: [{ x: 1, y: 0.1 }, { x: 2, y: 0.2 }] },
    { region: 2, points: [{ x: 2, y: 0.15 }] },
  ]);
  const mean = retentionSeries(rows, null);
  assert.equal(mean.length, 2);
  assert.ok(Math.abs(mean[0].points[1].y - 0.3) < 1e-12);
  assert.ok(Math.abs(mean[1].points[0].y - 0.2) < 1e-12);
});

test('the retention chart’s after-day axis spans the days drawn, a one-day run’s point in its middle', () => {
  const { rows } = parseCsv(`trial,after_day,region_day,rmse
0,1,1,0.1
0,2,1,0.2
0,2,2,0.15
0,3,1,0.3
0,3,2,0.2
0,3,3,0.1
`);
  assert.deepEqual(retentionAxis(retentionSeries(rows, 0)), { min: 0.5, max: 3.5, days: 3 });
  assert.deepEqual(retentionAxis([{ region: 1, points: [{ x: 1, y: 0.1 }] }]), { min: 0.5, max: 1.5, days: 1 });
  // A run continued from a model carries on the day numbering.
  assert.deepEqual(retentionAxis([{ region: 5, points: [{ x: 5, y: 0.1 }, { x: 6, y: 0.2 }] }]), { min: 4.5, max: 6.5, days: 2 });
  assert.equal(retentionAxis([]), null);
  assert.equal(retentionAxis(retentionSeries(rows, 7)), null);
});

// curves.csv with the validate rows' figures (docs/experiments.md): a kept night, a rolled back one, a row
// of a run recorded before the figures existed.
const VALIDATED = `trial,step,day,phase,iteration,model_size,ll,rmse,accepted,val_points,val_mean_ll_before,val_mean_ll_after,val_rmse_before,val_rmse_after,reason
0,0,1,wake,1,20,40.5,0.11,,,,,,,
0,1,1,validate,1,19,41.0,0.10,1,28,-0.53,-0.51,0.4159,0.4133,accepted
0,2,2,validate,1,24,20.0,0.3,0,28,-0.41,-0.39,0.21,517.3,rmse
0,3,2,validate,2,24,20.0,0.3,0,28,-0.41,-inf,0.21,nan,ll_rmse
`;

test('normalizePoint reads the validation figures and the reason', () => {
  const [wake, kept, rejected, broken] = parseCsv(VALIDATED).rows.map(normalizePoint);
  assert.equal(wake.reason, null);
  assert.equal(wake.val_points, null);
  assert.equal(kept.reason, 'accepted');
  assert.equal(kept.val_points, 28);
  assert.equal(kept.val_mean_ll_before, -0.53);
  assert.equal(rejected.val_rmse_after, 517.3);
  assert.equal(broken.val_mean_ll_after, -Infinity);
  assert.ok(Number.isNaN(broken.val_rmse_after));
  // REST points carry null off validate rows, and nothing at all from a store of an older version
  assert.equal(normalizePoint({ phase: 'validate', accepted: 1, reason: null }).reason, null);
  assert.equal(normalizePoint({ phase: 'validate', accepted: 1 }).reason, null);
});

test('hovering a validate point shows what its rule compared and why', () => {
  const [wake, kept, rejected, broken] = parseCsv(VALIDATED).rows.map(normalizePoint);
  assert.deepEqual(curveTooltip('Trial 0', 40.5, wake), ['Trial 0: 40.500 (day 1 wake 1)']);
  assert.deepEqual(curveTooltip('Kept night', 41, kept), [
    'Kept night: 41.000 (day 1 validate 1)',
    'kept (accepted), on 28 validation points:',
    '  mean LL per point -0.5300 → -0.5100',
    '  RMSE 0.4159 → 0.4133',
  ]);
  assert.deepEqual(curveTooltip('Rejected night', 0.3, rejected), [
    'Rejected night: 0.30000 (day 2 validate 1)',
    'rolled back: the RMSE rose too far (rmse), on 28 validation points:',
    '  mean LL per point -0.4100 → -0.3900',
    '  RMSE 0.2100 → 517.3',
  ]);
  const lines = curveTooltip('Rejected night', 0.3, broken);
  assert.equal(lines[1], 'rolled back: the LL fell and the RMSE rose too far (ll_rmse), on 28 validation points:');
  assert.equal(lines[2], '  mean LL per point -0.4100 → -Infinity');
  assert.equal(lines[3], '  RMSE 0.2100 → NaN');
  // a validate row without figures (an older run) shows only where it is
  assert.deepEqual(curveTooltip('Trial 0', 20, normalizePoint({ day: 2, phase: 'validate', iteration: 1, accepted: 0 })),
    ['Trial 0: 20.000 (day 2 validate 1)']);
  assert.deepEqual(curveTooltip('Trial 3', 1.5, undefined), ['Trial 3: 1.5000']);
});
