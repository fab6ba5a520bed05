/**
 * The portable math functions against the engine's Math.*: within 1 ulp everywhere (fdlibm's bound),
 * and bit for bit on V8 up to 11 (Node 20), whose Math.* they reproduce operation for operation, so
 * switching a call site to them leaves Node's outputs (the simulated corpus, the models) as they were.
 * Their digests in the page equal Node's in tests/planner/browser-identity.test.ts.
 */
import { describe, expect, it } from 'vitest';
import * as pm from '../../src/core/portable-math.ts';
import { argumentGrid, UNARY } from './portable-math-grid.ts';

const V8_MAJOR = Number(process.versions.v8.split('.')[0]);
const SAME_ENGINE = V8_MAJOR <= 11;

const buf = new Float64Array(2);
const bits = new BigInt64Array(buf.buffer);
/** Distance in ulps between two finite doubles of one sign (0 when both are NaN or equal). */
function ulps(a: number, b: number): number {
  if (Object.is(a, b) || (Number.isNaN(a) && Number.isNaN(b))) return 0;
  buf[0] = a;
  buf[1] = b;
  const d = bits[0] - bits[1];
  return Number(d < 0n ? -d : d);
}

const MATH: Record<keyof typeof UNARY, (x: number) => number> = {
  exp: Math.exp,
  log: Math.log,
  log10: Math.log10,
  expm1: Math.expm1,
  tanh: Math.tanh,
  sin: Math.sin,
  cos: Math.cos,
};
const SPECIAL = [
  0,
  -0,
  1,
  -1,
  2,
  0.5,
  10,
  Infinity,
  -Infinity,
  NaN,
  5e-324,
  1e-310,
  1.7976931348623157e308,
  Math.PI / 4,
  Math.PI / 2,
  Math.PI,
  709.78,
  710,
  -745.1,
  -746,
  1e22,
  -1e22,
];

describe('portable math', () => {
  const xs = [...argumentGrid(4000), ...SPECIAL];
  for (const name of Object.keys(UNARY) as (keyof typeof UNARY)[])
    it(`${name}: within 1 ulp of Math.${name}${SAME_ENGINE ? ', and its bits on this V8' : ''}`, () => {
      const f = UNARY[name];
      let worst = 0;
      let differ = 0;
      for (const x0 of xs) {
        const x = name.startsWith('log') ? Math.abs(x0) : x0;
        const d = ulps(f(x), MATH[name](x));
        worst = Math.max(worst, d);
        if (d > 0) differ++;
      }
      expect(worst).toBeLessThanOrEqual(1);
      if (SAME_ENGINE) expect(differ).toBe(0);
    });

  it(`pow: within 1 ulp of **${SAME_ENGINE ? ', and its bits on this V8' : ''}, with ECMAScript's special cases`, () => {
    let worst = 0;
    let differ = 0;
    const check = (x: number, y: number) => {
      const d = ulps(pm.pow(x, y), x ** y);
      worst = Math.max(worst, d);
      if (d > 0) differ++;
    };
    for (let i = 0; i < xs.length; i++) {
      check(Math.abs(xs[i]), xs[(i * 7) % xs.length] / 100);
      check(2, xs[i] / 1000);
      check(10, xs[i] / 1000);
    }
    for (const x of SPECIAL) for (const y of [...SPECIAL, 3, -3, 0.25, 1.5]) check(x, y);
    expect(worst).toBeLessThanOrEqual(1);
    if (SAME_ENGINE) expect(differ).toBe(0);
    expect(pm.pow(1, Infinity)).toBeNaN();
    expect(pm.pow(-1, -Infinity)).toBeNaN();
    expect(pm.pow(-8, 1 / 3)).toBeNaN();
    expect(pm.pow(-2, 3)).toBe(-8);
    expect(pm.pow(2, -1074)).toBe(5e-324);
  });

  it('sin and cos reduce large arguments exactly (x = n pi/2 + r beyond 2^20 pi/2)', () => {
    for (const x of [1e6, 1e9, 1e15, 1e300, -3e8])
      for (const [f, g] of [
        [pm.sin, Math.sin],
        [pm.cos, Math.cos],
      ] as const)
        expect(ulps(f(x), g(x))).toBeLessThanOrEqual(1);
  });
});
