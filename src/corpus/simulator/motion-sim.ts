/**
 * Physical-style head and torso dynamics driven by the respiratory drive (respiration.ts). Every
 * angle is a damped spring, theta'' = w^2 (target - theta) - 2 zeta w theta', integrated at the
 * drive rate (1 kHz, semi-implicit Euler) and sampled at 125 fps with mocap noise.
 *
 * Torso (relative to the pelvis): the sum of two modes (laughter-facts.md, "Motion").
 * - Shake mode (chest and shoulders, natural frequency near the pulse rate, ~5 Hz as Ruch & Ekman):
 *     force  = (0.6 + 0.8 effort) * exhale(t - muscleDelay)
 *     target = shake * (force - runningMean(force, shakeHoldTime))
 *   each syllable's expiratory pulse jolts the trunk forward around the held posture, so the shake
 *   is locked to the pulses and torso velocity follows the audio energy (same drive).
 * - Body mode (whole trunk, 1.27-3.66 Hz as Mancini et al. 2012):
 *     target = volumeFlex * (1 - lungVolume) - lift * inhale - leanBack * effort^1.5
 *            + rock * effort-weighted noise + sway + saccades
 *   emptying lungs curl the trunk forward, inhalations lift it, intense laughs throw it backward
 *   ("the whole body is often thrown backward and shakes", Darwin 1872), and the irregular push of
 *   laughing makes the lightly damped body mode ring at its own 1.3-3.7 Hz frequency (the swaying).
 * Roll and yaw: the same two modes with a per-bout side and twist factor (each bout rocks to its
 * own side), smaller.
 * Head (relative to the torso): a stiffer neck spring that follows both torso modes with a lag and
 * its own gain each (linked, not locked: laughter-facts.md gives NMI 17-22%); a positive gain
 * carries the head along with the trunk, a negative one counter-rotates it (gaze stabilisation).
 *   pitch target = kShake * shake(t - lag) + kBody * body(t - lag)
 *                + nod * (0.6 + 0.8 effort) * exhale(t - nodLag)   (negative nod: rocks back)
 *                - tiltBack * effort^1.5                           (head back on forced exhalation)
 *                + trembling (effort-weighted random push) + saccadic steps + slow sway
 *   yaw   = 0.5 (kShake shakeYaw + kBody bodyYaw)(t - lag) + per-bout twist per pulse + gaze + ...
 *   roll  = 0.8 (kShake shakeRoll + kBody bodyRoll)(t - lag) + side tilt with effort + ...
 * No published amplitude exists (laughter-facts.md): every gain is a documented, overridable choice
 * in subjects.ts, written to corpus.json.
 */
import type { Rng } from '../../core/prng.ts';
import { FPS, N_STREAMS } from '../../core/streams.ts';
import type { Motion } from '../../core/types.ts';
import type { LaughPlan } from './laugh-structure.ts';
import type { RespiratoryDrive } from './respiration.ts';
import type { MotionStyle } from './subjects.ts';

export interface MotionParams {
  /** Electromechanical delay from a respiratory pulse to trunk force (s). */
  muscleDelayS: number;
  /** Frequency ratio of the roll and yaw springs to the pitch spring (both modes). */
  rollFreqRatio: number;
  yawFreqRatio: number;
  /** Resting posture per episode (deg): torso pitch offset mean, and the sd of every offset. */
  postureTorsoPitchMeanDeg: number;
  postureSdDeg: number;
  /** Forward flexion of the trunk per unit of lung volume spent (deg). */
  volumeFlexDeg: number;
  /** Sideways head tilt at full effort (deg). */
  headSideTiltDeg: number;
  /** Time constant (s) of the running mean of the pulse force that the posture holds. */
  shakeHoldTimeS: number;
  /** Correlation time of the effort-weighted forcing of the body mode (s). */
  rockForceTimeS: number;
  /** Correlation time of the head's own trembling forcing (s). */
  headJitterTimeS: number;
  /** White mocap sensor noise sd (deg) and output frame rate. */
  sensorNoiseDeg: number;
  fps: number;
}

export const DEFAULT_MOTION: MotionParams = {
  muscleDelayS: 0.02,
  rollFreqRatio: 1.1,
  yawFreqRatio: 1.25,
  postureTorsoPitchMeanDeg: 2,
  postureSdDeg: 1.5,
  volumeFlexDeg: 3,
  headSideTiltDeg: 3,
  shakeHoldTimeS: 0.25,
  rockForceTimeS: 0.08,
  headJitterTimeS: 0.04,
  sensorNoiseDeg: 0.04,
  fps: FPS,
};

/** Damped spring state for one angle. */
class Spring {
  x = 0;
  v = 0;
  constructor(
    private readonly w: number,
    private readonly zeta: number,
  ) {}
  step(target: number, dt: number): number {
    this.v += (this.w * this.w * (target - this.x) - 2 * this.zeta * this.w * this.v) * dt;
    this.x += this.v * dt;
    return this.x;
  }
}

/** Smooth random process: an Ornstein-Uhlenbeck walk low-passed once more (deg). */
function sway(rng: Rng, n: number, dt: number, sd: number, tau: number): Float64Array {
  const out = new Float64Array(n);
  let x = rng.normal(0, sd);
  let y = x;
  const a = dt / tau;
  const s = sd * Math.sqrt(2 * a);
  const k = dt / (0.3 * tau);
  for (let i = 0; i < n; i++) {
    x += -a * x + s * rng.normal();
    y += k * (x - y);
    out[i] = y;
  }
  return out;
}

/** Saccadic steps: piecewise-constant random offsets at Poisson times, rate rising with effort. */
function saccades(rng: Rng, effort: Float64Array, dt: number, sd: number, interval: number): Float64Array {
  const out = new Float64Array(effort.length);
  let level = 0;
  let next = rng.uniform(0, interval);
  let t = 0;
  for (let i = 0; i < effort.length; i++) {
    t += dt * (0.5 + effort[i]);
    if (t >= next) {
      t = 0;
      next = -interval * Math.log(1 - rng.next());
      level = 0.4 * level + rng.normal(0, sd * (0.3 + effort[i]));
    }
    out[i] = level;
  }
  return out;
}

export function simulateMotion(
  plan: LaughPlan,
  drive: RespiratoryDrive,
  style: MotionStyle,
  rng: Rng,
  params: MotionParams = DEFAULT_MOTION,
): Motion {
  const n = drive.exhale.length;
  const dt = 1 / drive.rate;
  const amp = style.amplitude;
  const wS = 2 * Math.PI * style.shakeFreqHz;
  const wB = 2 * Math.PI * style.bodyFreqHz;
  const wH = 2 * Math.PI * style.headFreqHz;
  const ratio = [1, params.yawFreqRatio, params.rollFreqRatio];
  // Torso pitch, yaw, roll: a shake mode and a body mode each.
  const shake = ratio.map((r, k) => new Spring(wS * r, style.shakeDamping * (k === 1 ? 1.2 : 1)));
  const body = ratio.map((r, k) => new Spring(wB * r, style.bodyDamping * (k === 1 ? 1.2 : 1)));
  const head = [0, 1, 2].map((k) => new Spring(wH, style.headDamping * (k === 1 ? 1.2 : 1)));

  const swayT = [0, 1, 2].map((k) =>
    sway(rng.fork(`sway-t${k}`), n, dt, style.swayDeg * amp * (k === 0 ? 1 : 0.6), style.swayTimeS),
  );
  const swayH = [0, 1, 2].map((k) =>
    sway(rng.fork(`sway-h${k}`), n, dt, style.swayDeg * amp * 0.8, style.swayTimeS * 0.7),
  );
  // Forcing of the body mode: a short-correlated random push, as strong as the laugh is intense.
  const rock = [0, 1, 2].map((k) => {
    const f = sway(rng.fork(`rock-${k}`), n, dt, 1, params.rockForceTimeS);
    const g = style.rockDeg * amp * (k === 0 ? 1 : 0.7);
    for (let i = 0; i < n; i++) f[i] *= g * (0.15 + drive.effort[i]);
    return f;
  });
  // The head's own trembling: random pushes on the neck spring, stronger as the laugh is intense.
  const jitH = [0, 1, 2].map((k) => {
    const f = sway(rng.fork(`jitter-h${k}`), n, dt, 1, params.headJitterTimeS);
    const g = style.headJitterDeg * amp * (k === 0 ? 1 : 0.7);
    for (let i = 0; i < n; i++) f[i] *= g * (0.15 + drive.effort[i]);
    return f;
  });
  const sacH = [0, 1, 2].map((k) =>
    saccades(
      rng.fork(`sac-h${k}`),
      drive.effort,
      dt,
      style.saccadeDeg * amp * (k === 0 ? 1 : 0.8),
      style.saccadeIntervalS,
    ),
  );
  const sacT = saccades(
    rng.fork('sac-t'),
    drive.effort,
    dt,
    style.saccadeDeg * amp * 0.35,
    style.saccadeIntervalS * 1.5,
  );
  const gaze = saccades(
    rng.fork('gaze'),
    new Float64Array(n).fill(0.5),
    dt,
    style.gazeShiftDeg,
    style.gazeIntervalS,
  );

  // Per-bout sideways and twisting factors: each bout rocks to its own side.
  const side = new Float64Array(n);
  const twist = new Float64Array(n);
  const sideRng = rng.fork('side');
  for (const b of plan.bouts) {
    const s = sideRng.normal(0, 1);
    const w = sideRng.normal(0, 1);
    const i0 = Math.max(0, Math.floor(b.start * drive.rate));
    const i1 = Math.min(n - 1, Math.ceil((b.end + 0.3) * drive.rate));
    for (let i = i0; i <= i1; i++) {
      side[i] = s;
      twist[i] = w;
    }
  }
  const postureRng = rng.fork('posture');
  const base = [
    postureRng.normal(-2, params.postureSdDeg),
    postureRng.normal(0, 2 * params.postureSdDeg),
    postureRng.normal(0, params.postureSdDeg),
    postureRng.normal(params.postureTorsoPitchMeanDeg, params.postureSdDeg),
    postureRng.normal(0, params.postureSdDeg),
    postureRng.normal(0, params.postureSdDeg * 0.7),
  ];
  const episodeSide = postureRng.normal(0, 1);

  const muscle = Math.round(params.muscleDelayS * drive.rate);
  const lag = Math.round(style.headLagS * drive.rate);
  const nodLag = Math.round(style.headNodLagS * drive.rate);
  // Torso modes kept separately (the head follows each with its own gain); outputs as 6 streams.
  const sh = [0, 1, 2].map(() => new Float64Array(n));
  const bo = [0, 1, 2].map(() => new Float64Array(n));
  const out = Array.from({ length: N_STREAMS }, () => new Float64Array(n));
  const kS = style.headShakeCoupling;
  const kB = style.headBodyCoupling;
  const axisGain = [1, 0.5, 0.8];
  // The sustained part of the expiratory effort is held by the trunk's posture (the body mode's
  // volumeFlex term); the shake mode receives the pulse-to-pulse variation around it.
  const kHold = 1 - Math.exp(-dt / params.shakeHoldTimeS);
  let held = 0;
  for (let i = 0; i < n; i++) {
    const e = drive.effort[i];
    const e15 = e * Math.sqrt(e);
    const ex = i >= muscle ? drive.exhale[i - muscle] : 0;
    const force = amp * (0.6 + 0.8 * e) * ex;
    held += kHold * (force - held);
    const jolt = force - held;
    sh[0][i] = shake[0].step(style.shakeDeg * jolt, dt);
    sh[1][i] = shake[1].step(style.torsoYawShakeDeg * twist[i] * jolt, dt);
    sh[2][i] = shake[2].step(style.torsoRollShakeDeg * side[i] * jolt, dt);
    bo[0][i] = body[0].step(
      amp * params.volumeFlexDeg * (1 - drive.volume[i]) -
        amp * style.torsoInhaleLiftDeg * drive.inhale[i] -
        amp * style.torsoLeanBackDeg * e15 +
        rock[0][i] +
        swayT[0][i] +
        sacT[i],
      dt,
    );
    bo[1][i] = body[1].step(rock[1][i] + swayT[1][i], dt);
    bo[2][i] = body[2].step(rock[2][i] + swayT[2][i] + 0.5 * sacT[i], dt);
    const j = i - lag;
    const follow = (k: number) => (j >= 0 ? axisGain[k] * (kS * sh[k][j] + kB * bo[k][j]) : 0);
    const exNod = i >= nodLag ? drive.exhale[i - nodLag] : 0;
    const nod = amp * style.headNodDeg * (0.6 + 0.8 * e) * exNod;
    out[0][i] = head[0].step(
      follow(0) + nod - amp * style.headTiltBackDeg * e15 + jitH[0][i] + sacH[0][i] + swayH[0][i],
      dt,
    );
    out[1][i] = head[1].step(
      follow(1) + 0.8 * Math.abs(nod) * twist[i] + gaze[i] + jitH[1][i] + sacH[1][i] + swayH[1][i],
      dt,
    );
    out[2][i] = head[2].step(
      follow(2) + amp * params.headSideTiltDeg * episodeSide * e15 + jitH[2][i] + sacH[2][i] + swayH[2][i],
      dt,
    );
    for (let k = 0; k < 3; k++) out[3 + k][i] = sh[k][i] + bo[k][i];
  }
  const fps = params.fps;
  const nF = Math.round(plan.duration * fps);
  const noise = rng.fork('sensor');
  const streams = out.map((src, k) => {
    const outS = new Float64Array(nF);
    for (let f = 0; f < nF; f++) {
      const i = Math.min(n - 1, Math.round((f / fps) * drive.rate));
      outS[f] = base[k] + src[i] + noise.normal(0, params.sensorNoiseDeg);
    }
    return outS;
  });
  return { fps, streams };
}
