import { describe, expect, it } from 'vitest';
import { bestLoaded, nextLevel } from '../../src/engine/lod';

// The core's levels for an object with error_m [0, 0.05, 0.4] seen at distance d with
// 1000 px per unit at unit distance and tolerance T = 1 px, band h = 0.25: level l fits
// T when error·1000/d ≤ T, i.e. d ≥ 1000·error.
function levelsAt(d: number): { tight: number; loose: number } {
  const errors = [0, 0.05, 0.4];
  const fit = (t: number) => errors.reduce((best, e, i) => (e * 1000 / d <= t ? i : best), 0);
  return { tight: fit(1), loose: fit(1.25) };
}

describe('LOD hysteresis', () => {
  it('starts at the tight level', () => {
    expect(nextLevel(-1, 1, 2)).toBe(1);
  });

  it('keeps the level inside the band and switches outside it', () => {
    expect(nextLevel(1, 1, 1)).toBe(1);
    expect(nextLevel(1, 0, 1)).toBe(1); // finer would be allowed, coarser tolerated: keep
    expect(nextLevel(2, 0, 1)).toBe(0); // too coarse even for the band: refine to tight
    expect(nextLevel(0, 1, 2)).toBe(1); // finer than needed at T: coarsen to tight
  });

  it('does not flicker when the distance oscillates around a threshold', () => {
    // Level 1 fits T from 50 m, the band from 40 m.
    let level = -1;
    const seen: number[] = [];
    for (let i = 0; i < 200; i++) {
      const d = 50 + 3 * Math.sin(i / 3); // 47..53 m: crosses the 50 m threshold
      const { tight, loose } = levelsAt(d);
      level = nextLevel(level, tight, loose);
      seen.push(level);
    }
    const switches = seen.filter((l, i) => i > 0 && l !== seen[i - 1]).length;
    expect(switches).toBeLessThanOrEqual(1);
  });

  it('switches at the thresholds a factor (1 + h) apart when walking away and back', () => {
    let level = -1;
    let coarsenedAt = NaN;
    for (let d = 20; d <= 80; d += 0.5) {
      const { tight, loose } = levelsAt(d);
      const next = nextLevel(level, tight, loose);
      if (level === 0 && next === 1) coarsenedAt = d;
      level = next;
    }
    let refinedAt = NaN;
    for (let d = 80; d >= 20; d -= 0.5) {
      const { tight, loose } = levelsAt(d);
      const next = nextLevel(level, tight, loose);
      if (level === 1 && next === 0) refinedAt = d;
      level = next;
    }
    expect(coarsenedAt).toBe(50);
    expect(refinedAt).toBeLessThan(40);
    expect(refinedAt).toBeGreaterThanOrEqual(39);
  });

  it('draws the nearest coarser loaded level while the wanted one loads', () => {
    const loaded = [null, null, 'coarse'];
    expect(bestLoaded(0, loaded)).toBe(2);
    expect(bestLoaded(2, loaded)).toBe(2);
    expect(bestLoaded(1, ['fine', null, null])).toBe(0);
    expect(bestLoaded(0, [null, null])).toBe(-1);
  });
});
