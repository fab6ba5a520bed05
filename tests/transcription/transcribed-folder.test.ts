import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { FormatError } from '../../src/core/errors.ts';
import { writeLaughTextGrid } from '../../src/formats/laugh-textgrid.ts';
import { encodeWav } from '../../src/formats/wav.ts';
import { listTranscribed, readTranscribed } from '../../src/transcription/node/transcribed-folder.ts';

const dir = mkdtempSync(path.join(tmpdir(), 'laughmotion-transcribed-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('transcribed folders (fine-tuning data)', () => {
  it('pairs each recording with its TextGrid, no motion needed', async () => {
    mkdirSync(path.join(dir, 'me'));
    const x = Float32Array.from({ length: 16000 }, (_, i) => 0.1 * Math.sin(i / 5));
    const phones = [
      { label: 'sil' as const, intensity: null, start: 0, end: 0.4 },
      { label: 'a' as const, intensity: 'high' as const, start: 0.4, end: 1 },
    ];
    for (const id of ['laugh10', 'laugh2']) {
      writeFileSync(
        path.join(dir, 'me', `${id}.wav`),
        encodeWav({ sampleRate: 16000, channels: [x] }, { bitDepth: 16 }),
      );
      writeFileSync(path.join(dir, 'me', `${id}.TextGrid`), writeLaughTextGrid(phones, { xmax: 1 }));
    }
    const refs = await listTranscribed(dir);
    expect(refs.map((r) => r.id)).toEqual(['laugh2', 'laugh10']);
    const rec = await readTranscribed(refs[0]);
    expect(rec.subject).toBe('me');
    expect(rec.audio.sampleRate).toBe(16000);
    expect(rec.phones.map((p) => p.label)).toEqual(['sil', 'a']);
    writeFileSync(
      path.join(dir, 'me', 'lonely.wav'),
      encodeWav({ sampleRate: 16000, channels: [x] }, { bitDepth: 16 }),
    );
    await expect(listTranscribed(dir)).rejects.toThrow(FormatError);
    await expect(listTranscribed(dir)).rejects.toThrow(/me\/lonely\.wav/);
    await expect(listTranscribed(dir, ['you'])).rejects.toThrow(/you/);
  });
});
