// A run's live events: Server-Sent Events read over fetch + ReadableStream
// (EventSource cannot send the Authorization header), resumed with
// Last-Event-ID after a drop, and polling (GET /curves?after=SEQ and
// GET /runs/{id}) when streaming is not possible.

import { authFetch, api } from './api.js';
import { SseParser } from './lib/sse.js';

export const TERMINAL = new Set(['finished', 'failed', 'cancelled', 'interrupted']);

/**
 * Follows run `id` until it ends or stop() is called. Handlers (all optional):
 *   curve(point), progress({fraction, trials}), status({id, status, error}),
 *   model({trial, model}), mode('stream' | 'polling' | 'ended'), error(Error)
 * `after` is the last curve seq already known (points up to it are not re-sent).
 * Returns {stop(), get mode()}.
 */
export function followRun(id, handlers, { after = 0, pollInterval = 1000, forcePolling = false } = {}) {
  const controller = new AbortController();
  const { signal } = controller;
  let lastSeq = after;
  let mode = 'connecting';
  let ended = false;

  const call = (name, arg) => {
    try {
      handlers[name]?.(arg);
    } catch (error) {
      console.warn(`wsmoe: ${name} handler failed`, error);
    }
  };
  const setMode = (m) => {
    if (m === mode) return;
    mode = m;
    call('mode', m);
  };
  const end = () => {
    if (ended) return;
    ended = true;
    setMode('ended');
  };

  const onCurve = (point) => {
    if (typeof point.seq === 'number' && point.seq > lastSeq) lastSeq = point.seq;
    call('curve', point);
  };

  async function stream() {
    let failures = 0;
    while (!signal.aborted && !ended) {
      let response;
      try {
        const headers = { Accept: 'text/event-stream' };
        if (lastSeq > 0) headers['Last-Event-ID'] = String(lastSeq);
        response = await authFetch(`/api/runs/${encodeURIComponent(id)}/events`, { headers, signal, cache: 'no-store' });
      } catch (error) {
        if (signal.aborted) return;
        if (++failures >= 3) return poll();
        await sleep(500 * failures, signal);
        continue;
      }
      const type = response.headers.get('Content-Type') || '';
      if (!response.ok || !response.body || !type.includes('text/event-stream')) {
        // 404 for a run that never streamed here, 503 beyond the stream cap, or a proxy in the way: poll.
        response.body?.cancel().catch(() => {});
        return poll();
      }
      setMode('stream');
      const sawEvents = await read(response.body);
      if (signal.aborted || ended) return;
      // The stream ended without a final status: check where the run stands, then resume.
      const run = await api.run(id, { signal }).catch(() => null);
      if (run) {
        call('status', { id, status: run.status, error: run.error ?? null });
        if (run.progress) call('progress', run.progress);
        if (TERMINAL.has(run.status)) {
          await catchUp();
          return end();
        }
      }
      failures = sawEvents ? 0 : failures + 1;
      if (failures >= 3) return poll();
      await sleep(300 * (failures + 1), signal);
    }
  }

  /** Reads one response body to its end; returns whether any event arrived. */
  async function read(body) {
    const reader = body.getReader();
    const decoder = new TextDecoder();
    const parser = new SseParser();
    let any = false;
    const onAbort = () => reader.cancel().catch(() => {});
    signal.addEventListener('abort', onAbort, { once: true });
    try {
      for (;;) {
        const { value, done } = await reader.read();
        if (done) break;
        for (const event of parser.push(decoder.decode(value, { stream: true }))) {
          any = true;
          dispatch(event);
          if (ended) {
            reader.cancel().catch(() => {});
            return any;
          }
        }
      }
    } catch (error) {
      if (!signal.aborted) call('error', error);
    } finally {
      signal.removeEventListener('abort', onAbort);
    }
    return any;
  }

  function dispatch(event) {
    let data;
    try {
      data = event.data ? JSON.parse(event.data) : null;
    } catch {
      return;
    }
    switch (event.event) {
      case 'curve':
        if (data && event.id && data.seq === undefined) data.seq = Number(event.id);
        onCurve(data);
        break;
      case 'progress':
        call('progress', data);
        break;
      case 'model':
        call('model', data);
        break;
      case 'status':
        call('status', data);
        if (data && TERMINAL.has(data.status)) end();
        break;
      default:
        break; // heartbeats and unknown events
    }
  }

  /** Fetches the stored curve points after lastSeq, page by page while the server says there are more. */
  async function catchUp() {
    for (let guard = 0; guard < 1000 && !signal.aborted; guard++) {
      const { points, more } = await api.curves(id, lastSeq, { signal });
      const fresh = points.filter((p) => typeof p.seq !== 'number' || p.seq > lastSeq);
      for (const p of fresh) onCurve(p);
      if (!more || fresh.length === 0) return;
    }
  }

  async function poll() {
    setMode('polling');
    while (!signal.aborted && !ended) {
      try {
        await catchUp();
        const run = await api.run(id, { signal });
        call('status', { id, status: run.status, error: run.error ?? null });
        if (run.progress) call('progress', run.progress);
        if (TERMINAL.has(run.status)) {
          await catchUp();
          return end();
        }
        call('poll', run);
      } catch (error) {
        if (signal.aborted) return;
        call('error', error);
      }
      await sleep(pollInterval, signal);
    }
  }

  (forcePolling ? poll() : stream()).catch((error) => {
    if (!signal.aborted) call('error', error);
  });

  return {
    stop() {
      controller.abort();
    },
    get mode() {
      return mode;
    },
    get lastSeq() {
      return lastSeq;
    },
  };
}

function sleep(ms, signal) {
  return new Promise((resolve) => {
    if (signal?.aborted) return resolve();
    const timer = setTimeout(resolve, ms);
    signal?.addEventListener('abort', () => {
      clearTimeout(timer);
      resolve();
    }, { once: true });
  });
}
