/**
 * Physical-style head and torso dynamics driven by the respiratory drive (respiration.ts).
 *
 * Torso (relative to the pelvis), each angle a damped spring (natural frequency f, damping zeta):
 *   theta'' = w^2 (target - theta) - 2 zeta w theta'
 *   pitch target = jolt * (0.6 + 0.8 effort) * exhale(t - delay)     each pulse flexes the trunk forward
 *                - lift * inhale(t)                                  inhalation extends it (lifts)
 *                + volumeFlex * (1 - lungVolume(t))                  emptying lungs curl the trunk forward
 *                - leanBack * effort(t)^1.5                          intense laughs throw it backward
 *                + slow sway + small saccades
 *   roll / yaw targets = per-bout side factor * pulse, smaller (sideways rocking, twist).
 * Head (relative to the torso), a second spring-damper that follows the torso's deviation with a lag
 * and gain (the neck carries the head along after the trunk moves), plus its own motion:
 *   pitch target = coupling * dTorsoPitch(t - lag) + nod * exhale(t - nodLag)
 *                - tiltBack * effort^1.5 (head back on forced exhalation, Ruch & Ekman 2001)
 *                + saccadic trembling (random steps, more in intense laughs) + slow sway
 *   yaw target = -0.4 coupling * dTorsoYaw(t - lag) (gaze stabilisation) + per-bout side shake with
 *                each pulse + gaze shifts + saccades
 *   roll target = 0.8 coupling * dTorsoRoll(t - lag) + side tilt with effort + saccades
 * Integrated at the drive rate (1 kHz, semi-implicit Euler), sampled at 125 fps, plus mocap noise.
 */
import type { Rng } from '../../core/prng.ts';
import { FPS } from '../../core/streams.ts';
import type { Motion } from '../../core/types.ts';
import type { LaughPlan } from './laugh-structure.ts';
import type { RespiratoryDrive } from './respiration.ts';
import type { MotionStyle } from './subjects.ts';

export interface MotionParams {
  /** Electromechanical delay from a respiratory pulse to trunk force (s). */
  muscleDelayS: number;
  /** Frequency ratio of the roll and yaw springs to the pitch spring. */
  rollFreqRatio: number;
  yawFreqRatio: number;
  /** Resting posture sd per episode (deg): torso pitch offset mean, and sds. */
  postureTorsoPitchMeanDeg: number;
  postureSdDeg: number;
  /** Forward flexion of the trunk per unit of lung volume spent (deg). */
  volumeFlexDeg: number;
  /** Sideways head tilt at full effort (deg). */
  headSideTiltDeg: number;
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
  volumeFlexDeg: 4,
  headSideTiltDeg: 3,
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
  const wT = 2 * Math.PI * style.torsoFreqHz;
  const wH = 2 * Math.PI * style.headFreqHz;
  const tPitch = new Spring(wT, style.torsoDamping);
  const tYaw = new Spring(wT * params.yawFreqRatio, style.torsoDamping * 1.2);
  const tRoll = new Spring(wT * params.rollFreqRatio, style.torsoDamping);
  const hPitch = new Spring(wH, style.headDamping);
  const hYaw = new Spring(wH, style.headDamping * 1.2);
  const hRoll = new Spring(wH, style.headDamping);

  const swayT = [0, 1, 2].map((k) =>
    sway(rng.fork(`sway-t${k}`), n, dt, style.swayDeg * amp * (k === 0 ? 1 : 0.6), style.swayTimeS),
  );
  const swayH = [0, 1, 2].map((k) =>
    sway(rng.fork(`sway-h${k}`), n, dt, style.swayDeg * amp * 0.8, style.swayTimeS * 0.7),
  );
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
  const tp = new Float64Array(n);
  const ty = new Float64Array(n);
  const tr = new Float64Array(n);
  const hp = new Float64Array(n);
  const hy = new Float64Array(n);
  const hr = new Float64Array(n);
  const kc = style.headCouplingGain;
  for (let i = 0; i < n; i++) {
    const e = drive.effort[i];
    const e15 = e * Math.sqrt(e);
    const ex = i >= muscle ? drive.exhale[i - muscle] : 0;
    const jolt = amp * (0.6 + 0.8 * e) * ex;
    tp[i] = tPitch.step(
      style.torsoJoltDeg * jolt +
        amp * params.volumeFlexDeg * (1 - drive.volume[i]) -
        amp * style.torsoInhaleLiftDeg * drive.inhale[i] -
        amp * style.torsoLeanBackDeg * e15 +
        swayT[0][i] +
        sacT[i],
      dt,
    );
    ty[i] = tYaw.step(style.torsoYawJoltDeg * twist[i] * jolt + swayT[1][i], dt);
    tr[i] = tRoll.step(style.torsoRollJoltDeg * side[i] * jolt + swayT[2][i] + 0.5 * sacT[i], dt);
    const j = i - lag;
    const dTp = j >= 0 ? tp[j] : 0;
    const dTy = j >= 0 ? ty[j] : 0;
    const dTr = j >= 0 ? tr[j] : 0;
    const exNod = i >= nodLag ? drive.exhale[i - nodLag] : 0;
    hp[i] = hPitch.step(
      kc * dTp +
        amp * style.headNodDeg * (0.6 + 0.8 * e) * exNod -
        amp * style.headTiltBackDeg * e15 +
        sacH[0][i] +
        swayH[0][i],
      dt,
    );
    hy[i] = hYaw.step(
      -0.4 * kc * dTy +
        0.8 * amp * style.headNodDeg * twist[i] * (0.6 + 0.8 * e) * exNod +
        gaze[i] +
        sacH[1][i] +
        swayH[1][i],
      dt,
    );
    hr[i] = hRoll.step(
      0.8 * kc * dTr + amp * params.headSideTiltDeg * episodeSide * e15 + sacH[2][i] + swayH[2][i],
      dt,
    );
  }
  const fps = params.fps;
  const nF = Math.round(plan.duration * fps);
  const noise = rng.fork('sensor');
  const streams = [hp, hy, hr, tp, ty, tr].map((src, k) => {
    const outS = new Float64Array(nF);
    for (let f = 0; f < nF; f++) {
      const i = Math.min(n - 1, Math.round((f / fps) * drive.rate));
      outS[f] = base[k] + src[i] + noise.normal(0, params.sensorNoiseDeg);
    }
    return outS;
  });
  return { fps, streams };
}
