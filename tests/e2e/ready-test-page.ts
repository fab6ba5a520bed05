/** A test page of core code in Chromium for one describe block (Vitest hooks, so not in harness.ts, which the benches import). */
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll } from 'vitest';
import { devServerFor, launch } from './harness.ts';

/**
 * A test page folder (an index.html that sets document.title to 'ready' once its API is on window)
 * served by Vite for the enclosing describe block; open() launches Chromium and returns the ready page.
 * Server and browser are closed after the block.
 */
export function readyTestPage(root: string): { open(): Promise<Page> } {
  let served: { server: import('vite').ViteDevServer; base: string } | undefined;
  let browser: Browser | undefined;
  beforeAll(async () => {
    served = await devServerFor(root);
  });
  afterAll(async () => {
    await browser?.close();
    await served?.server.close();
  });
  return {
    async open() {
      browser = await launch();
      const page = await browser.newPage();
      await page.goto(`${served!.base}/index.html`);
      await page.waitForFunction(() => document.title === 'ready', null, { timeout: 60_000 });
      return page;
    },
  };
}
