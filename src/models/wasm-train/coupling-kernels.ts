/**
 * The coupling's kernels (coupled/switching-coupling.ts): mStepU's loop objective on examples placed once
 * per M-step, and a CouplingShard's Gibbs E-step with its sequences held in the kernel's memory.
 */
import type { Rng } from '../../core/prng.ts';
import type { CoupledStructure, SequenceFrames } from '../coupled/structure.ts';
import { sampleBackward } from '../forward-backward.ts';
import { Layout } from '../../core/wasm-kernel.ts';
import { allocate, type Exports, mem32, mem64, release, trainKernel } from './train-kernels.ts';

/** The coupling M-step's examples placed in the kernel, evaluated per L-BFGS step (mStepU's loopFive). */
export interface LoopFiveKernel {
  /** The ridge part is in grad and v0; returns the objective and adds the examples' gradient into grad. */
  objective(x: Float64Array, grad: Float64Array, v0: number): number;
  /** Frees the examples' block. */
  release(): void;
}

/**
 * Places n examples (base 3 doubles each, 15 parent indices each written by `fillIx` into the view it is
 * given, deg, chosen and same: switching-coupling.ts CouplingExamples) for tables of `size` doubles; null
 * when the kernel is unavailable.
 */
export function loopFiveKernel(
  n: number,
  base: Float64Array,
  deg: Int32Array,
  chosen: Int32Array,
  same: Int32Array,
  size: number,
  fillIx: (ix: Int32Array) => void,
): LoopFiveKernel | null {
  const k = trainKernel();
  if (!k) return null;
  const block = allocate(k, 16 * size + 8 * 3 * n + 4 * 18 * n + 32 * n);
  const xAt = block;
  const gradAt = xAt + 8 * size;
  const baseAt = gradAt + 8 * size;
  const memoAt = baseAt + 8 * 3 * n;
  const ixAt = memoAt + 32 * n;
  const degAt = ixAt + 4 * 15 * n;
  const chosenAt = degAt + 4 * n;
  const sameAt = chosenAt + 4 * n;
  mem64.set(base.subarray(0, 3 * n), baseAt >> 3);
  fillIx(mem32.subarray(ixAt >> 2, (ixAt >> 2) + 15 * n));
  mem32.set(deg.subarray(0, n), degAt >> 2);
  mem32.set(chosen.subarray(0, n), chosenAt >> 2);
  mem32.set(same.subarray(0, n), sameAt >> 2);
  return {
    objective(x, grad, v0) {
      mem64.set(x, xAt >> 3);
      mem64.set(grad, gradAt >> 3);
      const v = k.loopFive(n, baseAt, ixAt, degAt, chosenAt, sameAt, memoAt, xAt, gradAt, v0);
      grad.set(mem64.subarray(gradAt >> 3, (gradAt >> 3) + size));
      return v;
    },
    release: () => release(block),
  };
}

/**
 * The Gibbs E-step of one CouplingShard in the kernel (gibbs-ffbs.ts gibbsSweep and initialPaths with
 * conditionalChain + forwardFilter in WebAssembly; the backward sampling stays the shared core's JS, on
 * views of the kernel's filter, so the Rng sees the same calls). Holds the chains' tables, every
 * sequence's emissions and own-chain factors and the joint paths; the coupling's exp(U) tables are copied
 * in by setCoupling.
 */
export class GibbsKernel {
  private readonly block: number;
  private readonly chainsAt: number;
  private readonly euAt: number;
  private readonly euTables: number[][];
  private readonly seqAt: number[];
  private readonly statesAt: number[][];
  private readonly w: Record<'A' | 'E' | 'alpha' | 'scale' | 'ebeta' | 'num' | 'den' | 'eR' | 'tk', number>;

  private constructor(
    private readonly k: Exports,
    private readonly m: CoupledStructure,
    private readonly frames: readonly SequenceFrames[],
  ) {
    const { C, chains } = m;
    const L = new Layout();
    const chainsAt = L.take(4 * 8 * C);
    const tables = chains.map((ch) => ({
      off: L.take(4 * (ch.N + 1)),
      tgt: L.take(4 * ch.nnz),
      src: L.take(4 * ch.nnz),
      predOff: L.take(4 * (ch.N + 1)),
      predEdge: L.take(4 * ch.nnz),
      pi: L.take(8 * ch.N),
    }));
    const euAt = L.take(4 * C * C);
    const euTables = chains.map((ch, c) => chains.map((chd, d) => (d === c ? 0 : L.take(8 * chd.N * ch.N))));
    const seqAt = frames.map(() => L.take(4 * 3 * C));
    const seqData = frames.map((f) =>
      chains.map((ch) => ({ eB: L.take(8 * f.T * ch.N), eW: L.take(8 * f.T * ch.nnz), s: L.take(2 * f.T) })),
    );
    let maxT = 1;
    for (const f of frames) maxT = Math.max(maxT, f.T);
    const maxN = Math.max(...chains.map((ch) => ch.N));
    const maxNnz = Math.max(...chains.map((ch) => ch.nnz));
    const maxDeg = Math.max(...chains.map((ch) => ch.maxDeg));
    const w = {
      A: L.take(8 * maxT * maxNnz),
      E: L.take(8 * maxT * maxN),
      alpha: L.take(8 * maxT * maxN),
      scale: L.take(8 * maxT),
      ebeta: L.take(8 * maxN),
      num: L.take(8 * maxN),
      den: L.take(8 * maxN),
      eR: L.take(8 * maxDeg),
      tk: L.take(4 * maxDeg),
    };
    this.block = allocate(k, L.bytes);
    const at = (o: number) => this.block + o;
    for (const [c, ch] of chains.entries()) {
      const tb = tables[c];
      const meta = [ch.N, ch.nnz, tb.off, tb.tgt, tb.src, tb.predOff, tb.predEdge, tb.pi];
      for (let q = 0; q < 8; q++) mem32[(at(chainsAt) >> 2) + 8 * c + q] = q < 2 ? meta[q] : at(meta[q]);
      mem32.set(ch.off, at(tb.off) >> 2);
      mem32.set(ch.tgt, at(tb.tgt) >> 2);
      mem32.set(ch.src, at(tb.src) >> 2);
      mem32.set(ch.predOff, at(tb.predOff) >> 2);
      mem32.set(ch.predEdge, at(tb.predEdge) >> 2);
      mem64.set(ch.pi, at(tb.pi) >> 3);
      for (let d = 0; d < C; d++) mem32[(at(euAt) >> 2) + c * C + d] = d === c ? 0 : at(euTables[c][d]);
    }
    for (const [r, f] of frames.entries())
      for (let c = 0; c < C; c++) {
        const sd = seqData[r][c];
        mem32[(at(seqAt[r]) >> 2) + 3 * c] = at(sd.eB);
        mem32[(at(seqAt[r]) >> 2) + 3 * c + 1] = at(sd.eW);
        mem32[(at(seqAt[r]) >> 2) + 3 * c + 2] = at(sd.s);
        mem64.set(f.frames[c].eB, at(sd.eB) >> 3);
        mem64.set(f.frames[c].eW, at(sd.eW) >> 3);
      }
    this.chainsAt = at(chainsAt);
    this.euAt = at(euAt);
    this.euTables = euTables.map((row) => row.map((o) => (o === 0 ? 0 : at(o))));
    this.seqAt = seqAt.map(at);
    this.statesAt = seqData.map((row) => row.map((sd) => at(sd.s)));
    this.w = Object.fromEntries(Object.entries(w).map(([key, o]) => [key, at(o)])) as typeof w;
  }

  /** The kernel for a shard's sequences, or null when it is unavailable. */
  static open(m: CoupledStructure, frames: readonly SequenceFrames[]): GibbsKernel | null {
    const k = trainKernel();
    return k ? new GibbsKernel(k, m, frames) : null;
  }

  /** Copies the structure's current exp(U) tables in. */
  setCoupling(): void {
    const { C, eU } = this.m;
    for (let c = 0; c < C; c++)
      for (let d = 0; d < C; d++) if (d !== c) mem64.set(eU[c][d]!, this.euTables[c][d] >> 3);
  }

  /** Sequence r's joint path (views of the kernel's memory, valid until it grows). */
  states(r: number): Int16Array[] {
    const T = this.frames[r].T;
    return this.statesAt[r].map((at) => new Int16Array(mem64.buffer, at, T));
  }

  /** gibbs-ffbs.ts ffbsChain without gamma. */
  private ffbs(r: number, c: number, rng: Rng, coupled: boolean): void {
    const { w, m } = this;
    const T = this.frames[r].T;
    this.k.conditionalFilter(
      m.C,
      this.chainsAt,
      this.euAt,
      this.seqAt[r],
      c,
      T,
      coupled ? 1 : 0,
      w.A,
      w.E,
      w.alpha,
      w.scale,
      w.ebeta,
      w.num,
      w.den,
      w.eR,
      w.tk,
    );
    const ch = m.chains[c];
    const buf = mem64.buffer;
    sampleBackward(
      ch.topo,
      new Float64Array(buf, w.alpha, T * ch.N),
      T,
      new Float64Array(buf, w.A, T * ch.nnz),
      ch.nnz,
      rng,
      new Int16Array(buf, this.statesAt[r][c], T),
    );
  }

  /** gibbs-ffbs.ts initialPaths. */
  initial(r: number, rng: Rng): void {
    for (let c = 0; c < this.m.C; c++) this.ffbs(r, c, rng, false);
  }

  /** gibbs-ffbs.ts gibbsSweep. */
  sweep(r: number, rng: Rng, order: Int32Array): void {
    const C = this.m.C;
    for (let c = 0; c < C; c++) order[c] = c;
    for (let c = C - 1; c > 0; c--) {
      const q = rng.int(c + 1);
      const tmp = order[c];
      order[c] = order[q];
      order[q] = tmp;
    }
    for (let q = 0; q < C; q++) this.ffbs(r, order[q], rng, true);
  }

  close(): void {
    release(this.block);
  }
}
