import type { AudioClockedPlayer } from '../render/audio-clocked-player.ts';

/**
 * The page greets the visitor with a laugh: the first sample plays muted and looped as soon as it
 * is analysed (its recorded motion needs no model), while the models load, with a prompt to hear it.
 * Browsers keep sound off until a click, so the motion runs on the wall clock until then
 * (AudioClockedPlayer's muted play). Any playback choice of the visitor ends the greeting.
 */
export class Greeting {
  active = false;

  constructor(
    private readonly player: AudioClockedPlayer,
    private readonly prompt: HTMLButtonElement,
    /** The page's Loop setting, restored when the greeting ends. */
    private readonly loop: () => boolean,
    /** Called when the greeting starts or ends (e.g. to relabel the Play button). */
    private readonly onChange: () => void = () => {},
  ) {
    prompt.addEventListener('click', () => {
      void this.withSound();
    });
  }

  /** Starts the muted laugh; `prompt: false` leaves the prompt for showPrompt (its sound is not loaded yet). */
  async start(options: { prompt?: boolean } = {}): Promise<void> {
    this.active = true;
    this.prompt.hidden = options.prompt === false;
    this.player.setLoop(true);
    await this.player.play({ muted: true });
    this.onChange();
  }

  /** Shows the prompt for sound while the greeting plays. */
  showPrompt(): void {
    if (this.active) this.prompt.hidden = false;
  }

  /** The visitor asked for sound: the laugh again from its start, heard. */
  async withSound(): Promise<void> {
    this.end();
    this.player.pause();
    this.player.seek(0);
    await this.player.play();
  }

  /** Back to the page's own playback state (the player keeps playing only if asked to). */
  end(): void {
    if (!this.active) return;
    this.active = false;
    this.prompt.hidden = true;
    this.player.setLoop(this.loop());
    this.onChange();
  }
}
