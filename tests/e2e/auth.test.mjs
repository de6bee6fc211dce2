// Browser test with `wsmoe serve --token`: the dashboard asks for the token
// once, keeps it for the tab, and sends it as a header on every request —
// the event stream and downloads included — never in a URL.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { startServer, launchBrowser, watchPage } from './helpers.mjs';

const TOKEN = 'e2e-secret-token-42';
let server, browser, page, watch;
const requests = [];
const tid = (id) => `[data-testid="${id}"]`;

before(async () => {
  server = await startServer({ token: TOKEN });
  browser = await launchBrowser();
  page = await (await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true })).newPage();
  watch = watchPage(page, server.url);
  page.on('request', (r) => requests.push({ url: r.url(), auth: r.headers().authorization ?? null }));
});

after(async () => {
  await browser?.close().catch(() => {});
  await server?.stop();
});

test('the token is asked for once and then sent with every API request', async () => {
  // The first API calls answer 401 (Chromium logs them): expected here.
  watch.allow((text) => /status of 401/.test(text));
  await page.goto(server.url);
  await page.waitForSelector('#token-dialog[open]');
  await page.fill('#token-input', TOKEN);
  await page.press('#token-input', 'Enter');
  await page.waitForFunction(() => document.querySelectorAll('[data-testid="preset"] option').length > 5);
  watch.allow(null);
  assert.equal(await page.evaluate(() => sessionStorage.getItem('wsmoe.token')), TOKEN);

  // Followed live (the event stream) rather than found finished, however fast the engine or slow the
  // browser: a run started first over the API holds the server's one run slot (an expert per point of d8,
  // minutes of work) until the dashboard shows its own run queued behind it; then it is cancelled.
  const authorised = { Authorization: `Bearer ${TOKEN}`, 'Content-Type': 'application/json' };
  const blocker = await fetch(`${server.url}/api/runs`, {
    method: 'POST',
    headers: authorised,
    body: JSON.stringify({ dataset: 'd8', days: 4, trials: 100, threads: 1 }),
  });
  assert.equal(blocker.status, 202);
  const { id: blockerId } = await blocker.json();
  await page.selectOption(tid('preset'), 'table-6.4-4days');
  await page.fill(tid('trials'), '2');
  await page.click('details[data-group="optimization"] > summary');
  await page.fill('#f-optimization-iterations', '150');
  await page.click(tid('start-run'));
  await page.waitForFunction(() => document.querySelector('#run-status')?.textContent === 'queued', null, { timeout: 30_000 });
  const cancel = await fetch(`${server.url}/api/runs/${blockerId}/cancel`, { method: 'POST', headers: authorised });
  assert.ok([200, 202].includes(cancel.status), `cancel answered ${cancel.status}`);
  await page.waitForFunction(() => document.querySelector('#run-status')?.textContent === 'finished', null, { timeout: 60_000 });
  await page.waitForFunction(() => Number(document.querySelector('[data-testid="chart-ll"]').dataset.points) > 0);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(tid('download-summary'))]);
  assert.match(readFileSync(await download.path(), 'utf8'), /^dataset,method,days,bounds,splitting_threshold,trials,/);

  // A reload in the same tab keeps the token: no dialog.
  await page.reload();
  await page.waitForFunction(() => document.querySelectorAll('[data-testid="preset"] option').length > 5);
  assert.equal(await page.isVisible('#token-dialog'), false);

  const api = requests.filter((r) => new URL(r.url).pathname.startsWith('/api/') && !r.url.endsWith('/api/health'));
  assert.ok(api.some((r) => r.url.includes('/events')), 'the event stream was opened');
  for (const r of requests) assert.ok(!r.url.includes(TOKEN), `no token in ${r.url}`);
  const withToken = api.filter((r) => r.auth === `Bearer ${TOKEN}`);
  const after = api.slice(api.findIndex((r) => r.auth));
  assert.ok(withToken.length > 5);
  assert.deepEqual(after.filter((r) => r.auth !== `Bearer ${TOKEN}`).map((r) => r.url), [], 'every request after the dialog carries the token');
});

test('dismissing the dialog stops asking until the top bar’s button is used', async () => {
  const other = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
  const otherWatch = watchPage(other, server.url);
  otherWatch.allow((text) => /status of 401/.test(text));
  await other.goto(server.url);
  await other.waitForSelector('#token-dialog[open]');
  await other.keyboard.press('Escape');
  await other.waitForSelector('#token-button:not([hidden])');
  await other.waitForTimeout(2500); // a polling period: no new dialog
  assert.equal(await other.isVisible('#token-dialog'), false);
  await other.click('#token-button');
  await other.waitForSelector('#token-dialog[open]');
  await other.fill('#token-input', TOKEN);
  await other.click('#token-dialog button[value="ok"]');
  await other.waitForFunction(() => document.querySelectorAll('[data-testid="preset"] option').length > 5);
  await other.waitForSelector('#token-button', { state: 'hidden' });
  assert.deepEqual(otherWatch.problems, []);
  await other.context().close();
});

test('no console errors and no request left the server', () => {
  assert.deepEqual(watch.problems, []);
  assert.deepEqual(watch.external, []);
});

test('neither the token nor a wrong one ever reaches the server’s output', async () => {
  const wrong = 'e2e-wrong-token-77';
  const refused = [
    await fetch(`${server.url}/api/runs`, { headers: { Authorization: `Bearer ${wrong}` } }),
    await fetch(`${server.url}/api/runs?token=${wrong}`),
    await fetch(`${server.url}/api/runs/1?access_token=${TOKEN}`),
  ];
  assert.deepEqual(refused.map((r) => r.status), [401, 401, 401]);
  const output = server.log();
  assert.match(output, /\/api/, 'the server wrote its start-up lines');
  assert.equal(output.includes(TOKEN), false, 'the token is not in the output');
  assert.equal(output.includes(wrong), false, 'a wrong token is not in the output');
});
