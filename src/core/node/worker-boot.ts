/**
 * Node-only: how every worker thread of the project starts. Compiled (dist/, the npm package), the
 * worker module is plain JavaScript and is loaded as is; from the TypeScript sources a worker does
 * not inherit tsx's loader, so a tiny ES module bootstrap registers it (tsx/esm/api) first.
 */

/**
 * The URL to give `new Worker(...)`: it loads `tsModule` (a .ts URL; its .js twin when this file is
 * compiled) and then runs `afterLoad` (JavaScript source, e.g. a message saying the worker is up).
 */
export function workerBootUrl(tsModule: URL, afterLoad = ''): URL {
  const compiled = import.meta.url.endsWith('.js');
  const body = compiled ? new URL(tsModule.href.replace(/\.ts$/, '.js')) : tsModule;
  const register = compiled
    ? ''
    : `const { register } = await import(${JSON.stringify(import.meta.resolve('tsx/esm/api'))}); register();`;
  const code = `${register} await import(${JSON.stringify(body.href)}); ${afterLoad}`;
  return new URL(`data:text/javascript,${encodeURIComponent(code)}`);
}
