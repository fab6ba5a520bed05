import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import type { Motion } from '../../src/core/types.ts';
import { type Bvh, parseBvh, writeBvh } from '../../src/formats/bvh.ts';
import { bvhToMotion, motionToBvh } from '../../src/formats/bvh-motion.ts';
import type { EulerOrder } from '../../src/formats/rotation.ts';
import { formatError } from './format-error.ts';

const MIXAMO = 'tests/fixtures/formats/mixamo-laugh.bvh';
const mixamoText = readFileSync(MIXAMO, 'utf8');
const D = 180 / Math.PI;
const frame = (m: Motion, k: number) => m.streams.map((s) => s[k]);

describe('BVH reader', () => {
  it('reads a hand-written file in Mixamo naming (ZXY channels, a side branch)', () => {
    const bvh = parseBvh(mixamoText, MIXAMO);
    expect(bvh.joints.map((j) => j.name)).toEqual([
      'mixamorig:Hips',
      'mixamorig:Spine',
      'mixamorig:Spine1',
      'mixamorig:Spine2',
      'mixamorig:Neck',
      'mixamorig:Head',
      'mixamorig:LeftShoulder',
    ]);
    expect(bvh.joints.map((j) => j.parent)).toEqual([-1, 0, 1, 2, 3, 4, 3]);
    expect(bvh.joints.map((j) => j.channelStart)).toEqual([0, 6, 9, 12, 15, 18, 21]);
    expect(bvh.joints[0].channels).toEqual([
      'Xposition',
      'Yposition',
      'Zposition',
      'Zrotation',
      'Xrotation',
      'Yrotation',
    ]);
    expect(bvh.joints[0].offset).toEqual([0, 98.536301, -1.263702]);
    expect(bvh.joints[5].endSite).toEqual([0, 18.34752, 6.06293]);
    expect(bvh.joints[4].endSite).toBeNull();
    expect([bvh.frameCount, bvh.channelCount, bvh.frameTime]).toEqual([3, 24, 0.008]);
    expect(bvh.data[24 + 21]).toBe(-30);
  });

  it('maps Mixamo joints to the six angles (hand-computed)', () => {
    const m = bvhToMotion(parseBvh(mixamoText, MIXAMO));
    expect(m.fps).toBe(125);
    expect(m.streams[0].length).toBe(3);
    for (const v of frame(m, 0)) expect(v).toBeCloseTo(0, 12);
    // Frame 2: Spine X 10 and Spine1 X 5 -> torso pitch 15 (hips rotation ignored: torso is relative to
    // the pelvis); Neck Y 20 then Head X 15 -> Ry(20) Rx(15), i.e. YXZ (x 15, y 20, z 0).
    const f1 = frame(m, 1);
    [15, 20, 0, 15, 0, 0].forEach((v, i) => {
      expect(f1[i]).toBeCloseTo(v, 10);
    });
    // Frame 3: Spine Z 10 then Spine1 X 10 -> Rz(10) Rx(10): x = asin(ca sb), y = atan2(sa sb, cb),
    // z = atan2(sa, ca cb) with a = b = 10 degrees.
    const a = 10 / D;
    const f2 = frame(m, 2);
    expect(f2[3]).toBeCloseTo(Math.asin(Math.cos(a) * Math.sin(a)) * D, 10);
    expect(f2[4]).toBeCloseTo(Math.atan2(Math.sin(a) * Math.sin(a), Math.cos(a)) * D, 10);
    expect(f2[5]).toBeCloseTo(Math.atan2(Math.sin(a), Math.cos(a) * Math.cos(a)) * D, 10);
  });

  it('writes and reads back the same file structure and values', () => {
    const bvh = parseBvh(mixamoText, MIXAMO);
    expect(parseBvh(writeBvh(bvh), 'w.bvh')).toEqual(bvh);
  });

  it('a rig facing -Z: a forward bend is a positive pitch in the corpus frame', () => {
    const bvh = parseBvh(mixamoText, MIXAMO);
    const m = bvhToMotion(bvh, { facing: '-Z' });
    expect(m.streams[3][1]).toBeCloseTo(-15, 10);
    expect(m.streams[1][1]).toBeCloseTo(20, 10); // yaw about the vertical is unchanged
  });

  it('CMU naming, and a configurable mapping', () => {
    const motion = cmuBvh();
    const m = bvhToMotion(motion);
    // LowerBack + Spine + Spine1 pitch (4 + 3 + 2) -> torso; Neck + Neck1 + Head yaw (5 x 3) -> head.
    [0, 15, 0, 9, 0, 0].forEach((v, i) => {
      expect(m.streams[i][0]).toBeCloseTo(v, 10);
    });
    const custom = bvhToMotion(motion, {
      mapping: { name: 'low', pelvis: 'Hips', torso: 'Spine', head: 'Neck1' },
    });
    // torso = LowerBack + Spine (pitch 7); head = Spine1 X 2, Neck Y 5, Neck1 Y 5 = Rx(b) Ry(a), b = 2, a = 10:
    // [ca, 0, sa; sb sa, cb, -sb ca; -cb sa, sb, cb ca] => x = asin(sb ca), y = atan2(sa, cb ca), z = atan2(sb sa, cb)
    const a = 10 / D;
    const b = 2 / D;
    const head = [
      Math.asin(Math.sin(b) * Math.cos(a)) * D,
      Math.atan2(Math.sin(a), Math.cos(b) * Math.cos(a)) * D,
      Math.atan2(Math.sin(b) * Math.sin(a), Math.cos(b)) * D,
    ];
    [...head, 7, 0, 0].forEach((v, i) => {
      expect(custom.streams[i][0]).toBeCloseTo(v, 10);
    });
  });

  it('resamples the frame time to 125 fps', () => {
    const bvh = parseBvh(mixamoText.replace('Frame Time: 0.008', 'Frame Time: 0.04'), 'slow.bvh');
    const m = bvhToMotion(bvh);
    expect(m.streams[0].length).toBe(11); // 0 .. 0.08 s
    expect(m.streams[3][5]).toBeCloseTo(15, 10); // 0.04 s = source frame 2
    expect(m.streams[3][2]).toBeCloseTo(15 * (2 / 5), 10); // linear in between
  });
});

function cmuBvh(): Bvh {
  const names = ['Hips', 'LowerBack', 'Spine', 'Spine1', 'Neck', 'Neck1', 'Head'];
  const joints = names.map((name, i) => ({
    name,
    parent: i - 1,
    offset: [0, i === 0 ? 90 : 8, 0] as [number, number, number],
    channels: ['Zrotation', 'Yrotation', 'Xrotation'] as Bvh['joints'][0]['channels'],
    channelStart: 3 * i,
    endSite: i === names.length - 1 ? ([0, 10, 0] as [number, number, number]) : null,
  }));
  // per joint: Z, Y, X
  const data = Float64Array.from([0, 0, 0, 0, 0, 4, 0, 0, 3, 0, 0, 2, 0, 5, 0, 0, 5, 0, 0, 5, 0]);
  return { joints, frameTime: 1 / 120, frameCount: 1, channelCount: 21, data };
}

describe('motionToBvh -> writeBvh -> parseBvh -> bvhToMotion round trip', () => {
  const rng = new Rng('bvh-rt');
  const n = 60;
  const motion: Motion = {
    fps: 125,
    streams: Array.from({ length: 6 }, (_, s) =>
      Float64Array.from({ length: n }, () => (s % 3 === 0 ? rng.uniform(-80, 80) : rng.uniform(-170, 170))),
    ),
  };
  for (const order of ['YXZ', 'ZXY', 'XYZ', 'ZYX', 'YZX', 'XZY'] as EulerOrder[]) {
    it(`channel order ${order}: same angles to 1e-6 degree`, () => {
      const text = writeBvh(motionToBvh(motion, { order }), { digits: order === 'YXZ' ? 7 : 10 });
      const back = bvhToMotion(parseBvh(text, `rt-${order}.bvh`));
      expect(back.streams[0].length).toBe(n);
      let worst = 0;
      for (let s = 0; s < 6; s++)
        for (let k = 0; k < n; k++)
          worst = Math.max(worst, Math.abs(back.streams[s][k] - motion.streams[s][k]));
      expect(worst).toBeLessThan(1e-6);
    });
  }
  it('a 100 fps motion comes back resampled to 125 fps', () => {
    const slow: Motion = {
      fps: 100,
      streams: Array.from({ length: 6 }, (_, s) => Float64Array.from({ length: 101 }, (_, k) => s + k / 100)),
    };
    const back = bvhToMotion(parseBvh(writeBvh(motionToBvh(slow)), 's.bvh'));
    expect(back.streams[0].length).toBe(126);
    for (let s = 0; s < 6; s++) expect(back.streams[s][63]).toBeCloseTo(s + 63 / 125, 6);
  });
});

describe('motionToBvh with the shoulders and arms', () => {
  it('writes the upper-body chain; the six angles read back unchanged and each arm joint holds its track', () => {
    const n = 50;
    const motion: Motion = {
      fps: 125,
      streams: Array.from({ length: 6 }, (_, s) => Float64Array.from({ length: n }, (_, k) => s + 0.1 * k)),
    };
    // Arm tracks at half the rate: the writer resamples them to the motion's frames.
    const track = (base: number) =>
      [0, 1, 2].map((c) => Float64Array.from({ length: 25 }, (_, k) => base + c + 0.2 * k)) as [
        Float64Array,
        Float64Array,
        Float64Array,
      ];
    const arms = {
      fps: 62.5,
      tracks: { leftShoulder: track(10), rightUpperArm: track(20), leftLowerArm: track(30) },
    };
    const bvh = parseBvh(writeBvh(motionToBvh(motion, { arms })), 'arms.bvh');
    expect(bvh.joints.map((j) => j.name)).toEqual([
      'Hips',
      'Spine',
      'Neck',
      'Head',
      'LeftShoulder',
      'LeftArm',
      'LeftForeArm',
      'RightShoulder',
      'RightArm',
      'RightForeArm',
    ]);
    expect(bvh.joints.map((j) => j.parent)).toEqual([-1, 0, 1, 2, 1, 4, 5, 1, 7, 8]);
    const back = bvhToMotion(bvh);
    for (let s = 0; s < 6; s++)
      for (const k of [0, 20, 49]) expect(back.streams[s][k]).toBeCloseTo(motion.streams[s][k], 5);
    // YXZ channels: Y (yaw), X (pitch), Z (roll). Frame 10 of the motion = frame 5 of the tracks.
    const at = (joint: string, f: number) => {
      const j = bvh.joints.find((x) => x.name === joint)!;
      return [0, 1, 2].map((c) => bvh.data[f * bvh.channelCount + j.channelStart + c]);
    };
    expect(at('LeftShoulder', 10)).toEqual([11 + 1, 10 + 1, 12 + 1].map((v) => expect.closeTo(v, 6)));
    expect(at('RightArm', 10)[1]).toBeCloseTo(21, 6);
    expect(at('LeftForeArm', 10)[2]).toBeCloseTo(33, 6);
    // A joint without a track stays at rest.
    expect(at('RightShoulder', 10)).toEqual([0, 0, 0]);
  });
});

describe('BVH errors name file and line', () => {
  const lines = mixamoText.split('\n');
  const edit = (i: number, text: string) => lines.map((l, k) => (k === i ? text : l)).join('\n');
  it('empty, wrong header, unknown channel, bad offset, missing brace', () => {
    expect(formatError(() => parseBvh(new Uint8Array(0), 'z.bvh')).message).toBe(
      'z.bvh: line 1: expected "HIERARCHY", found an empty file',
    );
    expect(formatError(() => parseBvh(edit(0, 'HIERARCHIE'), 'h.bvh')).message).toBe(
      'h.bvh: line 1: expected "HIERARCHY", found "HIERARCHIE"',
    );
    expect(
      formatError(() => parseBvh(edit(8, '\t\tCHANNELS 3 Zrotation Xrot Yrotation'), 'c.bvh')).message,
    ).toMatch(/^c\.bvh: line 9: expected a channel name .*found "Xrot"/);
    expect(formatError(() => parseBvh(edit(7, '\t\tOFFSET 0 abc 0'), 'o.bvh')).message).toBe(
      'o.bvh: line 8: expected a number (OFFSET y), found "abc"',
    );
    const noBrace = lines.filter((_, k) => k !== 44).join('\n');
    expect(formatError(() => parseBvh(noBrace, 'b.bvh')).message).toContain('b.bvh: line');
  });
  it('truncated motion, wrong value count, bad value, bad frame time', () => {
    const cut = lines.slice(0, lines.length - 2).join('\n');
    expect(formatError(() => parseBvh(cut, 't.bvh')).message).toMatch(
      /^t\.bvh: line \d+: expected 3 frames .*found (at most )?2 (lines )?\(truncated\?\)/,
    );
    const lastData = lines.length - 2;
    expect(formatError(() => parseBvh(edit(lastData, '1 2 3'), 'n.bvh')).message).toBe(
      `n.bvh: line ${lastData + 1} (frame 3): expected 24 channel values, found 3`,
    );
    const badVal = edit(lastData, lines[lastData].replace('10.000000', '1O.0'));
    expect(formatError(() => parseBvh(badVal, 'v.bvh')).message).toBe(
      `v.bvh: line ${lastData + 1} (frame 3), value 7: expected a number, found "1O.0"`,
    );
    expect(
      formatError(() => parseBvh(mixamoText.replace('Frame Time: 0.008', 'Frame Time: 0'), 'f.bvh')).message,
    ).toContain('expected a frame time in (0, 10] s');
    expect(
      formatError(() => parseBvh(mixamoText.replace('Frames: 3', 'Frames 3'), 'g.bvh')).message,
    ).toContain('expected "Frames:"');
    const huge = mixamoText.replace('Frames: 3', 'Frames: 1000000000');
    expect(formatError(() => parseBvh(huge, 'g.bvh')).message).toContain('expected 1000000000 frames');
    expect(
      formatError(() => parseBvh(mixamoText.slice(0, mixamoText.indexOf('MOTION')), 'm.bvh')).message,
    ).toContain('expected "MOTION"');
  });
  it('an unknown rig lists the mappings it tried', () => {
    const other = mixamoText.replaceAll('mixamorig:Head', 'mixamorig:Skull');
    const e = formatError(() => bvhToMotion(parseBvh(other, 'r.bvh'), { file: 'r.bvh' }));
    expect(e.message).toMatch(
      /^r\.bvh: HIERARCHY: expected joints of a known rig: mixamo .*cmu .*generic .*laughmotion/,
    );
  });
});
