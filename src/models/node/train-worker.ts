/**
 * Node-only worker body for `npm run train`: feature extraction of episodes, training of one generator,
 * likelihood evaluation of one generator, and the units of carried training (one stream's band fit, one
 * chain's coupling M-step), each as a message task (see worker-pool.ts).
 */
import { parentPort } from 'node:worker_threads';
import { extractFeatures } from '../../analysis/features.ts';
import type { AudioData } from '../../core/types.ts';
import type { GeneratorEntry } from '../bundle.ts';
import { evaluateGenerator } from '../evaluate-generators.ts';
import type { TrainingSegment } from '../training-data.ts';
import { type TrainOptions, trainGeneratorModels } from '../train-generators.ts';
import { type CarriedBandTask, fitCarriedBand } from '../train-carried.ts';
import {
  type CouplingMStepInput,
  CouplingShard,
  type CouplingSweeps,
  mStepU,
  type SwitchingCoupledSequence,
} from '../coupled/switching-coupling.ts';
import type { TplhmmParams } from '../model-types.ts';

export type WorkerTask =
  | { task: 'features'; audio: AudioData; name: string }
  | { task: 'train'; key: string; segments: TrainingSegment[]; options: Omit<TrainOptions, 'onLog'> }
  | { task: 'evaluate'; entry: GeneratorEntry; segments: TrainingSegment[]; aisLevels: number; seed: number }
  | { task: 'carried-band'; unit: CarriedBandTask }
  | { task: 'coupling-mstep'; input: CouplingMStepInput }
  | {
      task: 'shard-open';
      id: number;
      chainsByGroup: TplhmmParams[][];
      seqs: SwitchingCoupledSequence[];
      first: number;
      seed: number;
    }
  | { task: 'shard-estep'; id: number; it: number; U: (Float64Array | null)[][]; sweeps: CouplingSweeps }
  | { task: 'shard-close'; id: number };

/** Coupling E-step shards this worker holds between tasks (their paths carry over the MCEM iterations). */
const shards = new Map<number, CouplingShard>();

parentPort!.on('message', (msg: WorkerTask) => {
  try {
    let value: unknown;
    if (msg.task === 'features') value = extractFeatures(msg.audio, { source: msg.name });
    else if (msg.task === 'train')
      value = trainGeneratorModels(msg.key, msg.segments, {
        ...msg.options,
        onLog: (e) => parentPort!.postMessage({ kind: 'event', value: e }),
      });
    else if (msg.task === 'carried-band') value = fitCarriedBand(msg.unit);
    else if (msg.task === 'coupling-mstep') value = mStepU(msg.input);
    else if (msg.task === 'shard-open') {
      shards.set(msg.id, new CouplingShard(msg.chainsByGroup, msg.seqs, msg.first, msg.seed));
      value = null;
    } else if (msg.task === 'shard-estep') value = shards.get(msg.id)!.estep(msg.it, msg.U, msg.sweeps);
    else if (msg.task === 'shard-close') {
      shards.get(msg.id)?.close();
      value = shards.delete(msg.id);
    } else value = evaluateGenerator(msg.entry, msg.segments, msg.aisLevels, msg.seed);
    parentPort!.postMessage({ kind: 'done', value });
  } catch (e) {
    parentPort!.postMessage({ kind: 'error', value: (e as Error).stack ?? String(e) });
  }
});
