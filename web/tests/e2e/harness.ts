// End-to-end harness: builds a small site with the real `meshwalk build`, serves it with
// `meshwalk serve --port 0`, and drives Debian's Chromium (playwright-core, no browser
// download) as a phone: 390×844 CSS px, DPR 3, touch, mobile.

import { execFileSync, spawn, type ChildProcess } from 'node:child_process';
import { createInterface } from 'node:readline';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium, type BrowserContext, type CDPSession, type Page } from 'playwright-core';

export const WEB = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const ROOT = path.resolve(WEB, '..');
export const RESULTS = path.join(WEB, 'test-results');

export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
export const CHROMIUM_ARGS = [
  '--no-sandbox',
  '--disable-gpu',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  // Software GL needs this in recent Chromium (WebGL falls back to SwiftShader).
  '--enable-unsafe-swiftshader',
  // Headless pages are hidden to the scheduler; keep rAF running at full rate.
  '--disable-renderer-backgrounding',
  '--disable-background-timer-throttling',
  '--disable-backgrounding-occluded-windows',
];

export const PHONE = { width: 390, height: 844, deviceScaleFactor: 3 } as const;

/** A name as IFC exports give them: one long word, no space to break at. */
export const LONG_NAME = 'IfcBuildingElementProxy_Wohnheim-Nord-Erdgeschoss_2XPyKWY018sA1ygZKgQPtU';

/** The campus-mini scene, georeferenced, with a spawn on the lawn (see scene.toml below). */
export const GEO = { latitude_deg: 30.5119, longitude_deg: 114.4136 };
const SCENE_TOML = `
eye_height_m = 1.7
[georeference]
latitude_deg = ${GEO.latitude_deg}
longitude_deg = ${GEO.longitude_deg}
altitude_m = 10.0
heading_deg = 0.0
[spawn]
position = [0.0, 0.0, 20.0]
yaw_deg = 0.0
[objects."Library"]
description = "Fifteen metres of books"
[objects."Dormitory 1"]
name = "${LONG_NAME}"
`;

function cargoBin(name: string): string {
  const cargo = process.env.CARGO ?? 'cargo';
  execFileSync(cargo, ['build', '-q', '-p', 'meshwalk-cli'], { cwd: ROOT, stdio: 'inherit' });
  const meta = JSON.parse(
    execFileSync(cargo, ['metadata', '--format-version', '1', '--no-deps'], { cwd: ROOT, encoding: 'utf8', maxBuffer: 64 << 20 }),
  ) as { target_directory: string };
  return path.join(meta.target_directory, 'debug', name);
}

/** Builds SITE from campus-mini (or uses $MESHWALK_SITE) and returns its folder. */
export function buildSite(): { site: string; meshwalk: string } {
  const meshwalk = process.env.MESHWALK_BIN ?? cargoBin('meshwalk');
  if (process.env.MESHWALK_SITE) return { site: process.env.MESHWALK_SITE, meshwalk };
  const dist = path.join(WEB, 'dist');
  if (!fs.existsSync(path.join(dist, 'index.html'))) {
    throw new Error('web/dist is missing: run `tools/build-wasm.sh && npm run build --prefix web` first');
  }
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'meshwalk-e2e-'));
  const models = path.join(tmp, 'models');
  fs.mkdirSync(models);
  for (const f of ['campus-mini.obj', 'campus-mini.mtl']) {
    fs.copyFileSync(path.join(ROOT, 'examples/models', f), path.join(models, f));
  }
  fs.writeFileSync(path.join(models, 'scene.toml'), SCENE_TOML);
  const site = path.join(tmp, 'site');
  execFileSync(meshwalk, ['build', models, '-o', site, '--viewer', dist], { stdio: ['ignore', 'ignore', 'inherit'] });
  return { site, meshwalk };
}

/** `meshwalk serve SITE --port 0`: resolves with the URL it prints on its first line. */
export async function serve(meshwalk: string, site: string): Promise<{ url: string; server: ChildProcess }> {
  const server = spawn(meshwalk, ['serve', site, '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
  const lines = createInterface({ input: server.stdout! });
  const url = await new Promise<string>((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('meshwalk serve printed no URL in 20 s')), 20000);
    lines.once('line', (line) => {
      clearTimeout(timer);
      const m = /https?:\/\/\S+/.exec(line);
      if (m) resolve(m[0].endsWith('/') ? m[0] : `${m[0]}/`);
      else reject(new Error(`meshwalk serve's first line has no URL: ${line}`));
    });
    server.once('exit', (code) => reject(new Error(`meshwalk serve exited with ${code}`)));
  });
  lines.on('line', () => {}); // keep draining
  return { url, server };
}

export interface Phone {
  context: BrowserContext;
  page: Page;
  cdp: CDPSession;
  /** Console errors and uncaught exceptions seen so far. */
  errors: string[];
  close(): Promise<void>;
}

/** A phone (or with `desktop`, a 1280×720 mouse-and-keyboard window). */
export async function launchPhone(options: { geolocation?: boolean; benchmark?: boolean; desktop?: boolean } = {}): Promise<Phone> {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'meshwalk-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    // The benchmark measures frame time: frames are not held to the display's rate.
    args: options.benchmark ? [...CHROMIUM_ARGS, '--disable-gpu-vsync', '--disable-frame-rate-limit'] : CHROMIUM_ARGS,
    ...(options.desktop
      ? { viewport: { width: 1280, height: 720 }, deviceScaleFactor: 1, hasTouch: false, isMobile: false }
      : {
          viewport: { width: PHONE.width, height: PHONE.height },
          deviceScaleFactor: PHONE.deviceScaleFactor,
          hasTouch: true,
          isMobile: true,
          userAgent:
            'Mozilla/5.0 (Linux; Android 14; Pixel 8) AppleWebKit/537.36 (KHTML, like Gecko) Chrome/156.0 Mobile Safari/537.36',
        }),
    ...(options.geolocation ? { geolocation: { latitude: GEO.latitude_deg, longitude: GEO.longitude_deg, accuracy: 5 } } : {}),
  });
  const page = context.pages()[0] ?? (await context.newPage());
  const errors: string[] = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(String(e)));
  const cdp = await context.newCDPSession(page);
  return {
    context,
    page,
    cdp,
    errors,
    async close() {
      await context.close();
      fs.rmSync(profile, { recursive: true, force: true });
    },
  };
}

/** Opens the viewer and waits for the first complete coarse view and the collision index. */
export async function openViewer(phone: Phone, url: string, query = ''): Promise<void> {
  await phone.page.goto(`${url}${query}`);
  await phone.page.waitForFunction(() => window.meshwalk?.loading.firstViewMs != null && window.meshwalk.loading.walkable, null, {
    timeout: 60000,
  });
}

const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));

/** A touch event as CDP takes it, at `timestamp` (seconds since the epoch). */
type TouchEvent = {
  type: 'touchStart' | 'touchMove' | 'touchEnd';
  touchPoints: { x: number; y: number; id: number }[];
  timestamp: number;
};

/**
 * Sends `events` together; each carries its own timestamp. Sent one by one, each waits
 * for the renderer to take the last, and with software GL on a loaded machine (frames of
 * 400 ms) a swipe's first move came more than 500 ms after its start, which the viewer
 * rightly reads as a long press (see `mouseDrag`).
 */
async function sendTouches(cdp: CDPSession, events: TouchEvent[]): Promise<void> {
  await Promise.all(events.map((event) => cdp.send('Input.dispatchTouchEvent', event)));
}

/**
 * One finger: down at `from`, through `steps` moves 30 ms apart to `to` (the moves take
 * `ms`), held `holdMs`, up. The press and the moves go out at once with their timestamps;
 * the release is sent once `ms` and `holdMs` have passed, so that the walk lasts as long.
 */
export async function swipe(
  cdp: CDPSession,
  from: [number, number],
  to: [number, number],
  ms: number,
  holdMs = 0,
): Promise<void> {
  const steps = Math.max(2, Math.round(ms / 30));
  const start = Date.now() / 1000;
  const point = (t: number) => [{ x: from[0] + (to[0] - from[0]) * t, y: from[1] + (to[1] - from[1]) * t, id: 1 }];
  const moves = Array.from({ length: steps }, (_, i) => ({
    type: 'touchMove' as const,
    touchPoints: point((i + 1) / steps),
    timestamp: start + (ms / 1000) * ((i + 1) / steps),
  }));
  await sendTouches(cdp, [{ type: 'touchStart', touchPoints: point(0), timestamp: start }, ...moves]);
  await sleep(Math.max(0, start * 1000 + ms + holdMs - Date.now()));
  await sendTouches(cdp, [{ type: 'touchEnd', touchPoints: [], timestamp: Date.now() / 1000 }]);
}

/** One finger held still at `at` for `ms`. */
export async function longPress(cdp: CDPSession, at: [number, number], ms = 800): Promise<void> {
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [{ x: at[0], y: at[1], id: 1 }] });
  await sleep(ms);
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
}

/**
 * A quick mouse drag with the left button, `from` → `to` in `steps` moves 16 ms apart.
 * The events go out together and carry their own timestamps: sent one by one, each
 * waits for the renderer to take the last, and with software GL on a loaded machine
 * (frames of 400 ms) the first move came 1.2 s after the press, which the viewer rightly
 * read as a long press.
 */
export async function mouseDrag(cdp: CDPSession, from: [number, number], to: [number, number], steps = 8): Promise<void> {
  const start = Date.now() / 1000;
  const at = (i: number) => ({
    x: from[0] + ((to[0] - from[0]) * i) / steps,
    y: from[1] + ((to[1] - from[1]) * i) / steps,
    timestamp: start + 0.016 * i,
  });
  const button = 'left' as const;
  const events = [
    { type: 'mousePressed' as const, ...at(0), button, buttons: 1, clickCount: 1 },
    ...Array.from({ length: steps }, (_, i) => ({ type: 'mouseMoved' as const, ...at(i + 1), button, buttons: 1 })),
    { type: 'mouseReleased' as const, ...at(steps), button, buttons: 0, clickCount: 1 },
  ];
  await Promise.all(events.map((event) => cdp.send('Input.dispatchMouseEvent', event)));
}

/** A 50 ms touch at `at`, press and release sent together (see `sendTouches`). */
export async function tap(cdp: CDPSession, at: [number, number]): Promise<void> {
  const start = Date.now() / 1000;
  await sendTouches(cdp, [
    { type: 'touchStart', touchPoints: [{ x: at[0], y: at[1], id: 1 }], timestamp: start },
    { type: 'touchEnd', touchPoints: [], timestamp: start + 0.05 },
  ]);
}

/** Standard deviation of the screenshot's luminance (0..255), computed in the page. */
export async function screenshotVariance(page: Page, file: string): Promise<number> {
  fs.mkdirSync(path.dirname(file), { recursive: true });
  const png = await page.screenshot({ path: file });
  return page.evaluate(async (b64) => {
    const blob = await (await fetch(`data:image/png;base64,${b64}`)).blob();
    const bmp = await createImageBitmap(blob);
    const c = new OffscreenCanvas(bmp.width, bmp.height);
    const g = c.getContext('2d')!;
    g.drawImage(bmp, 0, 0);
    const d = g.getImageData(0, 0, bmp.width, bmp.height).data;
    let s = 0;
    let s2 = 0;
    const n = d.length / 4;
    for (let i = 0; i < d.length; i += 4) {
      const y = 0.2126 * d[i]! + 0.7152 * d[i + 1]! + 0.0722 * d[i + 2]!;
      s += y;
      s2 += y * y;
    }
    const mean = s / n;
    return Math.sqrt(Math.max(0, s2 / n - mean * mean));
  }, png.toString('base64'));
}

export { sleep };
