import { Greeting } from './greeting.ts';
import { ui } from './page-dom.ts';
import { player, state } from './page-state.ts';
import { guard } from './status-notes.ts';

/** The transport: the greeting, play/pause, loop, the scrubber and the time shown beside it. */
export const greeting = new Greeting(
  player,
  ui.greetSound,
  () => ui.loop.checked,
  () => setPlayButton(player.isPlaying && !greeting.active),
);

export function updateTime(t: number): void {
  ui.time.value = `${t.toFixed(2)} / ${player.duration.toFixed(2)} s`;
  if (document.activeElement !== ui.scrub) ui.scrub.value = String(t);
  state.plots?.setTime(t);
}
export function setPlayButton(on: boolean): void {
  ui.play.setAttribute('aria-pressed', String(on));
  ui.play.textContent = on ? '❚❚ Pause' : greeting.active ? '▶ Play with sound' : '▶ Play';
}

/** Play/pause, loop, the scrubber and the space key. */
export function installTransport(): void {
  player.onTime = updateTime;
  player.onEnded = () => setPlayButton(false);
  ui.play.addEventListener(
    'click',
    guard(async () => {
      // During the muted greeting Play means: hear it.
      if (greeting.active) {
        await greeting.withSound();
        setPlayButton(player.isPlaying);
      } else if (player.isPlaying) {
        player.pause();
        setPlayButton(false);
      } else {
        await player.play();
        setPlayButton(player.isPlaying);
      }
    }),
  );
  ui.loop.addEventListener('change', () => player.setLoop(ui.loop.checked));
  ui.scrub.addEventListener('input', () => player.seek(Number(ui.scrub.value)));
  window.addEventListener('keydown', (e) => {
    const tag = (e.target as HTMLElement).tagName;
    if (e.key === ' ' && !['INPUT', 'SELECT', 'BUTTON', 'TEXTAREA'].includes(tag)) {
      e.preventDefault();
      ui.play.click();
    }
  });
}
