// Browser test of the dashboard against a real `wsmoe serve` (issue 5):
// preset → threshold → start a run → progress and live charts → finished
// summary equal to GET /api/runs/{id} → curves.csv download → compare → field
// errors; no console errors, no request leaving the server; screenshots in
// tests/e2e/artifacts/.
//
//   cd frontend && npm ci && npm run vendor && npm run test:e2e
//   (WSMOE_BIN=path/to/wsmoe to test another binary; default build/wsmoe)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { openDashboard, ensureArtifacts, sleep } from './helpers.mjs';

let dashboard;
let server;
let page;
let watch;
let runId;

const tid = (id) => `[data-testid="${id}"]`;
const api = (path, options) => dashboard.api(path, options);

before(async () => {
  dashboard = await openDashboard();
  ({ server, page, watch } = dashboard);
});

after(async () => {
  await dashboard?.close();
});

async function openGroup(name) {
  const details = page.locator(`details[data-group="${name}"]`);
  if (!(await details.evaluate((d) => d.open))) await details.locator('summary').click();
}

test('the dashboard loads with presets and built-in datasets', async () => {
  await page.waitForFunction(() => document.querySelectorAll('[data-testid="preset"] option').length > 5);
  const presets = await page.locator(`${tid('preset')} option`).evaluateAll((options) => options.map((o) => o.value));
  const fromApi = (await api('/api/presets')).body;
  for (const p of fromApi) assert.ok(presets.includes(p.name), `preset ${p.name} in the menu`);
  const datasets = await page.locator(`${tid('dataset')} option`).evaluateAll((options) => options.map((o) => o.value));
  assert.ok(datasets.includes('sine') && datasets.includes('nelson'));
  // Every stable test id of the issue is on the page.
  for (const id of ['preset', 'profile', 'dataset', 'dataset-upload', 'method', 'splitting-threshold', 'pruning-threshold', 'bounds',
    'max-bound', 'days', 'split', 'trials', 'seed', 'start-run', 'run-list', 'compare', 'chart-model', 'chart-gates',
    'chart-ll', 'chart-rmse', 'chart-size', 'chart-retention', 'summary-table', 'download-summary', 'download-trials',
    'download-curves', 'download-model', 'download-output-errors']) {
    assert.equal(await page.locator(tid(id)).count(), 1, `data-testid=${id}`);
  }
});

test('a preset fills the form and the threshold slider follows the typed value', async () => {
  await page.selectOption(tid('preset'), 'table-6.4-10days');
  const preset = (await api('/api/presets')).body.find((p) => p.name === 'table-6.4-10days');
  assert.equal(await page.inputValue(tid('profile')), preset.config.profile ?? 'default', 'the preset\u2019s profile');
  assert.equal(await page.inputValue(tid('days')), '10');
  assert.equal(await page.inputValue(tid('method')), 'wake_sleep');
  assert.equal(await page.isChecked(tid('bounds')), true);
  assert.equal(await page.inputValue(tid('splitting-threshold')), '1e-60');
  await page.fill(tid('splitting-threshold'), '1e-50');
  assert.equal(await page.inputValue(tid('splitting-threshold-slider')), '-50');
  // Moving the slider writes a power of ten back.
  await page.locator(tid('splitting-threshold-slider')).focus();
  await page.keyboard.press('ArrowLeft');
  assert.equal(await page.inputValue(tid('splitting-threshold')), '1e-51');
  await page.keyboard.press('ArrowRight');
  assert.equal(await page.inputValue(tid('splitting-threshold')), '1e-50');
  await page.fill(tid('trials'), '2');
  // Nights of 800 EM iterations: the run spans many progress events.
  await openGroup('optimization');
  await page.fill('#f-optimization-iterations', '800');
});

test('starting a run shows its progress and live charts, then the finished summary', async () => {
  // Followed from before it starts however fast the engine: a run started first over the API holds the
  // server's one run slot, so the dashboard's run waits queued behind it, its row already in the list.
  const blocker = await api('/api/runs', {
    method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ days: 10, trials: 10, optimization: { iterations: 300 } }),
  });
  assert.equal(blocker.status, 202);
  // Every progress value the runs list shows, recorded in the page as it changes (a fast run's day ends
  // can come closer together than the samples below).
  await page.evaluate(() => {
    const shown = (globalThis.shownFractions = []);
    const record = (bar) => {
      const row = bar.closest('li[data-run-id]');
      if (row) shown.push([Number(row.dataset.runId), Number(bar.getAttribute('data-fraction'))]);
    };
    new MutationObserver((changes) => {
      for (const change of changes) {
        if (change.type === 'attributes') record(change.target);
        for (const node of change.addedNodes ?? [])
          if (node.querySelectorAll) node.querySelectorAll('[data-testid="run-progress"][data-fraction]').forEach(record);
      }
    }).observe(document.querySelector('[data-testid="run-list"]'),
      { subtree: true, childList: true, attributes: true, attributeFilter: ['data-fraction'] });
  });
  await page.click(tid('start-run'));
  await page.waitForFunction(() => globalThis.wsmoe?.selectedRun !== null && globalThis.wsmoe?.selectedRun !== undefined);
  runId = await page.evaluate(() => globalThis.wsmoe.selectedRun);
  const run = (await api(`/api/runs/${runId}`)).body;
  assert.equal(run.config.online.splitting_threshold, 1e-50, 'the typed threshold was sent');
  assert.equal(run.config.days, 10);
  assert.equal(run.config.optimization.iterations, 800);
  assert.equal(run.config.trials, 2);

  // The run's row in the list, its progress bar sampled until the run ends.
  const row = page.locator(`${tid('run-list')} li[data-run-id="${runId}"]`);
  await row.waitFor();
  const fractions = [];
  const deadline = Date.now() + 180_000;
  let status = '';
  while (Date.now() < deadline) {
    fractions.push(Number(await row.locator(tid('run-progress')).getAttribute('data-fraction')));
    status = await row.getAttribute('data-status');
    if (status === 'finished' || status === 'failed') break;
    await sleep(20);
  }
  assert.equal(status, 'finished', `run ended ${status}`);
  fractions.push(Number(await row.locator(tid('run-progress')).getAttribute('data-fraction')));
  await page.waitForFunction(() => document.querySelector('#run-status')?.textContent === 'finished');
  const shown = (await page.evaluate(() => globalThis.shownFractions)).filter(([id]) => id === runId).map(([, f]) => f);
  assert.ok(shown.length > 0, 'the run\u2019s row showed its progress');
  assert.ok([...fractions, ...shown].some((f) => f > 0 && f < 1),
    `the progress bar moved through intermediate values: ${[...new Set([...fractions, ...shown])].join(' ')}`);
  for (let i = 1; i < shown.length; i++) assert.ok(shown[i] >= shown[i - 1] - 1e-12, 'the list never shows progress go back');
  for (let i = 1; i < fractions.length; i++) assert.ok(fractions[i] >= fractions[i - 1] - 1e-12, 'progress never goes back');
  assert.equal(fractions.at(-1), 1);

  // Every chart received data.
  for (const id of ['chart-model', 'chart-gates', 'chart-ll', 'chart-rmse', 'chart-size', 'chart-retention', 'chart-predicted']) {
    await page.waitForFunction((sel) => Number(document.querySelector(sel)?.dataset.points ?? 0) > 0, tid(id), { timeout: 20_000 });
  }
  const curvesCount = await page.evaluate(() => globalThis.wsmoe.curvePoints);
  const stored = (await api(`/api/runs/${runId}/curves?after=0`)).body;
  assert.equal(curvesCount, stored.points.length, 'every curve point reached the page');

  // The summary table holds exactly the numbers of GET /api/runs/{id}.
  const finished = (await api(`/api/runs/${runId}`)).body;
  await page.waitForSelector(`${tid('summary-table')} td[data-key="rmse_avg"]`);
  const cells = await page.locator(`${tid('summary-table')} tbody tr:first-child td[data-key]`).evaluateAll((tds) =>
    tds.map((td) => [td.dataset.key, td.dataset.value]));
  assert.ok(cells.length >= 9);
  for (const [key, value] of cells) {
    assert.equal(Number(value), finished.summary[key], `${key}: table ${value}, API ${finished.summary[key]}`);
  }

  // The values its trials learned with: trial 0's as its row in GET /api/runs/{id} has them, "auto" where its config says so.
  await page.waitForSelector(`${tid('learned-table')} tbody tr`);
  const learned = await page.locator(`${tid('learned-table')} tbody tr`).evaluateAll((trs) =>
    trs.map((tr) => [tr.dataset.key, tr.dataset.rule, tr.querySelector('td[data-value]').dataset.value]));
  assert.deepEqual(learned.map(([key]) => key).sort(), ['online.expert_variance', 'online.gate_variance', 'online.p_init', 'online.window']);
  const trial0 = finished.trials.find((t) => t.trial === 0);
  for (const [key, rule, value] of learned) {
    const column = key.slice('online.'.length);
    assert.equal(Number(value), trial0[column], `${key}: table ${value}, API ${trial0[column]}`);
    assert.equal(rule, finished.config.online[column] === 'auto' ? 'auto' : '', key);
  }
});

test('curves.csv downloads through fetch with its header', async () => {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(tid('download-curves'))]);
  assert.match(download.suggestedFilename(), /curves\.csv$/);
  assert.ok(download.url().startsWith('blob:'), 'downloaded from an object URL, not a URL with a token');
  const text = readFileSync(await download.path(), 'utf8');
  assert.equal(text.split('\n')[0], 'trial,step,day,phase,iteration,model_size,ll,rmse,accepted,'
    + 'val_points,val_mean_ll_before,val_mean_ll_after,val_rmse_before,val_rmse_after,reason');
  const fromApi = await (await fetch(`${server.url}/api/runs/${runId}/curves.csv`)).text();
  assert.equal(text, fromApi);
});

test('hovering a night on the LL chart shows what its validation compared and why', async () => {
  const canvas = page.locator(tid('chart-ll'));
  await canvas.scrollIntoViewIfNeeded();
  // The first night marker (kept or rejected) of the selected trial, in the canvas' CSS pixels.
  const target = await canvas.evaluate((element) => {
    const chart = globalThis.Chart.getChart(element);
    const index = [1, 2].find((i) => chart.data.datasets[i].data.length > 0);
    const { x, y } = chart.getDatasetMeta(index).data[0];
    return { x, y, reason: chart.data.datasets[index].data[0].point.reason };
  });
  assert.ok(['accepted', 'll', 'rmse', 'll_rmse'].includes(target.reason), `a reason code: ${target.reason}`);
  const box = await canvas.boundingBox();
  await page.mouse.move(box.x + target.x, box.y + target.y);
  const lines = await canvas.evaluate(async (element) => {
    const chart = globalThis.Chart.getChart(element);
    for (let i = 0; i < 50 && !(chart.tooltip.opacity > 0); i++) await new Promise((r) => setTimeout(r, 50));
    return chart.tooltip.body.flatMap((b) => b.lines);
  });
  const text = lines.join('\n');
  assert.match(text, /validate \d+\)/, text);
  assert.match(text, new RegExp(`\\(${target.reason}\\), on \\d+ validation points:`), text);
  assert.match(text, /mean LL per point \S+ → \S+/, text);
  assert.match(text, /RMSE \S+ → \S+/, text);
  await page.mouse.move(0, 0);
});

test('the finished dashboard, wide and narrow (screenshots)', async () => {
  const dir = ensureArtifacts();
  await page.evaluate(() => window.scrollTo(0, 0));
  await sleep(200);
  await page.screenshot({ path: join(dir, 'dashboard.png'), fullPage: false });
  await page.screenshot({ path: join(dir, 'dashboard-full.png'), fullPage: true });
  await page.setViewportSize({ width: 420, height: 900 });
  await sleep(300);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  assert.ok(overflow <= 1, `no horizontal scrolling in a narrow window (overflow ${overflow}px)`);
  await page.screenshot({ path: join(dir, 'dashboard-narrow.png'), fullPage: false });
  await page.setViewportSize({ width: 1280, height: 800 });
  await sleep(200);
});

test('compare overlays the curves and summaries of two runs', async () => {
  // A second, small run through the API.
  const created = await api('/api/runs', {
    method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ dataset: 'sine', method: 'online', trials: 2, epochs: 2, online: { splitting_threshold: 1e-60 } }),
  });
  assert.equal(created.status, 202);
  const second = created.body.id;
  for (let i = 0; i < 600; i++) {
    if ((await api(`/api/runs/${second}`)).body.status === 'finished') break;
    await sleep(100);
  }
  const secondRow = page.locator(`${tid('run-list')} li[data-run-id="${second}"]`);
  await secondRow.waitFor({ timeout: 10_000 });
  await page.waitForFunction((id) => document.querySelector(`li[data-run-id="${id}"]`)?.dataset.status === 'finished', second);
  await secondRow.locator(tid('compare-check')).check();
  await page.locator(`${tid('run-list')} li[data-run-id="${runId}"] ${tid('compare-check')}`).check();
  await page.click(tid('compare'));
  await page.waitForFunction(() => Number(document.querySelector('[data-testid="compare-ll"]')?.dataset.points ?? 0) > 0);
  await page.waitForFunction(() => Number(document.querySelector('[data-testid="compare-rmse"]')?.dataset.points ?? 0) > 0);
  const rows = await page.locator(`${tid('compare-table')} tbody tr[data-run-id]`).evaluateAll((trs) => trs.map((tr) => Number(tr.dataset.runId)));
  assert.deepEqual(rows.sort(), [runId, second].sort());
  await page.click('#compare-close');
});

test('cancel, retry and delete from the runs list', async () => {
  const created = await api('/api/runs', {
    method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ dataset: 'sine', days: 20, trials: 2, optimization: { iterations: 5000 }, validation: { enabled: false } }),
  });
  assert.equal(created.status, 202);
  const id = created.body.id;
  const row = page.locator(`${tid('run-list')} li[data-run-id="${id}"]`);
  await row.waitFor({ timeout: 10_000 });
  await row.locator(tid('cancel-run')).click();
  await page.waitForFunction((i) => document.querySelector(`li[data-run-id="${i}"]`)?.dataset.status === 'cancelled', id, { timeout: 30_000 });
  assert.equal((await api(`/api/runs/${id}`)).body.status, 'cancelled');
  assert.equal(await row.locator(tid('cancel-run')).isVisible(), false);

  await row.locator(tid('retry-run')).click();
  await page.waitForFunction((i) => globalThis.wsmoe.selectedRun > i, id);
  const retried = await page.evaluate(() => globalThis.wsmoe.selectedRun);
  assert.equal((await api(`/api/runs/${retried}`)).body.retry_of, id);

  // Delete asks for a second click.
  const retriedRow = page.locator(`${tid('run-list')} li[data-run-id="${retried}"]`);
  await retriedRow.locator(tid('delete-run')).click();
  assert.match(await retriedRow.locator(tid('delete-run')).textContent(), /Really/);
  await retriedRow.locator(tid('delete-run')).click();
  await retriedRow.waitFor({ state: 'detached', timeout: 15_000 });
  assert.equal((await api(`/api/runs/${retried}`)).status, 404);
  await row.locator(tid('delete-run')).click();
  await row.locator(tid('delete-run')).click();
  await row.waitFor({ state: 'detached', timeout: 15_000 });
  await page.locator(`${tid('run-list')} li[data-run-id="${runId}"] ${tid('run-select')}`).click();
  await page.waitForFunction((i) => globalThis.wsmoe.selectedRun === i, runId);
});

test('a poll answered late never drops a run created since', async () => {
  // The list's polls overlap (the timer, Refresh, a cancel, a retry, a run's end). Hold one poll's answer,
  // taken before a run is created, until a later poll has shown that run: the late answer must not remove it.
  let held;
  const taken = new Promise((resolveTaken) => {
    page.route(/\/api\/runs\?/, async (route) => {
      if (held) return route.continue();
      held = { route, response: await route.fetch() };
      resolveTaken();
    });
  });
  await page.click('#refresh-runs');
  await taken;
  const created = await api('/api/runs', {
    method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ dataset: 'sine', days: 1, trials: 1 }),
  });
  assert.equal(created.status, 202);
  const id = created.body.id;
  await page.click('#refresh-runs');
  await page.locator(`${tid('run-list')} li[data-run-id="${id}"]`).waitFor({ timeout: 10_000 });
  await page.evaluate((i) => {
    globalThis.removedRows = [];
    const list = document.querySelector('[data-testid="run-list"]');
    new MutationObserver((records) => {
      for (const record of records)
        for (const node of record.removedNodes) if (node.dataset?.runId === String(i)) globalThis.removedRows.push(i);
    }).observe(list, { childList: true });
  }, id);
  await held.route.fulfill({ response: held.response });
  await page.unroute(/\/api\/runs\?/);
  await sleep(500); // the late answer is handled well within this
  assert.deepEqual(await page.evaluate(() => globalThis.removedRows), [], 'the late answer removed the new run');
  assert.equal((await api(`/api/runs/${id}`, { method: 'DELETE' })).status, 204);
});

test('a run started from a finished run’s model (init_model)', async () => {
  await page.click('#run-form button.ghost'); // Reset
  await page.fill(tid('trials'), '1');
  await openGroup('init');
  await page.selectOption(tid('init-model'), String(runId));
  await page.fill(tid('init-model-trial'), '1');
  await page.click(tid('start-run'));
  await page.waitForFunction((i) => globalThis.wsmoe.selectedRun > i, runId);
  const id = await page.evaluate(() => globalThis.wsmoe.selectedRun);
  await page.waitForFunction(() => document.querySelector('#run-status')?.textContent === 'finished', null, { timeout: 60_000 });
  const run = (await api(`/api/runs/${id}`)).body;
  assert.deepEqual(run.config.init_model, { run: runId, trial: 1 });
  await page.selectOption(tid('init-model'), '');
  await page.locator(`${tid('run-list')} li[data-run-id="${runId}"] ${tid('run-select')}`).click();
});

test('bad values show field errors next to their fields', async () => {
  // Typed nonsense: caught in the browser.
  await page.fill(tid('splitting-threshold'), 'abc');
  await page.click(tid('start-run'));
  const thresholdError = page.locator(`[data-field="online.splitting_threshold"] ${tid('field-error')}`);
  await thresholdError.waitFor();
  assert.match(await thresholdError.textContent(), /number/);
  assert.equal(await page.getAttribute(tid('splitting-threshold'), 'aria-invalid'), 'true');
  await page.fill(tid('splitting-threshold'), '1e-50');
  assert.equal(await thresholdError.count(), 0, 'editing the field clears its error');

  // Out of the schema's range: caught in the browser too, worded as the server words it.
  const before = (await api('/api/runs?limit=1000')).body.total;
  await openGroup('online');
  await page.selectOption('#f-online-window', 'number'); // a number in place of its rule ("auto")
  await page.fill('#f-online-window-number', '0');
  await page.click(tid('start-run'));
  const windowError = page.locator(`[data-field="online.window"] ${tid('field-error')}`);
  await windowError.waitFor();
  assert.equal(await windowError.textContent(), 'Window L must be at least 1 (got 0)');
  assert.ok(await windowError.isVisible());
  await page.fill('#f-online-window-number', '25');
  assert.equal(await windowError.count(), 0);

  // What only the data can tell: the server's 400 {"error", "field"} lands next to the field.
  watch.allow((text) => /status of 400/.test(text));
  await page.fill(tid('days'), '100000');
  await page.click(tid('start-run'));
  const daysError = page.locator(`[data-field="days"] ${tid('field-error')}`);
  await daysError.waitFor();
  assert.match(await daysError.textContent(), /days \(100000\) exceeds the number of training samples/);
  assert.ok(await daysError.isVisible());
  watch.allow(null);
  assert.equal((await api('/api/runs?limit=1000')).body.total, before, 'no run was created');
  await sleep(200); // the form scrolls the error into view itself
  await page.screenshot({ path: join(ensureArtifacts(), 'field-error.png') });
  await page.fill(tid('days'), '1');
  assert.equal(await daysError.count(), 0);
});

test('no console errors and no request left the server', () => {
  assert.deepEqual(watch.problems, []);
  assert.deepEqual(watch.external, []);
});
