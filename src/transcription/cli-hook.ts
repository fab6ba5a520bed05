/**
 * The transcription part of `npm run analyze` (src/cli/analyze.ts loads this file when present):
 * transcribes with models/phones.onnx, reusing the analysis' pitch and energy, prints phone
 * counts by intensity and the syllable rate, and gives the TextGrid for `--out x.TextGrid`.
 */
import type { CliTranscriber } from '../cli/analyze.ts';
import { PHONES } from '../core/phonemes.ts';
import { writeLaughTextGrid } from '../formats/laugh-textgrid.ts';
import { laughStatistics } from './laugh-statistics.ts';
import { loadPhoneModelFile } from './load-model-file.ts';
import { transcribe } from './transcribe.ts';

export const transcribeForCli: CliTranscriber = async (audio, analysis, file) => {
  const model = await loadPhoneModelFile();
  try {
    const segs = await transcribe(audio, model, { acoustic: analysis.features, name: file });
    const counts = new Map<string, { low: number; high: number }>();
    for (const s of segs) {
      const c = counts.get(s.label) ?? { low: 0, high: 0 };
      if (s.intensity === 'high') c.high++;
      else c.low++;
      counts.set(s.label, c);
    }
    const stats = laughStatistics([segs]);
    const phones = PHONES.filter((p) => counts.has(p) && p !== 'sil')
      .map((p) => {
        const c = counts.get(p) as { low: number; high: number };
        return `${p} ${c.low + c.high} (${c.low} low, ${c.high} high)`;
      })
      .join(', ');
    const nonSil = segs.filter((s) => s.label !== 'sil').length;
    return {
      summary: [
        `phones        ${nonSil} non-silent + ${counts.get('sil')?.low ?? 0} silences (automatic, models/phones.onnx)`,
        `  by phone    ${phones || 'none'}`,
        `  syllables   ${Number.isFinite(stats.syllableRateHz) ? `${stats.syllableRateHz.toFixed(2)} Hz (median vowel-onset interval in bouts)` : 'too few for a rate'}`,
      ],
      textGrid: () => writeLaughTextGrid(segs, { xmax: analysis.duration }),
    };
  } finally {
    await model.classifier.release();
  }
};
