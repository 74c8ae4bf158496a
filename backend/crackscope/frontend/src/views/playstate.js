// Play/Pause as the server has it.  A click makes the request pending (the button is
// disabled and says so) until the server acknowledges it; stats that were on their way
// before the acknowledgement cannot flip the button back.
const GRACE_MS = 400;     // stats older than the ack may still arrive this long after it
const TIMEOUT_MS = 4000;  // no answer: show the last state the server reported

export class PlayState {
  constructor(onChange) {
    this.onChange = onChange;
    this.state = 'idle';
    this.pending = null;
    this.expected = null;
    this.ackAt = 0;
    this.timer = null;
  }

  emit() { this.onChange(this.state, this.pending); }

  expect(state) { this.expected = state; this.request(state); }

  // the simulation started in the state asked for
  confirm() { this.finish(this.expected || 'running'); }

  request(want) {
    this.pending = want;
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.settle(), TIMEOUT_MS);
    this.emit();
  }

  ack(of, state) {
    if (['pause', 'resume', 'step', 'reset'].includes(of)) this.finish(state);
  }

  observe(state) {
    if (this.pending || performance.now() - this.ackAt < GRACE_MS || state === this.state) return;
    this.state = state;
    this.emit();
  }

  finish(state) {
    clearTimeout(this.timer);
    this.state = state;
    this.pending = null;
    this.ackAt = performance.now();
    this.emit();
  }

  settle() { clearTimeout(this.timer); this.pending = null; this.emit(); }
  reset(state) { this.finish(state); }
}
