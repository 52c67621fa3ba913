import { describe, expect, it } from 'vitest';
import { Keys, Motion } from '../../src/input/motion';

function walk(fps: number, seconds: number, yaw = 0): { dx: number; dz: number } {
  const m = new Motion();
  const out = { dx: 0, dz: 0 };
  const total = { dx: 0, dz: 0 };
  const frames = Math.round(fps * seconds);
  for (let i = 0; i < frames; i++) {
    m.advance(1 / fps, 1, 0, false, yaw, out);
    total.dx += out.dx;
    total.dz += out.dz;
  }
  return total;
}

describe('frame-rate-independent motion', () => {
  it('walks the same distance at 10, 30 and 120 fps', () => {
    const d10 = -walk(10, 3).dz;
    const d30 = -walk(30, 3).dz;
    const d120 = -walk(120, 3).dz;
    // 2.5 m/s for 3 s, less the ramp-up (≈ speed × smoothing).
    expect(d120).toBeGreaterThan(7.0);
    expect(d120).toBeLessThan(7.5);
    expect(Math.abs(d10 - d120) / d120).toBeLessThan(0.03);
    expect(Math.abs(d30 - d120) / d120).toBeLessThan(0.01);
  });

  it('walks along the heading: yaw 90° is +X', () => {
    const d = walk(60, 1, Math.PI / 2);
    expect(d.dx).toBeGreaterThan(1);
    expect(Math.abs(d.dz)).toBeLessThan(1e-9);
  });

  it('a long stall does not teleport', () => {
    const m = new Motion();
    const out = { dx: 0, dz: 0 };
    m.advance(5, 1, 0, false, 0, out);
    expect(Math.hypot(out.dx, out.dz)).toBeLessThan(m.config.walkSpeed * m.config.maxDt);
  });

  it('keys map to axes', () => {
    const k = new Keys();
    k.press('KeyW');
    k.press('ArrowLeft');
    expect(k.walk).toBe(1);
    expect(k.turn).toBe(-1);
    k.press('KeyS');
    expect(k.walk).toBe(0);
    k.clear();
    expect(k.active).toBe(false);
  });
});
