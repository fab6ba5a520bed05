import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import type { Phone } from '../core/phonemes.ts';
import { STREAMS } from '../core/streams.ts';
import type { AudioFeatures, Motion, PhoneSegment } from '../core/types.ts';

/**
 * The plots under the character: the 6 angle curves (one or two takes), pitch and energy, and the
 * phone timeline with intensities, all on one time axis with a playhead; clicking seeks.
 */
export const PHONE_COLORS: Record<Phone, string> = {
  sil: '#d9d4ce',
  ne: '#9bb7d4',
  click: '#7f8c8d',
  nasal: '#8e7cc3',
  plosive: '#c27c5a',
  fricative: '#f2b880',
  ic: '#e0876a',
  e: '#d95d6b',
  o: '#b5427a',
  grunt: '#6d597a',
  cackle: '#e63946',
  a: '#c0392b',
};
const STREAM_COLORS = ['#1b7f79', '#2a6fba', '#7a4fb0', '#e07a1f', '#c8414b', '#8a6d1e'];
const AXIS_SIZE = 52;

export interface PlotData {
  duration: number;
  takes: { label: string; motion: Motion }[];
  features: AudioFeatures | null;
  phones: PhoneSegment[];
  /** Stretches (s) where the transcription was unsure: hatched over the phone timeline. */
  lowConfidence?: { start: number; end: number }[];
}

export class Plots {
  private plots: uPlot[] = [];
  private heads: HTMLDivElement[] = [];
  private phones: PhoneSegment[] = [];
  private lowConfidence: { start: number; end: number }[] = [];
  private phonePlot: uPlot | null = null;
  private phoneSelection: { start: number; end: number } | null = null;
  private container: HTMLElement;
  onSeek?: (t: number) => void;
  /** Called with the phone plot each time it is built (the phone editor attaches to it). */
  onPhonePlot?: (u: uPlot) => void;

  constructor(container: HTMLElement) {
    this.container = container;
  }

  private width(): number {
    return Math.max(240, Math.floor(this.container.clientWidth));
  }

  set(data: PlotData): void {
    for (const p of this.plots) p.destroy();
    this.plots = [];
    this.heads = [];
    this.phonePlot = null;
    this.container.replaceChildren();
    this.phones = data.phones;
    this.lowConfidence = data.lowConfidence ?? [];
    const dur = Math.max(0.1, data.duration);
    const xScale = { time: false, range: (): [number, number] => [0, dur] };
    const xAxis = {
      stroke: '#5b524b',
      grid: { stroke: '#eee5dc' },
      size: 28,
      values: (_u: uPlot, v: number[]) => v.map((x) => `${x.toFixed(1)} s`),
    };
    const yAxis = (label: string, side: 1 | 3 = 3, scale = 'y') => ({
      scale,
      side,
      label,
      labelSize: 14,
      size: AXIS_SIZE,
      stroke: '#5b524b',
      grid: { stroke: side === 3 ? '#eee5dc' : 'transparent' },
    });

    // 1. Angles: resampled to 50 fps for drawing.
    const fpsPlot = 50;
    const n = Math.max(2, Math.round(dur * fpsPlot));
    const t = Float64Array.from({ length: n }, (_, k) => k / fpsPlot);
    const series: uPlot.Series[] = [{}];
    const cols: (Float64Array | (number | null)[])[] = [t];
    data.takes.forEach((take, ti) => {
      STREAMS.forEach((name, s) => {
        const src = take.motion.streams[s];
        const v = new Float64Array(n);
        for (let k = 0; k < n; k++)
          v[k] = src[Math.min(src.length - 1, Math.round((k / fpsPlot) * take.motion.fps))] ?? 0;
        cols.push(v);
        series.push({
          label: `${data.takes.length > 1 ? `${take.label} ` : ''}${name.replace('_', ' ')}`,
          stroke: STREAM_COLORS[s],
          width: ti === 0 ? 1.6 : 1.2,
          dash: ti === 0 ? undefined : [5, 4],
          value: (_u, v) => (v == null ? '–' : `${v.toFixed(1)}°`),
        });
      });
    });
    if (data.takes.length > 0)
      this.add(
        'Head and torso angles (degrees)',
        {
          height: 170,
          scales: { x: xScale },
          axes: [xAxis, yAxis('degrees')],
          series,
          legend: { show: true, live: false },
        },
        cols as uPlot.AlignedData,
      );

    // 2. Pitch and energy at their own 125 fps grid (every other frame drawn).
    if (data.features) {
      const f = data.features;
      const step = 2;
      const m = Math.ceil(f.pitchHz.length / step);
      const ft = new Float64Array(m);
      const pitch: (number | null)[] = new Array(m);
      const energy = new Float64Array(m);
      for (let i = 0; i < m; i++) {
        const k = i * step;
        ft[i] = k / f.fps;
        const p = f.pitchHz[k];
        pitch[i] = p > 0 && Number.isFinite(p) ? p : null;
        energy[i] = Number.isFinite(f.energyDb[k]) ? Math.max(f.energyDb[k], 0) : 0;
      }
      this.add(
        'Pitch (Hz) and energy (dB)',
        {
          height: 130,
          scales: { x: xScale, hz: { auto: true }, db: { auto: true } },
          axes: [xAxis, yAxis('pitch Hz', 3, 'hz'), yAxis('energy dB', 1, 'db')],
          series: [
            {},
            {
              label: 'pitch',
              scale: 'hz',
              stroke: '#2a6fba',
              width: 1.6,
              spanGaps: false,
              value: (_u, v) => (v == null ? 'unvoiced' : `${v.toFixed(0)} Hz`),
            },
            {
              label: 'energy',
              scale: 'db',
              stroke: '#e07a1f',
              width: 1.2,
              fill: 'rgba(224,122,31,0.12)',
              value: (_u, v) => (v == null ? '–' : `${v.toFixed(0)} dB`),
            },
          ],
          legend: { show: true, live: false },
        },
        [ft, pitch, energy] as uPlot.AlignedData,
      );
    }

    // 3. Phone timeline: blocks drawn in a draw hook on the shared time axis.
    this.add(
      this.lowConfidence.length > 0
        ? 'Pseudo-phonemes (tall = high intensity; hatched = low confidence, worth a listen)'
        : 'Pseudo-phonemes (tall = high intensity)',
      {
        height: 86,
        scales: { x: xScale, y: { range: [0, 1] } },
        axes: [xAxis, { ...yAxis(''), values: () => [], grid: { show: false }, ticks: { show: false } }],
        series: [{}, { show: false }],
        legend: { show: false },
        hooks: { draw: [(u) => this.drawPhones(u)] },
      },
      [Float64Array.of(0, dur), Float64Array.of(0, 0)] as uPlot.AlignedData,
    );
    this.phonePlot = this.plots[this.plots.length - 1];
    this.onPhonePlot?.(this.phonePlot);
  }

  /** Redraws the phone plot with other phones (an edit), the rest unchanged. */
  updatePhones(phones: PhoneSegment[]): void {
    this.phones = phones;
    this.phonePlot?.redraw(false, false);
  }

  /** Outlines one stretch of the phone plot (the editor's selection), or none. */
  setPhoneSelection(sel: { start: number; end: number } | null): void {
    this.phoneSelection = sel;
    this.phonePlot?.redraw(false, false);
  }

  private add(title: string, opts: Omit<uPlot.Options, 'width' | 'title'>, data: uPlot.AlignedData): void {
    const wrap = document.createElement('figure');
    wrap.className = 'plot';
    const cap = document.createElement('figcaption');
    cap.textContent = title;
    wrap.append(cap);
    this.container.append(wrap);
    const u = new uPlot(
      { ...opts, width: this.width(), cursor: { drag: { x: false, y: false } } } as uPlot.Options,
      data,
      wrap,
    );
    const head = document.createElement('div');
    head.className = 'playhead';
    u.over.append(head);
    u.over.addEventListener('click', (e) => {
      const x = e.clientX - u.over.getBoundingClientRect().left;
      this.onSeek?.(u.posToVal(x, 'x'));
    });
    this.plots.push(u);
    this.heads.push(head);
  }

  private drawPhones(u: uPlot): void {
    const ctx = u.ctx;
    const top = u.bbox.top;
    const h = u.bbox.height;
    ctx.save();
    ctx.font = `${Math.round(11 * devicePixelRatio)}px system-ui, sans-serif`;
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    for (const p of this.phones) {
      const x0 = u.valToPos(p.start, 'x', true);
      const x1 = u.valToPos(p.end, 'x', true);
      const hh = p.label === 'sil' ? h * 0.18 : p.intensity === 'high' ? h * 0.9 : h * 0.5;
      ctx.fillStyle = PHONE_COLORS[p.label];
      ctx.globalAlpha = p.intensity === 'low' ? 0.7 : 1;
      ctx.fillRect(x0, top + h - hh, Math.max(1, x1 - x0 - 1), hh);
      ctx.globalAlpha = 1;
      const label = p.label === 'fricative' ? 'h' : p.label;
      if (p.label !== 'sil' && x1 - x0 > ctx.measureText(label).width + 4) {
        ctx.fillStyle = '#2b2420';
        ctx.fillText(label, (x0 + x1) / 2, top + h - hh / 2);
      }
    }
    // Low-confidence stretches: diagonal hatching and a bar along the top.
    ctx.strokeStyle = 'rgba(43,36,32,0.55)';
    ctx.fillStyle = 'rgba(43,36,32,0.7)';
    ctx.lineWidth = Math.max(1, devicePixelRatio);
    const step = 6 * devicePixelRatio;
    for (const s of this.lowConfidence) {
      const x0 = u.valToPos(s.start, 'x', true);
      const x1 = u.valToPos(s.end, 'x', true);
      ctx.fillRect(x0, top, Math.max(1, x1 - x0), 3 * devicePixelRatio);
      ctx.save();
      ctx.beginPath();
      ctx.rect(x0, top, x1 - x0, h);
      ctx.clip();
      ctx.beginPath();
      for (let x = x0 - h; x < x1; x += step) {
        ctx.moveTo(x, top + h);
        ctx.lineTo(x + h, top);
      }
      ctx.stroke();
      ctx.restore();
    }
    if (this.phoneSelection) {
      const x0 = u.valToPos(this.phoneSelection.start, 'x', true);
      const x1 = u.valToPos(this.phoneSelection.end, 'x', true);
      ctx.strokeStyle = '#1b7f79';
      ctx.lineWidth = 2 * devicePixelRatio;
      ctx.strokeRect(
        x0 + devicePixelRatio,
        top + devicePixelRatio,
        Math.max(2, x1 - x0 - 2 * devicePixelRatio),
        h - 2 * devicePixelRatio,
      );
    }
    ctx.restore();
  }

  /** Replaces the plots by a note (e.g. in live mode, where nothing is recorded to plot). */
  message(text: string): void {
    for (const p of this.plots) p.destroy();
    this.plots = [];
    this.phonePlot = null;
    this.heads = [];
    const note = document.createElement('p');
    note.className = 'note plots-note';
    note.textContent = text;
    this.container.replaceChildren(note);
  }

  setTime(t: number): void {
    this.plots.forEach((u, i) => {
      const x = u.valToPos(t, 'x');
      this.heads[i].style.transform = `translateX(${Math.round(x)}px)`;
    });
  }

  resize(): void {
    const w = this.width();
    for (const u of this.plots) u.setSize({ width: w, height: u.height });
  }
}
