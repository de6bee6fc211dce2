// Browser test of sweeps (issue 8) against a real `wsmoe serve`: a grid sweep started from the form
// (values per key), the sweep's group in the runs list unfolding into its cells, a chart per varied
// hyperparameter (a log axis for the threshold), the metric selector re-ranking the cells, opening a
// configuration as a run, sweep.csv through fetch, and a sweep's field errors from the browser and from
// the server; a random search from the form (samples, a range per key) and its errors; no console
// errors, no request leaving the server.
//
//   cd frontend && npm ci && npm run vendor && npm run test:e2e
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { openDashboard, ensureArtifacts, sleep } from './helpers.mjs';

let dashboard;
let page;
let watch;
let sweepId;
let sweep;

const tid = (id) => `[data-testid="${id}"]`;
const api = (path, options) => dashboard.api(path, options);

before(async () => {
  dashboard = await openDashboard({ viewport: { width: 1280, height: 900 } });
  ({ page, watch } = dashboard);
  await page.waitForFunction(() => document.querySelectorAll('[data-testid="preset"] option').length > 5);
});

after(async () => {
  await dashboard?.close();
});

async function waitForSweep(id, statuses) {
  const deadline = Date.now() + 90_000;
  for (;;) {
    const { body } = await api(`/api/sweeps/${id}`);
    if (statuses.includes(body.status)) return body;
    if (Date.now() > deadline) throw new Error(`sweep ${id} is still ${body.status}`);
    await sleep(200);
  }
}

/**
 * Waits until the sweep view shows `charts` charts (one per varied key), each plotting `points` cells. The view
 * renders its charts after the status line turns "finished", so the count is part of the condition: "every chart
 * has its points" alone holds while no chart exists yet.
 */
async function waitForSweepCharts(charts, points) {
  await page.waitForFunction(([n, p]) => {
    const shown = [...document.querySelectorAll('[data-testid="sweep-chart"]')];
    return shown.length === n && shown.every((c) => c.dataset.points === String(p));
  }, [charts, points], { timeout: 20_000 });
}

/** Fills sweep row `n` (adding rows as needed) with a key, (random search) its range's kind, and its values. */
async function sweepRow(n, key, values, range) {
  const rows = page.locator('.sweep-row');
  while ((await rows.count()) <= n) await page.click(tid('sweep-add'));
  await rows.nth(n).locator(tid('sweep-key')).selectOption(key);
  if (range) await rows.nth(n).locator(tid('sweep-range')).selectOption(range);
  await rows.nth(n).locator(tid('sweep-values')).fill(values);
}

async function removeSweepRows() {
  while ((await page.locator(tid('sweep-remove')).count()) > 0) await page.locator(tid('sweep-remove')).first().click();
}

test('a grid sweep starts from the form with values per key', async () => {
  await page.fill(tid('trials'), '1');
  await page.fill(tid('days'), '2');
  await page.locator('details[data-group="sweep"] summary').click();
  await sweepRow(0, 'online.splitting_threshold', '1e-40, 1e-60 1e-100');
  await sweepRow(1, 'days', '1, 2');
  assert.equal(await page.textContent(tid('start-run')), 'Start sweep (6 cells)');
  assert.match(await page.textContent(tid('sweep-cells-count')), /^6 configurations/);
  const [request] = await Promise.all([
    page.waitForRequest((r) => r.url().endsWith('/api/sweeps') && r.method() === 'POST'),
    page.click(tid('start-run')),
  ]);
  const body = request.postDataJSON();
  assert.deepEqual(Object.keys(body.grid), ['online.splitting_threshold', 'days'], 'the rows\u2019 order is the grid\u2019s');
  assert.deepEqual(body.grid.days, [1, 2]);
  assert.equal(body.config.trials, 1);
  assert.equal(body.rank, 'rmse_avg');
  await page.waitForFunction(() => globalThis.wsmoe.selectedSweep !== null);
  sweepId = await page.evaluate(() => globalThis.wsmoe.selectedSweep);
  assert.equal((await page.locator(tid('sweep-view')).isVisible()), true);
  sweep = await waitForSweep(sweepId, ['finished', 'failed', 'cancelled', 'interrupted']);
  assert.equal(sweep.status, 'finished');
  assert.equal(sweep.cells.length, 6);
});

test('the sweep view charts each varied key against the metric, a log axis for the threshold', async () => {
  await page.waitForFunction(() => document.querySelector('#sweep-status')?.textContent === 'finished', null, { timeout: 20_000 });
  const threshold = page.locator(`${tid('sweep-chart')}[data-key="online.splitting_threshold"]`);
  const days = page.locator(`${tid('sweep-chart')}[data-key="days"]`);
  await waitForSweepCharts(2, 6);
  assert.equal(await threshold.getAttribute('data-scale'), 'logarithmic');
  assert.equal(await days.getAttribute('data-scale'), 'linear');
  // The table ranks the cells by the sweep's metric, best first: the server's best.
  const first = page.locator(`${tid('sweep-table')} tbody tr`).first();
  assert.equal(await page.locator(`${tid('sweep-table')} tbody tr`).count(), 6);
  assert.equal(await first.getAttribute('data-cell'), String(sweep.best.cell));
  assert.equal(await page.inputValue(tid('sweep-metric')), 'rmse_avg');
});

test('the metric selector re-ranks the cells (log likelihood: highest first)', async () => {
  await page.selectOption(tid('sweep-metric'), 'll_avg');
  const best = [...sweep.cells].sort((a, b) => b.summary.ll_avg - a.summary.ll_avg || a.cell - b.cell)[0];
  await page.waitForFunction((cell) => document.querySelector('[data-testid="sweep-table"] tbody tr')?.dataset.cell === String(cell), best.cell);
  const values = await page.locator(`${tid('sweep-table')} tbody tr td[data-value]`).evaluateAll((tds) => tds.map((td) => Number(td.dataset.value)));
  assert.deepEqual(values, [...values].sort((a, b) => b - a));
  assert.equal(await page.locator(tid('sweep-chart')).first().getAttribute('data-points'), '6');
  await page.screenshot({ path: join(ensureArtifacts(), 'sweep.png'), fullPage: true });
});

test('a configuration opens as an ordinary run, from the table and from the runs list', async () => {
  const row = page.locator(`${tid('sweep-table')} tbody tr`).nth(1);
  const run = Number(await row.locator(tid('sweep-open-cell')).getAttribute('data-run-id'));
  await row.locator(tid('sweep-open-cell')).click();
  await page.waitForFunction((id) => globalThis.wsmoe.selectedRun === id, run);
  await page.waitForFunction(() => document.querySelector('#run-status')?.textContent === 'finished');
  assert.equal(await page.textContent('#run-title'), `Run #${run}`);
  await page.waitForFunction(() => Number(document.querySelector('[data-testid="chart-ll"]')?.dataset.points ?? 0) > 0);

  // The runs list: the sweep is one group, unfolding into its six cells.
  const group = page.locator(`li[data-sweep-id="${sweepId}"]`);
  // The list refreshes on its own schedule, which a loaded machine can put after the cell opened.
  await page.waitForFunction((id) => document.querySelector(`li[data-sweep-id="${id}"]`)?.dataset.status === 'finished', sweepId);
  assert.match(await group.locator('.run-title').textContent(), /grid over online\.splitting_threshold × days · 6 cells/);
  assert.equal(await page.locator(`${tid('run-list')} > li[data-run-id]`).count(), 0, 'cells are not listed as runs of their own');
  await group.locator(tid('sweep-toggle')).click();
  await page.waitForFunction((id) => document.querySelectorAll(`li[data-sweep-id="${id}"] [data-testid="sweep-cell"]`).length === 6, sweepId);
  const cell = sweep.cells[4];
  await group.locator(`${tid('sweep-cell')}[data-run-id="${cell.run}"]`).click();
  await page.waitForFunction((id) => globalThis.wsmoe.selectedRun === id, cell.run);
  assert.match(await group.locator(`${tid('sweep-cell')}[data-run-id="${cell.run}"]`).textContent(), /cell 5 · online\.splitting_threshold=1e-100, days=1/);
});

test('sweep.csv downloads through fetch, as the server serves it', async () => {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(tid('download-sweep'))]);
  assert.equal(download.suggestedFilename(), `wsmoe-sweep-${sweepId}.csv`);
  assert.ok(download.url().startsWith('blob:'));
  const text = readFileSync(await download.path(), 'utf8');
  assert.equal(text, (await api(`/api/sweeps/${sweepId}/sweep.csv`)).body);
  assert.match(text, /^cell,param\.online\.splitting_threshold,param\.days,dataset,/);
  assert.equal(text.trim().split('\n').length, 7);
});

test('a sweep\u2019s errors show at its rows: from the browser, and the server\u2019s 400', async () => {
  const before = (await api('/api/sweeps')).body.total;
  await sweepRow(1, 'days', '1, x');
  await page.click(tid('start-run'));
  const rowError = page.locator(`.sweep-row ${tid('field-error')}`);
  await rowError.waitFor();
  assert.match(await rowError.textContent(), /“x” is not a whole number/);
  await sweepRow(1, 'days', '1, 0');
  assert.equal(await rowError.count(), 0, 'editing clears the error');

  watch.allow((text) => /status of 400/.test(text));
  await page.click(tid('start-run'));
  await rowError.waitFor();
  assert.equal(await rowError.getAttribute('data-field'), 'grid.days');
  assert.match(await rowError.textContent(), /days must be between 1/);
  watch.allow(null);
  assert.equal((await api('/api/sweeps')).body.total, before, 'no sweep was created');

  // Without a key varied, the form starts a single run again.
  await removeSweepRows();
  assert.equal(await page.textContent(tid('start-run')), 'Start run');
});

test('a random search starts from the form with samples and a range per key', async () => {
  assert.equal(await page.locator(tid('sweep-samples')).isVisible(), false, 'a grid has no samples');
  await page.selectOption(tid('sweep-kind'), 'random');
  await page.fill(tid('sweep-samples'), '3');
  // Each key offers its ranges, the natural one first: log-uniform for a threshold, whole numbers for days.
  await sweepRow(0, 'online.splitting_threshold', '1e-100, 1e-40');
  assert.equal(await page.locator(`.sweep-row ${tid('sweep-range')}`).first().inputValue(), 'log_uniform');
  await sweepRow(1, 'days', '1, 2');
  assert.deepEqual(await page.locator(`.sweep-row ${tid('sweep-range')}`).nth(1).locator('option').evaluateAll((os) => os.map((o) => o.value)),
    ['int_uniform', 'choice']);
  await sweepRow(2, 'optimization.max_bound', '0.5, 1.5', 'uniform');
  await sweepRow(3, 'online.split_covariance', 'initial, gate', 'choice');
  assert.equal(await page.textContent(tid('start-run')), 'Start sweep (3 cells)');
  assert.match(await page.textContent(tid('sweep-cells-count')), /^3 configurations drawn from the form’s seed/);
  const [request] = await Promise.all([
    page.waitForRequest((r) => r.url().endsWith('/api/sweeps') && r.method() === 'POST'),
    page.click(tid('start-run')),
  ]);
  const body = request.postDataJSON();
  assert.equal(body.grid, undefined);
  assert.deepEqual(body.random, {
    samples: 3,
    ranges: {
      'online.splitting_threshold': { log_uniform: [1e-100, 1e-40] },
      days: { int_uniform: [1, 2] },
      'optimization.max_bound': { uniform: [0.5, 1.5] },
      'online.split_covariance': { choice: ['initial', 'gate'] },
    },
  });
  assert.deepEqual(Object.keys(body.random.ranges), ['online.splitting_threshold', 'days', 'optimization.max_bound', 'online.split_covariance']);
  assert.equal(body.config.trials, 1);
  await page.waitForFunction((previous) => ![null, previous].includes(globalThis.wsmoe.selectedSweep), sweepId);
  const id = await page.evaluate(() => globalThis.wsmoe.selectedSweep);
  const random = await waitForSweep(id, ['finished', 'failed', 'cancelled', 'interrupted']);
  assert.equal(random.status, 'finished');
  assert.equal(random.kind, 'random');
  assert.equal(random.cells.length, 3);
  for (const { values } of random.cells) {
    assert.ok(values['online.splitting_threshold'] >= 1e-100 && values['online.splitting_threshold'] <= 1e-40);
    assert.ok([1, 2].includes(values.days));
    assert.ok(values['optimization.max_bound'] >= 0.5 && values['optimization.max_bound'] < 1.5);
    assert.ok(['initial', 'gate'].includes(values['online.split_covariance']));
  }

  // Its view: a chart per key — a log axis for the log-uniform threshold, the choices as categories.
  await page.waitForFunction(() => document.querySelector('#sweep-status')?.textContent === 'finished', null, { timeout: 20_000 });
  await waitForSweepCharts(4, 3);
  const scale = (key) => page.locator(`${tid('sweep-chart')}[data-key="${key}"]`).getAttribute('data-scale');
  assert.equal(await scale('online.splitting_threshold'), 'logarithmic');
  assert.equal(await scale('optimization.max_bound'), 'linear');
  assert.equal(await scale('online.split_covariance'), 'category');
  assert.equal(await page.locator(`${tid('sweep-table')} tbody tr`).count(), 3);
  assert.match(await page.locator(`li[data-sweep-id="${id}"] .run-title`).textContent(),
    /random search over online\.splitting_threshold × days × optimization\.max_bound × online\.split_covariance · 3 cells/);
  await page.screenshot({ path: join(ensureArtifacts(), 'sweep-random.png'), fullPage: true });
});

test('a random search\u2019s errors show at its samples and rows: from the browser, and the server\u2019s 400', async () => {
  const before = (await api('/api/sweeps')).body.total;
  await removeSweepRows();
  const errorAt = (field) => page.locator(`${tid('field-error')}[data-field="${field}"]`);
  await page.fill(tid('sweep-samples'), '0');
  await sweepRow(0, 'online.splitting_threshold', '0, 1e-40');
  await page.click(tid('start-run'));
  await errorAt('random.samples').waitFor();
  assert.match(await errorAt('random.samples').textContent(), /a whole number from 1 to 10000/);
  assert.match(await errorAt('random.ranges.online.splitting_threshold').textContent(), /0 < low/);
  await page.fill(tid('sweep-samples'), '2');
  assert.equal(await page.locator(`.sweep-fields ${tid('field-error')}`).count(), 0, 'editing clears the errors');

  // What only the server can tell: windows below 1 among the draws.
  await sweepRow(0, 'online.window', '0, 0.5', 'uniform');
  watch.allow((text) => /status of 400/.test(text));
  await page.click(tid('start-run'));
  await errorAt('random.ranges.online.window').waitFor();
  assert.match(await errorAt('random.ranges.online.window').textContent(), /online\.window/);
  watch.allow(null);
  assert.equal((await api('/api/sweeps')).body.total, before, 'no sweep was created');

  await removeSweepRows();
  await page.selectOption(tid('sweep-kind'), 'grid');
  assert.equal(await page.textContent(tid('start-run')), 'Start run');
});

test('no console errors and no request left the server', () => {
  assert.deepEqual(watch.problems, []);
  assert.deepEqual(watch.external, []);
});
