// The WebSocket to /ws/live: JSON control messages out, JSON events and binary frames in.
// A server that is busy (all live simulations in use) keeps this socket in line after its
// start and says its place, and the run starts (`started`) when a simulation frees; one
// whose line is full closes it and is asked again every few seconds; a dropped connection
// is reopened.
import { decodeFrame } from './protocol.js';

export const BUSY_RETRY_MS = 3000;

export class LiveSocket {
  constructor(url = defaultUrl()) {
    this.url = url;
    this.handlers = new Map();
    this.ws = null;
    this.closedByUs = false;
    this.busy = false;
    this.attempts = 0;
    this.retryMs = BUSY_RETRY_MS;
  }

  on(type, fn) {
    if (!this.handlers.has(type)) this.handlers.set(type, []);
    this.handlers.get(type).push(fn);
    return this;
  }

  emit(type, payload) {
    for (const fn of this.handlers.get(type) || []) fn(payload);
  }

  connect() {
    this.busy = false;
    this.attempts++;
    const ws = new WebSocket(typeof this.url === 'function' ? this.url() : this.url); // a function: asked anew each time
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => this.emit('open');
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') {
        const msg = JSON.parse(ev.data);
        if (msg.type === 'busy') this.busy = true;
        if (msg.type === 'hello') { this.attempts = 0; this.busy = false; }
        if (msg.type === 'started') this.busy = false; // its turn in line came
        this.emit(msg.type, msg);
        this.emit('message', msg);
      } else {
        this.emit('frame', decodeFrame(ev.data));
      }
    };
    ws.onclose = (ev) => {
      this.emit('close', ev);
      if (this.closedByUs) return;
      setTimeout(() => this.connect(), this.busy ? this.retryMs : 2000);
    };
  }

  get ready() { return !!this.ws && this.ws.readyState === WebSocket.OPEN && !this.busy; }

  // dropped while not connected: the page sends its whole setup again on 'hello'
  send(msg) {
    if (this.ready) this.ws.send(JSON.stringify(msg));
  }

  close() {
    this.closedByUs = true;
    if (this.ws) this.ws.close();
  }

  static defaultUrl() { return defaultUrl(); }
}

function defaultUrl() {
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${proto}//${location.host}/ws/live`;
}
