import * as THREE from 'three';
import type { AudioFeatures, Motion } from '../core/types.ts';
import type { FaceTrack } from '../face/face-shapes.ts';
import { buildCharacter, type Character, PALETTES } from '../render/character.ts';
import { buildLaughClip } from '../render/clip.ts';
import { type FaceReport, faceReport, StandingAvatar } from '../render/avatar.ts';
import { type Rig, type RigOptions, rigFromObject } from '../render/rig.ts';
import { softwareRenderer } from '../render/gl-probe.ts';
import { Stage } from '../render/stage.ts';

/** One or two laughing figures on the stage: our characters, or a user's avatar in the first slot. */
export interface Take {
  label: string;
  motion: Motion;
  face: FaceTrack | null;
  /** The audio energy the shoulders shrug with (the take's analysis). */
  features?: AudioFeatures | null;
  /** Gain on the rule-driven shoulders and arms (1 = as the rules say). */
  expressiveness?: number;
}

export interface Avatar {
  root: THREE.Object3D;
  rig: Rig;
  /** How it stands: detected facing, the turn, arms relaxed (src/render/avatar.ts). */
  standing: StandingAvatar;
  /** Which of its expressions the laugh drives. */
  face: FaceReport;
  /** Called every frame (e.g. VRM expression/spring updates). */
  update?: (dt: number) => void;
  name: string;
}

interface Slot {
  root: THREE.Object3D;
  rig: Rig;
  mixer: THREE.AnimationMixer;
  clip: THREE.AnimationClip | null;
  update?: (dt: number) => void;
}

export class SceneView {
  readonly stage: Stage;
  /** Our figures; the second (side by side) is built when first needed, off the first frame's path. */
  readonly characters: Character[];
  private avatar: Avatar | null = null;
  private slots: Slot[] = [];
  private lastTakes: Take[] = [];

  /** The software rasterizer WebGL draws with, if any (then without multisampling). */
  readonly software: string | null;

  constructor(canvas: HTMLCanvasElement) {
    this.software = softwareRenderer();
    this.stage = new Stage(canvas, { preserveDrawingBuffer: true, antialias: !this.software });
    this.characters = [buildCharacter(PALETTES.teal)];
    this.setTakes([]);
  }

  setAvatar(avatar: Avatar | null): void {
    this.avatar = avatar;
    this.setTakes(this.lastTakes);
  }

  /** Turns the avatar (radians about +Y from as loaded, or 'auto' = the detected facing). */
  setAvatarYaw(yaw: number | 'auto'): void {
    if (!this.avatar) return;
    for (const s of this.slots) s.mixer.stopAllAction();
    this.avatar.rig = this.avatar.standing.setYaw(yaw);
    this.setTakes(this.lastTakes);
  }

  get currentAvatar(): Avatar | null {
    return this.avatar;
  }

  get avatarName(): string | null {
    return this.avatar?.name ?? null;
  }

  /** Builds one clip per take and shows one figure per take (at least one). */
  setTakes(takes: Take[]): void {
    this.lastTakes = takes;
    for (const s of this.slots) s.mixer.stopAllAction();
    const count = Math.max(1, Math.min(2, takes.length));
    const roots: THREE.Object3D[] = [];
    const pivots: (number | undefined)[] = [];
    this.slots = [];
    if (count > 1 && this.characters.length < 2) this.characters.push(buildCharacter(PALETTES.plum));
    for (let i = 0; i < count; i++) {
      const useAvatar = i === 0 && this.avatar;
      const root = useAvatar ? this.avatar!.root : this.characters[i].root;
      const rig = useAvatar ? this.avatar!.rig : rigFromObject(this.characters[i].root);
      // Back to the rest pose before a new clip binds (bindings capture the original state).
      this.resetPose(rig);
      const mixer = new THREE.AnimationMixer(root);
      let clip: THREE.AnimationClip | null = null;
      const take = takes[i];
      if (take) {
        clip = buildLaughClip(take.motion, take.face, rig, {
          name: take.label,
          fps: 60,
          energy: take.features ?? null,
          expressiveness: take.expressiveness ?? 1,
        });
        mixer.clipAction(clip).play();
      }
      this.slots.push({ root, rig, mixer, clip, update: useAvatar ? this.avatar!.update : undefined });
      roots.push(root);
      root.updateMatrixWorld(true);
      pivots.push(rig.bones.torso?.bone.getWorldPosition(new THREE.Vector3()).y);
    }
    this.stage.setCharacters(roots, pivots);
  }

  private resetPose(rig: Rig): void {
    for (const rb of Object.values(rig.bones)) rb?.bone.quaternion.copy(rb.rest);
  }

  get mixers(): THREE.AnimationMixer[] {
    return this.slots.map((s) => s.mixer);
  }

  /** The first figure and its clip (for glTF export). */
  primary(): { root: THREE.Object3D; clip: THREE.AnimationClip | null } {
    return { root: this.slots[0].root, clip: this.slots[0].clip };
  }

  rigs(): Rig[] {
    return this.slots.map((s) => s.rig);
  }

  /** The largest turn (degrees) of the first figure's bones away from their rest pose. */
  poseOffsetDeg(): number {
    let max = 0;
    for (const rb of Object.values(this.slots[0]?.rig.bones ?? {}))
      if (rb) max = Math.max(max, rb.bone.quaternion.angleTo(rb.rest));
    return (max * 180) / Math.PI;
  }

  frame(dt: number): void {
    for (const s of this.slots) s.update?.(dt);
    this.stage.render();
  }
}

/**
 * Loads a glTF/GLB (or VRM) avatar and stands it on our stage (src/render/avatar.ts, shared with
 * laughmotion/three): turned to face the camera, arms relaxed, 1.75 m tall, its rig and face found.
 */
export async function loadAvatar(
  bytes: ArrayBuffer,
  name: string,
  options: RigOptions = {},
): Promise<Avatar> {
  const [{ GLTFLoader }, vrmLib] = await Promise.all([
    import('three/examples/jsm/loaders/GLTFLoader.js'),
    import('@pixiv/three-vrm'),
  ]);
  const loader = new GLTFLoader();
  loader.register((parser) => new vrmLib.VRMLoaderPlugin(parser));
  const gltf = await loader.parseAsync(bytes, '');
  const vrm = gltf.userData.vrm as import('@pixiv/three-vrm').VRM | undefined;
  const model = vrm ? vrm.scene : gltf.scene;
  if (vrm) vrmLib.VRMUtils.rotateVRM0(vrm);
  model.traverse((o) => {
    o.castShadow = true;
    (o as THREE.Mesh).frustumCulled = false;
  });
  const standing = new StandingAvatar(model, { ...options, vrm: vrm ?? null });
  standing.root.name = `avatar-${name}`;
  const rig = standing.rig;
  if (!rig.bones.head && !rig.bones.torso)
    throw new Error(`${name}: no head or spine bone found (give a mapping, e.g. head=Bone_12)`);
  const vrmExpressions = vrm?.expressionManager?.expressions.map((e) => e.expressionName) ?? [];
  return {
    root: standing.root,
    rig,
    name,
    standing,
    face: faceReport(standing.root, rig, vrmExpressions),
    update: vrm ? (dt) => vrm.update(dt) : undefined,
  };
}
