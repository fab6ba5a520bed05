/**
 * Transcription metrics, reference vs hypothesis (segments in seconds):
 * - frame accuracy: label agreement on the frame grid (frame k at k / fps; a time covered by no
 *   segment is silence);
 * - phone error rate: Levenshtein distance (substitutions, insertions, deletions, each cost 1)
 *   between the label sequences with adjacent repeats merged, silence included, over the
 *   reference length;
 * - boundary F1: label-change times strictly inside the recording, matched one-to-one within
 *   +-tolerance (greedy in time order, which is optimal for 1-D tolerance matching);
 * - intensity accuracy: on frames where both reference and hypothesis are non-silent, the share
 *   whose low/high agree.
 */
import type { Intensity, Phone } from '../core/phonemes.ts';
import type { PhoneSegment } from '../core/types.ts';
import { FEATURE_FPS } from './frame-features.ts';

export interface FrameLabel {
  label: Phone;
  intensity: Intensity | null;
}

/** Frame labels at times k / fps, k < nFrames. */
export function frameLabels(segments: readonly PhoneSegment[], nFrames: number, fps: number): FrameLabel[] {
  const sorted = [...segments].sort((a, b) => a.start - b.start);
  const out: FrameLabel[] = [];
  let i = 0;
  for (let k = 0; k < nFrames; k++) {
    const t = k / fps;
    while (i < sorted.length && sorted[i].end <= t) i++;
    const s = sorted[i];
    out.push(
      s && s.start <= t && t < s.end
        ? { label: s.label, intensity: s.intensity }
        : { label: 'sil', intensity: null },
    );
  }
  return out;
}

export function frameAccuracy(ref: readonly FrameLabel[], hyp: readonly FrameLabel[]): number {
  const n = Math.min(ref.length, hyp.length);
  if (n === 0) return Number.NaN;
  let hit = 0;
  for (let k = 0; k < n; k++) if (ref[k].label === hyp[k].label) hit++;
  return hit / n;
}

/**
 * The gapless timeline of a transcription: sorted, gaps (and the lead-in) filled with silence,
 * adjacent segments of the same label merged.
 */
export function timeline(
  segments: readonly PhoneSegment[],
  duration?: number,
): { label: Phone; start: number; end: number }[] {
  const out: { label: Phone; start: number; end: number }[] = [];
  const push = (label: Phone, start: number, end: number): void => {
    if (end <= start) return;
    const last = out[out.length - 1];
    if (last && last.label === label) last.end = Math.max(last.end, end);
    else out.push({ label, start, end });
  };
  let t = 0;
  for (const s of [...segments].sort((a, b) => a.start - b.start)) {
    const start = Math.max(s.start, t);
    if (start > t) push('sil', t, start);
    push(s.label, start, s.end);
    t = Math.max(t, s.end);
  }
  if (duration !== undefined && duration > t) push('sil', t, duration);
  return out;
}

/** Label sequence with adjacent repeats merged (gaps are silence). */
export function labelSequence(segments: readonly PhoneSegment[]): Phone[] {
  return timeline(segments).map((s) => s.label);
}

export function editDistance<T>(a: readonly T[], b: readonly T[]): number {
  let prev = Array.from({ length: b.length + 1 }, (_, j) => j);
  for (let i = 1; i <= a.length; i++) {
    const cur = [i];
    for (let j = 1; j <= b.length; j++) {
      cur.push(Math.min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] === b[j - 1] ? 0 : 1)));
    }
    prev = cur;
  }
  return prev[b.length];
}

export function phoneErrorRate(ref: readonly PhoneSegment[], hyp: readonly PhoneSegment[]): number {
  const r = labelSequence(ref);
  const h = labelSequence(hyp);
  return r.length ? editDistance(r, h) / r.length : h.length ? 1 : 0;
}

/** Times where the label changes, strictly inside (0, duration). */
export function boundaries(segments: readonly PhoneSegment[], duration: number): number[] {
  return timeline(segments, duration)
    .slice(1)
    .map((s) => s.start)
    .filter((t) => t > 1e-9 && t < duration - 1e-9);
}

export interface BoundaryScore {
  precision: number;
  recall: number;
  f1: number;
  matched: number;
  nRef: number;
  nHyp: number;
}

export function boundaryF1(
  refTimes: readonly number[],
  hypTimes: readonly number[],
  tolerance = 0.02,
): BoundaryScore {
  const r = [...refTimes].sort((a, b) => a - b);
  const h = [...hypTimes].sort((a, b) => a - b);
  let i = 0;
  let j = 0;
  let matched = 0;
  while (i < r.length && j < h.length) {
    if (Math.abs(r[i] - h[j]) <= tolerance + 1e-12) {
      matched++;
      i++;
      j++;
    } else if (h[j] < r[i]) j++;
    else i++;
  }
  const precision = h.length ? matched / h.length : r.length ? 0 : 1;
  const recall = r.length ? matched / r.length : 1;
  const f1 = precision + recall > 0 ? (2 * precision * recall) / (precision + recall) : 0;
  return { precision, recall, f1, matched, nRef: r.length, nHyp: h.length };
}

export function intensityAccuracy(
  ref: readonly FrameLabel[],
  hyp: readonly FrameLabel[],
): { accuracy: number; frames: number } {
  let n = 0;
  let hit = 0;
  for (let k = 0; k < Math.min(ref.length, hyp.length); k++) {
    if (ref[k].label === 'sil' || hyp[k].label === 'sil') continue;
    n++;
    if ((ref[k].intensity ?? 'low') === (hyp[k].intensity ?? 'low')) hit++;
  }
  return { accuracy: n ? hit / n : Number.NaN, frames: n };
}

export interface TranscriptionScore {
  frameAccuracy: number;
  phoneErrorRate: number;
  boundary: BoundaryScore;
  intensityAccuracy: number;
  intensityFrames: number;
  nFrames: number;
  refPhones: number;
  hypPhones: number;
}

export function scoreTranscription(
  ref: readonly PhoneSegment[],
  hyp: readonly PhoneSegment[],
  duration: number,
  fps = FEATURE_FPS,
  tolerance = 0.02,
): TranscriptionScore {
  const nFrames = Math.round(duration * fps);
  const rf = frameLabels(ref, nFrames, fps);
  const hf = frameLabels(hyp, nFrames, fps);
  const ia = intensityAccuracy(rf, hf);
  return {
    frameAccuracy: frameAccuracy(rf, hf),
    phoneErrorRate: phoneErrorRate(ref, hyp),
    boundary: boundaryF1(boundaries(ref, duration), boundaries(hyp, duration), tolerance),
    intensityAccuracy: ia.accuracy,
    intensityFrames: ia.frames,
    nFrames,
    refPhones: labelSequence(ref).length,
    hypPhones: labelSequence(hyp).length,
  };
}

/**
 * Corpus-level figures: frame and intensity accuracy pooled over frames, PER as total edits over
 * total reference phones, boundary F1 from pooled matches.
 */
export function poolScores(
  items: { ref: readonly PhoneSegment[]; hyp: readonly PhoneSegment[]; duration: number }[],
  fps = FEATURE_FPS,
  tolerance = 0.02,
): TranscriptionScore {
  let frames = 0;
  let frameHits = 0;
  let edits = 0;
  let refPhones = 0;
  let hypPhones = 0;
  let matched = 0;
  let nRef = 0;
  let nHyp = 0;
  let iFrames = 0;
  let iHits = 0;
  for (const it of items) {
    const s = scoreTranscription(it.ref, it.hyp, it.duration, fps, tolerance);
    frames += s.nFrames;
    frameHits += Number.isFinite(s.frameAccuracy) ? s.frameAccuracy * s.nFrames : 0;
    edits += editDistance(labelSequence(it.ref), labelSequence(it.hyp));
    refPhones += s.refPhones;
    hypPhones += s.hypPhones;
    matched += s.boundary.matched;
    nRef += s.boundary.nRef;
    nHyp += s.boundary.nHyp;
    iFrames += s.intensityFrames;
    iHits += Number.isFinite(s.intensityAccuracy) ? s.intensityAccuracy * s.intensityFrames : 0;
  }
  const precision = nHyp ? matched / nHyp : 0;
  const recall = nRef ? matched / nRef : 0;
  return {
    frameAccuracy: frames ? frameHits / frames : Number.NaN,
    phoneErrorRate: refPhones ? edits / refPhones : Number.NaN,
    boundary: {
      precision,
      recall,
      f1: precision + recall > 0 ? (2 * precision * recall) / (precision + recall) : 0,
      matched,
      nRef,
      nHyp,
    },
    intensityAccuracy: iFrames ? iHits / iFrames : Number.NaN,
    intensityFrames: iFrames,
    nFrames: frames,
    refPhones,
    hypPhones,
  };
}
