/**
 * `npm run corpus:voices -- [--out data/corpus-voices] [--seed 1] [--episodes 50] [--families men,women,...]`
 * Writes a SIMULATED corpus of voice families for transcription training (src/corpus/simulator/
 * voice-families.ts): one subject folder per family, every episode a new speaker of that family
 * (tract length, vowels, source, noise spectra, recording chain incl. 16 kHz), the laugh structure
 * of the default subjects. The default corpus (`npm run corpus`) is not affected.
 */
import { writeCorpusMeta, writeEpisode } from '../corpus/node/corpus-writer.ts';
import { generateFamilyEpisode } from '../corpus/simulator/generate.ts';
import { defaultParams, GENERATOR_NAME, GENERATOR_VERSION } from '../corpus/simulator/params.ts';
import {
  familyById,
  HELD_OUT_FAMILY,
  SPECTRAL_SUFFIX,
  VOICE_FAMILIES,
  withBreath,
  withSpectral,
} from '../corpus/simulator/voice-families.ts';
import { intOption, parseCli, type UsageError, usageError } from './cli-args.ts';

const USAGE = `usage: npm run corpus:voices -- [--out data/corpus-voices] [--seed 1] [--episodes 50] [--families ${VOICE_FAMILIES.map((f) => f.id).join(',')}] [--breath] [--spectral]
  --episodes  episodes per family (default 50)
  --breath    the breath variant: glottal gaps between pulses breathed out (labelled fricative), central a, darker h
  --spectral  voice the families by spectral modelling synthesis (harmonics + shaped noise) instead of the
              source-filter cascade; subjects are <family>-sms
families (held out of phone training by default: ${HELD_OUT_FAMILY}):
${VOICE_FAMILIES.map((f) => `  ${f.id}: ${f.description}`).join('\n')}`;

const fail: UsageError = usageError('corpus:voices', USAGE);

async function main() {
  const { values } = parseCli(fail, {
    options: {
      out: { type: 'string' },
      seed: { type: 'string' },
      episodes: { type: 'string' },
      families: { type: 'string' },
      breath: { type: 'boolean' },
      spectral: { type: 'boolean' },
      help: { type: 'boolean' },
    },
    strict: true,
  });
  if (values.help) {
    console.log(USAGE);
    return;
  }
  const int = (name: 'seed' | 'episodes', def: number, min: number) =>
    intOption(fail, name, values[name], min) ?? def;
  const out = (values.out as string | undefined) ?? 'data/corpus-voices';
  const seed = int('seed', 1, 0);
  const perFamily = int('episodes', 50, 1);
  let families = VOICE_FAMILIES;
  if (typeof values.families === 'string') {
    try {
      families = values.families.split(',').filter(Boolean).map(familyById);
    } catch (e) {
      fail((e as Error).message);
    }
  }
  if (values.breath) families = families.map(withBreath);
  if (values.spectral) families = families.map(withSpectral);
  const params = defaultParams(seed);
  console.log(
    `${GENERATOR_NAME} ${GENERATOR_VERSION}: a SIMULATED voice-family corpus (seed ${seed}, ${perFamily} episodes per family) into ${out}`,
  );
  const t0 = performance.now();
  const episodes: Record<string, unknown>[] = [];
  for (const family of families) {
    let seconds = 0;
    for (let i = 0; i < perFamily; i++) {
      const { episode, member } = generateFamilyEpisode(params, family, i);
      await writeEpisode(out, episode);
      const d = episode.audio.channels[0].length / episode.audio.sampleRate;
      seconds += d;
      const v = member.voice;
      episodes.push({
        subject: episode.subject,
        id: episode.id,
        durationS: Math.round(d * 1e4) / 1e4,
        phones: episode.phones.length,
        voice: {
          tractCm: Math.round(member.tractCm * 100) / 100,
          f0MedianHz: Math.round(member.style.f0MedianHz),
          breathiness: Math.round(v.source.breathiness * 1000) / 1000,
          jitter: Math.round(v.source.jitter * 1e4) / 1e4,
          sampleRate: v.recording.sampleRate,
          highPassHz: Math.round(v.recording.highPassHz),
          lowPassHz: Math.round(v.recording.lowPassHz),
          noiseFloorDb: Math.round(v.recording.noiseFloorDb * 10) / 10,
        },
      });
    }
    console.log(`  ${family.id}: ${perFamily} episodes, ${seconds.toFixed(1)} s`);
  }
  const metaPath = await writeCorpusMeta(out, {
    simulated: true,
    description:
      'SIMULATED voice-family corpus for transcription training (not recorded from people): the simulator’s laughs, each episode voiced by a new speaker drawn from its family.',
    generator: {
      name: GENERATOR_NAME,
      version: GENERATOR_VERSION,
      mode: [
        'voice-families',
        values.breath ? 'breath variant' : '',
        values.spectral ? 'spectral renderer' : '',
      ]
        .filter(Boolean)
        .join(', '),
    },
    seed,
    heldOutFamily: values.spectral ? `${HELD_OUT_FAMILY}${SPECTRAL_SUFFIX}` : HELD_OUT_FAMILY,
    families,
    episodes,
  });
  console.log(`written in ${((performance.now() - t0) / 1000).toFixed(1)} s: ${metaPath}`);
}

await main();
