import { describe, expect, it } from 'vitest';
import { DEFAULT_GESTURES, GestureTracker } from '../../src/input/gestures';

function tracker() {
  const events: string[] = [];
  const g = new GestureTracker({
    longPress: (x, y) => events.push(`long ${x},${y}`),
    longPressRetracted: () => events.push('retracted'),
    tap: (x, y) => events.push(`tap ${x},${y}`),
  });
  return { g, events };
}

describe('gesture state machine', () => {
  it('a still finger held 500 ms is a long press, once, at where it came down', () => {
    const { g, events } = tracker();
    g.down(1, 100, 200, 0, 'touch');
    g.move(1, 103, 202, 100); // within the slop: still
    g.tick(499);
    expect(events).toEqual([]);
    g.tick(500);
    g.tick(900);
    expect(events).toEqual(['long 100,200']);
    expect(g.state).toBe('held');
    g.move(1, 180, 100, 1000); // moving after the press neither walks nor turns
    expect(g.walk).toBe(0);
    expect(g.turn).toBe(0);
    g.up(1, 180, 100, 1100);
    expect(g.state).toBe('idle');
    expect(events).toEqual(['long 100,200']);
  });

  it('moving beyond the slop before 500 ms cancels the long press', () => {
    const { g, events } = tracker();
    g.down(1, 100, 200, 0, 'touch');
    g.move(1, 100, 180, 200);
    expect(g.state).toBe('drag');
    g.tick(800);
    expect(events).toEqual([]);
  });

  it('a move made before 500 ms but delivered after the long press fired retracts it and walks', () => {
    const { g, events } = tracker();
    g.down(1, 200, 600, 0, 'touch');
    g.tick(1000); // a busy page: its frame ticks before the moves it held back
    expect(events).toEqual(['long 200,600']);
    g.move(1, 200, 590, 30); // within the slop: the press may still stand
    expect(g.state).toBe('held');
    g.move(1, 200, 500, 60);
    expect(events).toEqual(['long 200,600', 'retracted']);
    expect(g.state).toBe('drag');
    expect(g.walk).toBeGreaterThan(0);
    g.move(1, 200, 400, 90);
    expect(g.walk).toBe(1);
  });

  it('a move made after 500 ms does not retract a long press', () => {
    const { g, events } = tracker();
    g.down(1, 200, 600, 0, 'touch');
    g.tick(520);
    g.move(1, 200, 400, 500);
    expect(g.state).toBe('held');
    expect(g.walk).toBe(0);
    expect(events).toEqual(['long 200,600']);
  });

  it('a release or a second finger made before 500 ms but delivered late retracts the long press', () => {
    const { g, events } = tracker();
    g.down(1, 10, 20, 0, 'touch');
    g.tick(900);
    g.up(1, 10, 20, 80); // a tap, by its timestamps
    expect(events).toEqual(['long 10,20', 'retracted', 'tap 10,20']);
    expect(g.state).toBe('idle');
    events.length = 0;
    g.down(1, 10, 20, 1000, 'touch');
    g.tick(1600);
    g.down(2, 90, 20, 1200, 'touch'); // two fingers: a look
    expect(events).toEqual(['long 10,20', 'retracted']);
    expect(g.state).toBe('look');
    events.length = 0;
    g.up(2, 90, 20, 1700);
    g.up(1, 10, 20, 1700);
    g.down(1, 10, 20, 2000, 'touch');
    g.tick(2600);
    g.cancel(1, 2300); // the browser took the pointer before the press was due
    expect(events).toEqual(['long 10,20', 'retracted']);
    expect(g.state).toBe('idle');
  });

  it('a quick release without moving is a tap; a slow one is neither', () => {
    const { g, events } = tracker();
    g.down(1, 10, 20, 0, 'touch');
    g.up(1, 10, 20, 120);
    g.down(2, 30, 40, 1000, 'touch');
    g.up(2, 30, 40, 1450); // too slow for a tap, too short for a long press
    expect(events).toEqual(['tap 10,20']);
  });

  it('a vertical swipe up walks forward, proportionally, and holds while held', () => {
    const { g } = tracker();
    g.down(1, 200, 600, 0, 'touch');
    g.move(1, 200, 600 - DEFAULT_GESTURES.slopPx - DEFAULT_GESTURES.walkFullPx / 2, 50);
    expect(g.walk).toBeCloseTo(0.5, 5);
    g.move(1, 200, 100, 100);
    expect(g.walk).toBe(1);
    g.tick(2000); // holding keeps walking
    expect(g.walk).toBe(1);
    g.move(1, 200, 900, 2100);
    expect(g.walk).toBe(-1);
    g.up(1, 200, 900, 2200);
    expect(g.walk).toBe(0);
  });

  it('a horizontal swipe turns by the distance moved (grab the world), not by time', () => {
    const { g } = tracker();
    const out = { turn: 0, pitch: 0 };
    g.down(1, 100, 400, 0, 'touch');
    g.move(1, 120, 400, 10); // enters drag
    g.take(out);
    g.move(1, 220, 400, 20);
    g.take(out);
    expect(out.turn).toBeCloseTo(-100 * DEFAULT_GESTURES.turnRadPerPx, 9);
    g.take(out);
    expect(out.turn).toBe(0);
    expect(g.walk).toBe(0);
  });

  it('a second finger switches to looking up and down and stops walking', () => {
    const { g, events } = tracker();
    const out = { turn: 0, pitch: 0 };
    g.down(1, 100, 500, 0, 'touch');
    g.move(1, 100, 300, 50);
    expect(g.walk).toBeGreaterThan(0);
    g.down(2, 300, 500, 60, 'touch');
    expect(g.state).toBe('look');
    expect(g.walk).toBe(0);
    g.take(out);
    g.move(1, 100, 340, 70);
    g.move(2, 300, 540, 80);
    g.take(out);
    // Both fingers 40 px down: the midpoint moved 40 px: look up by 40 px worth.
    expect(out.pitch).toBeCloseTo(40 * DEFAULT_GESTURES.pitchRadPerPx, 9);
    g.up(2, 300, 540, 90);
    expect(g.state).toBe('rest');
    g.move(1, 100, 100, 100); // the remaining finger does not start walking
    expect(g.walk).toBe(0);
    g.up(1, 100, 100, 110);
    expect(g.state).toBe('idle');
    expect(events).toEqual([]);
  });

  it('a mouse drag looks around and never walks; a long click picks', () => {
    const { g, events } = tracker();
    const out = { turn: 0, pitch: 0 };
    g.down(1, 100, 100, 0, 'mouse');
    g.move(1, 150, 150, 10);
    g.move(1, 250, 250, 20);
    g.take(out);
    expect(g.walk).toBe(0);
    // From where the button went down: the slop is not lost.
    expect(out.turn).toBeCloseTo(-150 * DEFAULT_GESTURES.turnRadPerPx, 9);
    expect(out.pitch).toBeCloseTo(150 * DEFAULT_GESTURES.pitchRadPerPx, 9);
    g.up(1, 250, 250, 30);
    g.down(1, 5, 5, 100, 'mouse');
    g.tick(700);
    expect(events).toEqual(['long 5,5']);
  });

  it('a cancel after a still hold of 500 ms is still a long press (the browser took over)', () => {
    const { g, events } = tracker();
    g.down(1, 50, 60, 0, 'touch');
    g.cancel(1, 520); // no frame ticked in between
    expect(events).toEqual(['long 50,60']);
    g.down(2, 50, 60, 1000, 'touch');
    g.cancel(2, 1200);
    expect(events).toEqual(['long 50,60']);
    expect(g.state).toBe('idle');
  });

  it('cancel and reset drop the pointers', () => {
    const { g } = tracker();
    g.down(1, 0, 500, 0, 'touch');
    g.move(1, 0, 300, 10);
    g.cancel(1, 20);
    expect(g.state).toBe('idle');
    expect(g.walk).toBe(0);
    g.down(1, 0, 0, 20, 'touch');
    g.down(2, 0, 0, 20, 'touch');
    g.reset();
    expect(g.pointers).toBe(0);
    g.up(1, 0, 0, 30); // an up after a reset is ignored
    expect(g.state).toBe('idle');
  });
});
