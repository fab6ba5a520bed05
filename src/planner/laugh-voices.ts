/**
 * The voices a planned laugh can be rendered with: a registry of small self-describing entries over
 * the laughter voice (src/voice). Voices differ by pitch range (Bachorowski, Smoshi & Owren 2001: laugh
 * F0 about 282 Hz in males, 421 Hz in females) and vocal-tract length (formants scale as 1 / length,
 * src/voice/voice.ts).
 */
import { DEFAULT_VOICE, formantScaleOfTractLength, type Voice, withVoice } from '../voice/index.ts';

export interface LaughVoiceEntry {
  id: string;
  label: string;
  voice: Voice;
}

export const LAUGH_VOICES: readonly LaughVoiceEntry[] = [
  { id: 'default', label: 'Simulated speaker s1 (255 Hz, 17.5 cm tract)', voice: DEFAULT_VOICE },
  {
    id: 'low',
    label: 'Low (190 Hz, 18.5 cm tract)',
    voice: withVoice(DEFAULT_VOICE, {
      name: 'low',
      pitch: { lowHz: 110, medianHz: 190, highHz: 380 },
      tract: { formantScale: formantScaleOfTractLength(18.5) },
    }),
  },
  {
    id: 'high',
    label: 'High (420 Hz, 14.5 cm tract)',
    voice: withVoice(DEFAULT_VOICE, {
      name: 'high',
      pitch: { lowHz: 250, medianHz: 420, highHz: 800 },
      tract: { formantScale: formantScaleOfTractLength(14.5) },
      source: { breathiness: 0.1, openQuotient: 0.62 },
    }),
  },
];

/** A voice by registry id, or the voice itself; throws RangeError naming the known ids otherwise. */
export function resolveLaughVoice(voice: string | Voice | undefined): Voice {
  if (voice === undefined) return DEFAULT_VOICE;
  if (typeof voice !== 'string') return voice;
  const entry = LAUGH_VOICES.find((v) => v.id === voice);
  if (!entry)
    throw new RangeError(`voice "${voice}": expected one of ${LAUGH_VOICES.map((v) => v.id).join(', ')}`);
  return entry.voice;
}
