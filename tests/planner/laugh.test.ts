/**
 * The whole planned laugh, through the library and through `laughmotion laugh`: sound, phones and motion
 * from one plan (a tiny planner trained in-test, the frozen golden bundle), and the CLI's WAV and BVH
 * read back by our readers and by three.js's BVHLoader.
 */
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { afterAll, describe, expect, it } from 'vitest';
import { parseBvh } from '../../src/formats/bvh.ts';
import { bvhToMotion } from '../../src/formats/bvh-motion.ts';
import { readLaughTextGrid } from '../../src/formats/laugh-textgrid.ts';
import { decodeWav } from '../../src/formats/wav.ts';
import { parseBundle } from '../../src/models/bundle.ts';
import { laugh } from '../../src/planned-laugh.ts';
import { serializePlannerModel } from '../../src/planner/planner-model.ts';
import { tinyPlanner } from './tiny-planner.ts';

const root = path.resolve(import.meta.dirname, '../..');
const BUNDLE = path.join(root, 'tests/fixtures/golden/bundle.json');
const tmp = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-laugh-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

const rms = (x: Float32Array) => Math.sqrt(x.reduce((a, v) => a + v * v, 0) / x.length);
const range = (x: ArrayLike<number>) => Math.max(...Array.from(x)) - Math.min(...Array.from(x));

describe('laugh(bundle, options)', () => {
  it('gives audio, phones, motion and face of one plan, the same for a seed', { timeout: 60_000 }, () => {
    const bundle = parseBundle(readFileSync(BUNDLE, 'utf8'), BUNDLE);
    const { model: planner } = tinyPlanner();
    const a = laugh(bundle, { planner, duration: 2.5, intensity: 0.8, seed: 3 });
    expect(a.phonesSource).toBe('planned');
    expect(a.audio.channels[0].length).toBe(Math.round(2.5 * 44100));
    expect(rms(a.audio.channels[0])).toBeGreaterThan(1e-3);
    expect(a.motion.streams[0].length).toBe(Math.round(2.5 * 125));
    expect(Math.max(...a.motion.streams.map(range))).toBeGreaterThan(0.5);
    expect(a.phones).toEqual(
      a.plan.phones.map(({ label, intensity, start, end }) => ({ label, intensity, start, end })),
    );
    expect(a.features).toBe(a.plan.features);
    const b = laugh(bundle, { planner, duration: 2.5, intensity: 0.8, seed: 3 });
    expect(b.audio.channels[0]).toEqual(a.audio.channels[0]);
    expect(b.motion.streams).toEqual(a.motion.streams);
    const s = laugh(bundle, {
      planner,
      schedule: [
        { at: 0.4, duration: 1.2, intensity: 0.8 },
        { at: 2, duration: 1, intensity: 0.3 },
      ],
      voice: 'high',
      model: 'tplhmm',
    });
    expect(s.duration).toBe(3);
    expect(s.motion.streams[0].length).toBe(375);
    expect(() => laugh(bundle, { planner, duration: 2 })).toThrow(/duration and intensity, or a schedule/);
  });
});

describe('laughmotion laugh', () => {
  const run = (args: string[]) =>
    spawnSync(
      process.execPath,
      ['--import', 'tsx', path.join(root, 'src/cli/laughmotion.ts'), 'laugh', ...args],
      {
        cwd: root,
        encoding: 'utf8',
        timeout: 120_000,
      },
    );
  const plannerFile = path.join(tmp, 'planner.json');
  const t = (f: string) => path.join(tmp, f);

  it('writes a WAV and a BVH that our readers and three.js BVHLoader parse', { timeout: 120_000 }, () => {
    writeFileSync(plannerFile, serializePlannerModel(tinyPlanner().model));
    const common = ['--bundle', BUNDLE, '--planner', plannerFile, '-q'];
    const r = run([
      '--duration',
      '2.5',
      '--intensity',
      '0.8',
      '-o',
      t('laugh.wav'),
      '--motion',
      t('laugh.bvh'),
      '--textgrid',
      t('laugh.TextGrid'),
      ...common,
    ]);
    expect(r.stderr).toBe('');
    expect(r.status).toBe(0);
    const wav = decodeWav(new Uint8Array(readFileSync(path.join(tmp, 'laugh.wav'))), 'laugh.wav');
    expect(wav.sampleRate).toBe(44100);
    expect(wav.channels[0].length).toBe(Math.round(2.5 * 44100));
    expect(rms(wav.channels[0])).toBeGreaterThan(1e-3);
    const text = readFileSync(path.join(tmp, 'laugh.bvh'), 'utf8');
    const motion = bvhToMotion(parseBvh(text, 'laugh.bvh'));
    expect(motion.streams[0].length).toBe(Math.round(2.5 * 125));
    const { clip } = new BVHLoader().parse(text);
    expect(clip.duration).toBeCloseTo(2.5, 1);
    expect(clip.tracks.length).toBeGreaterThan(3);
    const tg = readLaughTextGrid(
      new Uint8Array(readFileSync(path.join(tmp, 'laugh.TextGrid'))),
      t('laugh.TextGrid'),
    );
    expect(tg.phones.some((p) => p.label !== 'sil')).toBe(true);

    writeFileSync(path.join(tmp, 'schedule.json'), '[{ "at": 0.4, "duration": 2.5, "intensity": 0.8 }]');
    const s = run(['--schedule', t('schedule.json'), '-o', t('sched.wav'), ...common]);
    expect(s.status).toBe(0);
    const sw = decodeWav(new Uint8Array(readFileSync(path.join(tmp, 'sched.wav'))), 'sched.wav');
    expect(sw.channels[0].length).toBe(Math.round(2.9 * 44100));
  });

  it('answers bad input with a usage error or the file and place', () => {
    expect(run(['--duration', '2', '-o', t('x.wav')]).status).toBe(2);
    expect(run(['--duration', '2', '--intensity', '3', '-o', t('x.wav')]).stderr).toContain(
      '--intensity: expected a number from 0 to 1',
    );
    writeFileSync(path.join(tmp, 'bad.json'), '[{ "at": 0, "duration": 2, "intensity": "loud" }]');
    const r = run([
      '--schedule',
      t('bad.json'),
      '-o',
      t('x.wav'),
      '--bundle',
      BUNDLE,
      '--planner',
      plannerFile,
    ]);
    expect(r.status).toBe(1);
    expect(r.stderr).toContain('bad.json: [0].intensity: expected a number from 0 to 1');
  });
});
