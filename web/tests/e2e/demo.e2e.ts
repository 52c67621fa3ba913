// The phone viewer on the demo campus itself (`meshwalk demo`, at reduced detail so that
// software GL stays quick: the same twelve buildings, fewer trees): what a person does
// first — look around at street level, hold a finger on the Library to read its name,
// and walk at it without passing through. Positions come from the package's own boxes
// (window.meshwalk.objects()), so the test follows the generated campus.

import { execFileSync, type ChildProcess } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { PHONE, WEB, buildSite, launchPhone, longPress, openViewer, serve, sleep, swipe, type Phone } from './harness';

type V3 = [number, number, number];
interface Box {
  id: number;
  name: string;
  min: V3;
  max: V3;
}

let url = '';
let server: ChildProcess | undefined;
let phone: Phone;
let site = '';
let library: Box;

const CENTER: [number, number] = [PHONE.width / 2, PHONE.height / 2];

beforeAll(async () => {
  const { meshwalk } = buildSite();
  site = fs.mkdtempSync(path.join(os.tmpdir(), 'meshwalk-e2e-demo-'));
  execFileSync(meshwalk, ['demo', '--no-serve', '--detail', '0.05', '-o', site, '--viewer', path.join(WEB, 'dist')], {
    stdio: ['ignore', 'ignore', 'inherit'],
  });
  const s = await serve(meshwalk, site);
  url = s.url;
  server = s.server;
  phone = await launchPhone();
  await openViewer(phone, url, '?dpr=1');
  const objects = await phone.page.evaluate(() => window.meshwalk!.objects() as Box[]);
  const found = objects.find((o) => o.name === 'Library');
  if (!found) throw new Error(`the demo has no Library among ${objects.length} objects`);
  library = found;
}, 240_000);

afterAll(async () => {
  await phone?.close();
  server?.kill();
  if (site) fs.rmSync(site, { recursive: true, force: true });
});

/** Stands `distance` m south of the Library's box, at its middle, facing north (−Z). */
async function standBeforeLibrary(distance: number): Promise<void> {
  const x = (library.min[0] + library.max[0]) / 2;
  const z = library.max[2] + distance;
  const placed = await phone.page.evaluate(
    ({ px, pz }) => window.meshwalk!.setPosition(px, pz, { headingDeg: 0 }),
    { px: x, pz: z },
  );
  expect(placed).toBe(true);
  await sleep(300);
}

describe('phone viewer on the demo campus', () => {
  it('loads the demo with no console errors and culls a street-level view to at most 25 % of its triangles', async () => {
    expect(phone.errors).toEqual([]);
    await standBeforeLibrary(20);
    const frame = await phone.page.evaluate(() => window.meshwalk!.stats.frame);
    await phone.page.waitForFunction((f) => window.meshwalk!.stats.frame > f + 3, frame);
    const stats = await phone.page.evaluate(() => window.meshwalk!.stats);
    expect(stats.triangles / stats.trianglesTotal).toBeLessThanOrEqual(0.25);
    expect(stats.visible).toBeLessThan(stats.objects);
  });

  it('a long press on the Library shows "Library"', async () => {
    await standBeforeLibrary(12);
    await longPress(phone.cdp, CENTER, 800);
    await phone.page.waitForFunction(() => window.meshwalk!.label !== null, null, { timeout: 5000 });
    const label = await phone.page.evaluate(() => window.meshwalk!.label);
    expect(label?.name).toBe('Library');
    expect(await phone.page.locator('#label .name').textContent()).toBe('Library');
  });

  it('walking at the Library for 10 s stops in front of it', async () => {
    await standBeforeLibrary(3);
    const start = await phone.page.evaluate(() => window.meshwalk!.feet as V3);
    const track: { t: number; z: number }[] = [];
    const began = Date.now();
    const poll = setInterval(() => {
      void phone.page.evaluate(() => window.meshwalk!.feet as V3).then(
        (p) => track.push({ t: Date.now() - began, z: p[2] }),
        () => {},
      );
    }, 100);
    await swipe(phone.cdp, [195, 700], [195, 450], 300, 10_000);
    clearInterval(poll);
    const end = await phone.page.evaluate(() => window.meshwalk!.feet as V3);
    // It walked north to the Library (up its entrance steps, under the portico that
    // the box includes) and was then held still by the building for the last 2 s,
    // with the finger still pushing forward.
    expect(start[2] - end[2]).toBeGreaterThan(2);
    const lastSeconds = track.filter((s) => s.t > 8_000).map((s) => s.z);
    expect(lastSeconds.length).toBeGreaterThan(5);
    expect(Math.max(...lastSeconds) - Math.min(...lastSeconds)).toBeLessThan(0.05);
    // Never beyond: the front part of the box, nowhere near its middle.
    expect(Math.min(...track.map((s) => s.z), end[2])).toBeGreaterThan(library.max[2] - 8);
  }, 30_000);
});
