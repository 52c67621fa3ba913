// Pointer tracker and gesture state machine (touch, pen and mouse), free of the DOM so
// that it can be tested with synthetic events and a fake clock.
//
//   idle ──down──▶ pending ──moved > slop──▶ drag ──up──▶ idle
//                    │  └──held ≥ longPressMs──▶ held ──up──▶ idle   (long press)
//                    └──up < tapMaxMs──▶ idle                         (tap)
//   pending/drag ──second finger──▶ look ──any up──▶ rest ──all up──▶ idle
//
// Touch, as the paper's application: in `drag`, horizontal motion turns (grab the world:
// the scene follows the finger) and the vertical offset from where the finger came
// down is a joystick axis for walking (up = forward), so holding the finger still keeps
// walking. Two fingers moving up or down look down or up. A mouse drag looks around
// (yaw and pitch); a mouse never walks (keys do). Moving farther than the slop
// from the first contact cancels a long press: a long press needs the finger still.
//
// Events are judged by their timestamps, not by when they arrive: a page busy past the
// long-press time (a frame that uploads geometry, on a slow phone) can tick first and
// deliver the moves, the release or a second finger that came before it afterwards.
// Those retract the long press: the gesture was a swipe, a tap or a look after all.

export type PointerKind = 'touch' | 'mouse' | 'pen';

export interface GestureConfig {
  /** Hold this long without moving to pick (paper §4's long press). */
  longPressMs: number;
  /** Movement in CSS px below which a finger is still. */
  slopPx: number;
  /** A press released sooner than this, without moving, is a tap. */
  tapMaxMs: number;
  /** Vertical offset in CSS px that gives full walking speed. */
  walkFullPx: number;
  /** Radians of turn per CSS px of horizontal drag. */
  turnRadPerPx: number;
  /** Radians of pitch per CSS px of vertical two-finger (or mouse) drag. */
  pitchRadPerPx: number;
}

export const DEFAULT_GESTURES: GestureConfig = {
  longPressMs: 500,
  slopPx: 10,
  tapMaxMs: 350,
  walkFullPx: 110,
  turnRadPerPx: 0.006,
  pitchRadPerPx: 0.005,
};

export type GestureState = 'idle' | 'pending' | 'drag' | 'held' | 'look' | 'rest';

export interface GestureListener {
  longPress(x: number, y: number): void;
  /** The last long press was not one: an event delivered late shows the finger moved or lifted in time. */
  longPressRetracted(): void;
  tap(x: number, y: number): void;
}

interface Contact {
  id: number;
  x: number;
  y: number;
}

export class GestureTracker {
  state: GestureState = 'idle';
  /** Accumulated turn (rad, positive = clockwise seen from above) since the last `take`. */
  turn = 0;
  /** Accumulated pitch (rad, positive = up) since the last `take`. */
  pitch = 0;
  /** Walking axis in [−1, 1], forward positive; holds while the finger holds. */
  walk = 0;

  private readonly contacts: Contact[] = [];
  private kind: PointerKind = 'touch';
  private startX = 0;
  private startY = 0;
  private startT = 0;
  private lastX = 0;
  private lastY = 0;
  private lastMidY = 0;

  constructor(
    private readonly listener: GestureListener,
    readonly config: GestureConfig = DEFAULT_GESTURES,
  ) {}

  /** Number of pointers down. */
  get pointers(): number {
    return this.contacts.length;
  }

  down(id: number, x: number, y: number, t: number, kind: PointerKind): void {
    if (this.find(id) >= 0) return;
    this.contacts.push({ id, x, y });
    if (this.contacts.length === 1) {
      this.kind = kind;
      this.state = 'pending';
      this.startX = this.lastX = x;
      this.startY = this.lastY = y;
      this.startT = t;
      this.walk = 0;
      return;
    }
    if (this.premature(t)) this.listener.longPressRetracted();
    if (this.state === 'pending' || this.state === 'drag' || this.state === 'held') {
      this.state = 'look';
      this.walk = 0;
      this.lastMidY = this.midY();
    }
  }

  move(id: number, x: number, y: number, t: number): void {
    const i = this.find(id);
    if (i < 0) return;
    const c = this.contacts[i]!;
    c.x = x;
    c.y = y;
    switch (this.state) {
      case 'pending':
        this.tick(t);
        if (this.state !== 'pending') return;
        if (Math.hypot(x - this.startX, y - this.startY) > this.config.slopPx) {
          this.state = 'drag';
          this.dragTo(x, y);
        }
        return;
      case 'held':
        if (this.premature(t) && Math.hypot(x - this.startX, y - this.startY) > this.config.slopPx) {
          this.listener.longPressRetracted();
          this.state = 'drag';
          this.dragTo(x, y);
        }
        return;
      case 'drag':
        this.dragTo(x, y);
        return;
      case 'look': {
        const mid = this.midY();
        this.pitch += (mid - this.lastMidY) * this.config.pitchRadPerPx;
        this.lastMidY = mid;
        return;
      }
      default:
        return;
    }
  }

  up(id: number, x: number, y: number, t: number): void {
    const i = this.find(id);
    if (i < 0) return;
    this.contacts.splice(i, 1);
    if (this.contacts.length === 0 && this.premature(t)) {
      this.listener.longPressRetracted();
      this.state = 'pending';
    }
    if (this.state === 'pending' && this.contacts.length === 0) {
      this.tick(t);
      if (this.state === 'pending' && t - this.startT <= this.config.tapMaxMs) this.listener.tap(x, y);
    }
    if (this.contacts.length === 0) {
      this.state = 'idle';
      this.walk = 0;
    } else if (this.state === 'look') {
      this.state = 'rest';
    }
  }

  /**
   * The browser took the pointer away (on phones, often its own long-press handling,
   * right at our threshold): a finger already held still long enough is a long press.
   */
  cancel(id: number, t: number): void {
    const i = this.find(id);
    if (i < 0) return;
    if (this.contacts.length === 1) {
      if (this.premature(t)) this.listener.longPressRetracted();
      this.tick(t);
    }
    this.contacts.splice(i, 1);
    this.walk = 0;
    this.state = this.contacts.length === 0 ? 'idle' : 'rest';
  }

  /** Drops every pointer (the page lost focus or was hidden). */
  reset(): void {
    this.contacts.length = 0;
    this.state = 'idle';
    this.walk = 0;
  }

  /** Fires the long press once a still finger has been held long enough. */
  tick(t: number): void {
    if (this.state === 'pending' && t - this.startT >= this.config.longPressMs) {
      this.state = 'held';
      this.walk = 0;
      this.listener.longPress(this.startX, this.startY);
    }
  }

  /** Whether a long press has fired that an event at time `t`, before it was due, shows premature. */
  private premature(t: number): boolean {
    return this.state === 'held' && t - this.startT < this.config.longPressMs;
  }

  /** Returns and clears the accumulated turn and pitch into `out`. */
  take(out: { turn: number; pitch: number }): void {
    out.turn = this.turn;
    out.pitch = this.pitch;
    this.turn = 0;
    this.pitch = 0;
  }

  private dragTo(x: number, y: number): void {
    const dx = x - this.lastX;
    const dy = y - this.lastY;
    this.lastX = x;
    this.lastY = y;
    // Grab the world: dragging right brings what is on the left into view.
    this.turn -= dx * this.config.turnRadPerPx;
    if (this.kind === 'mouse') {
      this.pitch += dy * this.config.pitchRadPerPx;
      return;
    }
    const offset = this.startY - y;
    const dead = this.config.slopPx;
    const live = Math.sign(offset) * Math.max(0, Math.abs(offset) - dead);
    this.walk = Math.max(-1, Math.min(1, live / this.config.walkFullPx));
  }

  private midY(): number {
    let s = 0;
    for (const c of this.contacts) s += c.y;
    return s / Math.max(1, this.contacts.length);
  }

  private find(id: number): number {
    for (let i = 0; i < this.contacts.length; i++) if (this.contacts[i]!.id === id) return i;
    return -1;
  }
}
