// followRun against a small local server: the SSE stream over fetch, resuming
// with Last-Event-ID after a dropped connection, and polling when the stream
// is refused.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import { followRun } from '../js/events.js';

function serve(handler) {
  return new Promise((resolve) => {
    const server = http.createServer(handler);
    server.listen(0, '127.0.0.1', () => {
      const base = `http://127.0.0.1:${server.address().port}`;
      const realFetch = globalThis.fetch;
      // The dashboard's paths are relative to the page; here, to the test server.
      globalThis.fetch = (path, options) => realFetch(new URL(path, base), options);
      resolve({ close: () => { globalThis.fetch = realFetch; server.close(); server.closeAllConnections?.(); } });
    });
  });
}

// GET /api/runs/{id} as the server sends it (docs/api.md), with `status` and `progress` given.
const runBody = (id, status, progress) => ({ id, status, config: { seed: 1, trials: 1 }, created: '2026-05-01T12:00:00.000Z',
  started: null, finished: null, progress, error: null, retry_of: null, sweep: null });

const point = (seq) => ({ seq, trial: 0, step: seq - 1, day: 1, phase: 'optimize', iteration: seq, model_size: 3, ll: -seq, rmse: 0.1, accepted: null });

function until(predicate, ms = 5000) {
  return new Promise((resolve, reject) => {
    const start = Date.now();
    const tick = () => (predicate() ? resolve() : Date.now() - start > ms ? reject(new Error('timeout')) : setTimeout(tick, 10));
    tick();
  });
}

test('streams events, resumes with Last-Event-ID after a drop, ends on the final status', async () => {
  const lastIds = [];
  let connections = 0;
  const server = await serve((req, res) => {
    if (req.url === '/api/runs/7/events') {
      connections++;
      lastIds.push(req.headers['last-event-id'] ?? null);
      res.writeHead(200, { 'Content-Type': 'text/event-stream' });
      res.write('retry: 3000\n\n');
      if (connections === 1) {
        res.write('event: status\ndata: {"id":7,"status":"running","error":null}\n\n');
        res.write(`event: curve\nid: 1\ndata: ${JSON.stringify(point(1))}\n\n`);
        res.write(`event: curve\nid: 2\ndata: ${JSON.stringify(point(2))}\n\n`);
        res.write('event: progress\ndata: {"fraction":0.5,"trials":[{"trial":0,"day":1,"phase":"optimize"}]}\n\n');
        res.write('event: model\ndata: {"trial":0,"model":{"gates":[]}}\n\n');
        res.end(); // dropped without a final status
      } else {
        res.write(`event: curve\nid: 3\ndata: ${JSON.stringify(point(3))}\n\n: heartbeat\n\n`);
        res.end('event: status\ndata: {"id":7,"status":"finished","error":null}\n\n');
      }
    } else if (req.url === '/api/runs/7') {
      res.writeHead(200, { 'Content-Type': 'application/json' });
      res.end(JSON.stringify(runBody(7, 'running', { fraction: 0.5, trials: [] })));
    } else {
      res.writeHead(404).end();
    }
  });
  const seen = { curves: [], statuses: [], progress: [], models: 0, modes: [] };
  const follower = followRun(7, {
    curve: (p) => seen.curves.push(p.seq),
    status: (s) => seen.statuses.push(s.status),
    progress: (p) => seen.progress.push(p.fraction),
    model: () => seen.models++,
    mode: (m) => seen.modes.push(m),
  });
  try {
    await until(() => seen.modes.includes('ended'));
    assert.deepEqual(seen.curves, [1, 2, 3]);
    assert.deepEqual(lastIds, [null, '2']);
    assert.equal(seen.statuses.at(-1), 'finished');
    assert.ok(seen.progress.includes(0.5));
    assert.equal(seen.models, 1);
    assert.deepEqual(seen.modes, ['stream', 'ended']);
  } finally {
    follower.stop();
    server.close();
  }
});

test('falls back to polling curves?after=SEQ and the run when the stream is refused', async () => {
  const afters = [];
  let polls = 0;
  const server = await serve((req, res) => {
    const url = new URL(req.url, 'http://x');
    if (url.pathname === '/api/runs/9/events') {
      res.writeHead(503, { 'Content-Type': 'application/json' }).end('{"error":"too many event streams","field":null}');
    } else if (url.pathname === '/api/runs/9/curves') {
      const after = Number(url.searchParams.get('after'));
      afters.push(after);
      const points = [1, 2, 3, 4].slice(0, Math.min(4, polls * 2)).map(point).filter((p) => p.seq > after);
      const last = points.at(-1)?.seq ?? after;
      res.writeHead(200, { 'Content-Type': 'application/json' }).end(JSON.stringify({ id: 9, status: 'running', points, last_seq: last, more: false }));
    } else if (url.pathname === '/api/runs/9') {
      polls++;
      res.writeHead(200, { 'Content-Type': 'application/json' })
        .end(JSON.stringify(runBody(9, polls >= 3 ? 'finished' : 'running', { fraction: Math.min(1, polls / 3), trials: [] })));
    } else {
      res.writeHead(404).end();
    }
  });
  const seen = { curves: [], modes: [], statuses: [] };
  const follower = followRun(9, {
    curve: (p) => seen.curves.push(p.seq),
    mode: (m) => seen.modes.push(m),
    status: (s) => seen.statuses.push(s.status),
  }, { pollInterval: 20 });
  try {
    await until(() => seen.modes.includes('ended'));
    assert.deepEqual(seen.modes, ['polling', 'ended']);
    assert.deepEqual(seen.curves, [1, 2, 3, 4]);
    assert.equal(afters[0], 0);
    assert.ok(afters.includes(2) && afters.includes(4), `after=${afters.join(',')}`);
    assert.equal(seen.statuses.at(-1), 'finished');
  } finally {
    follower.stop();
    server.close();
  }
});
