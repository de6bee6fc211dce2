// Browser test: uploading a CSV with two inputs, running on it, and the D ≥ 2
// views (inputs with gate ellipses on two chosen dimensions, predicted against
// actual); a malformed upload shows its error next to the upload control.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { startServer, launchBrowser, watchPage, ensureArtifacts } from './helpers.mjs';

let server, browser, page, watch;
const tid = (id) => `[data-testid="${id}"]`;

function planeCsv(rows = 240) {
  let text = 'u,v,z\n';
  let s = 7;
  const rand = () => ((s = (s * 16807) % 2147483647) / 2147483647);
  for (let n = 0; n < rows; n++) {
    const u = rand() * 6, v = rand() * 4 - 2;
    text += `${u.toFixed(4)},${v.toFixed(4)},${(Math.sin(u) + 0.5 * v + 0.05 * (rand() - 0.5)).toFixed(5)}\n`;
  }
  return text;
}

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  page = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
  watch = watchPage(page, server.url);
  await page.goto(server.url);
  await page.waitForFunction(() => document.querySelectorAll('[data-testid="preset"] option').length > 5);
});

after(async () => {
  await browser?.close().catch(() => {});
  await server?.stop();
});

test('an uploaded CSV becomes a dataset and a run on it shows the D ≥ 2 views', async () => {
  await page.click('details.upload > summary');
  await page.setInputFiles(tid('dataset-upload'), { name: 'plane.csv', mimeType: 'text/csv', buffer: Buffer.from(planeCsv()) });
  assert.equal(await page.inputValue(tid('dataset-upload-name')), 'plane');
  await page.click(tid('dataset-upload-submit'));
  await page.waitForFunction(() => document.querySelector('[data-testid="dataset"]').value === 'plane');
  const listed = await fetch(`${server.url}/api/datasets`).then((r) => r.json());
  assert.ok(listed.some((d) => d.name === 'plane'));
  // The split column menu names the CSV's inputs.
  await page.waitForFunction(() => [...document.querySelectorAll('[data-testid="split-column"] option')].map((o) => o.textContent).join('|') === '0: u|1: v');

  await page.selectOption(tid('method'), 'online');
  await page.fill(tid('trials'), '1');
  await page.fill(tid('splitting-threshold'), '1e-3');
  await page.click(tid('start-run'));
  await page.waitForFunction(() => document.querySelector('#run-status')?.textContent === 'finished', null, { timeout: 60_000 });
  const id = await page.evaluate(() => globalThis.wsmoe.selectedRun);
  const run = await fetch(`${server.url}/api/runs/${id}`).then((r) => r.json());
  assert.equal(run.status, 'finished');
  await page.waitForFunction(() => Number(document.querySelector('[data-testid="chart-model"]').dataset.points) > 240, null, { timeout: 20_000 });
  await page.waitForFunction(() => Number(document.querySelector('[data-testid="chart-predicted"]').dataset.points) > 0, null, { timeout: 20_000 });
  await page.waitForFunction(() => Number(document.querySelector('[data-testid="chart-gates"]').dataset.points) > 0);
  assert.equal(await page.isVisible('#dims-control'), true);
  // Swapping the dimensions redraws in place.
  await page.selectOption('#dim-x', '1');
  await page.selectOption('#dim-y', '0');
  await page.waitForTimeout(300);
  assert.ok(Number(await page.getAttribute(tid('chart-model'), 'data-points')) > 240);
  await page.screenshot({ path: join(ensureArtifacts(), 'dataset-2d.png') });
});

test('a malformed upload shows the server’s error next to the upload control', async () => {
  watch.allow((text) => /status of 400/.test(text));
  await page.setInputFiles(tid('dataset-upload'), { name: 'broken.csv', mimeType: 'text/csv', buffer: Buffer.from('a,b\n1,2\n3,oops\n') });
  await page.click(tid('dataset-upload-submit'));
  const error = page.locator(`.upload-body ${tid('field-error')}`);
  await error.waitFor();
  assert.ok((await error.textContent()).length > 0);
  watch.allow(null);
});

test('no console errors and no request left the server', () => {
  assert.deepEqual(watch.problems, []);
  assert.deepEqual(watch.external, []);
});
