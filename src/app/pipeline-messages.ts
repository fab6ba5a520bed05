import type { AudioData, AudioFeatures, Motion, PhoneSegment } from '../core/types.ts';
import type { FaceTrack } from '../face/face-shapes.ts';

/** What the page asks the pipeline worker, and what it answers (structured-clone friendly). */
export type ModelChoice = 'lhmm' | 'tplhmm' | 'ctplhmm';

export interface PartStatus {
  ok: boolean;
  /** Why the part is unavailable (shown to the visitor). */
  note?: string;
}

export interface PipelineStatus {
  analysis: PartStatus;
  synthesis: PartStatus;
  transcription: PartStatus;
  /** Model types the bundled models can synthesize. */
  models: ModelChoice[];
  bundleInfo?: string;
}

export interface AnalysisResult {
  features: AudioFeatures;
  phones: PhoneSegment[];
  /** 'none': no phones could be had (no transcription model): the face follows the energy only. */
  /** 'planned': a planned laugh's own phones and contours (no analysis ran). */
  phonesSource: 'given' | 'transcribed' | 'none' | 'planned';
  duration: number;
  /** Transcribed phones only: each phone's mean posterior, and the stretches under 0.5. */
  phoneConfidence?: number[];
  lowConfidence?: { start: number; end: number; meanConfidence: number }[];
}

export interface TakeResult {
  motion: Motion;
  face: FaceTrack;
}

export type WorkerRequest =
  | { type: 'status'; id: number }
  /** Replace the bundled models with a bundle the visitor trained (npm run train). */
  | { type: 'bundle'; id: number; text: string; name: string }
  | { type: 'analyze'; id: number; audio: AudioData; phones?: PhoneSegment[]; name: string }
  | {
      type: 'synthesize';
      id: number;
      phones: PhoneSegment[];
      features: AudioFeatures | null;
      model: ModelChoice;
      seed: number;
      duration: number;
      /** synthesize()'s gain on the motion around the rest pose (default 1). */
      expressiveness?: number;
    }
  | {
      type: 'face';
      id: number;
      phones: PhoneSegment[];
      features: AudioFeatures | null;
      seed: number;
      duration: number;
    };

export type WorkerResponse =
  | { type: 'progress'; id: number; stage: string; fraction: number }
  | { type: 'result'; id: number; result: unknown }
  | { type: 'error'; id: number; message: string };
