import { Rng } from '../../src/core/prng.ts';
import { type Bench, timeIt } from './bench-api.ts';

const bench: Bench = async ({ quick }) => {
  const n = quick ? 1_000_000 : 10_000_000;
  const rng = new Rng(1);
  const { seconds } = await timeIt(() => {
    let s = 0;
    for (let i = 0; i < n; i++) s += rng.next();
    return s;
  }, 3);
  return [
    {
      id: 'prng.uniform.ns',
      label: 'PRNG uniform draw',
      value: (seconds / n) * 1e9,
      unit: 'ns/draw',
      better: 'lower',
    },
  ];
};
export default bench;
