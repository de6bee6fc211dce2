// Shared set-up of the browser tests: a real `wsmoe serve` on a free loopback
// port with a fresh data folder, and headless Chromium driven by playwright-core.
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, existsSync, mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createRequire } from 'node:module';
import net from 'node:net';

const here = dirname(fileURLToPath(import.meta.url));
export const repoRoot = resolve(here, '..', '..');
export const frontendDir = join(repoRoot, 'frontend');
export const artifactsDir = join(here, 'artifacts');

// playwright-core is a dev dependency of frontend/ (frontend/package.json).
const require = createRequire(join(frontendDir, 'package.json'));
export const { chromium } = require('playwright-core');

export const CHROMIUM = process.env.CHROMIUM_PATH || '/usr/bin/chromium';
export const WSMOE_BIN = resolve(process.env.WSMOE_BIN || join(here, '..', '..', 'build', 'wsmoe'));

export function freePort() {
  return new Promise((resolvePort, reject) => {
    const server = net.createServer();
    server.unref();
    server.on('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const { port } = server.address();
      server.close(() => resolvePort(port));
    });
  });
}

/** Starts `wsmoe serve`; resolves to {url, port, stop(), log()} once /api/health answers. */
export async function startServer({ token, extraArgs = [] } = {}) {
  if (!existsSync(WSMOE_BIN)) throw new Error(`no wsmoe binary at ${WSMOE_BIN} (set WSMOE_BIN)`);
  if (!existsSync(join(frontendDir, 'vendor', 'chart.umd.js'))) {
    throw new Error('frontend/vendor/chart.umd.js is missing: run `npm ci && npm run vendor` in frontend/');
  }
  const port = await freePort();
  const dataDir = mkdtempSync(join(tmpdir(), 'wsmoe-e2e-'));
  const args = ['serve', '--host', '127.0.0.1', '--port', String(port), '--data-dir', dataDir, '--static-dir', frontendDir, ...extraArgs];
  if (token) args.push('--token', token);
  const child = spawn(WSMOE_BIN, args, { cwd: repoRoot, stdio: ['ignore', 'pipe', 'pipe'] });
  let output = '';
  child.stdout.on('data', (d) => { output += d; });
  child.stderr.on('data', (d) => { output += d; });
  let exited = null;
  child.on('exit', (code, signal) => { exited = { code, signal }; });
  const url = `http://127.0.0.1:${port}`;
  const deadline = Date.now() + 30_000;
  for (;;) {
    if (exited) throw new Error(`wsmoe serve exited (${JSON.stringify(exited)}):\n${output}`);
    try {
      const response = await fetch(`${url}/api/health`);
      if (response.ok) break;
    } catch { /* not listening yet */ }
    if (Date.now() > deadline) {
      child.kill('SIGKILL');
      throw new Error(`wsmoe serve did not answer /api/health within 30 s:\n${output}`);
    }
    await new Promise((r) => setTimeout(r, 100));
  }
  return {
    url,
    port,
    log: () => output,
    async stop() {
      if (!exited) {
        child.kill('SIGTERM');
        const done = new Promise((r) => child.once('exit', r));
        const timeout = new Promise((r) => setTimeout(r, 5000, 'timeout'));
        if ((await Promise.race([done, timeout])) === 'timeout') child.kill('SIGKILL');
      }
      rmSync(dataDir, { recursive: true, force: true });
    },
  };
}

export async function launchBrowser() {
  return chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--disable-gpu'],
  });
}

/**
 * Watches a page for console errors, uncaught exceptions and requests that
 * leave the server. `allow(text)` marks console errors that a step expects
 * (the network error Chromium logs for a deliberate 400).
 */
export function watchPage(page, baseUrl) {
  const problems = [];
  const external = [];
  const allowed = [];
  const state = { allow: null };
  page.on('console', (msg) => {
    if (msg.type() !== 'error') return;
    const text = msg.text();
    if (state.allow && state.allow(text, msg)) allowed.push(text);
    else problems.push(`console error: ${text} (${msg.location()?.url ?? ''})`);
  });
  page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
  page.on('request', (request) => {
    const u = request.url();
    if (!u.startsWith(baseUrl) && !u.startsWith('blob:') && !u.startsWith('data:')) external.push(u);
  });
  return {
    problems, external, allowed,
    allow(fn) { state.allow = fn; },
  };
}

export function ensureArtifacts() {
  mkdirSync(artifactsDir, { recursive: true });
  return artifactsDir;
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/**
 * A `wsmoe serve`, headless Chromium and a page on its dashboard, watched (watchPage):
 * {server, browser, context, page, watch, api(path, options) → {status, body}, close()}.
 * `api` parses JSON bodies and returns any other body as text.
 */
export async function openDashboard({ viewport = { width: 1280, height: 800 } } = {}) {
  const server = await startServer();
  const browser = await launchBrowser();
  const context = await browser.newContext({ viewport, acceptDownloads: true });
  const page = await context.newPage();
  const watch = watchPage(page, server.url);
  await page.goto(server.url, { waitUntil: 'load' });
  return {
    server, browser, context, page, watch,
    async api(path, options) {
      const response = await fetch(`${server.url}${path}`, options);
      const text = await response.text();
      const json = response.headers.get('content-type')?.includes('json');
      return { status: response.status, body: text === '' ? null : json ? JSON.parse(text) : text };
    },
    async close() {
      await context.close().catch(() => {});
      await browser.close().catch(() => {});
      if (process.env.E2E_SERVER_LOG) console.log(server.log());
      await server.stop();
    },
  };
}
