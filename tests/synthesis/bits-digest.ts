/** FNV-1a over the exact bits of typed arrays (Node and the page compute it the same way). */
export function bitsDigest(arrays: readonly (Float64Array | Int32Array)[]): string {
  let h = 0x811c9dc5;
  for (const a of arrays) {
    const u = new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
    for (let i = 0; i < u.length; i++) {
      h ^= u[i];
      h = Math.imul(h, 0x01000193);
    }
  }
  return (h >>> 0).toString(16).padStart(8, '0');
}
