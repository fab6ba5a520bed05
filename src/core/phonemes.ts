/**
 * The laughter pseudo-phoneme inventory of Urbain, Cakmak & Dutoit (ACII 2013): 12 classes,
 * see ../shared/laughter-facts.md. Silence has no intensity; the 11 others are low or high,
 * which gives the paper's 23 Animation Generators.
 */
export const PHONES = [
  'sil',
  'ne',
  'click',
  'nasal',
  'plosive',
  'fricative',
  'ic',
  'e',
  'o',
  'grunt',
  'cackle',
  'a',
] as const;
export type Phone = (typeof PHONES)[number];
export type Intensity = 'low' | 'high';

/**
 * Labels Greta knows beyond the 12 classes, mapped to a class with a warning by readers:
 * a glottal stop is a plosive closure; an unspecified vowel is taken as the central vowel 'a'.
 */
export const PHONE_ALIASES: Readonly<Record<string, Phone>> = { glotstop: 'plosive', vowel: 'a' };

const PHONE_SET: ReadonlySet<string> = new Set(PHONES);
export function isPhone(label: string): label is Phone {
  return PHONE_SET.has(label);
}

/** Key of an Animation Generator: 'sil' or '<phone>:<intensity>'. */
export type GeneratorKey = string;
export function generatorKey(phone: Phone, intensity: Intensity | null): GeneratorKey {
  return phone === 'sil' ? 'sil' : `${phone}:${intensity ?? 'low'}`;
}

/** All 23 generator keys in a fixed order: silence first, then each phone low and high. */
export const GENERATOR_KEYS: readonly GeneratorKey[] = [
  'sil',
  ...PHONES.filter((p) => p !== 'sil').flatMap((p) => [`${p}:low`, `${p}:high`]),
];
