import { describeAvatar, detectedFacingLabel, facingChoice, parseAvatarMap } from './avatar-panel.ts';
import { ui } from './page-dom.ts';
import { view } from './page-state.ts';
import { loadAvatar } from './scene-view.ts';
import { busy, guard, say } from './status-notes.ts';
import { showTakes } from './takes.ts';

// The avatar controls: a visitor's GLB/glTF/VRM in the first slot, its mapping, Facing and Reset.

export function installAvatarControls(): void {
  ui.avatar.addEventListener(
    'change',
    guard(async () => {
      const f = ui.avatar.files?.[0];
      if (!f) return;
      const { unknown, ...options } = parseAvatarMap(ui.avatarMap.value);
      const avatar = await busy('loading avatar', async () =>
        loadAvatar(await f.arrayBuffer(), f.name, options),
      );
      view.setAvatar(avatar);
      ui.avatarFacing.disabled = false;
      ui.avatarFacing.options[0].textContent = detectedFacingLabel(avatar);
      ui.avatarFacing.value = 'auto';
      showTakes();
      showAvatar(f.name, unknown);
    }),
  );
  ui.avatarFacing.addEventListener('change', () => {
    view.setAvatarYaw(facingChoice(ui.avatarFacing.value));
    showTakes();
    showAvatar(view.avatarName ?? 'avatar');
  });
  ui.avatarReset.addEventListener('click', () => {
    // The file box no longer holds what is shown (and the same file can be chosen again).
    ui.avatar.value = '';
    view.setAvatar(null);
    ui.avatarFacing.disabled = true;
    ui.avatarNote.textContent = '';
    showTakes();
    say('Back to our character.');
  });
}

/** The status and the note under the avatar controls: how it stands, what the laugh drives. */
function showAvatar(name: string, unknown: string[] = []): void {
  const a = view.currentAvatar;
  if (!a) return;
  const d = describeAvatar(a);
  const ignored = unknown.length ? `; not a bone role or face shape, ignored: ${unknown.join(', ')}` : '';
  ui.avatarNote.textContent = `${d.pose}. ${d.face}${ignored}.`;
  say(`${name}: ${d.pose}; ${d.bones}; ${d.face}.`);
}
