// Browser test of the continual-learning parts of the dashboard (issue 13 item 5) against a real
// `wsmoe serve`: the suite's presets in their own menu group, a thesis preset and a suite preset started
// from the form (2 trials each, well under a second), their forgetting figures in the summary and the
// retention chart, and the results view: grouped bars with whiskers and the thesis' figures, and the
// task × method table. Screenshots in tests/e2e/artifacts/.
//
//   cd frontend && node --test ../tests/e2e/results.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { openDashboard, ensureArtifacts, sleep } from './helpers.mjs';

const THESIS_PRESET = 'table-6.1-1e-50'; // online, one day
const SUITE_PRESET = 'suite-sine-4-online'; // online, 4 contiguous days

let dashboard;
let page;
let watch;
let presets;
const started = {}; // preset name → run id

const tid = (id) => `[data-testid="${id}"]`;
const api = (path, options) => dashboard.api(path, options);
const attr = (selector, name) => page.locator(selector).getAttribute(name);

before(async () => {
  dashboard = await openDashboard();
  ({ page, watch } = dashboard);
  presets = (await api('/api/presets')).body;
});

after(async () => {
  await dashboard?.close();
});

/** Picks a preset, 2 trials, starts it from the form and waits until it has finished. */
async function startFromForm(name) {
  await page.selectOption(tid('preset'), name);
  await page.fill(tid('trials'), '2');
  const before = await page.evaluate(() => globalThis.wsmoe.selectedRun);
  await page.click(tid('start-run'));
  await page.waitForFunction((previous) => ![null, undefined, previous].includes(globalThis.wsmoe?.selectedRun), before);
  const id = await page.evaluate(() => globalThis.wsmoe.selectedRun);
  const deadline = Date.now() + 60_000;
  let run;
  while (Date.now() < deadline) {
    run = (await api(`/api/runs/${id}`)).body;
    if (run.status !== 'queued' && run.status !== 'running') break;
    await sleep(50);
  }
  assert.equal(run.status, 'finished', `${name}: ${run.error ?? run.status}`);
  await page.waitForFunction(() => document.querySelector('#run-status')?.textContent === 'finished');
  started[name] = id;
  return run;
}

test('the suite\u2019s presets are a menu group of their own, labelled by their titles', async () => {
  await page.waitForFunction(() => document.querySelectorAll('[data-testid="preset"] option').length > 5);
  const groups = await page.locator(`${tid('preset')} optgroup`).evaluateAll((list) =>
    list.map((g) => ({ label: g.label, options: [...g.querySelectorAll('option')].map((o) => [o.value, o.textContent]) })));
  const suite = groups.find((g) => g.label === 'Suite: task \u00d7 method');
  assert.ok(suite, `groups: ${groups.map((g) => g.label).join(', ')}`);
  assert.deepEqual(suite.options, presets.filter((p) => p.table === 'suite').map((p) => [p.name, p.title]));
  assert.ok(groups.some((g) => g.label === 'Table 6.1' && g.options.some(([value]) => value === THESIS_PRESET)));
});

test('a thesis preset and a suite preset start from the form; their summaries show the forgetting figures', async () => {
  const thesis = await startFromForm(THESIS_PRESET);
  // One day: bwt and bwt_rel are undefined, shown as a dash; the retention chart its single R[1][1].
  const cell = (key) => `${tid('summary-table')} tbody tr:first-child td[data-key="${key}"]`;
  await page.waitForSelector(cell('bwt_avg'));
  assert.equal(thesis.summary.bwt_avg, null);
  for (const key of ['bwt_avg', 'bwt_rel_avg']) {
    assert.equal(await page.locator(cell(key)).textContent(), '\u2014', key);
    assert.equal(await attr(cell(key), 'data-value'), '', key);
  }
  assert.equal(Number(await attr(cell('learning_avg'), 'data-value')), thesis.summary.learning_avg);
  await page.waitForFunction(() => document.querySelector('[data-testid="chart-retention"]')?.dataset.points === '1');
  assert.match(await page.locator(tid('retention-note')).textContent(), /^One day: only R\[1\]\[1\]/);

  const suite = await startFromForm(SUITE_PRESET);
  assert.equal(suite.config.days, 4);
  assert.equal(suite.config.split, 'contiguous');
  await page.waitForFunction((id) => document.querySelector('[data-testid="summary-table"] tbody tr')?.dataset.runId === String(id), suite.id);
  for (const key of ['bwt_avg', 'bwt_rel_avg', 'learning_avg']) {
    assert.equal(Number(await attr(cell(key), 'data-value')), suite.summary[key], key);
  }
  const percent = `${(100 * suite.summary.bwt_rel_avg).toPrecision(4)}`.replace(/\.?0+$/, '');
  assert.equal(await page.locator(cell('bwt_rel_avg')).textContent(), `${suite.summary.bwt_rel_avg > 0 ? '+' : ''}${percent}%`);
  // Trial 0's R[t][i]: day i's line over t = i … 4, so 4 + 3 + 2 + 1 points, one line per day.
  await page.waitForFunction(() => document.querySelector('[data-testid="chart-retention"]')?.dataset.points === '10');
  assert.match(await page.locator(tid('retention-note')).textContent(), /One line per day i/);
  await page.locator('figure', { has: page.locator(tid('chart-retention')) }).screenshot({ path: join(ensureArtifacts(), 'retention.png') });
});

test('the results view draws grouped bars with whiskers, the thesis\u2019 figures beside ours, and the suite table', async () => {
  for (const id of Object.values(started)) {
    const row = page.locator(`${tid('run-list')} li[data-run-id="${id}"]`);
    await page.waitForFunction((run) => document.querySelector(`li[data-run-id="${run}"]`)?.dataset.status === 'finished', id);
    await row.locator(tid('compare-check')).check();
  }
  await page.click(tid('results'));
  await page.locator(tid('results-view')).waitFor();
  // Log likelihood: our two bars with whiskers and the thesis' printed one; RMSE and MSE: ours for both
  // runs, with whiskers, and the thesis' "RMSE".
  await page.waitForFunction(() => document.querySelector('[data-testid="results-ll"]')?.dataset.points === '3');
  assert.equal(await attr(tid('results-ll'), 'data-whiskers'), '2');
  assert.equal(await attr(tid('results-ll'), 'data-thesis'), '1');
  assert.equal(await attr(tid('results-rmse'), 'data-points'), '5');
  assert.equal(await attr(tid('results-rmse'), 'data-whiskers'), '4');
  assert.equal(await attr(tid('results-rmse'), 'data-thesis'), '1');
  const fields = (await api('/api/summary/fields')).body;
  assert.equal(await page.locator('#results-rmse-note').textContent(), fields.find((f) => f.name === 'rmse_avg').published_title);

  // The task × method table: the suite run in its cell, RMSE with bwt beneath.
  const table = tid('results-suite-table');
  await page.locator(table).waitFor();
  assert.deepEqual(await page.locator(`${table} tbody tr`).evaluateAll((trs) => trs.map((tr) => tr.dataset.task)), ['sine-4']);
  assert.deepEqual(await page.locator(`${table} thead th[data-method]`).evaluateAll((ths) => ths.map((th) => th.dataset.method)), ['online']);
  const suiteRun = (await api(`/api/runs/${started[SUITE_PRESET]}`)).body;
  const cell = page.locator(`${table} td[data-run-id="${suiteRun.id}"]`);
  assert.equal(Number(await cell.getAttribute('data-value')), suiteRun.summary.rmse_avg);
  assert.equal(Number(await cell.locator('[data-key="bwt_avg"]').getAttribute('data-value')), suiteRun.summary.bwt_avg);
  await page.locator(tid('results-view')).screenshot({ path: join(ensureArtifacts(), 'results.png') });

  // A cell opens its run.
  await cell.locator(tid('results-open-run')).click();
  await page.waitForFunction((id) => globalThis.wsmoe.selectedRun === id, suiteRun.id);
});

test('no console errors and no request left the server', () => {
  assert.deepEqual(watch.problems, []);
  assert.deepEqual(watch.external, []);
});
