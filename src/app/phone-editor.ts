/**
 * The phone editor on the page's phone plot: click a phone to select it, drag a boundary to move
 * it, relabel the phone and its intensity, split it, play the selection, undo; then re-synthesize
 * the motion from the corrected phones and export them as a TextGrid (for Praat, or to fine-tune
 * `npm run train:phones` on one's own voice: src/transcription/README.md).
 * The edits themselves are phone-edits.ts; the page wires it with a few hooks (mountPhoneEditor).
 */
import type uPlot from 'uplot';
import './phone-editor.css';
import { PHONES, type Phone } from '../core/phonemes.ts';
import type { PhoneSegment } from '../core/types.ts';
import type { AudioClockedPlayer } from '../render/audio-clocked-player.ts';
import { EditHistory, moveBoundary, nearestBoundary, phoneAt, relabel, splitPhone } from './phone-edits.ts';
import type { Plots } from './plots.ts';

export interface PhoneEditorHooks {
  /** The phones being shown (null before any sound). */
  phones(): PhoneSegment[] | null;
  /** Stores edited phones (the page's analysis), without re-synthesizing. */
  setPhones(phones: PhoneSegment[]): void;
  /** Re-synthesizes the motion from the stored phones. */
  resynthesize(): Promise<void>;
  /** Downloads the stored phones as a TextGrid. */
  exportTextGrid(): void;
  player: AudioClockedPlayer;
  /** Told when the editor starts or stops playback (the page's Play button). */
  onPlayState?(playing: boolean): void;
}

/** How near (px) a pointer must be to a boundary to grab it. */
const GRAB_PX = 6;

const PHONE_NAMES: Record<Phone, string> = {
  sil: 'sil (silence)',
  ne: 'ne (nareal fricative)',
  click: 'click',
  nasal: 'nasal',
  plosive: 'plosive',
  fricative: 'fricative (h)',
  ic: 'ic [ɪ]',
  e: 'e',
  o: 'o',
  grunt: 'grunt',
  cackle: 'cackle',
  a: 'a',
};

export class PhoneEditor {
  private selected = -1;
  private history = new EditHistory();
  /** The phone list this editor last saw or wrote: another one means a new sound. */
  private known: PhoneSegment[] | null = null;
  private edits = 0;
  private plot: uPlot | null = null;
  private readonly label: HTMLSelectElement;
  private readonly intensity: HTMLSelectElement;
  private readonly info: HTMLElement;
  private readonly buttons: Record<'split' | 'play' | 'undo' | 'apply' | 'export', HTMLButtonElement>;

  constructor(
    root: HTMLElement,
    private readonly plots: Plots,
    private readonly hooks: PhoneEditorHooks,
  ) {
    root.classList.add('phone-editor');
    const title = document.createElement('h3');
    title.textContent = 'Correct the phones';
    this.info = document.createElement('p');
    this.info.className = 'note';
    this.info.id = 'pe-info';
    this.label = document.createElement('select');
    this.label.id = 'pe-label';
    this.label.append(
      ...PHONES.map((p) => {
        const o = document.createElement('option');
        o.value = p;
        o.textContent = PHONE_NAMES[p];
        return o;
      }),
    );
    this.intensity = document.createElement('select');
    this.intensity.id = 'pe-intensity';
    for (const v of ['low', 'high']) {
      const o = document.createElement('option');
      o.value = v;
      o.textContent = v;
      this.intensity.append(o);
    }
    const labelled = (text: string, el: HTMLElement) => {
      const l = document.createElement('label');
      l.append(`${text} `, el);
      return l;
    };
    const button = (id: string, text: string, title: string) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.id = id;
      b.textContent = text;
      b.title = title;
      return b;
    };
    this.buttons = {
      split: button('pe-split', 'Split', 'Split the selected phone at the playhead (or in half)'),
      play: button('pe-play', 'Play selection', 'Play the selected phone'),
      undo: button('pe-undo', 'Undo', 'Undo the last edit (Ctrl+Z)'),
      apply: button(
        'pe-apply',
        'Re-synthesize motion',
        'Synthesize the motion again from the corrected phones',
      ),
      export: button('pe-export', 'Export TextGrid', 'Download the corrected phones as a Praat TextGrid'),
    };
    const row = document.createElement('div');
    row.className = 'phone-editor-row';
    row.append(
      labelled('Phone', this.label),
      labelled('Intensity', this.intensity),
      this.buttons.split,
      this.buttons.play,
      this.buttons.undo,
      this.buttons.apply,
      this.buttons.export,
    );
    root.replaceChildren(title, this.info, row);

    this.label.addEventListener('change', () => this.relabelSelected());
    this.intensity.addEventListener('change', () => this.relabelSelected());
    this.buttons.split.addEventListener('click', () => this.splitSelected());
    this.buttons.play.addEventListener('click', () => void this.playSelected());
    this.buttons.undo.addEventListener('click', () => this.undo());
    this.buttons.apply.addEventListener('click', () => void this.apply());
    this.buttons.export.addEventListener('click', () => this.hooks.exportTextGrid());
    root.addEventListener('keydown', (e) => {
      if ((e.ctrlKey || e.metaKey) && e.key === 'z') {
        e.preventDefault();
        this.undo();
      }
    });
    this.plots.onPhonePlot = (u) => this.attach(u);
    this.refresh();
  }

  /** Number of edits since the last re-synthesis (0 = the motion matches the phones). */
  get pendingEdits(): number {
    return this.edits;
  }

  private current(): PhoneSegment[] | null {
    const p = this.hooks.phones();
    if (p !== this.known) {
      // A new sound (or new phones from elsewhere): its own history.
      this.known = p;
      this.history.clear();
      this.selected = -1;
      this.edits = 0;
    }
    return p;
  }

  private commit(next: PhoneSegment[], before: PhoneSegment[]): void {
    this.history.push(before);
    this.store(next);
    this.edits++;
  }

  private store(next: PhoneSegment[]): void {
    this.known = next;
    this.hooks.setPhones(next);
    this.plots.updatePhones(next);
    this.refresh();
  }

  /** Page coordinates of time t on the phone plot, mid-height (for tests and tours). */
  pointOf(t: number): { x: number; y: number } | null {
    const u = this.plot;
    if (!u) return null;
    const r = u.over.getBoundingClientRect();
    return { x: r.left + u.valToPos(t, 'x'), y: r.top + r.height / 2 };
  }

  /** Wires the pointer to a (re)built phone plot. */
  attach(u: uPlot): void {
    this.plot = u;
    this.current();
    this.refresh();
    const over = u.over;
    const timeAt = (e: PointerEvent) => u.posToVal(e.clientX - over.getBoundingClientRect().left, 'x');
    let drag: { index: number; before: PhoneSegment[]; moved: boolean } | null = null;
    // A boundary is grabbed within GRAB_PX, but never from the middle third of a narrow phone.
    const grab = (phones: PhoneSegment[], t: number) => {
      const p = phones[phoneAt(phones, t)];
      const px = Math.abs(u.posToVal(GRAB_PX, 'x') - u.posToVal(0, 'x'));
      return nearestBoundary(phones, t, Math.min(px, (p.end - p.start) / 3));
    };
    over.style.cursor = 'pointer';
    over.addEventListener('pointermove', (e) => {
      const phones = this.current();
      if (!phones) return;
      if (drag) {
        const next = moveBoundary(drag.before, drag.index, timeAt(e));
        drag.moved = true;
        this.known = next;
        this.hooks.setPhones(next);
        this.plots.updatePhones(next);
        return;
      }
      over.style.cursor = grab(phones, timeAt(e)) > 0 ? 'ew-resize' : 'pointer';
    });
    over.addEventListener('pointerdown', (e) => {
      const phones = this.current();
      if (!phones || phones.length === 0) return;
      const t = timeAt(e);
      const b = grab(phones, t);
      if (b > 0) {
        drag = { index: b, before: phones.map((p) => ({ ...p })), moved: false };
        over.setPointerCapture(e.pointerId);
      } else {
        this.selected = phoneAt(phones, t);
        this.refresh();
      }
    });
    const endDrag = () => {
      if (!drag) return;
      const d = drag;
      drag = null;
      const phones = this.current();
      if (d.moved && phones) {
        this.history.push(d.before);
        this.edits++;
        this.refresh();
        // The click that ends a drag must not also seek the player.
        over.addEventListener('click', (c) => c.stopImmediatePropagation(), { capture: true, once: true });
      }
    };
    over.addEventListener('pointerup', endDrag);
    over.addEventListener('pointercancel', endDrag);
  }

  private relabelSelected(): void {
    const phones = this.current();
    if (!phones || this.selected < 0) return;
    const p = phones[this.selected];
    const label = this.label.value as Phone;
    const intensity = this.intensity.value as 'low' | 'high';
    const mid = (p.start + p.end) / 2;
    const next = relabel(phones, this.selected, label, intensity);
    this.commit(next, phones);
    this.selected = phoneAt(next, mid);
    this.refresh();
  }

  private splitSelected(): void {
    const phones = this.current();
    if (!phones || this.selected < 0) return;
    const p = phones[this.selected];
    const t = this.hooks.player.time;
    const at = t > p.start && t < p.end ? t : (p.start + p.end) / 2;
    const next = splitPhone(phones, this.selected, at);
    if (next.length === phones.length) return;
    this.commit(next, phones);
    this.refresh();
  }

  private undo(): void {
    this.current();
    const prev = this.history.undo();
    if (!prev) return;
    this.store(prev);
    this.edits = Math.max(0, this.edits - 1);
    if (this.selected >= prev.length) this.selected = -1;
    this.refresh();
  }

  private async playSelected(): Promise<void> {
    const phones = this.current();
    if (!phones || this.selected < 0) return;
    const { start, end } = phones[this.selected];
    const player = this.hooks.player;
    player.seek(start);
    await player.play();
    this.hooks.onPlayState?.(player.isPlaying);
    const stop = () => {
      if (!player.isPlaying) return;
      if (player.time >= end) {
        player.pause();
        this.hooks.onPlayState?.(false);
      } else requestAnimationFrame(stop);
    };
    requestAnimationFrame(stop);
  }

  private async apply(): Promise<void> {
    this.buttons.apply.disabled = true;
    try {
      await this.hooks.resynthesize();
      this.edits = 0;
    } finally {
      this.buttons.apply.disabled = false;
      this.refresh();
    }
  }

  private refresh(): void {
    const phones = this.hooks.phones();
    const p = phones && this.selected >= 0 ? phones[this.selected] : undefined;
    this.plots.setPhoneSelection(p ? { start: p.start, end: p.end } : null);
    const none = !p;
    this.label.disabled = none;
    this.intensity.disabled = none || p?.label === 'sil';
    this.buttons.split.disabled = none;
    this.buttons.play.disabled = none;
    this.buttons.undo.disabled = this.history.size === 0;
    this.buttons.export.disabled = !phones || phones.length === 0;
    if (p) {
      this.label.value = p.label;
      this.intensity.value = p.intensity ?? 'low';
    }
    const pending = this.edits > 0 ? ` ${this.edits} edit(s) not yet in the motion: Re-synthesize.` : '';
    this.info.textContent = p
      ? `Selected: ${p.label}${p.intensity ? ` (${p.intensity})` : ''}, ${p.start.toFixed(3)}-${p.end.toFixed(3)} s.${pending}`
      : `Click a phone on the phone plot to select it; drag a boundary to move it.${pending}`;
  }
}

export function mountPhoneEditor(root: HTMLElement, plots: Plots, hooks: PhoneEditorHooks): PhoneEditor {
  return new PhoneEditor(root, plots, hooks);
}
