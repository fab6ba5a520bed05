/**
 * The training's WebAssembly kernels (src/models/wasm-train/) give their JS loops' bits: fdlibm's exp and
 * log against the engine's Math.exp and Math.log (which the JS loops call; the same on V8 up to 11, Node
 * 20, tests/core/portable-math.test.ts), and carried training with the kernels against the JS loops
 * alone (the band fits' forward-backward, the coupling's E-step and M-step), byte for byte.
 */
import { afterEach, expect, it } from 'vitest';
import { instantiateKernel } from '../../src/core/wasm-kernel.ts';
import { serializeBundle } from '../../src/models/bundle.ts';
import { trainCarriedBundle } from '../../src/models/train-carried.ts';
import { useTrainKernels } from '../../src/models/wasm-train/train-kernels.ts';
import { TRAIN_WASM_BASE64 } from '../../src/models/wasm-train/train-wasm.ts';
import { argumentGrid } from '../core/portable-math-grid.ts';
import { syntheticEpisode } from './synthetic-episodes.ts';

const SAME_ENGINE = Number(process.versions.v8.split('.')[0]) <= 11;

afterEach(() => useTrainKernels(true));

it.runIf(SAME_ENGINE)("the kernels' exp and log are Math.exp and Math.log bit for bit", () => {
  const k = instantiateKernel<{ exp(x: number): number; log(x: number): number }>(
    'train',
    TRAIN_WASM_BASE64,
  )!;
  expect(k).not.toBeNull();
  const xs = [...argumentGrid(200_000), 0, -0, 1, -1, 709.78, 709.79, -745.13, -745.14, 5e-324, 1e-310];
  const differ = (f: (x: number) => number, g: (x: number) => number) =>
    xs.filter((x) => !Object.is(f(x), g(x)) && !(Number.isNaN(f(x)) && Number.isNaN(g(x))));
  expect(differ(k.exp, Math.exp)).toEqual([]);
  expect(differ(k.log, Math.log)).toEqual([]);
  expect(
    differ(
      (x) => k.log(Math.abs(x)),
      (x) => Math.log(Math.abs(x)),
    ),
  ).toEqual([]);
});

// On a later V8 whose Math.exp is not fdlibm's the JS loops give other bits than the kernels' exp.
it.runIf(SAME_ENGINE)(
  'carried training gives the same bundle with the kernels as with the JS loops',
  () => {
    const eps = [syntheticEpisode(420, 4), syntheticEpisode(421, 3, 's2')];
    const train = () => {
      const { bundle } = trainCarriedBundle(
        eps.map((e) => e.episode),
        eps.map((e) => e.features),
        { seed: 3, quick: true },
        { trainingSubjects: ['synthetic'], date: '2026-01-01T00:00:00.000Z' },
      );
      return serializeBundle({ ...bundle, provenance: { ...bundle.provenance, trainingSeconds: 0 } });
    };
    const withKernels = train();
    useTrainKernels(false);
    const js = train();
    expect(withKernels).toBe(js);
    expect(Object.values(JSON.parse(js).generators).some((g) => (g as { ctplhmm: unknown }).ctplhmm)).toBe(
      true,
    );
  },
  120_000,
);
