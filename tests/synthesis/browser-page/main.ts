/** Runs synthesis in the page: window.runSynthesis(bundleUrl, input, configs) -> bit digests per config. */
import type { AudioFeatures, PhoneSegment } from '../../../src/core/types.ts';
import { parseBundle } from '../../../src/models/bundle.ts';
import { samplerKernels } from '../../../src/models/wasm/sampler-kernels.ts';
import { synthesizeDetailed } from '../../../src/synthesis/synthesize.ts';
import { bitsDigest } from '../bits-digest.ts';

interface Config {
  model: 'lhmm' | 'tplhmm' | 'ctplhmm';
  output: 'means' | 'smooth';
  seed: number;
  withFeatures: boolean;
}

async function runSynthesis(
  bundleUrl: string,
  input: { phones: PhoneSegment[]; pitchHz: number[]; energyDb: number[] },
  configs: Config[],
): Promise<string[]> {
  const bundle = parseBundle(await (await fetch(bundleUrl)).text(), bundleUrl);
  const features: AudioFeatures = {
    fps: 125,
    pitchHz: Float64Array.from(input.pitchHz),
    energyDb: Float64Array.from(input.energyDb),
  };
  return configs.map((c) => {
    const d = synthesizeDetailed(
      bundle,
      { phones: input.phones, features: c.withFeatures ? features : undefined },
      { model: c.model, seed: c.seed, output: c.output },
    );
    return bitsDigest([...d.streams, ...d.states]);
  });
}

(window as unknown as { runSynthesis: typeof runSynthesis }).runSynthesis = runSynthesis;
/** Whether the page draws with the WebAssembly kernels (else the JS loops, the same bits). */
(window as unknown as { kernels: boolean }).kernels = samplerKernels() !== null;
document.title = 'ready';
