/**
 * MediaRecorder's WebM has no Duration (../shared/toolchain.md 6), so players show no length and
 * cannot seek. This writes one into the Segment's Info element (EBML: Info 0x1549A966, Duration
 * 0x4489, float64 in TimecodeScale units, default 1 ms).
 */
const INFO = 0x1549a966;
const SEGMENT = 0x18538067;
const TIMECODE_SCALE = 0x2ad7b1;
const DURATION = 0x4489;

function readId(b: Uint8Array, at: number): { id: number; len: number } {
  const first = b[at];
  let len = 1;
  while (len <= 4 && !(first & (0x80 >> (len - 1)))) len++;
  let id = 0;
  for (let i = 0; i < len; i++) id = id * 256 + b[at + i];
  return { id, len };
}

function readSize(b: Uint8Array, at: number): { size: number; len: number; unknown: boolean } {
  const first = b[at];
  let len = 1;
  while (len <= 8 && !(first & (0x80 >> (len - 1)))) len++;
  let size = first & (0xff >> len);
  let allOnes = size === 0xff >> len;
  for (let i = 1; i < len; i++) {
    size = size * 256 + b[at + i];
    if (b[at + i] !== 0xff) allOnes = false;
  }
  return { size, len, unknown: allOnes };
}

/** Returns a copy of the WebM bytes with Info/Duration set to `seconds`; unchanged bytes if the layout is unexpected. */
export function withWebmDuration(bytes: Uint8Array, seconds: number): Uint8Array {
  let at = 0;
  const head = readId(bytes, at);
  if (head.id !== 0x1a45dfa3) return bytes;
  const headSize = readSize(bytes, at + head.len);
  at += head.len + headSize.len + headSize.size;
  const seg = readId(bytes, at);
  if (seg.id !== SEGMENT) return bytes;
  const segSize = readSize(bytes, at + seg.len);
  at += seg.len + segSize.len;
  // Find Info among the Segment's first children.
  while (at < bytes.length) {
    const el = readId(bytes, at);
    const sz = readSize(bytes, at + el.len);
    if (sz.unknown) return bytes;
    if (el.id !== INFO) {
      at += el.len + sz.len + sz.size;
      continue;
    }
    const bodyStart = at + el.len + sz.len;
    const bodyEnd = bodyStart + sz.size;
    let scale = 1_000_000;
    let p = bodyStart;
    let durationAt = -1;
    while (p < bodyEnd) {
      const c = readId(bytes, p);
      const cs = readSize(bytes, p + c.len);
      const data = p + c.len + cs.len;
      if (c.id === TIMECODE_SCALE) {
        scale = 0;
        for (let i = 0; i < cs.size; i++) scale = scale * 256 + bytes[data + i];
      }
      if (c.id === DURATION) durationAt = data;
      p = data + cs.size;
    }
    const value = (seconds * 1e9) / scale;
    if (durationAt >= 0) {
      const out = bytes.slice();
      new DataView(out.buffer).setFloat64(durationAt, value);
      return out;
    }
    // Insert Duration (ID 2 bytes, size 1 byte, float64) and rewrite Info's size as an 8-byte vint.
    const dur = new Uint8Array(11);
    dur[0] = 0x44;
    dur[1] = 0x89;
    dur[2] = 0x88;
    new DataView(dur.buffer).setFloat64(3, value);
    const newSize = sz.size + dur.length;
    const sizeField = new Uint8Array(8);
    sizeField[0] = 0x01;
    let v = newSize;
    for (let i = 7; i >= 1; i--) {
      sizeField[i] = v & 0xff;
      v = Math.floor(v / 256);
    }
    const before = bytes.subarray(0, at + el.len);
    const body = bytes.subarray(bodyStart, bodyEnd);
    const after = bytes.subarray(bodyEnd);
    const out = new Uint8Array(before.length + 8 + dur.length + body.length + after.length);
    let o = 0;
    out.set(before, o);
    o += before.length;
    out.set(sizeField, o);
    o += 8;
    out.set(dur, o);
    o += dur.length;
    out.set(body, o);
    o += body.length;
    out.set(after, o);
    return out;
  }
  return bytes;
}
