/**
 * The package as its users get it: build, pack, install the tarball into fresh projects (offline,
 * from the npm cache; see offline-install.ts) and use it there: (a) plain Node ESM, the README's
 * library example and `npx laughmotion synth`; (b) a strict TypeScript project against the
 * declarations; (c) a Vite page with the README's three.js example, in Chromium.
 */
import { execFile, execFileSync, spawn } from 'node:child_process';
import {
  copyFileSync,
  cpSync,
  existsSync,
  mkdirSync,
  mkdtempSync,
  readFileSync,
  rmSync,
  writeFileSync,
} from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { promisify } from 'node:util';
import { gzipSync } from 'node:zlib';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { freePort, launch } from '../e2e/harness.ts';
import { installOffline } from './offline-install.ts';
import { readmeBlock } from './readme.ts';

const run = promisify(execFile);
const REPO = path.resolve(import.meta.dirname, '../..');
const LAUGH = path.resolve(REPO, '../shared/real-laughs/korymath_justforlaughs__example_audio.wav');
const tmp = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-package-'));
const stage = path.join(tmp, 'pkg');
const nodeProject = path.join(tmp, 'node-project');
const webProject = path.join(tmp, 'web-project');
let tarball = '';
let packed: {
  size: number;
  unpackedSize: number;
  entryCount: number;
  files: { path: string; size: number }[];
};
const timings: Record<string, number> = {};
const timed = async <T>(name: string, f: () => Promise<T> | T): Promise<T> => {
  const t = performance.now();
  try {
    return await f();
  } finally {
    timings[name] = Math.round(performance.now() - t) / 1000;
  }
};

beforeAll(async () => {
  // Stage the package from a fresh build (not the shared dist/, which the page build also writes).
  await timed('build', () =>
    run(
      path.join(REPO, 'node_modules/.bin/tsc'),
      ['-p', 'tsconfig.build.json', '--outDir', path.join(stage, 'dist')],
      {
        cwd: REPO,
      },
    ),
  );
  for (const f of ['package.json', 'README.md', 'LICENSE', 'CHANGELOG.md'])
    copyFileSync(path.join(REPO, f), path.join(stage, f));
  cpSync(path.join(REPO, 'models'), path.join(stage, 'models'), { recursive: true });
  // What must stay out: `files` decides, as it would in the repository.
  mkdirSync(path.join(stage, 'src'));
  copyFileSync(path.join(REPO, 'src/index.ts'), path.join(stage, 'src/index.ts'));
  mkdirSync(path.join(stage, 'tests'));
  writeFileSync(path.join(stage, 'tests/x.test.ts'), '');
  const { stdout } = await timed('pack', () =>
    run('npm', ['pack', '--ignore-scripts', '--json', '--pack-destination', tmp], { cwd: stage }),
  );
  const info = JSON.parse(stdout)[0];
  packed = info;
  tarball = path.join(tmp, info.filename);
  mkdirSync(nodeProject);
  mkdirSync(webProject);
  copyFileSync(LAUGH, path.join(nodeProject, 'laugh.wav'));
  copyFileSync(LAUGH, path.join(webProject, 'laugh.wav'));
  await timed('install', () =>
    Promise.all([
      installOffline(nodeProject, tarball),
      installOffline(webProject, tarball, ['three', '@types/three', '@types/node', 'typescript', 'vite']),
    ]),
  );
}, 180_000);

afterAll(() => {
  console.log(`package test timings (s): ${JSON.stringify(timings)}`);
  rmSync(tmp, { recursive: true, force: true });
});

describe('the tarball', () => {
  it('holds the build, the models and the docs only', () => {
    const files = packed.files.map((f) => f.path);
    const outside = files.filter((f) => !f.startsWith('dist/'));
    expect(outside.sort()).toEqual(
      [
        'CHANGELOG.md',
        'LICENSE',
        'README.md',
        'models/README.md',
        'models/default.json',
        'models/phones.json',
        'models/phones.onnx',
        'models/planner.json',
        'package.json',
      ].sort(),
    );
    expect(files.filter((f) => f.startsWith('dist/') && !/\.(js|d\.ts|js\.map)$/.test(f))).toEqual([]);
    for (const entry of ['dist/index.js', 'dist/node.js', 'dist/three/index.js', 'dist/cli/laughmotion.js'])
      expect(files).toContain(entry);
    console.log(
      `tarball: ${(packed.size / 1024).toFixed(0)} kB packed, ${(packed.unpackedSize / 1024).toFixed(0)} kB unpacked, ${packed.entryCount} files`,
    );
  });

  it('declares no `any` in its public types', () => {
    const offenders: string[] = [];
    for (const f of packed.files.filter((x) => x.path.endsWith('.d.ts'))) {
      const code = readFileSync(path.join(nodeProject, 'node_modules/laughmotion', f.path), 'utf8')
        .replace(/\/\*[\s\S]*?\*\//g, '')
        .replace(/\/\/.*$/gm, '')
        .replace(/'(?:[^'\\\n]|\\.)*'|"(?:[^"\\\n]|\\.)*"|`(?:[^`\\]|\\.)*`/g, "''");
      for (const line of code.split('\n'))
        if (/\bany\b/.test(line)) offenders.push(`${f.path}: ${line.trim()}`);
    }
    expect(offenders).toEqual([]);
  });
});

describe('(a) plain Node ESM', () => {
  it("runs the README's library example and `npx laughmotion synth`, with the same BVH", async () => {
    writeFileSync(path.join(nodeProject, 'example.mjs'), readmeBlock('js', "from 'laughmotion/node'"));
    await timed('node example', () => run(process.execPath, ['example.mjs'], { cwd: nodeProject }));
    const bvh = readFileSync(path.join(nodeProject, 'laugh.bvh'), 'utf8');
    expect(bvh).toMatch(/^HIERARCHY\nROOT Hips/);
    const frames = Number(/Frames:\s*(\d+)/.exec(bvh)?.[1]);
    expect(frames).toBeGreaterThan(600); // 5.29 s at 125 fps
    const { stderr } = await timed('npx synth', () =>
      run('npx', ['--offline', 'laughmotion', 'synth', 'laugh.wav', '-o', 'cli.bvh'], { cwd: nodeProject }),
    );
    expect(stderr).toMatch(/wrote cli\.bvh: \d+ frames at 125 fps/);
    expect(readFileSync(path.join(nodeProject, 'cli.bvh'), 'utf8')).toBe(bvh);
  });

  it('the CLI: --help 0, usage errors 2, failures 1 naming the file', () => {
    const bin = path.join(nodeProject, 'node_modules/.bin/laughmotion');
    const status = (...args: string[]) => {
      try {
        execFileSync(bin, args, { cwd: nodeProject, stdio: 'pipe' });
        return { code: 0, stderr: '' };
      } catch (e) {
        const err = e as { status: number; stderr: Buffer };
        return { code: err.status, stderr: String(err.stderr) };
      }
    };
    for (const cmd of [['--help'], ['synth', '--help'], ['analyze', '--help']])
      expect(status(...cmd).code).toBe(0);
    expect(status('synth', 'laugh.wav').code).toBe(2);
    expect(status('synth', 'laugh.wav', '-o', 'x.mp4').code).toBe(2);
    expect(status('synth', 'laugh.wav', '-o', 'x.bvh', '--model', 'hmm').code).toBe(2);
    expect(status('frobnicate').code).toBe(2);
    const missing = status('synth', 'nope.wav', '-o', 'x.bvh');
    expect(missing.code).toBe(1);
    expect(missing.stderr).toContain('nope.wav');
    writeFileSync(path.join(nodeProject, 'bad.TextGrid'), 'not a textgrid');
    const bad = status('synth', 'laugh.wav', '-o', 'x.bvh', '--textgrid', 'bad.TextGrid');
    expect(bad.code).toBe(1);
    expect(bad.stderr).toContain('bad.TextGrid');
    expect(status('train').code).toBe(1);
    // .glb needs the optional peer three.js, which this project does not have.
    const glb = status('synth', 'laugh.wav', '-o', 'x.glb');
    expect(glb.code).toBe(1);
    expect(glb.stderr).toMatch(/x\.glb: \.glb output needs three\.js/);
  });
});

describe('(a) with three.js installed', () => {
  it('`laughmotion synth -o x.glb` writes our character with the laugh as a glTF animation', async () => {
    await timed('npx synth glb', () =>
      run('npx', ['--offline', 'laughmotion', 'synth', 'laugh.wav', '-o', 'laugh.glb', '-q'], {
        cwd: webProject,
      }),
    );
    const bytes = readFileSync(path.join(webProject, 'laugh.glb'));
    expect(bytes.subarray(0, 4).toString('latin1')).toBe('glTF');
    const json = JSON.parse(bytes.subarray(20, 20 + bytes.readUInt32LE(12)).toString('utf8')) as {
      animations: { channels: { target: { path: string } }[] }[];
      skins: unknown[];
    };
    expect(json.skins.length).toBeGreaterThan(0);
    const paths = new Set(json.animations[0].channels.map((c) => c.target.path));
    expect([...paths].sort()).toEqual(['rotation', 'weights']);
  });
});

describe('(b) a strict TypeScript project', () => {
  it('type-checks against the declarations, with no `any` reaching user code', async () => {
    const check = `
import * as core from 'laughmotion';
import * as three from 'laughmotion/three';
import { laughFromAudio, type Laugh } from 'laughmotion';
import { attach, buildCharacter, Laughter, type LaughTarget } from 'laughmotion/three';
import type * as THREE from 'three';

type IsAny<T> = 0 extends 1 & T ? true : false;
/** Exports that are any, or functions taking or returning any (one level deep). */
type Leaks<M> = {
  [K in keyof M]: IsAny<M[K]> extends true
    ? K
    : M[K] extends (...args: infer A) => infer R
      ? true extends IsAny<R> | IsAny<Awaited<R>> | { [I in keyof A]: IsAny<A[I]> }[number]
        ? K
        : never
      : never;
}[keyof M];
const noCoreLeaks: [Leaks<typeof core>] extends [never] ? true : Leaks<typeof core> = true;
const noThreeLeaks: [Leaks<typeof three>] extends [never] ? true : Leaks<typeof three> = true;

export async function demo(buffer: AudioBuffer, ctx: AudioContext): Promise<THREE.AnimationClip> {
  const laughter = await Laughter.load();
  const target: LaughTarget = attach(buildCharacter().root);
  const laugh = await laughter.laugh(buffer, { ctx, model: 'tplhmm', seed: 2 });
  const motionFrames: number = laugh.motion.streams[0].length;
  const l: Laugh = await laughFromAudio({ sampleRate: 16000, channels: [new Float32Array(16000)] }, laughter.bundle, {
    phones: [{ label: 'sil', intensity: null, start: 0, end: 1 }],
  });
  void motionFrames;
  void l;
  void noCoreLeaks;
  void noThreeLeaks;
  // @ts-expect-error: not a model type
  await laughter.laugh(buffer, { model: 'hmm' });
  return laughter.clip(laugh, target);
}
`;
    const checkNode = `
import { loadDefaultBundle, loadDefaultPhoneModel, readAudioFile } from 'laughmotion/node';
import { laughFromAudio, motionToBvh, writeBvh, type ModelType } from 'laughmotion';
import * as node from 'laughmotion/node';

type IsAny<T> = 0 extends 1 & T ? true : false;
type Leaks<M> = {
  [K in keyof M]: IsAny<M[K]> extends true
    ? K
    : M[K] extends (...args: infer A) => infer R
      ? true extends IsAny<R> | IsAny<Awaited<R>> | { [I in keyof A]: IsAny<A[I]> }[number]
        ? K
        : never
      : never;
}[keyof M];
const noNodeLeaks: [Leaks<typeof node>] extends [never] ? true : Leaks<typeof node> = true;

export async function bvhOf(file: string, model: ModelType): Promise<string> {
  const phoneModel = await loadDefaultPhoneModel();
  const laugh = await laughFromAudio(readAudioFile(file), await loadDefaultBundle(), { phoneModel, model });
  void noNodeLeaks;
  return writeBvh(motionToBvh(laugh.motion));
}
`;
    const dir = path.join(webProject, 'ts');
    mkdirSync(dir);
    writeFileSync(path.join(dir, 'check.ts'), check);
    writeFileSync(path.join(dir, 'check-node.ts'), checkNode);
    const base = {
      target: 'ES2022',
      strict: true,
      skipLibCheck: false,
      noEmit: true,
      noUncheckedIndexedAccess: false,
    };
    // Browser: no Node types, every declaration checked. Node: nodenext resolution, no DOM.
    writeFileSync(
      path.join(dir, 'tsconfig.json'),
      JSON.stringify({
        compilerOptions: {
          ...base,
          module: 'ESNext',
          moduleResolution: 'bundler',
          lib: ['ES2023', 'DOM'],
          types: [],
        },
        files: ['check.ts'],
      }),
    );
    writeFileSync(
      path.join(dir, 'tsconfig.node.json'),
      JSON.stringify({
        compilerOptions: {
          ...base,
          module: 'nodenext',
          moduleResolution: 'nodenext',
          lib: ['ES2023'],
          types: ['node'],
          // onnxruntime-common's own declarations name DOM types (ImageData, WebGLTexture).
          skipLibCheck: true,
        },
        files: ['check-node.ts'],
      }),
    );
    writeFileSync(path.join(dir, 'package.json'), '{"type":"module"}');
    const tsc = path.join(webProject, 'node_modules/.bin/tsc');
    const res = await timed('tsc', () =>
      Promise.allSettled([
        run(tsc, ['-p', 'tsconfig.json'], { cwd: dir }),
        run(tsc, ['-p', 'tsconfig.node.json'], { cwd: dir }),
      ]),
    );
    const errors = res.flatMap((r) =>
      r.status === 'rejected' ? [String((r.reason as { stdout: string }).stdout)] : [],
    );
    expect(errors).toEqual([]);
  });
});

describe('(c) a Vite page with laughmotion/three', () => {
  const page = path.join(webProject, 'page');

  it("builds the README's three.js example", async () => {
    mkdirSync(path.join(page, 'public'), { recursive: true });
    copyFileSync(LAUGH, path.join(page, 'public/laugh.wav'));
    writeFileSync(
      path.join(page, 'index.html'),
      '<!doctype html><html><body style="margin:0"><canvas width="480" height="360"></canvas><script type="module" src="./main.js"></script></body></html>',
    );
    // The README's code, then what the test reads: a user's own idle clip on the same mixer, and
    // the pose and the audio clock on every frame.
    const probe = `
import bundleUrl from 'laughmotion/models/default.json?url';
import onnxUrl from 'laughmotion/models/phones.onnx?url';
const assets = {
  bundleFormat: (await (await fetch(bundleUrl)).json()).format,
  onnxBytes: (await (await fetch(onnxUrl)).arrayBuffer()).byteLength,
};
const hips = character.root.getObjectByName('hips');
const sway = new THREE.QuaternionKeyframeTrack('hips.quaternion', [0, 1, 2], [0, -0.05, 0, 0.9987, 0, 0.05, 0, 0.9987, 0, -0.05, 0, 0.9987]);
target.mixer.clipAction(new THREE.AnimationClip('idle', 2, [sway])).play();
const head = target.rig.bones.head.bone;
const samples = [];
globalThis.lm = { samples, assets, head: Array.from(laugh.motion.streams[0]), fps: laugh.motion.fps, duration: laugh.duration };
(function sample() {
  samples.push({ t: playback.time, playing: playback.isPlaying, head: head.quaternion.toArray(), hips: hips.quaternion.toArray() });
  if (playback.isPlaying || samples.length < 5) requestAnimationFrame(sample);
  else globalThis.lm.done = true;
})();
// Then the microphone (Chromium's fake device plays the laugh file).
import { MicrophoneLaugh } from 'laughmotion/three';
globalThis.startMic = async () => {
  const stream = await navigator.mediaDevices.getUserMedia({
    audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false },
  });
  const mic = new MicrophoneLaugh(ctx, laughter, target, { onError: (e) => (globalThis.micError = e.message) });
  await mic.start(stream);
  const pitches = [];
  globalThis.mic = { mic, pitches };
  (function sample() {
    const [x, y, z, w] = head.quaternion.toArray();
    pitches.push((-Math.asin(Math.max(-1, Math.min(1, 2 * (y * z - w * x)))) * 180) / Math.PI);
    if (mic.running) requestAnimationFrame(sample);
  })();
};
`;
    writeFileSync(
      path.join(page, 'main.js'),
      `${readmeBlock('js', "from 'laughmotion/three'")}\n${probe}`.replace("'laugh.wav'", "'./laugh.wav'"),
    );
    await timed('vite build', () =>
      run(path.join(webProject, 'node_modules/.bin/vite'), ['build', '--logLevel', 'error'], { cwd: page }),
    );
    expect(existsSync(path.join(page, 'dist/index.html'))).toBe(true);
  });

  it('in Chromium, the character moves with the audio, then with the microphone', async () => {
    const port = await freePort();
    const server = spawn(
      path.join(webProject, 'node_modules/.bin/vite'),
      ['preview', '--port', String(port), '--strictPort', '--host', '127.0.0.1'],
      { cwd: page, stdio: 'ignore' },
    );
    const browser = await launch([
      '--use-fake-device-for-media-stream',
      '--use-fake-ui-for-media-stream',
      `--use-file-for-fake-audio-capture=${path.join(page, 'public/laugh.wav')}`,
    ]);
    try {
      const url = `http://127.0.0.1:${port}/`;
      for (let i = 0; i < 100; i++) {
        if (
          await fetch(url).then(
            (r) => r.ok,
            () => false,
          )
        )
          break;
        await new Promise((r) => setTimeout(r, 100));
      }
      const p = await browser.newPage();
      const errors: string[] = [];
      p.on('pageerror', (e) => errors.push(e.message));
      p.on('response', (r) => {
        if (r.status() >= 400 && !r.url().endsWith('favicon.ico')) errors.push(`${r.status()} ${r.url()}`);
      });
      await timed('chromium', async () => {
        await p.goto(url);
        await p.waitForFunction(() => (globalThis as { lm?: { done?: boolean } }).lm?.done === true, null, {
          timeout: 40_000,
        });
      });
      const lm = (await p.evaluate(() => (globalThis as unknown as { lm: unknown }).lm)) as {
        samples: { t: number; playing: boolean; head: number[]; hips: number[] }[];
        head: number[];
        fps: number;
        duration: number;
        assets: { bundleFormat: string; onnxBytes: number };
      };
      expect(errors).toEqual([]);
      // The model files as assets of the user's build (laughmotion/models/*?url).
      expect(lm.assets).toEqual({
        bundleFormat: 'laughmotion-bundle',
        onnxBytes: readFileSync(path.join(REPO, 'models/phones.onnx')).length,
      });
      const playing = lm.samples.filter((s) => s.playing && s.t > 0.3 && s.t < lm.duration - 0.3);
      expect(playing.length).toBeGreaterThan(30);
      // The audio clock ran through the laugh (frames are sparse on a loaded machine).
      expect(Math.max(...lm.samples.map((s) => s.t))).toBeGreaterThan(0.8 * lm.duration);
      // Head pitch on screen (our character: rest = identity, Euler YXZ) against the synthesized
      // curve at the audio clock's time: the same, so the motion follows the sound.
      const pitchOf = ([x, y, z, w]: number[]) => {
        const m23 = 2 * (y * z - w * x);
        return (-Math.asin(Math.max(-1, Math.min(1, m23))) * 180) / Math.PI;
      };
      const shown = playing.map((s) => pitchOf(s.head));
      const wanted = playing.map((s) => lm.head[Math.min(lm.head.length - 1, Math.round(s.t * lm.fps))]);
      const range = Math.max(...shown) - Math.min(...shown);
      expect(range).toBeGreaterThan(1);
      const err = shown.map((v, i) => Math.abs(v - wanted[i])).sort((a, b) => a - b);
      expect(err[Math.floor(err.length / 2)]).toBeLessThan(0.1 * range + 0.2);
      // The user's idle clip kept playing on the same mixer.
      const yaw = lm.samples.map((s) => s.hips[1]);
      expect(Math.max(...yaw) - Math.min(...yaw)).toBeGreaterThan(0.02);

      // Live from the microphone: a few windows in, the head moves.
      await timed('microphone', async () => {
        await p.evaluate(() => (globalThis as unknown as { startMic: () => Promise<void> }).startMic());
        await p.waitForFunction(
          () => ((globalThis as { mic?: { mic: { windows: number } } }).mic?.mic.windows ?? 0) >= 4,
          null,
          { timeout: 30_000 },
        );
      });
      const mic = (await p.evaluate(() => {
        const g = globalThis as unknown as {
          mic: { mic: { windows: number; latency: number; stop(): void }; pitches: number[] };
          micError?: string;
        };
        g.mic.mic.stop();
        return {
          windows: g.mic.mic.windows,
          latency: g.mic.mic.latency,
          pitches: g.mic.pitches,
          error: g.micError,
        };
      })) as { windows: number; latency: number; pitches: number[]; error?: string };
      expect(mic.error).toBeUndefined();
      expect(Math.max(...mic.pitches) - Math.min(...mic.pitches)).toBeGreaterThan(0.5);
      console.log(`microphone: ${mic.windows} windows, ${mic.latency.toFixed(2)} s behind the sound`);
    } finally {
      await browser.close();
      server.kill('SIGTERM');
    }
  });

  it('entry points, as a bundler includes them: the core pulls in neither three.js nor onnxruntime', async () => {
    const dir = path.join(webProject, 'sizes');
    mkdirSync(dir);
    const entries = { core: 'laughmotion', three: 'laughmotion/three', synthOnly: 'laughmotion' };
    writeFileSync(path.join(dir, 'core.js'), "import * as m from 'laughmotion';\nglobalThis.m = m;\n");
    writeFileSync(path.join(dir, 'three.js'), "import * as m from 'laughmotion/three';\nglobalThis.m = m;\n");
    writeFileSync(
      path.join(dir, 'synthOnly.js'),
      "import { parseBundle, synthesize } from 'laughmotion';\nglobalThis.m = { parseBundle, synthesize };\n",
    );
    writeFileSync(
      path.join(dir, 'vite.config.js'),
      `export default { logLevel: 'error', build: { manifest: true, outDir: 'out', rolldownOptions: { input: ${JSON.stringify(
        Object.fromEntries(Object.keys(entries).map((k) => [k, `${k}.js`])),
      )} } } };`,
    );
    await timed('vite sizes', () =>
      run(path.join(webProject, 'node_modules/.bin/vite'), ['build'], { cwd: dir }),
    );
    const manifest = JSON.parse(readFileSync(path.join(dir, 'out/.vite/manifest.json'), 'utf8')) as Record<
      string,
      { file: string; imports?: string[]; dynamicImports?: string[]; isEntry?: boolean }
    >;
    const gz = (f: string) => gzipSync(readFileSync(path.join(dir, 'out', f))).length;
    const report: string[] = [];
    const initialCode: Record<string, string> = {};
    const initialFiles: Record<string, string[]> = {};
    for (const name of Object.keys(entries)) {
      const seen = new Set<string>();
      const walk = (key: string) => {
        if (seen.has(key)) return;
        seen.add(key);
        for (const i of manifest[key].imports ?? []) walk(i);
      };
      walk(`${name}.js`);
      const lazy = new Set<string>();
      for (const k of seen) for (const d of manifest[k].dynamicImports ?? []) if (!seen.has(d)) lazy.add(d);
      const files = [...seen].map((k) => manifest[k].file);
      initialFiles[name] = files;
      initialCode[name] = files.map((f) => readFileSync(path.join(dir, 'out', f), 'utf8')).join('\n');
      const initial = files.reduce((a, f) => a + gz(f), 0);
      const lazyKb = [...lazy].map(
        (k) => `${path.basename(manifest[k].file)} ${(gz(manifest[k].file) / 1024).toFixed(1)}`,
      );
      report.push(
        `${name}: ${(initial / 1024).toFixed(1)} kB gzip initial; lazy: ${lazyKb.join(', ') || 'none'}`,
      );
    }
    console.log(`entry points (gzip kB):\n  ${report.join('\n  ')}`);
    // three.js by its classes, onnxruntime by its own files (the core only names it in messages).
    const pulls = (name: string) => ({
      three: /THREE\.(PropertyBinding|AnimationMixer|KeyframeTrack)/.test(initialCode[name]),
      onnxruntime:
        /ort-wasm-simd-threaded/.test(initialCode[name]) ||
        initialFiles[name].some((f) => /(^|\/)ort[.-]/.test(f)),
    });
    expect(pulls('core')).toEqual({ three: false, onnxruntime: false });
    expect(pulls('synthOnly')).toEqual({ three: false, onnxruntime: false });
    expect(pulls('three')).toEqual({ three: true, onnxruntime: false });
  });
});
