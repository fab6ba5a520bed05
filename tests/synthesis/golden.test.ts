/**
 * Golden output: synthesis from a frozen bundle (tests/fixtures/golden/bundle.json, cut from a carried
 * default bundle; also read as a 'restart' bundle without sway chains) for every model type x output mode,
 * with and without audio features and with an expressiveness gain, hashed (sha256 over the exact bits of
 * the streams, states, state means and posture) and compared with the hashes stored in golden-hashes.json.
 * Any change to the samplers, the smoothing or the model compilation that changes one bit fails here.
 * The face track (independent of the bundle) is hashed too. `GOLDEN_UPDATE=1` rewrites the stored hashes
 * (only after an intended change of the synthesized motion).
 */
import { createHash } from 'node:crypto';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { afterAll, describe, expect, it } from 'vitest';
import { synthesizeFace } from '../../src/face/synthesize-face.ts';
import { type Bundle, MODEL_TYPES, parseBundle } from '../../src/models/bundle.ts';
import { synthesize, synthesizeDetailed } from '../../src/synthesis/synthesize.ts';
import { randomInput } from './inputs.ts';

const FIXTURE = 'tests/fixtures/golden/bundle.json';
const HASHES = 'tests/synthesis/golden-hashes.json';
const update = process.env.GOLDEN_UPDATE === '1';
const stored: Record<string, string> = existsSync(HASHES) ? JSON.parse(readFileSync(HASHES, 'utf8')) : {};
const fresh: Record<string, string> = {};

function sha256(arrays: readonly (Float64Array | Float32Array | Int32Array)[], extra = ''): string {
  const h = createHash('sha256');
  for (const a of arrays) h.update(new Uint8Array(a.buffer, a.byteOffset, a.byteLength));
  h.update(extra);
  return h.digest('hex');
}

function carried(): Bundle {
  return parseBundle(readFileSync(FIXTURE, 'utf8'), FIXTURE);
}

/** The same models read the paper's way: each segment drawn on its own, the generators' mean posture. */
function restart(): Bundle {
  const b = structuredClone(carried());
  b.chainState = 'restart';
  for (const g of Object.values(b.generators)) g.sway = null;
  return b;
}

const OUTPUTS = ['means', 'smooth'] as const;
const long = randomInput(20, 41);
const short = randomInput(4, 42);
const cases = [
  { name: 'features', input: long, seed: 11, expressiveness: 1 },
  { name: 'no features', input: { phones: long.phones }, seed: 12, expressiveness: 1 },
  { name: 'short, gain 1.7', input: short, seed: 13, expressiveness: 1.7 },
];

function check(key: string, hash: string): void {
  fresh[key] = hash;
  if (!update) expect(hash, `${key}: stored hash in ${HASHES}`).toBe(stored[key]);
}

describe.each([
  ['carried', carried],
  ['restart', restart],
] as const)('synthesis output is bit-identical to the stored golden hashes: %s bundle', (variant, load) => {
  const bundle = load();
  for (const model of MODEL_TYPES)
    for (const output of OUTPUTS)
      it(`${model}, ${output}`, () => {
        for (const c of cases) {
          const d = synthesizeDetailed(bundle, c.input, {
            model,
            output,
            seed: c.seed,
            expressiveness: c.expressiveness,
          });
          expect(d.streams[0].length).toBeGreaterThan(400);
          check(
            `${variant}/${model}/${output}/${c.name}`,
            sha256([...d.streams, ...d.states, ...d.means, ...d.posture], JSON.stringify(d.segments)),
          );
          // synthesize() keeps its work arrays between calls: the same streams, which no later call overwrites.
          const options = { model, output, seed: c.seed, expressiveness: c.expressiveness };
          const first = synthesize(bundle, c.input, options).streams;
          synthesize(bundle, cases[0].input, { ...options, seed: c.seed + 1 });
          expect(sha256(first)).toBe(sha256(d.streams));
        }
      });
});

it('the face track is bit-identical to its stored golden hash', () => {
  const face = synthesizeFace(long.phones, { seed: 5, energyDb: long.features.energyDb, energyFps: 125 });
  check('face', sha256(face.values, face.names.join(',')));
});

afterAll(() => {
  if (update) writeFileSync(HASHES, `${JSON.stringify({ ...stored, ...fresh }, null, 2)}\n`);
});
