// Entry: reads the page's options from the URL, starts the viewer, wires the panels.
//
// URL parameters (all optional): scene=URL of manifest.json (default ./manifest.json),
// dpr=largest device-pixel ratio drawn (default 2), error=LOD tolerance in device px
// (default 2), culling=0 / lod=0 to start with them off, hud=1 to show the HUD,
// gpumb=geometry budget in MB (default 160).

import { makeApi } from './api';
import { Hud, Label, LoadingBar, Toast, locateButton } from './ui/panels';
import { Viewer } from './viewer';

const params = new URLSearchParams(location.search);
const num = (name: string, fallback: number): number => {
  const v = Number(params.get(name));
  return params.has(name) && Number.isFinite(v) && v > 0 ? v : fallback;
};

const canvas = document.getElementById('view') as HTMLCanvasElement;
const loadingBar = new LoadingBar();
const label = new Label();
const toast = new Toast();

const viewer = new Viewer(
  canvas,
  {
    manifestUrl: params.get('scene') ?? './manifest.json',
    maxPixelRatio: num('dpr', 2),
    maxErrorPx: num('error', 2),
    hysteresis: 0.25,
    culling: params.get('culling') !== '0',
    lod: params.get('lod') !== '0',
    gpuBudgetBytes: num('gpumb', 160) * 1048576,
  },
  {
    loading: (s) => loadingBar.show(s),
    frame: (s, now) => hud.show(s, now),
    label: (l) => (l ? label.show(l.name, l.description) : label.hide()),
    message: (text, ms) => toast.show(text, ms),
  },
);

const hud = new Hud(
  (visible) => hud.setVisible(visible),
  (culling, lod) => {
    viewer.culling = culling;
    viewer.lod = lod;
  },
);
hud.setOptions(viewer.culling, viewer.lod);
hud.setVisible(params.get('hud') === '1');
locateButton(() => viewer.locate());

window.meshwalk = makeApi(viewer, {
  message: () => toast.text,
  hud: () => hud.visible,
  setHud: (v) => hud.setVisible(v),
  setOptions: (c, l) => hud.setOptions(c, l),
});

viewer.start();
void viewer.load();
