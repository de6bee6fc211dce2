import { test } from 'node:test';
import assert from 'node:assert/strict';
import { SseParser } from '../js/lib/sse.js';

test('parses named events with ids across chunk boundaries', () => {
  const p = new SseParser();
  assert.deepEqual(p.push('id: 5\nevent: cur'), []);
  const events = p.push('ve\ndata: {"seq":5}\n\n: heartbeat\n\nevent: status\ndata: {"status":"finished"}\n\n');
  assert.deepEqual(events, [
    { event: 'curve', data: '{"seq":5}', id: '5' },
    { event: 'status', data: '{"status":"finished"}', id: '5' },
  ]);
  assert.equal(p.lastEventId, '5');
});

test('multi-line data, CRLF, missing space and default event name', () => {
  const p = new SseParser();
  const events = p.push('data:a\r\ndata: b\r\n\r\nid:7\r');
  assert.deepEqual(events, [{ event: 'message', data: 'a\nb', id: '' }]);
  assert.deepEqual(p.push('\ndata: x\n\n'), [{ event: 'message', data: 'x', id: '7' }]);
});

test('an event without data is not dispatched; retry is read', () => {
  const p = new SseParser();
  assert.deepEqual(p.push('event: progress\n\nretry: 3000\n\n'), []);
  assert.equal(p.retry, 3000);
});
