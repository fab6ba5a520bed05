/**
 * The bundled model files, found at build time with import.meta.glob so the page builds (and says
 * so honestly) while a model has not been trained and committed yet.
 */
/** URLs of the bundled models (emitted as assets by the build). */
export const bundleUrls = import.meta.glob<string>('../../models/default.json', {
  query: '?url',
  import: 'default',
  eager: true,
});
export const phoneModelUrls = import.meta.glob<string>('../../models/phones.{onnx,json}', {
  query: '?url',
  import: 'default',
  eager: true,
});

export function urlOf(urls: Record<string, string>, suffix: string): string | null {
  const key = Object.keys(urls).find((k) => k.endsWith(suffix));
  return key ? urls[key] : null;
}
