// The viewer in a real Chromium emulating a phone, against a site built and served by
// the meshwalk CLI. Input is real touch (CDP touch events → pointer events); the
// position, label and stats are read from window.meshwalk (docs/VIEWER.md).

import path from 'node:path';
import type { ChildProcess } from 'node:child_process';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  GEO,
  LONG_NAME,
  PHONE,
  RESULTS,
  buildSite,
  launchPhone,
  longPress,
  mouseDrag,
  openViewer,
  screenshotVariance,
  serve,
  sleep,
  swipe,
  tap,
  type Phone,
} from './harness';

let url = '';
let server: ChildProcess | undefined;
let phone: Phone;

const CENTER: [number, number] = [PHONE.width / 2, PHONE.height / 2];
type V3 = [number, number, number];
const position = () => phone.page.evaluate(() => window.meshwalk!.position as V3);
const heading = () => phone.page.evaluate(() => window.meshwalk!.heading);

/** lat/lon of a model point by FORMAT.md's equirectangular formula (independent of the viewer's). */
function latLonOf(x: number, z: number): { latitude: number; longitude: number } {
  const R = 6378137;
  const lat0 = (GEO.latitude_deg * Math.PI) / 180;
  return {
    latitude: GEO.latitude_deg + ((-z / R) * 180) / Math.PI,
    longitude: GEO.longitude_deg + ((x / (R * Math.cos(lat0))) * 180) / Math.PI,
  };
}

beforeAll(async () => {
  const { site, meshwalk } = buildSite();
  const s = await serve(meshwalk, site);
  url = s.url;
  server = s.server;
  phone = await launchPhone();
  await phone.context.grantPermissions(['geolocation'], { origin: new URL(url).origin });
  // DPR 1 drawing keeps software GL fast; the page still sees devicePixelRatio 3.
  await openViewer(phone, url, '?dpr=1');
}, 240_000);

afterAll(async () => {
  await phone?.close();
  server?.kill();
});

describe('phone viewer', () => {
  it('loads with no console errors and draws a non-blank view', async () => {
    await phone.page.waitForFunction(() => window.meshwalk!.stats.frame > 5);
    const sd = await screenshotVariance(phone.page, path.join(RESULTS, 'phone-first-view.png'));
    expect(sd).toBeGreaterThan(8);
    const loading = await phone.page.evaluate(() => window.meshwalk!.loading);
    expect(loading.state === 'complete' || loading.state === 'refining').toBe(true);
    expect(loading.firstViewMs).toBeLessThan(10000);
    expect(await phone.page.evaluate(() => window.devicePixelRatio)).toBe(3);
    expect(phone.errors).toEqual([]);
  });

  it('a swipe up moves the walker forward', async () => {
    await phone.page.evaluate(() => window.meshwalk!.setPosition(0, 20, { headingDeg: 0 }));
    const before = await position();
    const h = ((await heading()) * Math.PI) / 180;
    await swipe(phone.cdp, [195, 650], [195, 400], 400, 300);
    await sleep(400);
    const after = await position();
    const forward = (after[0] - before[0]) * Math.sin(h) - (after[2] - before[2]) * Math.cos(h);
    expect(forward).toBeGreaterThan(0.3);
    expect(Math.abs(after[1] - before[1])).toBeLessThan(0.05);
  });

  it('walking straight at a wall for 10 s ends in front of it, never beyond', async () => {
    // The Library's east wall is the plane x = −5 (campus-mini.obj); stand 6 m east of
    // it and face west (heading 270).
    expect(await phone.page.evaluate(() => window.meshwalk!.setPosition(1, 0, { headingDeg: 270 }))).toBe(true);
    const xs: number[] = [];
    const poll = setInterval(() => {
      void position().then((p) => xs.push(p[0]), () => {});
    }, 100);
    await swipe(phone.cdp, [195, 700], [195, 450], 300, 10_000);
    clearInterval(poll);
    await sleep(300);
    const end = await position();
    xs.push(end[0]);
    expect(Math.min(...xs)).toBeGreaterThan(-5);
    expect(end[0]).toBeLessThan(-5 + 0.6); // it reached the wall: radius 0.25 + skin
    expect(Math.abs(end[2])).toBeLessThan(0.5); // and did not slide off sideways
  }, 30_000);

  it('a long press on the Library shows "Library", a tap elsewhere closes it', async () => {
    await phone.page.evaluate(() => window.meshwalk!.setPosition(10, 0, { headingDeg: 270 }));
    await sleep(300);
    await longPress(phone.cdp, CENTER, 800);
    await phone.page.waitForFunction(() => window.meshwalk!.label !== null, null, { timeout: 5000 });
    const label = await phone.page.evaluate(() => window.meshwalk!.label);
    expect(label?.name).toBe('Library');
    expect(await phone.page.locator('#label .name').textContent()).toBe('Library');
    expect(await phone.page.locator('#label').isVisible()).toBe(true);
    // Picking looks in the pick index (coarsest levels), fetched with the first view.
    const fetched = await phone.page.evaluate(() =>
      performance.getEntriesByType('resource').some((e) => new URL(e.name).pathname.endsWith('/pick.bin')),
    );
    expect(fetched).toBe(true);
    await tap(phone.cdp, [100, 200]);
    await phone.page.waitForFunction(() => window.meshwalk!.label === null, null, { timeout: 5000 });
    expect(await phone.page.locator('#label').isVisible()).toBe(false);
  });

  it('a long name in the label wraps within it, clear of the buttons', async () => {
    // Dormitory 1 (x 5..25, z -15..-5) is named like an IFC export's element.
    await phone.page.evaluate(() => window.meshwalk!.setPosition(15, 0, { headingDeg: 0 }));
    await sleep(300);
    await longPress(phone.cdp, CENTER, 800);
    await phone.page.waitForFunction((name) => window.meshwalk!.label?.name === name, LONG_NAME, { timeout: 5000 });
    const name = phone.page.locator('#label .name');
    const [box, buttons] = [await name.boundingBox(), await phone.page.locator('.buttons').boundingBox()];
    expect(box!.x + box!.width).toBeLessThanOrEqual(buttons!.x);
    // The text stays inside its box: nothing runs past its right edge.
    const overflow = await name.evaluate((n) => n.scrollWidth - n.clientWidth);
    expect(overflow).toBeLessThanOrEqual(0);
    await tap(phone.cdp, [100, 200]);
    await phone.page.waitForFunction(() => window.meshwalk!.label === null, null, { timeout: 5000 });
  });

  it('a swipe begun just before the page stalls for a second is a swipe, not a long press', async () => {
    // Facing the Library, so that a long press taken by mistake would name it.
    await phone.page.evaluate(() => window.meshwalk!.setPosition(10, 0, { headingDeg: 270 }));
    await sleep(300);
    const before = await position();
    // The press is handled, then the page is busy for a second (a slow phone uploading
    // geometry) while the finger swipes up for 900 ms, a move every 30 ms. The moves
    // reach the page afterwards as one coalesced event stamped with the last move's
    // time, past the long-press time: read alone, it says the finger was still until
    // then (the long press fired, and named the Library, before the viewer read the
    // coalesced moves).
    await phone.page.evaluate(() => {
      const canvas = document.querySelector('canvas')!;
      canvas.addEventListener(
        'pointerdown',
        () => {
          const end = performance.now() + 1000;
          while (performance.now() < end);
        },
        { once: true },
      );
    });
    await swipe(phone.cdp, CENTER, [CENTER[0], CENTER[1] - 250], 900, 600);
    await sleep(300);
    expect(await phone.page.evaluate(() => window.meshwalk!.label)).toBe(null);
    const after = await position();
    // Heading 270 faces −x: forward is −x.
    expect(before[0] - after[0]).toBeGreaterThan(0.3);
  }, 20_000);

  it('"Locate me" at a known point of the campus puts the walker there', async () => {
    const target = { x: 15, z: 12 };
    await phone.context.setGeolocation({ ...latLonOf(target.x, target.z), accuracy: 5 });
    await phone.page.locator('#btn-locate').tap();
    await phone.page.waitForFunction(() => window.meshwalk!.message.startsWith('You are here'), null, { timeout: 10000 });
    const p = await phone.page.evaluate(() => window.meshwalk!.feet as V3);
    expect(Math.hypot(p[0] - target.x, p[2] - target.z)).toBeLessThan(2);
    expect(Math.abs(p[1])).toBeLessThan(0.05);
  });

  it('"Locate me" inside the Library never stands inside it', async () => {
    // The collision index has no roofs (only what a walker on the ground reaches): a fix
    // in the Library stood on its floor, shut in. Wherever it lands now, it is outside.
    const library = (await phone.page.evaluate(() => window.meshwalk!.objects())).find((o) => o.name === 'Library')!;
    const centre = { x: (library.min[0]! + library.max[0]!) / 2, z: (library.min[2]! + library.max[2]!) / 2 };
    await phone.context.setGeolocation({ ...latLonOf(centre.x, centre.z), accuracy: 40 });
    await phone.page.evaluate(() => window.meshwalk!.setPosition(15, 12, { headingDeg: 0 }));
    await phone.page.locator('#btn-locate').tap();
    await phone.page.waitForFunction(() => /You are here|No walkable/.test(window.meshwalk!.message), null, { timeout: 10000 });
    const p = await phone.page.evaluate(() => window.meshwalk!.feet as V3);
    const inside = p[0] > library.min[0]! && p[0] < library.max[0]! && p[2] > library.min[2]! && p[2] < library.max[2]!;
    expect(inside).toBe(false);
  });

  it('a manifest answered by a login page says so, and how to try again', async () => {
    // A captive portal answers every request with its page: the JSON parser's
    // "Unexpected token '<'" told the person nothing.
    const page = await phone.context.newPage();
    await page.route('**/manifest.json', (route) => route.fulfill({ status: 200, contentType: 'text/html', body: '<!doctype html><p>Log in to the Wi-Fi</p>' }));
    await page.goto(`${url}?dpr=1`);
    await page.waitForFunction(() => window.meshwalk?.loading.state === 'error', null, { timeout: 20000 });
    const toast = await page.locator('#toast').textContent();
    expect(toast).toContain('is not JSON (a network');
    expect(toast).toContain('Reload the page to try again.');
    await page.close();
  });

  it('"Locate me" outside the campus says so and does not jump', async () => {
    const before = await position();
    await phone.context.setGeolocation({ ...latLonOf(0, -3000), accuracy: 10 });
    await phone.page.locator('#btn-locate').tap();
    await phone.page.waitForFunction(() => window.meshwalk!.message.includes('outside'), null, { timeout: 10000 });
    expect(await phone.page.locator('#toast').textContent()).toMatch(/outside the model's area \(about 3\.0 km/);
    const after = await position();
    expect(Math.hypot(after[0] - before[0], after[2] - before[2])).toBeLessThan(0.01);
  });

  it('"Locate me" with the permission refused gives a clear message', async () => {
    await phone.context.clearPermissions();
    await phone.page.locator('#btn-locate').tap();
    await phone.page.waitForFunction(() => window.meshwalk!.message.includes('permission'), null, { timeout: 10000 });
    expect(await phone.page.locator('#toast').textContent()).toContain('Location permission was refused');
  });

  it('with culling on, a street-level view draws at most 25 % of the triangles', async () => {
    // On the lawn's south edge, looking south, away from both buildings.
    await phone.page.evaluate(() => window.meshwalk!.setPosition(0, 28, { headingDeg: 180 }));
    const frame = await phone.page.evaluate(() => window.meshwalk!.stats.frame);
    await phone.page.waitForFunction((f) => window.meshwalk!.stats.frame > f + 3, frame);
    const on = await phone.page.evaluate(() => window.meshwalk!.stats);
    expect(on.triangles / on.trianglesTotal).toBeLessThanOrEqual(0.25);
    expect(on.visible).toBeLessThan(on.objects);
    // Culling off: every object is drawn.
    await phone.page.evaluate(() => window.meshwalk!.configure({ culling: false }));
    const f2 = await phone.page.evaluate(() => window.meshwalk!.stats.frame);
    await phone.page.waitForFunction((f) => window.meshwalk!.stats.frame > f + 3, f2);
    const off = await phone.page.evaluate(() => window.meshwalk!.stats);
    expect(off.visible).toBe(off.objects);
    expect(off.triangles).toBeGreaterThan(on.triangles);
    await phone.page.evaluate(() => window.meshwalk!.configure({ culling: true }));
  });

  it('the HUD shows the frame statistics and its switches turn culling and LOD off', async () => {
    await phone.page.locator('#btn-hud').tap();
    await expect.poll(() => phone.page.locator('#hud .numbers').textContent(), { timeout: 5000 }).toMatch(/fps[\s\S]*draw calls[\s\S]*triangles[\s\S]*objects[\s\S]*cull [\d.]+ ms +collision [\d.]+ ms/);
    await phone.page.locator('#opt-culling').tap();
    await phone.page.locator('#opt-lod').tap();
    expect(await phone.page.evaluate(() => window.meshwalk!.settings)).toEqual({ culling: false, lod: false, hud: true });
    await phone.page.locator('#opt-culling').tap();
    await phone.page.locator('#opt-lod').tap();
    await phone.page.locator('#btn-hud').tap();
    expect(await phone.page.evaluate(() => window.meshwalk!.settings)).toEqual({ culling: true, lod: true, hud: false });
  });

  it('follows a turn to landscape without scrolling the page', async () => {
    await phone.page.setViewportSize({ width: PHONE.height, height: PHONE.width });
    await phone.page.waitForFunction(() => (document.getElementById('view') as HTMLCanvasElement).width === window.innerWidth);
    const size = await phone.page.evaluate(() => {
      const c = document.getElementById('view') as HTMLCanvasElement;
      return { w: c.width, h: c.height, scrollY: window.scrollY, touchAction: getComputedStyle(c).touchAction };
    });
    expect(size).toEqual({ w: PHONE.height, h: PHONE.width, scrollY: 0, touchAction: 'none' });
    await swipe(phone.cdp, [400, 300], [400, 150], 300);
    expect(await phone.page.evaluate(() => window.scrollY)).toBe(0);
    await phone.page.setViewportSize({ width: PHONE.width, height: PHONE.height });
    await phone.page.waitForFunction(() => (document.getElementById('view') as HTMLCanvasElement).width === window.innerWidth);
  });

  it('on a desktop, W walks forward and a long click names the Library', async () => {
    const desktop = await launchPhone({ desktop: true });
    try {
      await openViewer(desktop, url, '?dpr=1');
      await desktop.page.evaluate(() => window.meshwalk!.setPosition(10, 0, { headingDeg: 270 }));
      const before = await desktop.page.evaluate(() => window.meshwalk!.position as V3);
      await desktop.page.keyboard.down('KeyW');
      await sleep(1000);
      await desktop.page.keyboard.up('KeyW');
      await sleep(300);
      const after = await desktop.page.evaluate(() => window.meshwalk!.position as V3);
      expect(before[0] - after[0]).toBeGreaterThan(1); // heading 270 is −X
      const [cx, cy] = [640, 360];
      await desktop.page.mouse.move(cx, cy);
      await desktop.page.mouse.down();
      await sleep(800);
      await desktop.page.mouse.up();
      await desktop.page.waitForFunction(() => window.meshwalk!.label?.name === 'Library', null, { timeout: 5000 });
      // A mouse drag turns the view and does not walk.
      const h0 = await desktop.page.evaluate(() => window.meshwalk!.heading);
      const p0 = await desktop.page.evaluate(() => window.meshwalk!.position as V3);
      await mouseDrag(desktop.cdp, [cx, cy], [cx + 200, cy]);
      await desktop.page.waitForFunction((h) => Math.abs(window.meshwalk!.heading - h) > 1, h0, { timeout: 5000 });
      const p1 = await desktop.page.evaluate(() => window.meshwalk!.position as V3);
      expect(Math.hypot(p1[0] - p0[0], p1[2] - p0[2])).toBeLessThan(0.01);
      expect(desktop.errors).toEqual([]);
    } finally {
      await desktop.close();
    }
  });

  it('stops drawing while the tab is hidden and resumes when it is shown', async () => {
    const setHidden = (hidden: boolean) =>
      phone.page.evaluate((h) => {
        Object.defineProperty(document, 'hidden', { value: h, configurable: true });
        Object.defineProperty(document, 'visibilityState', { value: h ? 'hidden' : 'visible', configurable: true });
        document.dispatchEvent(new Event('visibilitychange'));
      }, hidden);
    await setHidden(true);
    await sleep(200);
    const f0 = await phone.page.evaluate(() => window.meshwalk!.stats.frame);
    await sleep(700);
    expect(await phone.page.evaluate(() => window.meshwalk!.stats.frame)).toBe(f0);
    await setHidden(false);
    await phone.page.waitForFunction((f) => window.meshwalk!.stats.frame > f + 3, f0, { timeout: 5000 });
  });

  it('keeps working through a WebGL context loss', async () => {
    await phone.page.evaluate(() => {
      const gl = (document.getElementById('view') as HTMLCanvasElement).getContext('webgl2')!;
      const ext = gl.getExtension('WEBGL_lose_context')!;
      ext.loseContext();
      setTimeout(() => ext.restoreContext(), 300);
    });
    await sleep(1200);
    const f = await phone.page.evaluate(() => window.meshwalk!.stats.frame);
    await phone.page.waitForFunction((n) => window.meshwalk!.stats.frame > n + 3, f, { timeout: 10000 });
    const sd = await screenshotVariance(phone.page, path.join(RESULTS, 'phone-after-context-loss.png'));
    expect(sd).toBeGreaterThan(8);
    expect(phone.errors).toEqual([]);
  });
});
