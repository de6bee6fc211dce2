// Browser test of sweeps (issue 8) against a real `wsmoe serve`: a grid sweep started from the form
// (values per key), the sweep's group in the runs list unfolding into its cells, a chart per varied
// hyperparameter (a log axis for the threshold), the metric selector re-ranking the cells, opening a
// configuration as a run, sweep.csv through fetch, and a sweep's field errors from the browser and from
// the server; no console errors, no request leaving the server.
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

/** Fills sweep row `n` (adding rows as needed) with a key and its values. */
async function sweepRow(n, key, values) {
  const rows = page.locator('.sweep-row');
  while ((await rows.count()) <= n) await page.click(tid('sweep-add'));
  await rows.nth(n).locator(tid('sweep-key')).selectOption(key);
  await rows.nth(n).locator(tid('sweep-values')).fill(values);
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
  await page.waitForFunction(() => [...document.querySelectorAll('[data-testid="sweep-chart"]')]
    .every((c) => c.dataset.points === '6'), null, { timeout: 20_000 });
  assert.equal(await page.locator(tid('sweep-chart')).count(), 2);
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
  assert.equal(await group.getAttribute('data-status'), 'finished');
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
  while ((await page.locator(tid('sweep-remove')).count()) > 0) await page.locator(tid('sweep-remove')).first().click();
  assert.equal(await page.textContent(tid('start-run')), 'Start run');
});

test('no console errors and no request left the server', () => {
  assert.deepEqual(watch.problems, []);
  assert.deepEqual(watch.external, []);
});
