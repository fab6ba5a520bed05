/**
 * laughmotion/node: Node-only IO (corpus folders, audio files, the shipped model files) and the
 * parallel analysis.
 *
 * @module laughmotion/node
 */
export { listEpisodes, readEpisode, readCorpus, type EpisodeRef } from './corpus/node/corpus-reader.ts';
export { writeEpisode, writeCorpusMeta, writeFileAtomic } from './corpus/node/corpus-writer.ts';
export { readAudioFile } from './analysis/node/read-audio-file.ts';
export {
  analyseAudioParallel,
  closeSharedPitchPools,
  type ParallelAnalysisOptions,
} from './analysis/node/parallel-analysis.ts';
export { loadPhoneModelFile } from './transcription/node/load-model-file.ts';
export {
  DEFAULT_MODEL_FILES,
  loadBundleFile,
  loadDefaultBundle,
  loadDefaultPhoneModel,
  loadPlannerFile,
} from './node-models.ts';
