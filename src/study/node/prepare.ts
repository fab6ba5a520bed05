/**
 * `study prepare`: picks held-out episodes of the test subject and makes one stimulus per condition of
 * the design for each (its stimulus source: a model's synthesis, the recorded motion, either made for
 * another episode and cut to length when the condition is mismatched), one seeded face track and the
 * episode's own audio per sample (the same in every condition: the study judges motion, not
 * appearance), and writes study/<name>/stimuli/* and manifest.json. Any corpus in the documented
 * formats works (src/corpus); the manifest says whether it is the simulated one.
 */
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, readFileSync, rmSync } from 'node:fs';
import path from 'node:path';
import { extractFeatures } from '../../analysis/features.ts';
import { FormatError } from '../../core/errors.ts';
import { hashString, Rng } from '../../core/prng.ts';
import type { AudioData, AudioFeatures, Episode } from '../../core/types.ts';
import { listEpisodes, readEpisode } from '../../corpus/node/corpus-reader.ts';
import { synthesizeFace } from '../../face/synthesize-face.ts';
import { writeMotionCsv } from '../../formats/motion-csv.ts';
import { encodeWav, inspectWav } from '../../formats/wav.ts';
import { parseBundle } from '../../models/bundle.ts';
import { FeatureCache } from '../../models/node/feature-cache.ts';
import { getDesign } from '../designs/index.ts';
import { chooseByDuration, PAPER_DURATIONS_S } from '../episode-choice.ts';
import {
  type Design,
  MANIFEST_FORMAT,
  MANIFEST_VERSION,
  parseManifest,
  type StudyManifest,
  validateManifest,
} from '../manifest.ts';
import { chooseDonor, fitMotionLength, stimulusSource } from '../stimulus-sources.ts';
import { writeFileAtomicSync } from './atomic-file.ts';

export interface PrepareOptions {
  bundle: string;
  corpus: string;
  testSubject: string;
  design: Design;
  out: string;
  seed?: number;
  /** Explicit episode ids instead of the duration match. */
  episodes?: string[];
  targets?: readonly number[];
  /** Replace an existing study folder (refused by default when it holds responses). */
  force?: boolean;
  /** Feature cache (default data/cache/features, shared with training); null: no cache. */
  featureCache?: FeatureCache | null;
  log?: (line: string) => void;
}

function mono(a: AudioData): AudioData {
  if (a.channels.length === 1) return a;
  const n = a.channels[0].length;
  const out = new Float32Array(n);
  for (const ch of a.channels) for (let i = 0; i < n; i++) out[i] += ch[i] / a.channels.length;
  return { sampleRate: a.sampleRate, channels: [out] };
}

function faceJson(f: ReturnType<typeof synthesizeFace>): string {
  return JSON.stringify({
    format: 'laughmotion-face',
    version: 1,
    fps: f.fps,
    names: f.names,
    values: f.values.map((v) => Array.from(v, (x) => Math.round(x * 1e4) / 1e4)),
  });
}

async function simulatedCorpus(dir: string): Promise<boolean> {
  const p = path.join(dir, 'corpus.json');
  if (!existsSync(p)) return false;
  try {
    return (JSON.parse(readFileSync(p, 'utf8')) as { simulated?: unknown }).simulated === true;
  } catch (e) {
    throw new FormatError(p, 'JSON', 'valid JSON', (e as Error).message);
  }
}

export async function prepareStudy(o: PrepareOptions): Promise<StudyManifest> {
  const log = o.log ?? (() => {});
  const seed = (o.seed ?? 1) >>> 0;
  const name = path.basename(path.resolve(o.out));
  if (!/^[A-Za-z0-9_-]{1,64}$/.test(name))
    throw new RangeError(
      `--out ${o.out}: the folder name "${name}" must be letters, digits, _ or - (it names the study)`,
    );
  const bundleText = readFileSync(o.bundle, 'utf8');
  const bundle = parseBundle(bundleText, o.bundle);
  const bundleSha256 = createHash('sha256').update(bundleText).digest('hex');
  const trained = bundle.provenance.trainingSubjects;
  if (trained.includes(o.testSubject))
    throw new RangeError(
      `${o.bundle} was trained on ${trained.join(', ')}: subject ${o.testSubject} is not held out`,
    );
  const design = getDesign(o.design);
  const conditions = design.conditions;

  const refs = await listEpisodes(o.corpus, { subjects: [o.testSubject] });
  const cands: { id: string; durationS: number; ref: (typeof refs)[number] }[] = [];
  for (const ref of refs) {
    const info = inspectWav(new Uint8Array(readFileSync(ref.wavPath)), ref.wavPath);
    cands.push({ id: ref.id, durationS: info.frames / info.sampleRate, ref });
  }
  let picks: typeof cands;
  if (o.episodes?.length) {
    picks = o.episodes.map((id) => {
      const c = cands.find((x) => x.id === id);
      if (!c) throw new RangeError(`--episodes: ${o.testSubject}/${id} is not in ${o.corpus}`);
      return c;
    });
  } else {
    picks = chooseByDuration(cands, o.targets ?? PAPER_DURATIONS_S);
  }
  if (picks.length === 0) throw new RangeError(`${o.corpus}/${o.testSubject}: no episodes`);
  const simulated = await simulatedCorpus(o.corpus);
  const dataNote = simulated
    ? `Stimuli from the SIMULATED corpus (${o.corpus}: made by npm run corpus, not recorded from people); models ${path.basename(o.bundle)} trained on it.`
    : `Stimuli from the corpus ${o.corpus} (subject ${o.testSubject}, held out of ${path.basename(o.bundle)}).`;

  const outDir = path.resolve(o.out);
  if (existsSync(path.join(outDir, 'responses.sqlite')) && !o.force)
    throw new RangeError(
      `${o.out} already holds responses (responses.sqlite); pass --force to replace the study, or choose another --out`,
    );
  const stimDir = path.join(outDir, 'stimuli');
  rmSync(stimDir, { recursive: true, force: true });
  mkdirSync(stimDir, { recursive: true });
  const cache = o.featureCache === undefined ? new FeatureCache() : o.featureCache;
  const idRng = new Rng(`${seed}:${name}:stimulus-ids`);
  const opaque = () => `x${idRng.nextUint32().toString(16).padStart(8, '0')}`;
  const samples: StudyManifest['samples'] = [];
  const episodes = new Map<string, { ep: Episode; features: AudioFeatures }>();
  const episode = async (ref: (typeof refs)[number]) => {
    let e = episodes.get(ref.id);
    if (!e) {
      const ep: Episode = await readEpisode(ref, { onWarning: (w) => log(`warning: ${w}`) });
      const features = cache?.get(ep) ?? extractFeatures(ep.audio);
      cache?.set(ep, features);
      e = { ep, features };
      episodes.set(ref.id, e);
    }
    return e;
  };
  const sampleIds = new Set(picks.map((p) => p.id));
  for (const [i, pick] of picks.entries()) {
    const { ep, features } = await episode(pick.ref);
    const sid = `sample${i + 1}`;
    const durationS = ep.audio.channels[0].length / ep.audio.sampleRate;
    const faceSeed = hashString(`${seed}:${name}:${sid}:face`);
    const face = synthesizeFace(ep.phones, {
      seed: faceSeed,
      duration: durationS,
      energyDb: features.energyDb,
      energyFps: features.fps,
    });
    const audio = `stimuli/${sid}.wav`;
    const faceFile = `stimuli/${sid}.face.json`;
    writeFileAtomicSync(path.join(outDir, audio), encodeWav(mono(ep.audio), { bitDepth: 16 }));
    writeFileAtomicSync(path.join(outDir, faceFile), faceJson(face));
    const stimuli: StudyManifest['samples'][number]['stimuli'] = [];
    for (const c of conditions) {
      const donor = c.source.mismatched ? chooseDonor(pick, cands, sampleIds) : pick;
      if (!donor)
        throw new RangeError(
          `condition ${c.id} needs another episode of ${o.testSubject} to take its motion from; ${o.corpus} has only ${pick.id}`,
        );
      const from = await episode(donor.ref);
      const made = stimulusSource(c.source.kind).make({
        bundle,
        episode: from.ep,
        features: from.features,
        seed: hashString(`${seed}:${name}:${sid}:${c.id}`),
        spec: c.source,
      });
      const motion = c.source.mismatched
        ? fitMotionLength(made.motion, Math.round(durationS * made.motion.fps))
        : made.motion;
      const id = opaque();
      const file = `stimuli/${id}.motion.csv`;
      writeFileAtomicSync(path.join(outDir, file), writeMotionCsv(motion, { digits: 3 }));
      const own = made.audio ? `stimuli/${id}.wav` : undefined;
      if (made.audio && own)
        writeFileAtomicSync(path.join(outDir, own), encodeWav(mono(made.audio), { bitDepth: 16 }));
      stimuli.push({
        id,
        condition: c.id,
        motion: file,
        ...(own ? { audio: own } : {}),
        ...(donor !== pick ? { from: { subject: from.ep.subject, id: from.ep.id } } : {}),
      });
      if (donor !== pick)
        log(
          `${sid} ${c.id}: motion made for ${from.ep.id} (${donor.durationS.toFixed(2)} s), fitted to ${durationS.toFixed(2)} s${donor.durationS < durationS ? ` (its last frame held ${(durationS - donor.durationS).toFixed(2)} s)` : ''}`,
        );
    }
    samples.push({
      id: sid,
      episode: { subject: ep.subject, id: ep.id },
      durationS: Math.round(durationS * 1000) / 1000,
      phones: ep.phones.length,
      audio,
      face: faceFile,
      faceSeed,
      stimuli,
    });
    log(`${sid}: ${ep.subject}/${ep.id}, ${durationS.toFixed(2)} s, ${ep.phones.length} phones`);
  }
  const manifest = validateManifest(
    {
      format: MANIFEST_FORMAT,
      version: MANIFEST_VERSION,
      name,
      design: o.design,
      createdAt: new Date().toISOString(),
      seed,
      simulatedCorpus: simulated,
      dataNote,
      source: {
        corpus: o.corpus,
        testSubject: o.testSubject,
        bundle: o.bundle,
        bundleSha256,
        bundleTrainingSubjects: trained,
      },
      conditions: conditions.map((c) => ({ id: c.id, label: c.label })),
      questions: design.questions.map((q) => ({ id: q.id, short: q.short, text: q.text })),
      likert: design.scale ? { points: design.scale.points, labels: [...design.scale.labels] } : null,
      samples,
    },
    path.join(o.out, 'manifest.json'),
  );
  writeFileAtomicSync(path.join(outDir, 'manifest.json'), `${JSON.stringify(manifest, null, 2)}\n`);
  return manifest;
}

export function loadManifest(studyDir: string): StudyManifest {
  const p = path.join(studyDir, 'manifest.json');
  if (!existsSync(p))
    throw new FormatError(
      p,
      'file',
      `a study manifest (run npm run study -- prepare --out ${studyDir})`,
      'no such file',
    );
  return parseManifest(readFileSync(p, 'utf8'), p);
}
