/** The median of the values (the mean of the middle two for an even count); `empty` when there are none. */
export function median(values: readonly number[], empty = Number.NaN): number {
  if (values.length === 0) return empty;
  const s = [...values].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}
