// The WebSocket to /ws/live: JSON control messages out, JSON events and binary frames in.
import { decodeFrame } from './protocol.js';

export class LiveSocket {
  constructor(url = defaultUrl()) {
    this.url = url;
    this.handlers = new Map();
    this.ws = null;
    this.closedByUs = false;
    this.busy = false;
    this.queue = [];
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
    const ws = new WebSocket(this.url);
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      this.emit('open');
      for (const m of this.queue.splice(0)) ws.send(JSON.stringify(m));
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') {
        const msg = JSON.parse(ev.data);
        if (msg.type === 'busy') this.busy = true;
        this.emit(msg.type, msg);
        this.emit('message', msg);
      } else {
        this.emit('frame', decodeFrame(ev.data));
      }
    };
    ws.onclose = (ev) => {
      this.emit('close', ev);
      if (!this.closedByUs && !this.busy) setTimeout(() => this.connect(), 2000);
    };
  }

  send(msg) {
    if (this.ws && this.ws.readyState === WebSocket.OPEN) this.ws.send(JSON.stringify(msg));
    else this.queue.push(msg);
  }

  close() {
    this.closedByUs = true;
    if (this.ws) this.ws.close();
  }
}

function defaultUrl() {
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${proto}//${location.host}/ws/live`;
}
