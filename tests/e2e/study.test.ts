import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import type { FastifyInstance } from 'fastify';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { StudyManifest } from '../../src/study/manifest.ts';
import { prepareStudy } from '../../src/study/node/prepare.ts';
import { buildStudyServer } from '../../src/study/node/server.ts';
import type { StudyStore } from '../../src/study/node/storage.ts';
import { openStudyStore } from '../../src/study/node/study-files.ts';
import { canvasThumb, collectErrors, freePort, launch, REPO, SCREENSHOTS, thumbDiff } from './harness.ts';

/**
 * One participant completes a short pairwise study in Debian's chromium: the production build of
 * public/study.html served by the study server, stimuli prepared from the hand-made corpus fixture
 * (real formats: WAV at 16/8 kHz, TextGrid, motion CSV and BVH). The A/B badges stand above their
 * figures (measured against the figures' pixels); the admin page shows the progress and downloads the
 * answers; a MOS study's page asks its one rating question. Screenshots: reports/screenshots/study-*.png.
 */
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'laughmotion-study-e2e-'));
const studyDir = path.join(tmp, 'e2e-pairwise');
const dist = path.join(tmp, 'dist');
let manifest: StudyManifest;
let store: StudyStore;
let app: FastifyInstance;
let url: string;
const mosDir = path.join(tmp, 'e2e-mos');
let mos: { manifest: StudyManifest; store: StudyStore; app: FastifyInstance; url: string };
let browser: Browser;

type StudyState = {
  screen: string;
  trialReady: number;
  watched: boolean;
  player: { isPlaying: boolean } | null;
};
const state = (p: Page) =>
  p.evaluate(() => (globalThis as unknown as { laughStudy: StudyState }).laughStudy.screen);

beforeAll(async () => {
  execFileSync(
    path.join(REPO, 'node_modules/.bin/vite'),
    ['build', '--outDir', dist, '--emptyOutDir', '--logLevel', 'error'],
    {
      cwd: REPO,
      stdio: 'pipe',
    },
  );
  manifest = await prepareStudy({
    bundle: path.join(REPO, 'models/default.json'),
    corpus: path.join(REPO, 'tests/fixtures/handmade-corpus'),
    testSubject: 's01',
    design: 'pairwise',
    out: studyDir,
    seed: 3,
    featureCache: null,
  });
  store = await openStudyStore(studyDir, manifest);
  app = await buildStudyServer({ studyDir, manifest, store, adminToken: 'e2e-admin', pageDir: dist });
  const port = await freePort();
  url = await app.listen({ port, host: '127.0.0.1' });
  const mosManifest = await prepareStudy({
    bundle: path.join(REPO, 'models/default.json'),
    corpus: path.join(REPO, 'tests/fixtures/handmade-corpus'),
    testSubject: 's01',
    design: 'mos',
    out: mosDir,
    seed: 3,
    featureCache: null,
  });
  const mosStore = await openStudyStore(mosDir, mosManifest);
  const mosApp = await buildStudyServer({
    studyDir: mosDir,
    manifest: mosManifest,
    store: mosStore,
    adminToken: 'e2e-admin',
    pageDir: dist,
  });
  mos = {
    manifest: mosManifest,
    store: mosStore,
    app: mosApp,
    url: await mosApp.listen({ port: await freePort(), host: '127.0.0.1' }),
  };
  browser = await launch();
}, 180_000);

afterAll(async () => {
  await browser?.close();
  await app?.close();
  store?.close();
  await mos?.app.close();
  mos?.store.close();
  fs.rmSync(tmp, { recursive: true, force: true });
});

/**
 * The badges' centres and the figures' centres on the canvas (CSS px from its left): a figure is the
 * columns holding its teal shirt (green well above red; the backdrop is warm beige), split into the
 * two largest runs of such columns; its centre is the middle of its run.
 */
async function badgesAndFigures(
  page: Page,
): Promise<{ badges: { text: string; x: number }[]; figures: number[] }> {
  const m = await page.evaluate(() => {
    const canvas = document.getElementById('canvas') as HTMLCanvasElement;
    const rect = canvas.getBoundingClientRect();
    const badges = [...document.querySelectorAll<HTMLElement>('#side-labels span')].map((b) => {
      const r = b.getBoundingClientRect();
      return { text: b.textContent ?? '', x: r.left + r.width / 2 - rect.left };
    });
    const w = Math.round(rect.width);
    const h = Math.round(rect.height);
    const c = document.createElement('canvas');
    c.width = w;
    c.height = h;
    const g = c.getContext('2d')!;
    g.drawImage(canvas, 0, 0, w, h);
    const d = g.getImageData(0, 0, w, h).data;
    const cols = new Array<number>(w).fill(0);
    for (let y = 0; y < h; y++)
      for (let x = 0; x < w; x++) {
        const i = 4 * (y * w + x);
        if (d[i + 1] - d[i] > 40 && d[i + 2] - d[i] > 30) cols[x]++;
      }
    return { badges, cols };
  });
  const runs: { a: number; b: number; mass: number }[] = [];
  m.cols.forEach((n, x) => {
    if (n < 2) return;
    const last = runs[runs.length - 1];
    if (last && x - last.b <= 3) {
      last.b = x;
      last.mass += n;
    } else runs.push({ a: x, b: x, mass: n });
  });
  const figures = runs
    .sort((u, v) => v.mass - u.mass)
    .slice(0, 2)
    .map((r) => (r.a + r.b) / 2)
    .sort((u, v) => u - v);
  return { badges: m.badges, figures };
}

async function shot(page: Page, name: string, fullPage = true): Promise<void> {
  fs.mkdirSync(SCREENSHOTS, { recursive: true });
  await page.waitForTimeout(150);
  await page.screenshot({ path: path.join(SCREENSHOTS, `study-${name}.png`), fullPage });
}

describe('study page (pairwise), end to end', () => {
  it('prepared the hand-made corpus as a real (not simulated) corpus', () => {
    expect(manifest.simulatedCorpus).toBe(false);
    expect(manifest.samples.map((s) => s.episode.id).sort()).toEqual(['ep01', 'ep02', 'ep10']);
    expect(manifest.conditions.map((c) => c.id)).toEqual(['ctplhmm', 'tplhmm']);
  });

  it('a participant consents, watches each pair, answers (mouse and keyboard) and finishes', async () => {
    const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
    const errors = collectErrors(page);
    // No run-time downloads: every request goes to the study server (or is inline data).
    const foreign: string[] = [];
    page.on('request', (r) => {
      if (!r.url().startsWith(url) && !/^(data|blob):/.test(r.url())) foreign.push(r.url());
    });
    await page.goto(url);
    await page.waitForSelector('#screen-consent:not([hidden])');
    await shot(page, 'consent');
    expect(await page.isDisabled('#consent-next')).toBe(true);
    await page.check('#consent');
    await page.click('#consent-next');
    await page.waitForSelector('#screen-about:not([hidden])');
    // A bad age is refused on the page, with a message.
    await page.fill('#age', '7');
    await page.click('#about-next');
    expect(await page.isVisible('#age-error')).toBe(true);
    await page.fill('#age', '34');
    await page.selectOption('#gender', 'other');
    await shot(page, 'about');
    await page.click('#about-next');

    for (let i = 0; i < manifest.samples.length; i++) {
      await page.waitForFunction(
        (n) => (globalThis as unknown as { laughStudy: StudyState }).laughStudy.trialReady === n,
        i,
        {
          timeout: 30_000,
        },
      );
      expect(await page.textContent('#progress-text')).toBe(`Clip ${i + 1} of ${manifest.samples.length}`);
      // Locked until the pair has been watched through.
      expect(await page.isDisabled('#next')).toBe(true);
      expect(await page.isDisabled('#questions input >> nth=0')).toBe(true);
      if (i === 0) await shot(page, 'trial-locked');
      const before = await canvasThumb(page);
      await page.click('#play');
      await page.waitForTimeout(400);
      const during = await canvasThumb(page);
      if (i === 0) {
        await shot(page, 'trial-playing');
        // The figures move while it plays.
        expect(thumbDiff(before, during).changed).toBeGreaterThan(0.002);
      }
      await page.waitForFunction(
        () => (globalThis as unknown as { laughStudy: StudyState }).laughStudy.watched,
        null,
        {
          timeout: 20_000,
        },
      );
      if (i === 0) {
        // Each badge stands centred above its figure (the figures stand turned a little, so the
        // middle of a canvas half is not the middle of its figure).
        const { badges, figures } = await badgesAndFigures(page);
        console.log(
          `badges ${badges.map((b) => `${b.text} x=${b.x.toFixed(0)}`).join(', ')}; figure centres ${figures.map((x) => x.toFixed(0)).join(', ')} (CSS px)`,
        );
        expect(badges.map((b) => b.text)).toEqual(['A', 'B']);
        expect(figures).toHaveLength(2);
        for (const k of [0, 1]) expect(Math.abs(badges[k].x - figures[k])).toBeLessThan(12);
        // Replay once: allowed as often as wanted.
        await page.click('#play');
        await page.waitForFunction(
          () => !(globalThis as unknown as { laughStudy: StudyState }).laughStudy.player?.isPlaying,
          null,
          {
            timeout: 20_000,
          },
        );
      }
      expect(await page.isDisabled('#questions input >> nth=0')).toBe(false);
      if (i === 1) {
        // Keyboard only: Tab into each radio group, arrow to B, Space to select.
        for (const q of manifest.questions) {
          await page.focus(`#q-${q.id}-0`);
          await page.keyboard.press('ArrowRight');
        }
        expect(await page.isChecked(`#q-${manifest.questions[0].id}-1`)).toBe(true);
        await page.focus('#next');
        await page.keyboard.press('Enter');
      } else {
        for (const [k, q] of manifest.questions.entries()) await page.check(`#q-${q.id}-${k % 2}`);
        if (i === 0) await shot(page, 'trial-answered');
        await page.click('#next');
        if (i === 0) {
          // A reload resumes at the next unanswered clip (token in localStorage, progress on the server).
          await page.waitForFunction(
            () => (globalThis as unknown as { laughStudy: StudyState }).laughStudy.trialReady === 1,
          );
          await page.reload();
        }
      }
    }
    await page.waitForSelector('#screen-thanks:not([hidden])');
    expect(await state(page)).toBe('thanks');
    expect(await page.textContent('#completion-code')).toMatch(/^[0-9A-F]{8}$/);
    await shot(page, 'thanks');
    expect(errors).toEqual([]);
    expect(foreign).toEqual([]);
    // The build's other pages (the demo) are not part of the study site.
    expect((await page.request.get(`${url}/index.html`)).status()).toBeGreaterThanOrEqual(400);

    // What the server stored: one finished participant, every trial, the sides as shown.
    const [p] = store.participants();
    expect(p).toMatchObject({ age: 34, gender: 'other', simulated: false });
    expect(p.finishedAt).not.toBeNull();
    const rows = store.exportRows();
    expect(rows).toHaveLength(manifest.samples.length * 4);
    const trial0 = rows.filter((r) => r.trial === 0);
    expect(trial0[0].plays).toBe(2);
    const shown0 = p.assignment.trials[0].stimuli;
    // Mouse answers on trial 0: question k chose side k % 2.
    for (const r of trial0) {
      const k = manifest.questions.findIndex((q) => q.id === r.question);
      expect(r.stimulusId).toBe(shown0[k % 2]);
    }
    // Keyboard answers on trial 1: all B (right).
    for (const r of rows.filter((x) => x.trial === 1))
      expect(r.stimulusId).toBe(p.assignment.trials[1].stimuli[1]);
    await page.close();
  });

  it('admin page: refuses a wrong token, shows the progress, downloads CSV and JSON', async () => {
    const page = await browser.newPage({ viewport: { width: 1280, height: 900 }, acceptDownloads: true });
    const errors = collectErrors(page);
    await page.goto(`${url}/admin.html`);
    await page.fill('#token', 'not-the-token');
    await page.click('#token-go');
    await page.waitForSelector('#token-error:not([hidden])');
    expect(await page.textContent('#token-error')).toMatch(/not the admin token/);
    expect(await page.isHidden('#progress-view')).toBe(true);
    await page.fill('#token', 'e2e-admin');
    await page.click('#token-go');
    await page.waitForSelector('#progress-view:not([hidden])');
    const totals = await page.$$eval('#totals div', (ds) =>
      Object.fromEntries(
        ds.map((d) => [d.querySelector('dt')!.textContent, d.querySelector('dd')!.textContent]),
      ),
    );
    const c = store.counts();
    expect(totals).toMatchObject({
      participants: String(c.participants),
      finished: String(c.finished),
      answers: String(c.answers),
    });
    expect(c.finished).toBeGreaterThanOrEqual(1);
    // One row per condition; the answers of all conditions add up to every answer.
    const condRows = await page.$$eval('#conditions tbody tr', (rs) =>
      rs.map((r) => [...r.querySelectorAll('td')].map((td) => td.textContent)),
    );
    expect(condRows.map((r) => r[0])).toEqual(manifest.conditions.map((x) => x.label));
    expect(condRows.reduce((n, r) => n + Number(r[1]), 0)).toBe(c.answers);
    expect(await page.$$eval('#samples tbody tr', (rs) => rs.length)).toBe(manifest.samples.length);
    await shot(page, 'admin');
    const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#download-csv')]);
    expect(csv.suggestedFilename()).toBe(`${manifest.name}-answers.csv`);
    const csvText = fs.readFileSync(await csv.path(), 'utf8');
    expect(csvText.trim().split('\n')).toHaveLength(c.answers + 1);
    const [json] = await Promise.all([page.waitForEvent('download'), page.click('#download-json')]);
    const body = JSON.parse(fs.readFileSync(await json.path(), 'utf8'));
    expect(body.answers).toHaveLength(c.answers);
    expect(errors.filter((e) => !/401/.test(e))).toEqual([]);
    await page.close();
  });

  it('a MOS study: one clip, no badges, one naturalness question on the 1-5 ACR scale', async () => {
    const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
    const errors = collectErrors(page);
    await page.goto(mos.url);
    await page.check('#consent');
    await page.click('#consent-next');
    await page.click('#about-next');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughStudy: StudyState }).laughStudy.trialReady === 0,
      null,
      { timeout: 30_000 },
    );
    expect(await page.isHidden('#side-labels')).toBe(true);
    expect(await page.$$eval('#questions fieldset', (f) => f.length)).toBe(1);
    const labels = await page.$$eval('#questions .option span:not(.num)', (ss) =>
      ss.map((x) => x.textContent),
    );
    expect(labels).toEqual(mos.manifest.likert!.labels);
    expect(await page.textContent('#watch-note')).toMatch(/the clip/);
    await page.click('#play');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughStudy: StudyState }).laughStudy.watched,
      null,
      {
        timeout: 20_000,
      },
    );
    await page.check('#q-naturalness-3');
    await shot(page, 'mos-trial');
    await page.click('#next');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughStudy: StudyState }).laughStudy.trialReady === 1,
      null,
      { timeout: 30_000 },
    );
    const rows = mos.store.exportRows();
    expect(rows).toHaveLength(1);
    expect(rows[0]).toMatchObject({ question: 'naturalness', value: 4 });
    expect(errors).toEqual([]);
    await page.close();
  });

  it('phone layout: the pair, the player and the questions fit a 390 px wide screen', async () => {
    const ctx = await browser.newContext({
      viewport: { width: 390, height: 844 },
      deviceScaleFactor: 2,
      isMobile: true,
      hasTouch: true,
    });
    const page = await ctx.newPage();
    await page.goto(url);
    await page.check('#consent');
    await page.tap('#consent-next');
    await page.tap('#about-next');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughStudy: StudyState }).laughStudy.trialReady === 0,
      null,
      {
        timeout: 30_000,
      },
    );
    // The badges follow their figures on a narrow screen too.
    const { badges, figures } = await badgesAndFigures(page);
    console.log(
      `phone: badges ${badges.map((b) => b.x.toFixed(0)).join(', ')}; figure centres ${figures.map((x) => x.toFixed(0)).join(', ')} (CSS px)`,
    );
    expect(figures).toHaveLength(2);
    for (const k of [0, 1]) expect(Math.abs(badges[k].x - figures[k])).toBeLessThan(8);
    await shot(page, 'phone');
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    expect(overflow).toBeLessThanOrEqual(0);
    await ctx.close();
  });
});
