/**
 * The synthesis kernels in WebAssembly (assembly/samplers.ts, built into samplers-wasm.ts): the coupled
 * sampler's and the independent chains' loops for the shipped shape (6 streams, 6 features, loop rows)
 * and the smoothing of state means, bit-identical to their JS versions and faster (the JS pays a bounds
 * and type check per typed-array access). WebAssembly is in Node, workers and pages alike; where it cannot
 * be instantiated (a CSP that forbids it; a browser main thread that compiles only small modules
 * synchronously: Chrome allows 8 MB, older versions 4 kB) the JS versions run, with the same results.
 * Memory: each sampler's tables are copied in once (cached per table object), the coupled samplers'
 * coupling tables once per distinct coupling (a carried bundle's 23 generators share one: phone segments
 * switch generators every ~0.3 s, and one shared copy stays in cache where 23 did not); the phi rows, Rng
 * words, states and curves of one call are copied in and out per call.
 */
import type { Rng } from '../../core/prng.ts';
import { growMemory, instantiateKernel } from '../../core/wasm-kernel.ts';
import type { AncestralSampler } from '../coupled/ancestral.ts';
import { EXP2_TABLE, SOFTMAX_DRAW_CONSTANTS } from '../softmax-draw.ts';
import { SAMPLERS_WASM_BASE64 } from './samplers-wasm.ts';

interface Exports {
  memory: WebAssembly.Memory;
  setTables(constants: number, exp2: number): void;
  coupled6(
    I: number,
    Uc: number,
    R: number,
    U2: number,
    U2meta: number,
    tgtAt: number,
    phi: number,
    hasPhi: number,
    stride: number,
    T: number,
    rp: number,
    out: number,
  ): void;
  chains6(
    C: number,
    I: number,
    R: number,
    tgtAt: number,
    phi: number,
    stride: number,
    T: number,
    rp: number,
    out: number,
  ): void;
  smoothMeans(
    values: number,
    n: number,
    out: number,
    kx: number,
    ky: number,
    h: number,
    delta: number,
    m: number,
  ): void;
  butter4Pair(x: number, len: number, c: number): void;
}

/** Below this many frames a call's copies cost more than the kernel saves: the JS loop draws them. */
export const MIN_KERNEL_FRAMES = 4;

/** Copies longer than this go through a view and one memcpy; shorter ones element by element. */
const COPY_BY_VIEW = 64;

/** Tables placed once stay until the memory passes this size; then everything is placed again. */
const TABLE_BUDGET = 32 << 20;

let kernel: Exports | null | undefined;
let enabled = true;
/**
 * Views of the whole memory, rebuilt only when it grows (the buffer getter is a slow call, and a view
 * per call would cost more than the copies it serves).
 */
let mem32 = new Int32Array(0);
let mem64 = new Float64Array(0);

function viewMemory(k: Exports): void {
  mem32 = new Int32Array(k.memory.buffer);
  mem64 = new Float64Array(k.memory.buffer);
}
/** First free byte; tables are bump-allocated, a call's work area sits above them. */
let tablesEnd = 0;
let tablesStart = 0;
let generation = 0;
interface Placed {
  floats: number;
  ints: number;
  generation: number;
}
const placed = new WeakMap<object, Placed>();
/**
 * Coupling tables (coupledKernel) are placed by content: samplers whose tables have the same state counts
 * and bytes share one entry (found by a string of those contents once per sampler, then by the sampler).
 */
interface CouplingEntry {
  placed: Placed | null;
}
const couplingOf = new WeakMap<AncestralSampler, CouplingEntry>();
const couplingsByContent = new Map<string, CouplingEntry>();
const MAX_COUPLING_KEYS = 64;
/** The entries placed in the current generation. */
const placedCouplings = new Set<CouplingEntry>();

function load(): Exports | null {
  if (kernel !== undefined) return kernel;
  kernel = instantiateKernel<Exports>('samplers', SAMPLERS_WASM_BASE64);
  if (kernel) {
    // The draw's constants and the EXP2 table, from softmax-draw.ts itself (the same doubles).
    viewMemory(kernel);
    const base = mem64.byteLength;
    const bytes = 8 * (SOFTMAX_DRAW_CONSTANTS.length + EXP2_TABLE.length);
    ensure(kernel, base + bytes);
    mem64.set(SOFTMAX_DRAW_CONSTANTS, base >> 3);
    mem64.set(EXP2_TABLE, (base >> 3) + SOFTMAX_DRAW_CONSTANTS.length);
    kernel.setTables(base, base + 8 * SOFTMAX_DRAW_CONSTANTS.length);
    tablesStart = tablesEnd = base + bytes;
  }
  return kernel;
}

function ensure(k: Exports, bytes: number): void {
  if (growMemory(k.memory, bytes, mem64.byteLength)) viewMemory(k);
}

/** The kernels, or null where WebAssembly is unavailable or they are switched off. */
export function samplerKernels(): Exports | null {
  return enabled ? load() : null;
}

/** How many coupling table sets are placed now (generators with the same coupling share one). */
export function placedCouplingCount(): number {
  return placedCouplings.size;
}

/** Switch the kernels off (true: on again), so tests can compare them with the JS loops. */
export function useSamplerKernels(on: boolean): void {
  enabled = on;
}

/**
 * Where a table set lives in the kernel's memory: built (floats, then ints) and copied in on first use
 * (per `key` object). Returns the byte addresses of its floats and of its ints (which follow them).
 */
function tableAddress(
  k: Exports,
  key: object,
  build: () => { ints: Int32Array; floats: Float64Array },
): Placed {
  const p = placed.get(key);
  if (p && p.generation === generation) return p;
  const q = placeTables(k, build());
  placed.set(key, q);
  return q;
}

/** Copies a table set into the memory (a new generation first when the budget is spent). */
function placeTables(k: Exports, { ints, floats }: { ints: Int32Array; floats: Float64Array }): Placed {
  const bytes = 8 * floats.length + 4 * ints.length + 16;
  if (tablesEnd + bytes - tablesStart > TABLE_BUDGET) {
    generation++;
    tablesEnd = tablesStart;
    placedCouplings.clear();
    couplingsByContent.clear();
  }
  const at = (tablesEnd + 15) & ~15;
  ensure(k, at + bytes);
  mem64.set(floats, at >> 3);
  mem32.set(ints, (at >> 2) + 2 * floats.length);
  tablesEnd = at + bytes;
  return { floats: at, ints: at + 8 * floats.length, generation };
}

/** Doubles per row block (assembly/samplers.ts ROW_BLOCK). */
const ROW_BLOCK = 18;

/**
 * The kernels' row blocks: for each row start I[r] = e0 (r in [from, to), the rows' index into the int
 * table) the weights of its first two edges interleaved, [w_e0_d, w_e0+1_d] for d = 0..5 (so both logits
 * are f64x2 lanes, each lane the JS loop's additions in its order), then its third edge's w_e0+2_d (zeros
 * for a row of two): one contiguous block per row, so a step reads 144 bytes in one place and a phone
 * segment's generator touches few cache lines.
 */
function rowBlocks(W: Float64Array, I: Int32Array, from: number, to: number): Float64Array {
  const out = new Float64Array(ROW_BLOCK * (to - from));
  const nEdges = W.length / 6;
  for (let r = from; r < to - 1; r++) {
    const e0 = I[r];
    const deg = I[r + 1] - e0;
    if (deg < 2 || deg > 3 || e0 + deg > nEdges) continue;
    const at = ROW_BLOCK * (r - from);
    for (let d = 0; d < 6; d++) {
      out[at + 2 * d] = W[6 * e0 + d];
      out[at + 2 * d + 1] = W[6 * (e0 + 1) + d];
      if (deg === 3) out[at + 12 + d] = W[6 * (e0 + 2) + d];
    }
  }
  return out;
}

/**
 * The work area of one call above the tables: phi rows [from, from + T) of the caller's phi (stride
 * doubles each, or none), the Rng words of `rngs`, and C x T output states. Returns their addresses.
 */
function workArea(
  k: Exports,
  phi: Float64Array | null,
  from: number,
  stride: number,
  T: number,
  rngs: readonly Rng[],
  C: number,
): { phi: number; rp: number; out: number } {
  const phiAt = (tablesEnd + 7) & ~7;
  const phiBytes = phi ? 8 * T * stride : 0;
  const rp = phiAt + phiBytes;
  const out = rp + 16 * rngs.length;
  ensure(k, out + 4 * C * T);
  if (phi) {
    const n = T * stride;
    const src = from * stride;
    const dst = phiAt >> 3;
    // A long copy is one memcpy; a short one is cheaper element by element than the view it would need.
    if (n > COPY_BY_VIEW) mem64.set(phi.subarray(src, src + n), dst);
    else for (let i = 0; i < n; i++) mem64[dst + i] = phi[src + i];
  }
  for (let c = 0; c < rngs.length; c++) {
    const w = rngs[c].words;
    const at = (rp >> 2) + 4 * c;
    mem32[at] = w[0];
    mem32[at + 1] = w[1];
    mem32[at + 2] = w[2];
    mem32[at + 3] = w[3];
  }
  return { phi: phiAt, rp, out };
}

/** The Rng words and states back from the work area; out[c][a + 1 .. a + T) get frames 1 .. T-1. */
function readBack(
  at: { rp: number; out: number },
  rngs: readonly Rng[],
  C: number,
  T: number,
  out: readonly Int32Array[],
  a: number,
): void {
  for (let c = 0; c < rngs.length; c++) {
    const w = rngs[c].words;
    const r = (at.rp >> 2) + 4 * c;
    w[0] = mem32[r];
    w[1] = mem32[r + 1];
    w[2] = mem32[r + 2];
    w[3] = mem32[r + 3];
  }
  for (let c = 0; c < C; c++) {
    const o = out[c];
    const src = (at.out >> 2) + c * T - a;
    if (T > COPY_BY_VIEW) o.set(mem32.subarray(src + a + 1, src + a + T), a + 1);
    else for (let t = a + 1; t < a + T; t++) o[t] = mem32[src + t];
  }
}

/**
 * ancestral.ts loop6Path in the kernel: frames 1 .. T-1 from S_0 = states[0..6) into out[c][a + t], phi
 * rows phiFrame + t (or none). False (nothing drawn) when the kernels are unavailable.
 */
export function coupledKernel(
  tables: AncestralSampler,
  states: Int32Array,
  phi: Float64Array | null,
  phiFrame: number,
  stride: number,
  T: number,
  rng: Rng,
  out: readonly Int32Array[],
  a: number,
): boolean {
  const k = samplerKernels();
  if (!k || T < MIN_KERNEL_FRAMES || (phi && phi.length < (phiFrame + T) * stride)) return false;
  // The coupling first: placing it may start a new generation, which the generator's tables must be in.
  const Uc = couplingAddress(k, tables);
  const { floats: F, ints: I } = tableAddress(k, tables.I, () => generatorTables(tables));
  if (Uc.generation !== generation)
    return coupledKernel(tables, states, phi, phiFrame, stride, T, rng, out, a);
  // generatorTables' layout: floats = row blocks of I's rows from offAt, ints [I, pair starts];
  // coupling [Ucat, pairs].
  const R = F - 8 * ROW_BLOCK * tables.offAt;
  const U2 = Uc.floats + 8 * tables.Ucat.length;
  const U2meta = I + 4 * tables.I.length;
  for (let c = 0; c < 6; c++) mem32[(I >> 2) + c] = states[c];
  const at = workArea(k, phi, phiFrame, stride, T, [rng], 6);
  k.coupled6(I, Uc.floats, R, U2, U2meta, tables.tgtAt, at.phi, phi ? 1 : 0, stride, T, at.rp, at.out);
  readBack(at, [rng], 6, T, out, a);
  return true;
}

/** Parents per chain of the kernels' coupled shape (6 chains, each coupled to the other 5). */
const P = 5;

/** Where chain c's pairs for parent slot q start, in doubles from the pairs' start. */
function pairStarts(s: AncestralSampler): { meta: Int32Array; pairs: number } {
  let pairs = 0;
  const meta = new Int32Array(6 * P);
  for (let c = 0; c < 6; c++)
    for (let q = 0; q < P; q++) {
      meta[c * P + q] = 2 * pairs;
      pairs += s.N[s.par[c * P + q]] * s.N[c];
    }
  return { meta, pairs };
}

/**
 * A generator's own kernel tables: floats = the row blocks of its rows, ints = [I with its U starts
 * counted from the coupling tables' start, then pairStarts' meta].
 */
function generatorTables(s: AncestralSampler): { ints: Int32Array; floats: Float64Array } {
  const floats = rowBlocks(s.W, s.I, s.offAt, s.tgtAt);
  const { meta } = pairStarts(s);
  const ints = new Int32Array(s.I.length + meta.length);
  ints.set(s.I, 0);
  for (let c = 0; c < 6; c++) for (let q = 0; q < P; q++) ints[12 + 12 * c + 7 + q] = s.uAt[c * P + q];
  ints.set(meta, s.I.length);
  return { ints, floats };
}

/**
 * The coupling tables of a sampler: [Ucat, the paired coupling terms]; pair (c, q, s, i) =
 * U[c][par_q][s, target of i's first edge and of its second]. They depend on the coupling, the state
 * counts and the row starts' targets, so generators that share all three (a carried bundle's, whose
 * streams share their states and the coupling) share one copy: placed once, under a key of those
 * contents, and so kept in cache across phone segments instead of one copy per generator.
 */
function couplingTables(s: AncestralSampler): Float64Array {
  const { meta, pairs } = pairStarts(s);
  const floats = new Float64Array(s.Ucat.length + 2 * pairs);
  floats.set(s.Ucat, 0);
  const U2 = floats.subarray(s.Ucat.length);
  for (let c = 0; c < 6; c++) {
    const Nc = s.N[c];
    for (let q = 0; q < P; q++) {
      const Nd = s.N[s.par[c * P + q]];
      const u = s.uAt[c * P + q];
      for (let sd = 0; sd < Nd; sd++)
        for (let i = 0; i < Nc; i++) {
          const e0 = s.off[s.rowBase[c] + i];
          const at = meta[c * P + q] + 2 * (sd * Nc + i);
          U2[at] = s.Ucat[u + sd * Nc + s.tgt[e0]];
          U2[at + 1] = s.Ucat[u + sd * Nc + s.tgt[e0 + 1]];
        }
    }
  }
  return floats;
}

function couplingAddress(k: Exports, s: AncestralSampler): Placed {
  let entry = couplingOf.get(s);
  let floats: Float64Array | null = null;
  if (entry === undefined) {
    floats = couplingTables(s);
    const words = new Uint16Array(floats.buffer, floats.byteOffset, floats.length * 4);
    let key = `${s.N.join(',')}|`;
    for (let i = 0; i < words.length; i += 4096) key += String.fromCharCode(...words.subarray(i, i + 4096));
    entry = couplingsByContent.get(key);
    if (entry === undefined) {
      entry = { placed: null };
      // The keys are ~46 kB each: a process that compiles many models keeps only the recent ones.
      if (couplingsByContent.size >= MAX_COUPLING_KEYS) couplingsByContent.clear();
      couplingsByContent.set(key, entry);
    }
    couplingOf.set(s, entry);
  }
  if (entry.placed && entry.placed.generation === generation) return entry.placed;
  const q = placeTables(k, { ints: new Int32Array(0), floats: floats ?? couplingTables(s) });
  entry.placed = q;
  placedCouplings.add(entry);
  return q;
}

/**
 * chain-sampler.ts group6 in the kernel: C chains, frames 1 .. T-1 from the states in I[0..C), phi
 * rows a + t, chain c's draws from rngs[c]. False when the kernels are unavailable.
 */
export function chainsKernel(
  group: { C: number; I: Int32Array; W: Float64Array; tgtAt: number },
  phi: Float64Array,
  stride: number,
  T: number,
  rngs: readonly Rng[],
  out: readonly Int32Array[],
  a: number,
): boolean {
  const k = samplerKernels();
  if (!k || T < MIN_KERNEL_FRAMES || phi.length < (a + T) * stride) return false;
  // Floats: the row blocks of the group's rows (from 2C); ints: the group's table.
  const from = 2 * group.C;
  const { floats: B, ints: I } = tableAddress(k, group.I, () => ({
    ints: group.I,
    floats: rowBlocks(group.W, group.I, from, group.tgtAt),
  }));
  for (let c = 0; c < group.C; c++) mem32[(I >> 2) + c] = group.I[c];
  const at = workArea(k, phi, a, stride, T, rngs, group.C);
  k.chains6(group.C, I, B - 8 * ROW_BLOCK * from, group.tgtAt, at.phi, stride, T, at.rp, at.out);
  readBack(at, rngs, group.C, T, out, a);
  return true;
}

/**
 * synthesis/smooth-curve.ts stateMeanCurve in the kernel: values -> out (the monotone cubic through the
 * runs' centres). False when the kernels are unavailable.
 */
export function stateMeanCurveKernel(values: Float64Array, out: Float64Array): boolean {
  const k = samplerKernels();
  const n = values.length;
  if (!k || n < MIN_KERNEL_FRAMES) return false;
  const at = (tablesEnd + 7) & ~7;
  // values, out, then the work arrays kx, ky, h, delta, m: n doubles each.
  ensure(k, at + 7 * 8 * n);
  const v = at >> 3;
  mem64.set(values, v);
  const p = (i: number) => at + 8 * n * i;
  k.smoothMeans(p(0), n, p(1), p(2), p(3), p(4), p(5), p(6));
  out.set(mem64.subarray(v + n, v + 2 * n));
  return true;
}

/**
 * posture.ts butterworthLowPass2's forward and backward passes in the kernel: x holds the two padded
 * signals interleaved (len frames), c the two sections' coefficients (8 doubles); in place. False when
 * the kernels are unavailable.
 */
export function butter4PairKernel(x: Float64Array, len: number, c: Float64Array): boolean {
  const k = samplerKernels();
  if (!k || len < MIN_KERNEL_FRAMES) return false;
  const at = (tablesEnd + 15) & ~15;
  ensure(k, at + 8 * (8 + 2 * len));
  const v = at >> 3;
  mem64.set(c, v);
  mem64.set(x, v + 8);
  k.butter4Pair(at + 64, len, at);
  x.set(mem64.subarray(v + 8, v + 8 + 2 * len));
  return true;
}
