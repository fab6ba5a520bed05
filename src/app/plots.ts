import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import type { Phone } from '../core/phonemes.ts';
import { STREAMS } from '../core/streams.ts';
import type { AudioFeatures, Motion, PhoneSegment } from '../core/types.ts';

/**
 * The plots under the character: the 6 angle curves (one or two takes), pitch and energy, and the
 * phone timeline with intensities, all on one time axis with a playhead; clicking seeks.
 */
const PHONE_COLORS: Record<Phone, string> = {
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

/** The phone classes' names (../shared/laughter-facts.md, after Urbain et al. 2013) for the legend and hover. */
export const PHONE_NAMES: Record<Phone, string> = {
  sil: 'silence',
  ne: 'nareal fricative (through the nose)',
  click: 'click',
  nasal: 'nasal sound, hum',
  plosive: 'plosive',
  fricative: 'h-like fricative',
  ic: 'vowel [ɪ]',
  e: 'vowel [e]',
  o: 'vowel [o]',
  grunt: 'grunt',
  cackle: 'cackle',
  a: 'vowel [a]',
};
/** The narrowest view the zoom allows (s). */
const MIN_VIEW = 0.25;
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
  private duration = 0.1;
  /** The shown time range, shared by every plot; null = the whole take. */
  private view: [number, number] | null = null;
  private lastTime = Number.NaN;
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
    this.duration = dur;
    this.view = null;
    this.container.append(this.toolbar());
    const xScale = { time: false, range: (): [number, number] => this.range() };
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
    const timeSeries: uPlot.Series = {
      label: 'time',
      value: (_u, v) => (v == null ? '–' : `${v.toFixed(2)} s`),
    };
    const series: uPlot.Series[] = [timeSeries];
    const cols: (Float64Array | (number | null)[])[] = [t];
    data.takes.forEach((take, ti) => {
      STREAMS.forEach((name, s) => {
        const src = take.motion.streams[s];
        const v = new Float64Array(n);
        for (let k = 0; k < n; k++)
          v[k] = src[Math.min(src.length - 1, Math.round((k / fpsPlot) * take.motion.fps))] ?? 0;
        cols.push(v);
        series.push({
          label: `${data.takes.length > 1 ? `${take.label} ${ti === 0 ? '(solid)' : '(dashed)'}: ` : ''}${name.replace('_', ' ')}`,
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
          // Values at the pointer; the marker is dashed like the second take's lines.
          legend: {
            show: true,
            live: true,
            markers: { dash: (u: uPlot, i: number) => (u.series[i].dash ? 'dashed' : 'solid') },
          },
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
            timeSeries,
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
          legend: { show: true, live: true },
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
    this.attachPhoneHover(this.phonePlot);
    this.container.append(this.phoneLegend());
    this.onPhonePlot?.(this.phonePlot);
  }

  /** The shown range: the zoomed view, or the whole take. */
  private range(): [number, number] {
    return this.view ?? [0, this.duration];
  }

  /** Shows [t0, t1] (clamped to the take, at least MIN_VIEW wide) on every plot. */
  setView(t0: number, t1: number): void {
    const d = this.duration;
    const w = Math.min(d, Math.max(MIN_VIEW, t1 - t0));
    const a = Math.min(Math.max(0, t0), d - w);
    this.view = w >= d ? null : [a, a + w];
    const [min, max] = this.range();
    for (const u of this.plots) u.setScale('x', { min, max });
    this.container.classList.toggle('zoomed', this.view !== null);
  }

  /** Zooms by `factor` (< 1 = in) about time `at` (default the view's centre). */
  zoom(factor: number, at?: number): void {
    const [a, b] = this.range();
    const c = at ?? (a + b) / 2;
    this.setView(c - (c - a) * factor, c + (b - c) * factor);
  }

  get shown(): [number, number] {
    return this.range();
  }

  private toolbar(): HTMLElement {
    const bar = document.createElement('div');
    bar.className = 'plot-tools';
    const button = (text: string, label: string, fn: () => void) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = text;
      b.setAttribute('aria-label', label);
      b.addEventListener('click', fn);
      return b;
    };
    const hint = document.createElement('span');
    hint.className = 'note';
    hint.textContent = 'Wheel over a plot to zoom, drag to pan; the view follows the playhead.';
    bar.append(
      button('+', 'Zoom in', () => this.zoom(0.5)),
      button('−', 'Zoom out', () => this.zoom(2)),
      button('Whole take', 'Show the whole take', () => this.setView(0, this.duration)),
      hint,
    );
    return bar;
  }

  /** The colours of the phones in this take, with their names. */
  private phoneLegend(): HTMLElement {
    const legend = document.createElement('ul');
    legend.className = 'phone-legend';
    legend.setAttribute('aria-label', 'Phone colours');
    const present = new Set(this.phones.map((p) => p.label));
    for (const [phone, name] of Object.entries(PHONE_NAMES) as [Phone, string][]) {
      if (!present.has(phone)) continue;
      const li = document.createElement('li');
      const sw = document.createElement('span');
      sw.className = 'swatch';
      sw.style.background = PHONE_COLORS[phone];
      li.append(sw, `${phone === 'fricative' ? 'h' : phone}: ${name}`);
      legend.append(li);
    }
    return legend;
  }

  /** Hovering the phone timeline names the phone under the pointer, its intensity and its time. */
  private attachPhoneHover(u: uPlot): void {
    const tip = document.createElement('div');
    tip.className = 'phone-tip';
    tip.hidden = true;
    u.over.append(tip);
    u.over.addEventListener('pointermove', (e) => {
      const x = e.clientX - u.over.getBoundingClientRect().left;
      const t = u.posToVal(x, 'x');
      const p = this.phones.find((q) => t >= q.start && t < q.end);
      tip.hidden = !p;
      if (!p) return;
      const intensity = p.label === 'sil' ? '' : `, ${p.intensity} intensity`;
      tip.textContent = `${PHONE_NAMES[p.label]}${intensity} · ${p.start.toFixed(2)}–${p.end.toFixed(2)} s`;
      tip.style.left = `${Math.max(0, Math.min(x - 60, u.over.clientWidth - 200))}px`;
    });
    u.over.addEventListener('pointerleave', () => {
      tip.hidden = true;
    });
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
    // Wheel: zoom about the pointer (shift or a sideways wheel pans); a drag pans, a click seeks.
    u.over.addEventListener(
      'wheel',
      (e) => {
        e.preventDefault();
        const x = e.clientX - u.over.getBoundingClientRect().left;
        const [a, b] = this.range();
        const dx = e.shiftKey ? e.deltaY : e.deltaX;
        if (Math.abs(dx) > Math.abs(e.deltaY) || e.shiftKey) {
          const dt = (dx / Math.max(1, u.over.clientWidth)) * (b - a);
          this.setView(a + dt, b + dt);
        } else this.zoom(e.deltaY > 0 ? 1.25 : 0.8, u.posToVal(x, 'x'));
      },
      { passive: false },
    );
    let drag: { x: number; view: [number, number]; moved: boolean } | null = null;
    u.over.addEventListener('pointerdown', (e) => {
      // The phone plot's pointer belongs to the phone editor (boundaries are dragged there).
      if (u === this.phonePlot || e.button !== 0) return;
      drag = { x: e.clientX, view: this.range(), moved: false };
    });
    u.over.addEventListener('pointermove', (e) => {
      if (!drag || !(e.buttons & 1)) return;
      const dx = e.clientX - drag.x;
      if (Math.abs(dx) > 4) drag.moved = true;
      if (!drag.moved) return;
      const [a, b] = drag.view;
      const dt = (-dx / Math.max(1, u.over.clientWidth)) * (b - a);
      this.setView(a + dt, b + dt);
    });
    u.over.addEventListener('pointerup', () => {
      setTimeout(() => {
        drag = null;
      }, 0);
    });
    u.over.addEventListener('click', (e) => {
      if (drag?.moved) return;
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
    // Zoomed in, the view turns the page when the moving playhead leaves it (a still playhead
    // outside the view stays there, so the visitor can pan away from it).
    const moved = t !== this.lastTime;
    this.lastTime = t;
    if (this.view && moved) {
      const [a, b] = this.view;
      const w = b - a;
      if (t > b || t < a) this.setView(t - 0.1 * w, t + 0.9 * w);
    }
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
