/**
 * The five real AVLaughterCycle laughs of ../shared/real-laughs/avlc-sequences.json (from Greta's
 * PhonemeGeneratorLaughSynthetizer.java): phone labels with durations in frames at 25 fps, and
 * energy (linear RMS) and pitch (Hz, 0 = unvoiced, octave-jumpy) every 10 ms. No intensity labels.
 * Greta's extra labels (glotstop, vowel) are mapped by PHONE_ALIASES.
 */
import { z } from 'zod';
import { FormatError } from '../core/errors.ts';
import { isPhone, PHONE_ALIASES, type Phone } from '../core/phonemes.ts';
import type { PhoneSegment } from '../core/types.ts';

export const AVLC_LABEL_FPS = 25;

export interface AvlcLaugh {
  name: string;
  /** Gapless from 0, labels as transcribed (adjacent repeats kept); intensity is unknown: null. */
  phones: PhoneSegment[];
  duration: number;
  /** Linear RMS every 10 ms (frame i at i / 100 s). */
  energy: Float64Array;
  /** Hz every 10 ms, 0 = unvoiced. */
  pitchHz: Float64Array;
}

const schema = z.object({
  laughs: z.array(
    z.object({
      name: z.string(),
      phonemes: z.array(z.string()),
      durSeq: z.array(z.number().finite().nonnegative()),
      speechEnergy: z.array(z.number().finite()),
      speechPitch: z.array(z.number().finite()),
    }),
  ),
});

export function parseAvlcSequences(text: string, file = 'avlc-sequences.json'): AvlcLaugh[] {
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (e) {
    throw new FormatError(file, 'JSON text', 'valid JSON', (e as Error).message);
  }
  const r = schema.safeParse(json);
  if (!r.success) {
    const issue = r.error.issues[0];
    throw new FormatError(file, `$.${issue.path.join('.')}`, issue.message);
  }
  return r.data.laughs.map((l, li) => {
    if (l.phonemes.length !== l.durSeq.length)
      throw new FormatError(
        file,
        `$.laughs.${li}.durSeq`,
        `${l.phonemes.length} durations (one per phoneme)`,
        `${l.durSeq.length}`,
      );
    let t = 0;
    const phones: PhoneSegment[] = l.phonemes.map((raw, i) => {
      const label: Phone | undefined = isPhone(raw) ? raw : PHONE_ALIASES[raw];
      if (!label) throw new FormatError(file, `$.laughs.${li}.phonemes.${i}`, 'a phone label', raw);
      const start = t;
      t += l.durSeq[i] / AVLC_LABEL_FPS;
      return { label, intensity: null, start, end: t };
    });
    return {
      name: l.name,
      phones: phones.filter((p) => p.end > p.start),
      duration: t,
      energy: Float64Array.from(l.speechEnergy),
      pitchHz: Float64Array.from(l.speechPitch),
    };
  });
}
