/**
 * Byte <-> text for the text formats (TextGrid, CSV, BVH). Praat writes UTF-8 or, when a text holds
 * characters outside ASCII/Latin-1 and its preference says so, UTF-16 with a byte-order mark; older
 * files may be Latin-1. No DOM: TextDecoder/TextEncoder exist in Node, workers and pages.
 */

export type TextEncodingName = 'utf-8' | 'utf-16le' | 'utf-16be';

export interface DecodedText {
  text: string;
  encoding: TextEncodingName | 'windows-1252';
  bom: boolean;
}

/**
 * Decode bytes by their BOM (UTF-8, UTF-16 LE/BE); without a BOM, a NUL byte in the first two
 * positions means BOM-less UTF-16, otherwise UTF-8, falling back to Windows-1252 (as Praat reads
 * non-UTF-8 text) when the bytes are not valid UTF-8. A string is passed through.
 */
export function decodeText(input: Uint8Array | string): DecodedText {
  if (typeof input === 'string') {
    const bom = input.charCodeAt(0) === 0xfeff;
    return { text: bom ? input.slice(1) : input, encoding: 'utf-8', bom };
  }
  const b = input;
  if (b.length >= 3 && b[0] === 0xef && b[1] === 0xbb && b[2] === 0xbf) {
    return { text: new TextDecoder('utf-8').decode(b.subarray(3)), encoding: 'utf-8', bom: true };
  }
  if (b.length >= 2 && b[0] === 0xff && b[1] === 0xfe) {
    return { text: new TextDecoder('utf-16le').decode(b.subarray(2)), encoding: 'utf-16le', bom: true };
  }
  if (b.length >= 2 && b[0] === 0xfe && b[1] === 0xff) {
    return { text: decodeUtf16be(b.subarray(2)), encoding: 'utf-16be', bom: true };
  }
  if (b.length >= 2 && b[0] === 0 && b[1] !== 0)
    return { text: decodeUtf16be(b), encoding: 'utf-16be', bom: false };
  if (b.length >= 2 && b[0] !== 0 && b[1] === 0) {
    return { text: new TextDecoder('utf-16le').decode(b), encoding: 'utf-16le', bom: false };
  }
  try {
    return { text: new TextDecoder('utf-8', { fatal: true }).decode(b), encoding: 'utf-8', bom: false };
  } catch {
    return { text: new TextDecoder('windows-1252').decode(b), encoding: 'windows-1252', bom: false };
  }
}

function decodeUtf16be(b: Uint8Array): string {
  // Swap to little-endian (portable: not every TextDecoder build knows 'utf-16be').
  const n = b.length - (b.length % 2);
  const sw = new Uint8Array(n);
  for (let i = 0; i < n; i += 2) {
    sw[i] = b[i + 1];
    sw[i + 1] = b[i];
  }
  return new TextDecoder('utf-16le').decode(sw);
}

/** Encode text; UTF-16 always gets a BOM (Praat's way), UTF-8 gets one only on request. */
export function encodeText(text: string, encoding: TextEncodingName = 'utf-8', utf8Bom = false): Uint8Array {
  if (encoding === 'utf-8') {
    const body = new TextEncoder().encode(text);
    if (!utf8Bom) return body;
    const out = new Uint8Array(body.length + 3);
    out.set([0xef, 0xbb, 0xbf]);
    out.set(body, 3);
    return out;
  }
  const out = new Uint8Array(2 + text.length * 2);
  const le = encoding === 'utf-16le';
  out[0] = le ? 0xff : 0xfe;
  out[1] = le ? 0xfe : 0xff;
  for (let i = 0; i < text.length; i++) {
    const c = text.charCodeAt(i); // UTF-16 code units, surrogate pairs included
    out[2 + 2 * i] = le ? c & 0xff : c >> 8;
    out[3 + 2 * i] = le ? c >> 8 : c & 0xff;
  }
  return out;
}
