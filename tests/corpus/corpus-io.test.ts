import {
  cpSync,
  existsSync,
  mkdirSync,
  mkdtempSync,
  readdirSync,
  readFileSync,
  rmSync,
  writeFileSync,
} from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { listEpisodes, readCorpus, readEpisode, readSubjects } from '../../src/corpus/node/corpus-reader.ts';
import { writeEpisode } from '../../src/corpus/node/corpus-writer.ts';
import { FormatError } from '../../src/core/errors.ts';
import type { Episode } from '../../src/core/types.ts';

const HANDMADE = 'tests/fixtures/handmade-corpus';
const tmpRoot = mkdtempSync(path.join(tmpdir(), 'laughmotion-corpus-io-'));
afterAll(() => rmSync(tmpRoot, { recursive: true, force: true }));
const scratch = (name: string) => path.join(tmpRoot, name);

async function formatError(p: Promise<unknown>): Promise<FormatError> {
  try {
    await p;
  } catch (e) {
    if (e instanceof FormatError) return e;
    throw e;
  }
  throw new Error('expected a FormatError');
}

// The signals make.py wrote (degrees); the BVH episode carries no head roll / torso yaw / torso roll.
const SIGNALS = [
  (t: number) => 2 * Math.sin(2 * Math.PI * 2.2 * t),
  (t: number) => Math.sin(2 * Math.PI * 0.7 * t),
  (t: number) => 0.5 * t,
  (t: number) => 3 * Math.sin(2 * Math.PI * 1.5 * t) + 2 * t,
  (t: number) => 0.3 * t,
  (t: number) => -0.4 + 0.1 * t,
];
const MAX_D2 = [2 * (4.4 * Math.PI) ** 2, (1.4 * Math.PI) ** 2, 0, 3 * (3 * Math.PI) ** 2, 0, 0];

/** Max error against the signals, allowing the linear-interpolation bound of a source at `fps`. */
function checkMotion(ep: Episode, fps: number, t0: number, bvh = false): void {
  const h = 1 / fps;
  ep.motion.streams.forEach((s, i) => {
    const ref = bvh && (i === 2 || i === 4 || i === 5) ? () => 0 : SIGNALS[i];
    const bound = (h * h * MAX_D2[i]) / 8 + 1e-3 * (bvh ? 1 : 0) + 1e-6;
    for (let k = 0; k < s.length; k++) {
      const t = Math.max(k / 125, t0);
      expect(Math.abs(s[k] - ref(t))).toBeLessThanOrEqual(bound);
    }
  });
}

describe('the hand-made corpus', () => {
  it('lists episodes sorted (natural order), with their files', async () => {
    const refs = await listEpisodes(HANDMADE);
    expect(refs.map((r) => `${r.subject}/${r.id}`)).toEqual([
      's01/ep01',
      's01/ep02',
      's01/ep10',
      's02/laugh_a',
      's02/laugh_b',
    ]);
    expect(path.basename(refs[2].motionPath)).toBe('ep10.bvh');
    expect(path.basename(refs[0].textGridPath)).toBe('ep01.TextGrid');
  });

  it('reads every episode back: audio, phones, motion at 125 fps, corpus.json', async () => {
    const corpus = await readCorpus(HANDMADE);
    expect((corpus.meta as { name: string }).name).toBe('handmade');
    const byId = new Map(corpus.episodes.map((e) => [e.id, e]));
    const spec = [
      ['ep01', 1.0, 16000, 1, 125, 0],
      ['ep02', 0.8, 8000, 2, 100, 0],
      ['ep10', 0.7, 8000, 1, 30, 0],
      ['laugh_a', 0.9, 11025, 1, 250, 0],
      ['laugh_b', 0.6, 22050, 1, 60, 0.02],
    ] as const;
    for (const [id, seconds, rate, nch, fps, t0] of spec) {
      const ep = byId.get(id)!;
      expect(ep.audio.sampleRate).toBe(rate);
      expect(ep.audio.channels.length).toBe(nch);
      expect(Math.abs(ep.audio.channels[0].length - seconds * rate)).toBeLessThanOrEqual(0.5);
      // phones: sil 0-0.12, then fricative/vowel syllables of 0.08 + 0.12 s, then sil to the end
      expect(ep.phones[0]).toEqual({ label: 'sil', intensity: null, start: 0, end: 0.12 });
      expect(ep.phones[1]).toEqual({ label: 'fricative', intensity: 'high', start: 0.12, end: 0.2 });
      expect(ep.phones[2]).toEqual({ label: 'a', intensity: 'high', start: 0.2, end: 0.32 });
      expect(ep.phones.at(-1)!.end).toBe(seconds);
      expect(ep.motion.fps).toBe(125);
      const lastSource = t0 + Math.floor((seconds - t0) * fps + 1e-9) / fps;
      expect(ep.motion.streams[0].length).toBe(Math.floor(lastSource * 125 + 1e-6) + 1);
      checkMotion(ep, fps, t0, id === 'ep10');
    }
    // the stereo file's second channel is 0.8 x the first (24-bit quantization apart)
    const st = byId.get('ep02')!.audio.channels;
    for (let i = 0; i < st[0].length; i += 13) expect(Math.abs(st[1][i] - 0.8 * st[0][i])).toBeLessThan(1e-6);
    // 'glotstop' in laugh_a is read as plosive with a warning
    expect(byId.get('laugh_a')!.phones.filter((p) => p.label === 'plosive').length).toBeGreaterThan(0);
    expect(
      corpus.warnings.some(
        (w) => w.includes('laugh_a.TextGrid') && w.includes('"glotstop" read as "plosive"'),
      ),
    ).toBe(true);
  });

  it('reads a subset of subjects', async () => {
    const corpus = await readCorpus(HANDMADE, { subjects: ['s02'] });
    expect(corpus.episodes.map((e) => e.id)).toEqual(['laugh_a', 'laugh_b']);
    const e = await formatError(readCorpus(HANDMADE, { subjects: ['s03'] }));
    expect(e.message).toContain('subject folders s03');
  });
});

describe('corpus folder errors', () => {
  it('lists every episode that lacks a file', async () => {
    const dir = scratch('missing');
    cpSync(HANDMADE, dir, { recursive: true });
    rmSync(path.join(dir, 's01/ep02.TextGrid'));
    rmSync(path.join(dir, 's02/laugh_b.wav'));
    rmSync(path.join(dir, 's02/laugh_a.motion.csv'));
    const e = await formatError(listEpisodes(dir));
    expect(e.file).toBe(dir);
    expect(e.message).toContain('s01/ep02 lacks .TextGrid');
    expect(e.message).toContain('s02/laugh_a lacks .motion.csv or .bvh');
    expect(e.message).toContain('s02/laugh_b lacks .wav');
  });
  it('two motion files for one episode, missing folder, bad corpus.json, broken episode file', async () => {
    const dir = scratch('ambiguous');
    cpSync(HANDMADE, dir, { recursive: true });
    cpSync(path.join(dir, 's01/ep01.motion.csv'), path.join(dir, 's01/ep10.motion.csv'));
    expect((await formatError(listEpisodes(dir))).message).toContain('s01/ep10 lacks a single motion file');
    expect((await formatError(listEpisodes(scratch('nowhere')))).message).toContain('no such folder');

    const bad = scratch('badmeta');
    cpSync(HANDMADE, bad, { recursive: true });
    writeFileSync(path.join(bad, 'corpus.json'), '{"name": ');
    expect((await formatError(readCorpus(bad))).message).toMatch(/corpus\.json: JSON: expected valid JSON/);

    writeFileSync(path.join(bad, 'corpus.json'), '{}');
    writeFileSync(path.join(bad, 's01/ep02.wav'), 'not audio at all');
    const e = await formatError(readCorpus(bad));
    expect(e.file).toBe(path.join(bad, 's01/ep02.wav'));
    expect(e.message).toContain('byte 0: expected "RIFF"');
  });
});

describe('writeEpisode', () => {
  const n = 251;
  const episode: Episode = {
    subject: 'sim1',
    id: 'e001',
    audio: {
      sampleRate: 44100,
      channels: [Float32Array.from({ length: 88200 }, (_, i) => 0.3 * Math.sin(i / 7))],
    },
    phones: [
      { label: 'sil', intensity: null, start: 0, end: 0.4 },
      { label: 'fricative', intensity: 'high', start: 0.4, end: 0.52 },
      { label: 'a', intensity: 'high', start: 0.52, end: 0.63 },
      { label: 'sil', intensity: null, start: 0.63, end: 2 },
    ],
    motion: { fps: 125, streams: SIGNALS.map((f) => Float64Array.from({ length: n }, (_, k) => f(k / 125))) },
  };

  for (const motionFormat of ['csv', 'bvh'] as const) {
    it(`round trip through the folder (${motionFormat})`, async () => {
      const dir = scratch(`write-${motionFormat}`);
      const written = await writeEpisode(dir, episode, { motionFormat });
      const [ref] = await listEpisodes(dir);
      expect(ref.motionPath).toBe(written.motionPath);
      const back = await readEpisode(ref);
      expect(back.phones).toEqual(episode.phones);
      expect(back.audio.sampleRate).toBe(44100);
      for (let i = 0; i < 88200; i += 101) {
        expect(Math.abs(back.audio.channels[0][i] - episode.audio.channels[0][i])).toBeLessThanOrEqual(
          0.5 / 32768 + 1e-7,
        );
      }
      for (let s = 0; s < 6; s++) {
        for (let k = 0; k < n; k++)
          expect(Math.abs(back.motion.streams[s][k] - episode.motion.streams[s][k])).toBeLessThan(1e-6);
      }
    });
  }

  it('switching motion format removes the old motion file', async () => {
    const dir = scratch('switch');
    await writeEpisode(dir, episode, { motionFormat: 'csv' });
    await writeEpisode(dir, episode, { motionFormat: 'bvh' });
    expect(readdirSync(path.join(dir, 'sim1')).sort()).toEqual(['e001.TextGrid', 'e001.bvh', 'e001.wav']);
  });

  it('a failing write loses nothing already saved and leaves no temporary files', async () => {
    const dir = scratch('atomic');
    await writeEpisode(dir, episode);
    const folder = path.join(dir, 'sim1');
    const before = readFileSync(path.join(folder, 'e001.motion.csv'), 'utf8');
    // an episode that cannot be encoded fails before any file is touched
    const broken: Episode = {
      ...episode,
      audio: { sampleRate: 44100, channels: [new Float32Array(10), new Float32Array(9)] },
    };
    await expect(writeEpisode(dir, broken)).rejects.toThrow(/channels differ/);
    expect(readFileSync(path.join(folder, 'e001.motion.csv'), 'utf8')).toBe(before);
    // a rename that fails (a folder sits where the TextGrid goes) removes its temporary file
    mkdirSync(path.join(folder, 'e002.TextGrid'));
    await expect(writeEpisode(dir, { ...episode, id: 'e002' })).rejects.toThrow();
    expect(readdirSync(folder).filter((f) => f.endsWith('.tmp'))).toEqual([]);
    expect(existsSync(path.join(folder, 'e001.TextGrid'))).toBe(true);
  });

  it('rejects names that are not a single path segment', async () => {
    await expect(writeEpisode(scratch('names'), { ...episode, id: '../escape' })).rejects.toThrow(RangeError);
  });
});

describe('readSubjects', () => {
  it("gives readCorpus's episodes in its order, reusing the subjects already read", async () => {
    const both = (await readCorpus(HANDMADE, { subjects: ['s01', 's02'] })).episodes;
    const s02 = (await readCorpus(HANDMADE, { subjects: ['s02'] })).episodes;
    const reading: (readonly string[])[] = [];
    const got = await readSubjects(HANDMADE, ['s02', 's01'], s02, { onReading: (m) => reading.push(m) });
    expect(reading).toEqual([['s01']]);
    expect(got.map((e) => `${e.subject}/${e.id}`)).toEqual(both.map((e) => `${e.subject}/${e.id}`));
    expect(got).toEqual(both);
    // s02 is not read again: the very objects passed in come back.
    for (const e of got.filter((x) => x.subject === 's02')) expect(s02).toContain(e);
    // Subjects not asked for are left out; nothing read means a plain read.
    expect((await readSubjects(HANDMADE, ['s01'], s02)).map((e) => e.subject)).toEqual(['s01', 's01', 's01']);
    expect(await readSubjects(HANDMADE, ['s02'], [])).toEqual(s02);
  });
});
