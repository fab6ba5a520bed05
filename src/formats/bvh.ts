/**
 * Biovision BVH: HIERARCHY (ROOT / JOINT / End Site, OFFSET, CHANNELS in any order) and MOTION
 * (Frames:, Frame Time:, one line of channel values per frame).
 *
 * A joint's local rotation is the product of its rotation channels in the order listed, e.g.
 * "Zrotation Xrotation Yrotation" is Rz Rx Ry (v' = M v), the reading of Biovision and of three.js's
 * BVHLoader. The rest pose has every rotation at zero; bone directions come from the offsets.
 * Reading and writing the file; bvh-motion.ts maps a rig onto the six corpus angles and back.
 */
import { FormatError } from '../core/errors.ts';
import {
  checkDuration,
  checkTextSize,
  MAX_ABS_VALUE,
  MAX_BVH_DEPTH,
  MAX_BVH_JOINTS,
  MAX_MOTION_FRAMES,
  PREVIEW_CHARS,
} from './limits.ts';
import { decodeText } from './text-encoding.ts';

export type BvhChannel = 'Xposition' | 'Yposition' | 'Zposition' | 'Xrotation' | 'Yrotation' | 'Zrotation';
const CHANNEL_NAMES: ReadonlySet<string> = new Set([
  'Xposition',
  'Yposition',
  'Zposition',
  'Xrotation',
  'Yrotation',
  'Zrotation',
]);

export interface BvhJoint {
  name: string;
  /** Index of the parent in `joints`, -1 for a root. */
  parent: number;
  offset: [number, number, number];
  channels: BvhChannel[];
  /** Index of this joint's first channel within a frame. */
  channelStart: number;
  /** Offset of the End Site, when the joint has one. */
  endSite: [number, number, number] | null;
}

export interface Bvh {
  /** Joints in file order (depth first), which is also the channel order of a frame. */
  joints: BvhJoint[];
  frameTime: number;
  frameCount: number;
  channelCount: number;
  /** frameCount x channelCount values, row-major. */
  data: Float64Array;
}

interface Word {
  text: string;
  line: number;
}

/**
 * A word reader over `words`, refilled by `more` (which appends and returns false at the end), so a
 * file that is wrong early is rejected without tokenizing all of it.
 */
class Words {
  i = 0;
  constructor(
    readonly words: Word[],
    readonly file: string,
    private readonly more: (into: Word[]) => boolean = () => false,
  ) {}
  private at(k: number): Word | undefined {
    while (k >= this.words.length && this.more(this.words)) {}
    return this.words[k];
  }
  peek(): Word | undefined {
    return this.at(this.i);
  }
  where(): string {
    const w = this.at(this.i) ?? this.words[this.words.length - 1];
    return w ? `line ${w.line}` : 'line 1';
  }
  found(): string {
    const w = this.at(this.i);
    return w ? JSON.stringify(w.text.slice(0, PREVIEW_CHARS)) : 'end of file';
  }
  next(expected: string): Word {
    const w = this.at(this.i);
    if (!w) throw new FormatError(this.file, this.where(), expected, 'end of file');
    this.i++;
    return w;
  }
  expect(text: string): Word {
    const w = this.at(this.i);
    if (w?.text !== text) throw new FormatError(this.file, this.where(), `"${text}"`, this.found());
    this.i++;
    return w;
  }
  number(what: string): number {
    const w = this.at(this.i);
    const v = w ? Number(w.text) : Number.NaN;
    if (!w || w.text === '' || !Number.isFinite(v)) {
      throw new FormatError(this.file, this.where(), `a number (${what})`, this.found());
    }
    if (Math.abs(v) > MAX_ABS_VALUE) {
      throw new FormatError(
        this.file,
        this.where(),
        `a number of magnitude at most ${MAX_ABS_VALUE} (${what}, input limit)`,
        w.text.slice(0, PREVIEW_CHARS),
      );
    }
    this.i++;
    return v;
  }
}

/** Parse a BVH file (bytes or text). Errors name the line. */
export function parseBvh(input: Uint8Array | string, file: string): Bvh {
  checkTextSize(input, file);
  const { text } = decodeText(input);
  if (text.trim() === '') throw new FormatError(file, 'line 1', '"HIERARCHY"', 'an empty file');
  const lines = text.split('\n');
  // The hierarchy is tokenized word by word, line by line as the reader asks, except joint names,
  // which run to the end of their line.
  let motionLine = -1;
  let next = 0;
  const more = (into: Word[]): boolean => {
    while (next < lines.length) {
      const l = next++;
      const parts = lines[l].trim().split(/\s+/).filter(Boolean);
      if (parts[0] === 'MOTION') {
        motionLine = l;
        next = lines.length;
        return false;
      }
      if ((parts[0] === 'ROOT' || parts[0] === 'JOINT') && parts.length > 1) {
        const brace = parts[parts.length - 1] === '{' && parts.length > 2;
        const name = (brace ? parts.slice(1, -1) : parts.slice(1)).join(' ');
        into.push({ text: parts[0], line: l + 1 }, { text: name, line: l + 1 });
        if (brace) into.push({ text: '{', line: l + 1 });
        return true;
      }
      for (const p of parts) into.push({ text: p, line: l + 1 });
      if (parts.length > 0) return true;
    }
    return false;
  };
  const w = new Words([], file, more);
  w.expect('HIERARCHY');
  const joints: BvhJoint[] = [];
  let channelCount = 0;
  const names = new Set<string>();

  // The header of a joint, after its ROOT/JOINT keyword: name, "{", OFFSET and CHANNELS.
  const readJointHeader = (parent: number, depth: number): { index: number; name: string } => {
    const nameWord = w.next('a joint name');
    if (nameWord.text === '{') throw new FormatError(file, `line ${nameWord.line}`, 'a joint name', '"{"');
    if (joints.length >= MAX_BVH_JOINTS) {
      throw new FormatError(
        file,
        `line ${nameWord.line}`,
        `at most ${MAX_BVH_JOINTS} joints (input limit)`,
        'more',
      );
    }
    if (depth > MAX_BVH_DEPTH) {
      throw new FormatError(
        file,
        `line ${nameWord.line}`,
        `joints nested at most ${MAX_BVH_DEPTH} deep (input limit)`,
        'deeper nesting',
      );
    }
    if (names.has(nameWord.text)) {
      throw new FormatError(
        file,
        `line ${nameWord.line}`,
        'a unique joint name',
        `a second "${nameWord.text.slice(0, PREVIEW_CHARS)}"`,
      );
    }
    names.add(nameWord.text);
    w.expect('{');
    w.expect('OFFSET');
    const offset: [number, number, number] = [
      w.number('OFFSET x'),
      w.number('OFFSET y'),
      w.number('OFFSET z'),
    ];
    const channels: BvhChannel[] = [];
    if (w.peek()?.text === 'CHANNELS') {
      w.next('CHANNELS');
      const nLine = w.where();
      const n = w.number('channel count');
      if (!Number.isInteger(n) || n < 0 || n > 6)
        throw new FormatError(file, nLine, 'a channel count 0..6', String(n));
      for (let c = 0; c < n; c++) {
        const cw = w.next('a channel name');
        if (!CHANNEL_NAMES.has(cw.text)) {
          throw new FormatError(
            file,
            `line ${cw.line}`,
            `a channel name (${[...CHANNEL_NAMES].join(', ')})`,
            JSON.stringify(cw.text.slice(0, PREVIEW_CHARS)),
          );
        }
        if (channels.includes(cw.text as BvhChannel)) {
          throw new FormatError(
            file,
            `line ${cw.line}`,
            'each channel once per joint',
            `a second ${cw.text}`,
          );
        }
        channels.push(cw.text as BvhChannel);
      }
    }
    const index = joints.length;
    joints.push({ name: nameWord.text, parent, offset, channels, channelStart: channelCount, endSite: null });
    channelCount += channels.length;
    return { index, name: nameWord.text };
  };

  // The hierarchy is read with an explicit stack of open joints: its depth is input-controlled, so
  // recursion would overflow the call stack on a hostile file.
  if (w.peek()?.text !== 'ROOT') throw new FormatError(file, w.where(), '"ROOT"', w.found());
  while (w.peek()?.text === 'ROOT') {
    w.next('ROOT');
    const open = [readJointHeader(-1, 1)];
    while (open.length > 0) {
      const top = open[open.length - 1];
      const t = w.peek();
      if (!t) {
        throw new FormatError(
          file,
          w.where(),
          `"}" closing joint "${top.name.slice(0, PREVIEW_CHARS)}"`,
          'end of hierarchy',
        );
      }
      if (t.text === '}') {
        w.next('}');
        open.pop();
      } else if (t.text === 'JOINT') {
        w.next('JOINT');
        open.push(readJointHeader(top.index, open.length + 1));
      } else if (t.text === 'End') {
        w.next('End');
        w.expect('Site');
        w.expect('{');
        w.expect('OFFSET');
        joints[top.index].endSite = [w.number('End Site x'), w.number('End Site y'), w.number('End Site z')];
        w.expect('}');
      } else {
        throw new FormatError(
          file,
          `line ${t.line}`,
          `"JOINT", "End Site" or "}" in joint "${top.name.slice(0, PREVIEW_CHARS)}"`,
          JSON.stringify(t.text.slice(0, PREVIEW_CHARS)),
        );
      }
    }
  }
  if (w.peek()) throw new FormatError(file, w.where(), '"ROOT" or "MOTION"', w.found());
  if (motionLine < 0) throw new FormatError(file, `line ${lines.length}`, '"MOTION"', 'end of file');

  // MOTION header: "Frames: n" and "Frame Time: dt", then one line per frame.
  let l = motionLine + 1;
  const headerWords: Word[] = [];
  let dataStart = -1;
  for (; l < lines.length; l++) {
    const parts = lines[l].trim().split(/\s+/).filter(Boolean);
    for (const p of parts) headerWords.push({ text: p, line: l + 1 });
    if (parts[0] === 'Frame' && parts[1] === 'Time:') {
      dataStart = l + 1;
      break;
    }
  }
  const h = new Words(headerWords, file);
  h.expect('Frames:');
  const fcLine = h.where();
  const frameCount = h.number('frame count');
  if (!Number.isInteger(frameCount) || frameCount < 0) {
    throw new FormatError(file, fcLine, 'a whole frame count >= 0', String(frameCount));
  }
  if (dataStart < 0) throw new FormatError(file, h.where(), '"Frame Time: <seconds>"', 'end of file');
  h.expect('Frame');
  h.expect('Time:');
  const ftLine = h.where();
  const frameTime = h.number('frame time');
  if (!(frameTime > 0) || frameTime > 10)
    throw new FormatError(file, ftLine, 'a frame time in (0, 10] s', String(frameTime));
  // Check the declared count against the lines present before allocating (a corrupt count must not
  // allocate gigabytes).
  if (frameCount > lines.length - dataStart) {
    throw new FormatError(
      file,
      `line ${lines.length}`,
      `${frameCount} frames (as "Frames:" declares)`,
      `at most ${lines.length - dataStart} lines (truncated?)`,
    );
  }
  if (frameCount > MAX_MOTION_FRAMES) {
    throw new FormatError(
      file,
      fcLine,
      `at most ${MAX_MOTION_FRAMES} frames (input limit)`,
      String(frameCount),
    );
  }
  // Readers resample to a fixed rate, so the duration, not the frame count, sets the output size.
  checkDuration(Math.max(0, frameCount - 1) * frameTime, file, ftLine);

  const data = new Float64Array(frameCount * channelCount);
  let f = 0;
  for (l = dataStart; l < lines.length; l++) {
    const line = lines[l].trim();
    if (line === '') continue;
    if (f >= frameCount) {
      throw new FormatError(
        file,
        `line ${l + 1}`,
        `no more than the ${frameCount} frames that "Frames:" declares`,
        'more',
      );
    }
    const parts = line.split(/\s+/);
    if (parts.length !== channelCount) {
      throw new FormatError(
        file,
        `line ${l + 1} (frame ${f + 1})`,
        `${channelCount} channel values`,
        String(parts.length),
      );
    }
    const base = f * channelCount;
    for (let c = 0; c < channelCount; c++) {
      const v = Number(parts[c]);
      if (!Number.isFinite(v) || Math.abs(v) > MAX_ABS_VALUE) {
        throw new FormatError(
          file,
          `line ${l + 1} (frame ${f + 1}), value ${c + 1}`,
          Number.isFinite(v) ? `a number of magnitude at most ${MAX_ABS_VALUE} (input limit)` : 'a number',
          JSON.stringify(parts[c].slice(0, PREVIEW_CHARS)),
        );
      }
      data[base + c] = v;
    }
    f++;
  }
  if (f < frameCount) {
    throw new FormatError(
      file,
      `line ${lines.length}`,
      `${frameCount} frames (as "Frames:" declares)`,
      `${f} (truncated?)`,
    );
  }
  return { joints, frameTime, frameCount, channelCount, data };
}

function fmt(x: number, digits: number): string {
  const s = x.toFixed(digits);
  const t = s.includes('.') ? s.replace(/\.?0+$/, '') : s;
  return t === '-0' ? '0' : t;
}

/** Write a BVH in the usual layout (tabs, one frame per line). `digits` decimals for values. */
export function writeBvh(bvh: Bvh, options: { digits?: number } = {}): string {
  const digits = options.digits ?? 7;
  const out: string[] = ['HIERARCHY'];
  const children = bvh.joints.map(() => [] as number[]);
  bvh.joints.forEach((j, i) => {
    if (j.parent >= 0) children[j.parent].push(i);
  });
  const o3 = (v: readonly number[]) => v.map((x) => fmt(x, 6)).join(' ');
  const emit = (i: number, depth: number) => {
    const j = bvh.joints[i];
    const pad = '\t'.repeat(depth);
    out.push(`${pad}${j.parent < 0 ? 'ROOT' : 'JOINT'} ${j.name}`, `${pad}{`);
    out.push(`${pad}\tOFFSET ${o3(j.offset)}`);
    if (j.channels.length) out.push(`${pad}\tCHANNELS ${j.channels.length} ${j.channels.join(' ')}`);
    for (const c of children[i]) emit(c, depth + 1);
    if (j.endSite)
      out.push(`${pad}\tEnd Site`, `${pad}\t{`, `${pad}\t\tOFFSET ${o3(j.endSite)}`, `${pad}\t}`);
    out.push(`${pad}}`);
  };
  bvh.joints.forEach((j, i) => {
    if (j.parent < 0) emit(i, 0);
  });
  out.push('MOTION', `Frames: ${bvh.frameCount}`, `Frame Time: ${fmt(bvh.frameTime, 9)}`);
  for (let f = 0; f < bvh.frameCount; f++) {
    const row: string[] = new Array(bvh.channelCount);
    for (let c = 0; c < bvh.channelCount; c++) row[c] = fmt(bvh.data[f * bvh.channelCount + c], digits);
    out.push(row.join(' '));
  }
  return `${out.join('\n')}\n`;
}
