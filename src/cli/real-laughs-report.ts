/**
 * `npx tsx src/cli/real-laughs-report.ts [--model models/phones.onnx] [--dir ../shared/real-laughs]
 *                                       [--out reports/real-laughs] [--gains -20,0,20]`
 *
 * The plausibility check of the automatic transcription on REAL laughter: transcribes the
 * real recordings of ../shared/real-laughs (no labels there) and compares their phone statistics
 * with the five transcribed AVLaughterCycle sequences (avlc-sequences.json) and laughter-facts.md.
 * Writes <out>.md (tables), <out>.json (all figures) and <out>.png (per recording: log-mel
 * spectrogram, waveform, Praat energy and pitch, the phone tier coloured by label, high intensity
 * marked). Also transcribes each recording at the --gains (dB) to show how much a level change moves
 * the labels and the high-intensity share, and runs the intensity model on the AVLC contours.
 */
import { readdirSync, readFileSync } from 'node:fs';
import { mkdir, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { extractFeatures } from '../analysis/features.ts';
import { readAudioFile } from '../analysis/node/read-audio-file.ts';
import { PHONES, type Phone } from '../core/phonemes.ts';
import type { AudioData, PhoneSegment } from '../core/types.ts';
import { PHONE_COLOUR_SCALE } from '../report/phone-colours.ts';
import { minMaxDownsample, type TopLevelSpec, writePlot } from '../report/node/plot.ts';
import { type AvlcLaugh, parseAvlcSequences } from '../transcription/avlc.ts';
import { frameLabels } from '../transcription/evaluate-transcription.ts';
import { FEATURE_FPS, N_MEL, referenceLevel } from '../transcription/frame-features.ts';
import {
  INTENSITY_FEATURES,
  intensityContext,
  intensityContextOf,
  predictIntensity,
  segmentIntensityFeatures,
} from '../transcription/intensity.ts';
import {
  highTimeShare,
  jensenShannon,
  type LaughStats,
  laughStatistics,
  shareVector,
  totalVariation,
} from '../transcription/laugh-statistics.ts';
import { loadPhoneModelFile } from '../transcription/node/load-model-file.ts';
import type { PhoneModel } from '../transcription/phone-model.ts';
import { type TranscriptionDetail, transcribeDetailed } from '../transcription/transcribe.ts';

const USAGE =
  'usage: npx tsx src/cli/real-laughs-report.ts [--model models/phones.onnx] [--dir ../shared/real-laughs] [--out reports/real-laughs] [--gains -20,0,20]';

/** laughter-facts.md: shares of the 141 AVLC phones (by count, repeats not merged). */
const FACTS_SHARES: Partial<Record<Phone, number>> = {
  fricative: 0.31,
  sil: 0.3,
  a: 0.12,
  ic: 0.1,
  e: 0.08,
  click: 0.03,
  plosive: 0.03, // 2% plosive + 1% glotstop (mapped to plosive)
  ne: 0.02,
  nasal: 0.01,
};

function scaleAudio(audio: AudioData, gainDb: number): AudioData {
  const g = 10 ** (gainDb / 20);
  return { sampleRate: audio.sampleRate, channels: audio.channels.map((c) => c.map((v) => v * g)) };
}

interface Recording {
  file: string;
  audio: AudioData;
  detail: TranscriptionDetail;
  stats: LaughStats;
  highShare: number;
  highCountShare: number;
}

const fmt = (x: number, d = 2) => (Number.isFinite(x) ? x.toFixed(d) : 'n/a');
const pct = (x: number) => (Number.isFinite(x) ? `${Math.round(100 * x)}%` : 'n/a');

function highCountShare(segs: readonly PhoneSegment[]): number {
  const ns = segs.filter((s) => s.label !== 'sil');
  return ns.length ? ns.filter((s) => s.intensity === 'high').length / ns.length : Number.NaN;
}

/** AVLC 10 ms contours as 125 fps AudioFeatures (energy: 20 log10(RMS / 2e-5), Praat's reference). */
function avlcAcoustic(l: AvlcLaugh) {
  const n = Math.round(l.duration * FEATURE_FPS);
  const energyDb = new Float64Array(n);
  const pitchHz = new Float64Array(n);
  const m = l.energy.length;
  for (let k = 0; k < n; k++) {
    const i = Math.min(m - 1, Math.round((k / FEATURE_FPS) * 100));
    if (m === 0 || (k / FEATURE_FPS) * 100 > m - 0.5) {
      energyDb[k] = Number.NaN; // no contour there (one sequence has only its first 1.18 s)
      continue;
    }
    energyDb[k] = 20 * Math.log10(Math.max(l.energy[i], 1e-9) / 2e-5);
    pitchHz[k] = Math.max(l.pitchHz[i], 0);
  }
  return { fps: FEATURE_FPS, energyDb, pitchHz };
}

/** The intensity model on an AVLC laugh's reference segments (where its contours exist). */
function avlcIntensity(model: PhoneModel, l: AvlcLaugh) {
  const ac = avlcAcoustic(l);
  const finite = Array.from(ac.energyDb).filter(Number.isFinite);
  const ctx = intensityContext(ac, referenceLevel(finite));
  const out: PhoneSegment[] = [];
  for (const p of l.phones) {
    const a = Math.round(p.start * FEATURE_FPS);
    const b = Math.min(Math.round(p.end * FEATURE_FPS), ac.energyDb.length);
    if (b <= a || !Number.isFinite(ac.energyDb[a])) continue;
    let e = b;
    while (e > a && !Number.isFinite(ac.energyDb[e - 1])) e--;
    const intensity =
      p.label === 'sil'
        ? null
        : predictIntensity(
            model.sidecar.intensity,
            segmentIntensityFeatures(ctx, a, e),
            model.sidecar.labels.indexOf(p.label),
          );
    out.push({ ...p, intensity });
  }
  return out;
}

/**
 * Mean level-invariant cues per phone: energy re the recording reference (dB), energy re its voiced
 * median (dB) and pitch re its median F0 (semitones), over the segments of one set of recordings.
 */
function cueMeans(items: { segs: PhoneSegment[]; ctx: ReturnType<typeof intensityContext> }[]) {
  const sums = new Map<Phone, { n: number; rel: number; relVoiced: number; pitch: number; nPitch: number }>();
  const iRel = INTENSITY_FEATURES.indexOf('energyRel');
  const iVoiced = INTENSITY_FEATURES.indexOf('energyRelVoiced');
  const iPitch = INTENSITY_FEATURES.indexOf('pitchRelRecording');
  const iShare = INTENSITY_FEATURES.indexOf('voicedShare');
  for (const { segs, ctx } of items) {
    for (const p of segs) {
      const a = Math.round(p.start * FEATURE_FPS);
      const b = Math.min(Math.round(p.end * FEATURE_FPS), ctx.acoustic.energyDb.length);
      if (
        b <= a ||
        !Number.isFinite(ctx.acoustic.energyDb[a]) ||
        !Number.isFinite(ctx.acoustic.energyDb[b - 1])
      )
        continue;
      const f = segmentIntensityFeatures(ctx, a, b);
      const s = sums.get(p.label) ?? { n: 0, rel: 0, relVoiced: 0, pitch: 0, nPitch: 0 };
      s.n++;
      s.rel += 10 * f[iRel];
      s.relVoiced += 10 * f[iVoiced];
      if (f[iShare] > 0) {
        s.pitch += 12 * f[iPitch];
        s.nPitch++;
      }
      sums.set(p.label, s);
    }
  }
  return sums;
}

function statsRow(name: string, st: LaughStats, ref: number[], extra: string[]): string {
  const v = shareVector(st, PHONES);
  const shares = v.map((share) => (share > 0 ? pct(share) : '·'));
  return `| ${name} | ${st.phones} | ${fmt(st.totalDuration, 1)} | ${shares.join(' | ')} | ${fmt(st.syllableRateHz)} | ${extra.join(' | ')} | ${fmt(totalVariation(v, ref))} | ${fmt(jensenShannon(v, ref), 3)} |`;
}

function durationTable(rows: [string, LaughStats][]): string[] {
  const head = `| phone | ${rows.map(([n]) => n).join(' | ')} |`;
  const sep = `|---|${rows.map(() => '---').join('|')}|`;
  const lines = PHONES.filter((p) => rows.some(([, st]) => st.byLabel[p])).map((p) => {
    const cells = rows.map(([, st]) => {
      const b = st.byLabel[p];
      return b ? `${fmt(b.meanDuration)} / ${fmt(b.medianDuration)} (${b.count})` : '·';
    });
    return `| ${p} | ${cells.join(' | ')} |`;
  });
  return [head, sep, ...lines];
}

/** Per recording: log-mel, waveform, energy, pitch, phone tier. */
function recordingPanel(r: Recording): object {
  const d = r.detail;
  const fs = r.audio.sampleRate;
  const x = r.audio.channels[0];
  const dur = d.duration;
  const xEnc = { field: 't', type: 'quantitative', title: null, scale: { domain: [0, dur], nice: false } };
  const W = 1000;
  const mel: { t: number; t2: number; b: number; db: number }[] = [];
  const step = 2;
  for (let k = 0; k < d.nFrames; k += step)
    for (let b = 0; b < N_MEL; b++)
      mel.push({
        t: (k - 0.5) / FEATURE_FPS,
        t2: (k + step - 0.5) / FEATURE_FPS,
        b,
        db: d.features.data[k * (d.features.data.length / d.nFrames) + b],
      });
  const ts = Float64Array.from({ length: x.length }, (_, i) => i / fs);
  const wave = minMaxDownsample(ts, x, 3000).map((p) => ({ t: p.x, v: p.y }));
  const energy = Array.from(d.features.acoustic.energyDb, (e, k) => ({
    t: k / FEATURE_FPS,
    db: Math.max(0, e),
  }));
  const pitch = Array.from(d.features.acoustic.pitchHz, (f, k) => ({ t: k / FEATURE_FPS, f0: f })).filter(
    (p) => p.f0 > 0,
  );
  const segs = d.segments.map((s) => ({
    t: s.start,
    t2: s.end,
    phone: s.label,
    mid: 0.5 * (s.start + s.end),
    tag: s.label === 'sil' ? '' : `${s.label}${s.intensity === 'high' ? '+' : ''}`,
    high: s.intensity === 'high' ? 'high' : s.intensity === 'low' ? 'low' : 'none',
  }));
  return {
    title: {
      text: `${r.file}: ${fmt(dur)} s, syllable rate ${fmt(r.stats.syllableRateHz)} Hz, high ${pct(r.highShare)} of non-silent time`,
      anchor: 'start',
      fontSize: 12,
    },
    vconcat: [
      {
        width: W,
        height: 90,
        data: { values: mel },
        mark: { type: 'rect' },
        encoding: {
          x: { ...xEnc, field: 't' },
          x2: { field: 't2' },
          y: { field: 'b', type: 'ordinal', title: 'mel band', sort: 'descending', axis: { labels: false } },
          color: {
            field: 'db',
            type: 'quantitative',
            title: 'dB re ref',
            scale: { scheme: 'viridis', domain: [-60, 0] },
          },
        },
      },
      {
        width: W,
        height: 50,
        data: { values: wave },
        mark: { type: 'line', strokeWidth: 0.5, color: '#444' },
        encoding: { x: xEnc, y: { field: 'v', type: 'quantitative', title: 'wave' } },
      },
      {
        width: W,
        height: 60,
        data: { values: energy },
        mark: { type: 'line', strokeWidth: 1, color: '#333' },
        encoding: {
          x: xEnc,
          y: { field: 'db', type: 'quantitative', title: 'energy dB', scale: { zero: false } },
        },
      },
      {
        width: W,
        height: 60,
        data: { values: pitch },
        mark: { type: 'point', size: 5, filled: true, color: '#c03' },
        encoding: {
          x: xEnc,
          y: {
            field: 'f0',
            type: 'quantitative',
            title: 'F0 Hz',
            scale: { type: 'log', domain: [75, 1000] },
          },
        },
      },
      {
        width: W,
        height: 44,
        data: { values: segs },
        layer: [
          {
            mark: { type: 'rect', y: 0, y2: 22 },
            encoding: {
              x: { ...xEnc, title: 'time (s)' },
              x2: { field: 't2' },
              color: {
                field: 'phone',
                type: 'nominal',
                scale: PHONE_COLOUR_SCALE,
              },
            },
          },
          {
            transform: [{ filter: "datum.high === 'high'" }],
            mark: { type: 'rect', y: 24, y2: 30, color: '#111' },
            encoding: { x: xEnc, x2: { field: 't2' } },
          },
          {
            mark: { type: 'text', y: 40, fontSize: 8, angle: 0 },
            encoding: { x: { ...xEnc, field: 'mid' }, text: { field: 'tag' } },
          },
        ],
      },
    ],
  };
}

async function main() {
  const { values } = parseArgs({
    options: {
      model: { type: 'string' },
      dir: { type: 'string' },
      out: { type: 'string' },
      gains: { type: 'string' },
      help: { type: 'boolean' },
    },
  });
  if (values.help) {
    console.log(USAGE);
    return;
  }
  const modelPath = values.model ?? path.join('models', 'phones.onnx');
  const dir = values.dir ?? path.join('..', 'shared', 'real-laughs');
  const out = values.out ?? path.join('reports', 'real-laughs');
  const gains = (values.gains ?? '-20,0,20').split(',').map(Number);
  if (gains.some((g) => !Number.isFinite(g))) throw new Error(`--gains must be numbers, got ${values.gains}`);
  const model = await loadPhoneModelFile(modelPath);
  const files = readdirSync(dir)
    .filter((f) => /\.(wav|ogg|flac|mp3)$/i.test(f))
    .sort();
  const recs: Recording[] = [];
  const gainRows: { file: string; gainDb: number; changedFrames: number; highShare: number }[] = [];
  for (const file of files) {
    const audio = readAudioFile(path.join(dir, file));
    const detail = await transcribeDetailed(audio, model, { name: file });
    const stats = laughStatistics([detail.segments]);
    recs.push({
      file,
      audio,
      detail,
      stats,
      highShare: highTimeShare(detail.segments),
      highCountShare: highCountShare(detail.segments),
    });
    const ref = frameLabels(detail.segments, detail.nFrames, FEATURE_FPS);
    for (const g of gains) {
      const scaled = scaleAudio(audio, g);
      const segs =
        g === 0
          ? detail.segments
          : (
              await transcribeDetailed(scaled, model, {
                acoustic: extractFeatures(scaled, { fps: FEATURE_FPS }),
              })
            ).segments;
      const h = frameLabels(segs, detail.nFrames, FEATURE_FPS);
      let changed = 0;
      for (let k = 0; k < ref.length; k++) if (ref[k].label !== h[k].label) changed++;
      gainRows.push({
        file,
        gainDb: g,
        changedFrames: changed / Math.max(1, ref.length),
        highShare: highTimeShare(segs),
      });
    }
  }
  const avlc = parseAvlcSequences(readFileSync(path.join(dir, 'avlc-sequences.json'), 'utf8'));
  const avlcStats = laughStatistics(avlc.map((l) => l.phones));
  const avlcRef = shareVector(avlcStats, PHONES);
  const factsRef = PHONES.map((p) => FACTS_SHARES[p] ?? 0);
  const pooled = laughStatistics(recs.map((r) => r.detail.segments));
  const pooledHigh = highTimeShare(recs.flatMap((r) => r.detail.segments));
  const pooledHighCount = highCountShare(recs.flatMap((r) => r.detail.segments));
  const avlcIntens = avlc.map((l) => ({ name: l.name, segs: avlcIntensity(model, l) }));
  const avlcCues = cueMeans(
    avlc.map((l) => {
      const ac = avlcAcoustic(l);
      return {
        segs: l.phones,
        ctx: intensityContext(ac, referenceLevel(Array.from(ac.energyDb).filter(Number.isFinite))),
      };
    }),
  );
  const realCues = cueMeans(
    recs.map((r) => ({ segs: r.detail.segments, ctx: intensityContextOf(r.detail.features) })),
  );
  const cueCell = (c: ReturnType<typeof cueMeans>, p: Phone) => {
    const s = c.get(p);
    return s
      ? `${fmt(s.rel / s.n, 1)} / ${fmt(s.relVoiced / s.n, 1)} / ${s.nPitch ? fmt(s.pitch / s.nPitch, 1) : '·'} (${s.n})`
      : '·';
  };
  const cueTable = [
    '| phone | REAL (automatic segments) | AVLC (manual segments) |',
    '|---|---|---|',
    ...PHONES.filter((p) => avlcCues.has(p) || realCues.has(p)).map(
      (p) => `| ${p} | ${cueCell(realCues, p)} | ${cueCell(avlcCues, p)} |`,
    ),
  ];

  const head = `| | phones | s | ${PHONES.join(' | ')} | syll. Hz | high (time) | high (count) | TV vs AVLC | JS vs AVLC (bits) |`;
  const sep = `|---|---|---|${PHONES.map(() => '---').join('|')}|---|---|---|---|---|`;
  const rows = [
    ...recs.map((r) => statsRow(r.file, r.stats, avlcRef, [pct(r.highShare), pct(r.highCountShare)])),
    statsRow('**REAL pooled (automatic)**', pooled, avlcRef, [pct(pooledHigh), pct(pooledHighCount)]),
    ...avlc.map((l, i) =>
      statsRow(`AVLC ${l.name} (manual)`, laughStatistics([l.phones]), avlcRef, [
        pct(highTimeShare(avlcIntens[i].segs)),
        pct(highCountShare(avlcIntens[i].segs)),
      ]),
    ),
    statsRow('**AVLC pooled (manual)**', avlcStats, avlcRef, [
      pct(highTimeShare(avlcIntens.flatMap((a) => a.segs))),
      pct(highCountShare(avlcIntens.flatMap((a) => a.segs))),
    ]),
  ];
  const factsRow = `| laughter-facts.md (141 phones, repeats not merged) | 141 | | ${PHONES.map((p) => (FACTS_SHARES[p] ? pct(FACTS_SHARES[p] as number) : '·')).join(' | ')} | 3.6-5 | | | ${fmt(totalVariation(factsRef, avlcRef))} | ${fmt(jensenShannon(factsRef, avlcRef), 3)} |`;
  const gainTable = [
    `| recording | ${gains.map((g) => `${g} dB: changed frames / high`).join(' | ')} |`,
    `|---|${gains.map(() => '---').join('|')}|`,
    ...files.map((f) => {
      const cells = gains.map((g) => {
        const r = gainRows.find((x) => x.file === f && x.gainDb === g);
        return r ? `${pct(r.changedFrames)} / ${pct(r.highShare)}` : '';
      });
      return `| ${f} | ${cells.join(' | ')} |`;
    }),
  ];
  const md = [
    `# Automatic transcription on REAL laughter (${modelPath})`,
    '',
    'Real recordings: automatic transcription (no reference labels exist). AVLC: the five manual transcriptions;',
    'their "high" columns are what this model\'s intensity model says on the AVLC energy/pitch contours (no labels).',
    'Shares by count of phones with adjacent repeats merged; TV = total variation distance, JS = Jensen-Shannon',
    'divergence, both against the AVLC pooled shares. Syllable rate = 1 / median vowel-onset interval in bouts.',
    '',
    head,
    sep,
    ...rows,
    factsRow,
    '',
    '## Mean / median duration (s) and count per phone',
    '',
    ...durationTable([
      ['REAL pooled', pooled],
      ['AVLC pooled', avlcStats],
    ]),
    '',
    '## Level-invariant cues per phone: energy re reference dB / energy re voiced median dB / pitch re median F0 semitones (segments)',
    '',
    'AVLC energy is 20 log10(RMS / 2e-5) of its 10 ms RMS contour (not Praat intensity), its pitch octave-jumpy.',
    '',
    ...cueTable,
    '',
    '## Level change: share of frames whose label changes vs 0 dB, and high share of non-silent time',
    '',
    ...gainTable,
    '',
  ].join('\n');
  await mkdir(path.dirname(out), { recursive: true });
  await writeFile(`${out}.md`, md);
  await writeFile(
    `${out}.json`,
    JSON.stringify(
      {
        model: modelPath,
        recordings: recs.map((r) => ({
          file: r.file,
          stats: r.stats,
          highShare: r.highShare,
          segments: r.detail.segments,
        })),
        pooled: { stats: pooled, highShare: pooledHigh },
        avlc: { stats: avlcStats, intensity: avlcIntens },
        distances: {
          tv: totalVariation(shareVector(pooled, PHONES), avlcRef),
          js: jensenShannon(shareVector(pooled, PHONES), avlcRef),
        },
        gains: gainRows,
      },
      null,
      1,
    ),
  );
  const spec = {
    $schema: 'https://vega.github.io/schema/vega-lite/v6.json',
    config: { view: { stroke: null } },
    vconcat: recs.map(recordingPanel),
    resolve: { scale: { color: 'independent' } },
  } as unknown as TopLevelSpec;
  await writePlot(spec, `${out}.png`);
  console.log(md);
  console.log(`wrote ${out}.md, ${out}.json, ${out}.png`);
  await model.classifier.release();
}

main().catch((e) => {
  console.error(`real-laughs-report: ${(e as Error).message}`);
  process.exit(1);
});
