import fs from 'node:fs';
import path from 'node:path';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { PhoneSegment } from '../../src/core/types.ts';
import { readLaughTextGrid } from '../../src/formats/laugh-textgrid.ts';
import { buildAndServe, launch, openDemo, REPO, SCREENSHOTS, type Served } from './harness.ts';

/**
 * The phone editor on the production build: drag a boundary with the mouse, relabel a phone and
 * its intensity, re-synthesize the motion, export the TextGrid and read it back, undo.
 */
let served: Served;
let browser: Browser;
let page: Page;
let errors: string[];
const tmp = fs.mkdtempSync(path.join(REPO, 'node_modules', '.cache-e2e-editor-'));

type Demo = {
  takes: { motion: { streams: ArrayLike<number>[] } }[];
  analysis: { phones: PhoneSegment[]; duration: number };
  phoneEditor: { pointOf(t: number): { x: number; y: number } | null; pendingEdits: number };
};
const demo = <T>(p: Page, f: (d: Demo) => T): Promise<T> =>
  p.evaluate(`(${f.toString()})(globalThis.laughDemo)`) as Promise<T>;

beforeAll(async () => {
  served = await buildAndServe();
  browser = await launch();
  ({ page, errors } = await openDemo(browser, served.url, { width: 1280, height: 1000 }));
}, 120_000);

afterAll(async () => {
  await browser?.close();
  served?.stop();
  fs.rmSync(tmp, { recursive: true, force: true });
});

describe('phone editor', () => {
  it('drags a boundary, relabels, re-synthesizes, exports a TextGrid that reads back, undoes', async () => {
    const phones = await demo(page, (d) => d.analysis.phones);
    // A boundary between two phones of at least 80 ms, away from the ends.
    const i = phones.findIndex(
      (p, k) => k > 0 && p.end - p.start > 0.08 && phones[k - 1].end - phones[k - 1].start > 0.08,
    );
    expect(i).toBeGreaterThan(0);
    const t0 = phones[i].start;
    await page.locator('#phone-editor').scrollIntoViewIfNeeded();
    const a = (await page.evaluate(`globalThis.laughDemo.phoneEditor.pointOf(${t0})`)) as {
      x: number;
      y: number;
    };
    const b = (await page.evaluate(`globalThis.laughDemo.phoneEditor.pointOf(${t0 + 0.03})`)) as {
      x: number;
      y: number;
    };
    // Drag the boundary 30 ms later with the mouse.
    await page.mouse.move(a.x, a.y);
    await page.mouse.down();
    for (let s = 1; s <= 5; s++) await page.mouse.move(a.x + ((b.x - a.x) * s) / 5, a.y);
    await page.mouse.up();
    const moved = await demo(page, (d) => d.analysis.phones);
    expect(moved.length).toBe(phones.length);
    expect(moved[i].start).toBeGreaterThan(t0 + 0.02);
    expect(moved[i].start).toBeLessThan(t0 + 0.04);
    expect(moved[i - 1].end).toBe(moved[i].start);

    // Select the phone after the boundary and relabel it (a label neither neighbour has), high.
    const mid = (moved[i].start + moved[i].end) / 2;
    const c = (await page.evaluate(`globalThis.laughDemo.phoneEditor.pointOf(${mid})`)) as {
      x: number;
      y: number;
    };
    await page.mouse.click(c.x, c.y);
    expect(await page.textContent('#pe-info')).toMatch(/^Selected: /);
    const taken = new Set([moved[i - 1].label, moved[i + 1]?.label, moved[i].label]);
    const label = ['a', 'e', 'o', 'ic', 'fricative'].find(
      (l) => !taken.has(l as PhoneSegment['label']),
    ) as string;
    await page.selectOption('#pe-label', label);
    await page.selectOption('#pe-intensity', 'high');
    const edited = await demo(page, (d) => d.analysis.phones);
    expect(edited[i].label).toBe(label);
    expect(edited[i].intensity).toBe('high');
    expect(await demo(page, (d) => d.phoneEditor.pendingEdits)).toBe(3);
    fs.mkdirSync(SCREENSHOTS, { recursive: true });
    await page.locator('section.plots').screenshot({ path: path.join(SCREENSHOTS, 'phone-editor.png') });

    // Re-synthesize: new takes, motion made from the corrected phones.
    const before = await demo(page, (d) => Array.from(d.takes[0].motion.streams[3]).slice(0, 2000));
    await page.click('#pe-apply');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.phoneEditor.pendingEdits === 0,
      null,
      { timeout: 60_000 },
    );
    const after = await demo(page, (d) => Array.from(d.takes[0].motion.streams[3]).slice(0, 2000));
    expect(after.length).toBe(before.length);
    expect(after.some((v, k) => Math.abs(v - before[k]) > 1e-9)).toBe(true);

    // Export the corrected TextGrid and read it back.
    const [dl] = await Promise.all([
      page.waitForEvent('download', { timeout: 60_000 }),
      page.click('#pe-export'),
    ]);
    const file = path.join(tmp, dl.suggestedFilename());
    await dl.saveAs(file);
    const back = readLaughTextGrid(fs.readFileSync(file), 'corrected.TextGrid').phones;
    expect(back.length).toBe(edited.length);
    expect(back[i].label).toBe(label);
    expect(back[i].intensity).toBe('high');
    expect(back[i].start).toBeCloseTo(moved[i].start, 5);

    // Undo twice: the relabels go, the moved boundary stays; once more and it is back.
    await page.click('#pe-undo');
    await page.click('#pe-undo');
    const undone = await demo(page, (d) => d.analysis.phones);
    expect(undone[i].label).toBe(phones[i].label);
    expect(undone[i].start).toBeCloseTo(moved[i].start, 9);
    await page.click('#pe-undo');
    const original = await demo(page, (d) => d.analysis.phones);
    expect(original[i].start).toBeCloseTo(t0, 9);
    expect(errors).toEqual([]);
  }, 180_000);
});
