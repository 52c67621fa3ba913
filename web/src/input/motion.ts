// Frame-rate-independent walking: intents (walk axis, strafe axis, turn rate) become
// velocities that approach their targets exponentially, so the same input moves the
// walker the same distance at 10 fps and at 120 fps, and starts and stops are smooth.

export interface MotionConfig {
  /** Walking speed at full axis, m/s. */
  walkSpeed: number;
  /** With the run modifier, m/s. */
  runSpeed: number;
  /** Keyboard turn rate, rad/s. */
  turnRate: number;
  /** Time constant of speed changes, s (63 % of the way to the target). */
  smoothing: number;
  /** Longest frame integrated at once, s (a frame after a pause does not teleport). */
  maxDt: number;
  /** Pitch limit, rad. */
  maxPitch: number;
}

export const DEFAULT_MOTION: MotionConfig = {
  walkSpeed: 2.5,
  runSpeed: 6,
  turnRate: 1.6,
  smoothing: 0.12,
  maxDt: 0.25,
  maxPitch: 1.3,
};

export class Motion {
  /** Current forward and rightward speeds, m/s. */
  forward = 0;
  strafe = 0;

  constructor(readonly config: MotionConfig = DEFAULT_MOTION) {}

  /**
   * Advances the speeds towards the targets over `dt` seconds and returns the
   * horizontal displacement (m) into `out`, for heading `yawRad` (clockwise from −Z).
   */
  advance(
    dt: number,
    walkAxis: number,
    strafeAxis: number,
    run: boolean,
    yawRad: number,
    out: { dx: number; dz: number },
  ): void {
    const h = Math.min(Math.max(dt, 0), this.config.maxDt);
    const speed = run ? this.config.runSpeed : this.config.walkSpeed;
    const k = 1 - Math.exp(-h / this.config.smoothing);
    const f0 = this.forward;
    const s0 = this.strafe;
    this.forward += (walkAxis * speed - this.forward) * k;
    this.strafe += (strafeAxis * speed - this.strafe) * k;
    if (Math.abs(this.forward) < 1e-3 && walkAxis === 0) this.forward = 0;
    if (Math.abs(this.strafe) < 1e-3 && strafeAxis === 0) this.strafe = 0;
    // Trapezoid of the speed over the frame: exact enough and independent of frame rate.
    const along = 0.5 * (f0 + this.forward) * h;
    const side = 0.5 * (s0 + this.strafe) * h;
    const sin = Math.sin(yawRad);
    const cos = Math.cos(yawRad);
    // Forward is (sin yaw, −cos yaw); right is (cos yaw, sin yaw).
    out.dx = along * sin + side * cos;
    out.dz = -along * cos + side * sin;
  }

  stop(): void {
    this.forward = 0;
    this.strafe = 0;
  }

  clampPitch(p: number): number {
    return Math.max(-this.config.maxPitch, Math.min(this.config.maxPitch, p));
  }
}

/** Keys held, by `KeyboardEvent.code`. */
export class Keys {
  private readonly down = new Set<string>();

  press(code: string): void {
    this.down.add(code);
  }
  release(code: string): void {
    this.down.delete(code);
  }
  clear(): void {
    this.down.clear();
  }
  /** 1 when either key is held (two fixed arguments: no array per call, per frame). */
  private any(a: string, b: string): number {
    return this.down.has(a) || this.down.has(b) ? 1 : 0;
  }
  get walk(): number {
    return this.any('KeyW', 'ArrowUp') - this.any('KeyS', 'ArrowDown');
  }
  get strafe(): number {
    return this.any('KeyD', 'KeyD') - this.any('KeyA', 'KeyA');
  }
  /** Turn axis, positive clockwise (right). */
  get turn(): number {
    return this.any('ArrowRight', 'KeyE') - this.any('ArrowLeft', 'KeyQ');
  }
  get run(): boolean {
    return this.any('ShiftLeft', 'ShiftRight') === 1;
  }
  get active(): boolean {
    return this.down.size > 0;
  }
}
