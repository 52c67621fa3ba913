import { describe, expect, it } from 'vitest';
import { snapToGround, type HitOut, type SegmentQuery } from '../../src/geo/ground';
import type { Aabb } from '../../src/engine/manifest';

// Seen from above (x right, z down), ground y = 0 over ±50 m, one building 10 m high:
//
//   -50 ┌──────────────────────┐
//       │        ┌────┐        │
//       │        │bldg│ -5..5  │
//       │        └────┘        │
//    50 └──────────────────────┘
const bounds: Aabb = { min: [-50, 0, -50], max: [50, 10, 50] };
const inBuilding = (x: number, z: number) => Math.abs(x) < 5 && Math.abs(z) < 5;
const inGround = (x: number, z: number) => Math.abs(x) <= 50 && Math.abs(z) <= 50;

const scene: SegmentQuery = {
  // Only vertical segments are asked for by the snapper.
  firstHit(ax, ay, az, _bx, by, _bz, hit: HitOut) {
    const surfaces: number[] = [];
    if (inBuilding(ax, az)) surfaces.push(10);
    if (inGround(ax, az)) surfaces.push(0);
    for (const y of surfaces) {
      if (y <= ay && y >= by) {
        hit.y = y;
        hit.normalY = 1;
        return y === 10 ? 1 : 0;
      }
    }
    return -1;
  },
  isBlocked(ax, ay, az, bx, by, bz) {
    // A segment is blocked when it crosses the building's walls (below its roof).
    if (Math.max(ay, by) <= 0 || Math.min(ay, by) >= 10) return false;
    return inBuilding(ax, az) !== inBuilding(bx, bz);
  },
  isCovered(x, z, fromY, toY) {
    return inBuilding(x, z) && toY <= 10 && 10 <= fromY;
  },
};

// The same, as the real indexes have it: the collision index without the roof (it keeps
// only what a walker on the ground reaches), a paved square laid 5 cm over the ground
// at 20..30, and a terrace 1.5 m up at -30..-20; the pick index with the roof.
const inSquare = (x: number, z: number) => x >= 20 && x <= 30 && z >= 20 && z <= 30;
const onTerrace = (x: number, z: number) => x >= -30 && x <= -20 && z >= 20 && z <= 30;
const walkerScene: SegmentQuery = {
  ...scene,
  firstHit(ax, ay, az, _bx, by, _bz, hit: HitOut) {
    const surfaces: number[] = [];
    if (inSquare(ax, az)) surfaces.push(0.05);
    if (onTerrace(ax, az)) surfaces.push(1.5);
    if (inGround(ax, az)) surfaces.push(0);
    for (const y of surfaces) {
      if (y <= ay && y >= by) {
        hit.y = y;
        hit.normalY = 1;
        return 0;
      }
    }
    return -1;
  },
};

describe('snapping a GPS fix to walkable ground', () => {
  it('keeps a fix that is on open ground', () => {
    const r = snapToGround(scene, bounds, 20, 30, 5);
    expect(r.kind).toBe('ground');
    if (r.kind === 'ground') {
      expect(r.feet).toEqual([20, 0, 30]);
      expect(r.distanceM).toBe(0);
    }
  });

  it('moves a fix inside a building to the nearest ground outside it, never the roof', () => {
    const r = snapToGround(scene, bounds, 3.5, 0, 8);
    expect(r.kind).toBe('ground');
    if (r.kind === 'ground') {
      expect(r.feet[1]).toBe(0);
      expect(inBuilding(r.feet[0], r.feet[2])).toBe(false);
      // Nearest free ground is past the wall at x = 5 plus the body's radius.
      expect(r.feet[0]).toBeGreaterThan(5.25);
      expect(r.distanceM).toBeLessThan(3.5);
    }
  });

  it('searches no farther than the accuracy allows', () => {
    // In the middle of the building, the outside is 5 m away: a 3 m fix cannot reach it.
    expect(snapToGround(scene, bounds, 0, 0, 3).kind).toBe('no-ground');
    expect(snapToGround(scene, bounds, 0, 0, 8).kind).toBe('ground');
  });

  it('says outside, with the distance, for a fix beyond the model', () => {
    const r = snapToGround(scene, bounds, 400, 0, 10);
    expect(r).toEqual({ kind: 'outside', distanceM: 350 });
  });

  it('takes a fix just outside the edge onto the model when within its accuracy', () => {
    const r = snapToGround(scene, bounds, 52, 0, 10);
    expect(r.kind).toBe('ground');
  });

  it('never puts a fix inside a building whose roof only the pick index has', () => {
    // The floor inside looked like open ground (a fix in the Library stood in it, shut in).
    const r = snapToGround(walkerScene, bounds, 3.5, 0, 8);
    expect(r.kind).toBe('ground');
    if (r.kind === 'ground') expect(inBuilding(r.feet[0], r.feet[2])).toBe(false);
    expect(snapToGround(walkerScene, bounds, 0, 0, 3).kind).toBe('no-ground');
  });

  it('stands on paving laid over the ground, and on a terrace lower than the eye', () => {
    // Paving had a surface under it and was taken for a roof: "no walkable ground".
    const square = snapToGround(walkerScene, bounds, 25, 25, 5);
    expect(square).toEqual({ kind: 'ground', feet: [25, 0.05, 25], distanceM: 0 });
    const terrace = snapToGround(walkerScene, bounds, -25, 25, 5);
    expect(terrace).toEqual({ kind: 'ground', feet: [-25, 1.5, 25], distanceM: 0 });
  });
});
