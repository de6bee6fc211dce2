// An incremental parser for the Server-Sent Events wire format (WHATWG HTML
// §9.2.6): feed it decoded text chunks as they arrive, get whole events.
// Pure (unit tested); events.js drives it from a fetch ReadableStream.

export class SseParser {
  constructor() {
    this.buffer = '';
    this.data = [];
    this.event = '';
    this.lastEventId = '';
    this.idSeen = false;
    this.retry = null;
  }

  /**
   * Feeds a chunk; returns the events it completed, each
   * {event: name ('message' by default), data: text, id: last event id}.
   * Comment lines (heartbeats, ':' first) are ignored.
   */
  push(chunk) {
    this.buffer += chunk;
    const events = [];
    for (;;) {
      const match = /\r\n|\r|\n/.exec(this.buffer);
      if (!match) break;
      // A lone '\r' at the very end may be the first half of '\r\n': wait for more.
      if (match[0] === '\r' && match.index === this.buffer.length - 1) break;
      const line = this.buffer.slice(0, match.index);
      this.buffer = this.buffer.slice(match.index + match[0].length);
      const event = this.line(line);
      if (event) events.push(event);
    }
    return events;
  }

  line(line) {
    if (line === '') return this.dispatch();
    if (line.startsWith(':')) return null;
    const colon = line.indexOf(':');
    const field = colon < 0 ? line : line.slice(0, colon);
    let value = colon < 0 ? '' : line.slice(colon + 1);
    if (value.startsWith(' ')) value = value.slice(1);
    switch (field) {
      case 'data': this.data.push(value); break;
      case 'event': this.event = value; break;
      case 'id': if (!value.includes('\0')) { this.lastEventId = value; this.idSeen = true; } break;
      case 'retry': if (/^\d+$/.test(value)) this.retry = Number(value); break;
      default: break;
    }
    return null;
  }

  dispatch() {
    if (this.data.length === 0) {
      this.event = '';
      return null;
    }
    const event = { event: this.event || 'message', data: this.data.join('\n'), id: this.lastEventId };
    this.data = [];
    this.event = '';
    return event;
  }
}
