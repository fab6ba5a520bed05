/**
 * Shared e2e plumbing: one `vite build` into a temp folder, `vite preview` on a free port, and
 * Debian's chromium through playwright-core (flags from ../shared/toolchain.md 1 and 4).
 */
import { type ChildProcess, execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { type Browser, type BrowserContext, chromium, type Page } from 'playwright-core';

export const REPO = path.resolve(import.meta.dirname, '../..');
export const SCREENSHOTS = path.join(REPO, 'reports', 'screenshots');
const VITE = path.join(REPO, 'node_modules', '.bin', 'vite');

/** Debian's chromium, which .ci/run installs. */
export const CHROMIUM = '/usr/bin/chromium';

export const BASE_ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--enable-unsafe-swiftshader',
  '--autoplay-policy=no-user-gesture-required',
];

export function freePort(): Promise<number> {
  return new Promise((resolve, reject) => {
    const srv = net.createServer();
    srv.listen(0, '127.0.0.1', () => {
      const port = (srv.address() as net.AddressInfo).port;
      srv.close(() => resolve(port));
    });
    srv.on('error', reject);
  });
}

export interface Served {
  url: string;
  outDir: string;
  stop(): void;
}

/** Builds the site once into a temp dir and serves it with vite preview. */
export async function buildAndServe(): Promise<Served> {
  const outDir = fs.mkdtempSync(path.join(os.tmpdir(), 'laughmotion-e2e-'));
  // Each build has its own folder, so test files may build at once (Vite's project lock would refuse).
  execFileSync(VITE, ['build', '--outDir', outDir, '--emptyOutDir', '--logLevel', 'error', '--bypass-lock'], {
    cwd: REPO,
    stdio: 'pipe',
  });
  assertPageBuilt(outDir);
  const port = await freePort();
  const proc: ChildProcess = spawn(
    VITE,
    [
      'preview',
      '--outDir',
      outDir,
      '--port',
      String(port),
      '--strictPort',
      '--host',
      '127.0.0.1',
      '--bypass-lock',
    ],
    {
      cwd: REPO,
      stdio: ['ignore', 'ignore', 'pipe'],
    },
  );
  let stderr = '';
  proc.stderr?.on('data', (d) => {
    stderr += String(d);
  });
  const url = `http://127.0.0.1:${port}/`;
  const t0 = Date.now();
  for (;;) {
    try {
      const r = await fetch(url);
      if (r.ok) break;
    } catch {
      // not up yet
    }
    if (Date.now() - t0 > 20_000) throw new Error(`vite preview did not start: ${stderr}`);
    await new Promise((r) => setTimeout(r, 150));
  }
  return {
    url,
    outDir,
    stop() {
      proc.kill('SIGTERM');
      fs.rmSync(outDir, { recursive: true, force: true });
    },
  };
}

/**
 * The demo's entry chunk must be in the build. A package.json `"sideEffects": false` that does not
 * list the page modules lets the bundler drop `import '../src/app/main.ts'` (public/main.ts), and the
 * page then loads with no script: say so instead of timing out in the browser.
 */
export function assertPageBuilt(outDir: string): void {
  const html = fs.readFileSync(path.join(outDir, 'index.html'), 'utf8');
  if (!/<script[^>]+src="[^"]*assets\/index-[^"]+\.js"/.test(html))
    throw new Error(
      'vite build produced a demo page without its script (assets/index-*.js): the app modules were ' +
        'tree-shaken away. Check package.json "sideEffects": it must list ./public/*.ts, ./src/app/** and CSS.',
    );
}

export async function launch(extraArgs: string[] = []): Promise<Browser> {
  return chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: [...BASE_ARGS, ...extraArgs],
  });
}

/** Console errors and page errors seen by a page (benign GPU/favicon noise excluded). */
export function collectErrors(page: Page): string[] {
  const errors: string[] = [];
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    const t = m.text();
    if (/GPU stall|favicon/.test(t)) return;
    errors.push(t);
  });
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  return errors;
}

export async function openDemo(
  ctx: BrowserContext | Browser,
  url: string,
  viewport = { width: 1280, height: 720 },
): Promise<{ page: Page; errors: string[] }> {
  const page = await ctx.newPage({ viewport, acceptDownloads: true } as never);
  const errors = collectErrors(page);
  await page.goto(url);
  await page.waitForFunction(() => (globalThis as { laughDemo?: unknown }).laughDemo !== undefined);
  await page.evaluate(
    () => (globalThis as unknown as { laughDemo: { ready: Promise<unknown> } }).laughDemo.ready,
  );
  await page.waitForFunction(
    () => (globalThis as unknown as { laughDemo: { takes: unknown[] } }).laughDemo.takes.length > 0,
    null,
    {
      timeout: 60_000,
    },
  );
  return { page, errors };
}

export async function shot(page: Page, name: string): Promise<string> {
  fs.mkdirSync(SCREENSHOTS, { recursive: true });
  const file = path.join(SCREENSHOTS, `${name}.png`);
  // The character is the subject: the top of the page, whatever control was last scrolled to.
  await page.evaluate(() => window.scrollTo(0, 0));
  await page.waitForTimeout(100);
  await page.screenshot({ path: file });
  return file;
}

/** In-page canvas statistics: a 192x108 luminance thumbnail of the WebGL canvas. */
export async function canvasThumb(page: Page): Promise<number[]> {
  return page.evaluate(() => {
    const src = document.getElementById('canvas') as HTMLCanvasElement;
    const c = document.createElement('canvas');
    c.width = 192;
    c.height = 108;
    const g = c.getContext('2d')!;
    g.drawImage(src, 0, 0, 192, 108);
    const d = g.getImageData(0, 0, 192, 108).data;
    const out: number[] = [];
    for (let i = 0; i < d.length; i += 4) out.push(0.2126 * d[i] + 0.7152 * d[i + 1] + 0.0722 * d[i + 2]);
    return out;
  });
}

export function thumbDiff(a: number[], b: number[]): { mean: number; changed: number } {
  let s = 0;
  let changed = 0;
  for (let i = 0; i < a.length; i++) {
    const d = Math.abs(a[i] - b[i]);
    s += d;
    if (d > 4) changed++;
  }
  return { mean: s / a.length, changed: changed / a.length };
}

/**
 * Vite's dev server on a test page folder (root), on a free port, allowed to read the repository
 * (src/ modules), for checks that run our core code in the browser. Returns the server and its URL.
 */
export async function devServerFor(
  root: string,
  extra: { worker?: { format: 'es' } } = {},
): Promise<{ server: import('vite').ViteDevServer; base: string }> {
  const { createServer } = await import('vite');
  const server = await createServer({
    configFile: false,
    root,
    logLevel: 'error',
    server: { port: 0, host: '127.0.0.1', fs: { allow: [REPO] } },
    ...extra,
  });
  await server.listen();
  const addr = server.httpServer?.address();
  return { server, base: `http://127.0.0.1:${typeof addr === 'object' && addr ? addr.port : 0}` };
}
