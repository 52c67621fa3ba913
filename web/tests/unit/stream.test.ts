import { describe, expect, it } from 'vitest';
import { FileQueue, FIRST_RETRY_MS, MAX_ATTEMPTS } from '../../src/engine/stream';
import type { Manifest } from '../../src/engine/manifest';

const manifest = { files: [{ path: 'lod/coarse.glb', bytes: 10 }, { path: 'lod/a.glb', bytes: 20 }] } as unknown as Manifest;
const settle = () => new Promise((resolve) => setTimeout(resolve, 0));

/** A queue over `manifest` whose loads fail `failures` times, with a clock the test moves. */
function queue(failures: number) {
  const clock = { ms: 0 };
  const tries: number[] = [];
  const q = new FileQueue(
    manifest,
    (file) => {
      tries.push(clock.ms);
      return tries.length <= failures ? Promise.reject(new Error('HTTP 503')) : Promise.resolve();
    },
    4,
    () => clock.ms,
  );
  const frame = async () => {
    q.begin();
    q.want(1, 5);
    q.pump();
    await settle();
  };
  return { q, clock, tries, frame };
}

describe('the refinement queue', () => {
  it('tries a failed file again after a wait, and loads it', async () => {
    const { q, clock, tries, frame } = queue(1);
    await frame();
    expect(tries).toEqual([0]);
    expect(q.isLoaded(1)).toBe(false);
    // Waiting for its next try, it is still to come.
    q.begin();
    q.want(1, 5);
    expect(q.outstanding).toBe(1);
    clock.ms = FIRST_RETRY_MS - 1;
    await frame();
    expect(tries).toEqual([0]);
    clock.ms = FIRST_RETRY_MS;
    await frame();
    expect(tries).toEqual([0, FIRST_RETRY_MS]);
    expect(q.isLoaded(1)).toBe(true);
    expect(q.failures).toBe(0);
  });

  it('gives a file up after its last try, each wait twice the one before', async () => {
    const { q, clock, tries, frame } = queue(Infinity);
    for (let i = 0; i < 20; i++) {
      await frame();
      clock.ms += 500;
    }
    expect(tries.length).toBe(MAX_ATTEMPTS);
    const waits = tries.slice(1).map((t, i) => t - tries[i]!);
    expect(waits).toEqual([1000, 2000, 4000]);
    expect(q.failures).toBe(1);
  });
});
