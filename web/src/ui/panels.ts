// The page's few DOM panels: loading bar, HUD, label, message. They only display what
// the viewer hands them; nothing here runs per frame except the HUD's text (throttled).

import type { FrameStats, LoadingState } from '../state';

function el<T extends HTMLElement>(id: string): T {
  const e = document.getElementById(id);
  if (!e) throw new Error(`index.html lacks #${id}`);
  return e as T;
}

export class LoadingBar {
  private readonly root = el<HTMLDivElement>('loading');
  private readonly bar = this.root.querySelector<HTMLDivElement>('.bar')!;
  private readonly text = this.root.querySelector<HTMLDivElement>('.text')!;
  private lastText = '';

  show(s: LoadingState): void {
    const pct = Math.round(100 * s.progress);
    this.bar.style.width = `${pct}%`;
    this.root.setAttribute('aria-valuenow', String(pct));
    let text: string;
    switch (s.state) {
      case 'error':
        text = s.error ?? 'Could not load the scene';
        break;
      case 'refining':
        text = s.walkable ? `Refining… ${s.filesLoaded}/${s.filesWanted} files` : `Loading walls and ground… ${pct} %`;
        break;
      case 'complete':
        text = '';
        break;
      default:
        text = `Loading… ${pct} %`;
    }
    if (text !== this.lastText) {
      this.text.textContent = text;
      this.text.hidden = text === '';
      this.lastText = text;
    }
    this.root.classList.toggle('done', s.state === 'complete');
  }
}

export class Hud {
  private readonly root = el<HTMLDivElement>('hud');
  private readonly numbers = this.root.querySelector<HTMLPreElement>('.numbers')!;
  private readonly button = el<HTMLButtonElement>('btn-hud');
  readonly culling = el<HTMLInputElement>('opt-culling');
  readonly lod = el<HTMLInputElement>('opt-lod');
  private nextUpdate = 0;

  constructor(onToggle: (visible: boolean) => void, onOptions: (culling: boolean, lod: boolean) => void) {
    this.button.addEventListener('click', () => onToggle(!this.visible));
    const changed = (): void => onOptions(this.culling.checked, this.lod.checked);
    this.culling.addEventListener('change', changed);
    this.lod.addEventListener('change', changed);
  }

  setVisible(v: boolean): void {
    this.root.hidden = !v;
    this.button.setAttribute('aria-pressed', String(v));
  }

  setOptions(culling: boolean, lod: boolean): void {
    this.culling.checked = culling;
    this.lod.checked = lod;
  }

  get visible(): boolean {
    return this.root.hidden === false;
  }

  /** Rewrites the numbers at most 4 times a second. */
  show(s: FrameStats, now: number): void {
    if (!this.visible || now < this.nextUpdate) return;
    this.nextUpdate = now + 250;
    const pct = s.trianglesTotal > 0 ? (100 * s.triangles) / s.trianglesTotal : 0;
    this.numbers.textContent =
      `${s.fps.toFixed(0).padStart(3)} fps  ${s.frameMs.toFixed(1)} ms\n` +
      `draw calls ${s.drawCalls}\n` +
      `triangles  ${s.triangles.toLocaleString('en')} / ${s.trianglesTotal.toLocaleString('en')} (${pct.toFixed(1)} %)\n` +
      `objects    ${s.visible} / ${s.objects}\n` +
      `cull ${s.cullMs.toFixed(2)} ms  collision ${s.collisionMs.toFixed(2)} ms\n` +
      `memory ~${(s.memoryBytes / 1048576).toFixed(0)} MB`;
  }
}

export class Label {
  private readonly root = el<HTMLDivElement>('label');
  private readonly name = this.root.querySelector<HTMLDivElement>('.name')!;
  private readonly description = this.root.querySelector<HTMLDivElement>('.description')!;

  show(name: string, description: string | null): void {
    this.name.textContent = name;
    this.description.textContent = description ?? '';
    this.root.hidden = false;
  }

  hide(): void {
    this.root.hidden = true;
  }
}

export class Toast {
  private readonly root = el<HTMLDivElement>('toast');
  private timer: ReturnType<typeof setTimeout> | undefined;
  /** The message currently shown ('' when none). */
  text = '';

  show(text: string, ms = 5000): void {
    this.text = text;
    this.root.textContent = text;
    this.root.hidden = false;
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.hide(), ms);
  }

  hide(): void {
    this.root.hidden = true;
    this.text = '';
  }
}

export function locateButton(onClick: () => void): HTMLButtonElement {
  const b = el<HTMLButtonElement>('btn-locate');
  b.addEventListener('click', onClick);
  return b;
}
