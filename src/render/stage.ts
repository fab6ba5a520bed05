import * as THREE from 'three';
import type { QualityLevel } from './quality-governor.ts';

/**
 * The scene the characters laugh in: soft key/fill/rim lights, a hemisphere sky, one shadow-casting
 * light, a round floor and a gradient backdrop. Holds one or two characters side by side.
 */
export interface StageOptions {
  antialias?: boolean;
  pixelRatio?: number;
  /** Keep the drawing buffer so screenshots and pixel reads see the last frame. */
  preserveDrawingBuffer?: boolean;
}

export class Stage {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera = new THREE.PerspectiveCamera(30, 16 / 9, 0.1, 50);
  private slots: THREE.Object3D[] = [];
  private pivots: number[] = [];
  private readonly keyLight: THREE.DirectionalLight;
  private readonly floor: THREE.Mesh;
  /** Lambert shading in place of the standard (PBR) materials: the cheapest quality level. */
  private simple = false;
  private readonly lambertOf = new WeakMap<THREE.Material, THREE.Material>();
  private readonly standardOf = new WeakMap<THREE.Material, THREE.Material>();

  constructor(canvas: HTMLCanvasElement, options: StageOptions = {}) {
    this.renderer = new THREE.WebGLRenderer({
      canvas,
      antialias: options.antialias ?? true,
      preserveDrawingBuffer: options.preserveDrawingBuffer ?? false,
    });
    this.renderer.setPixelRatio(options.pixelRatio ?? Math.min(2, globalThis.devicePixelRatio || 1));
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.renderer.toneMapping = THREE.ACESFilmicToneMapping;
    this.renderer.toneMappingExposure = 1.05;
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;

    const s = this.scene;
    s.background = new THREE.Color(0xf6efe6);
    s.add(backdrop());
    s.add(new THREE.HemisphereLight(0xfff4e8, 0xb79b8a, 1.35));
    const key = new THREE.DirectionalLight(0xfff0dd, 2.3);
    key.position.set(1.6, 3.2, 2.6);
    key.castShadow = true;
    this.keyLight = key;
    key.shadow.mapSize.set(1024, 1024);
    key.shadow.camera.left = -1.6;
    key.shadow.camera.right = 1.6;
    key.shadow.camera.top = 2.2;
    key.shadow.camera.bottom = -0.6;
    key.shadow.camera.near = 0.5;
    key.shadow.camera.far = 8;
    key.shadow.bias = -0.0005;
    key.shadow.normalBias = 0.02;
    key.target.position.set(0, 1, 0);
    s.add(key, key.target);
    const fill = new THREE.DirectionalLight(0xdfeaff, 0.8);
    fill.position.set(-2.5, 1.6, 1.8);
    s.add(fill);
    const rim = new THREE.DirectionalLight(0xffffff, 1.2);
    rim.position.set(-0.8, 2.4, -2.5);
    s.add(rim);

    const floor = (this.floor = new THREE.Mesh(
      new THREE.CircleGeometry(3.2, 64),
      new THREE.MeshStandardMaterial({ color: 0xe9d8c6, roughness: 0.95 }),
    ));
    floor.rotation.x = -Math.PI / 2;
    floor.receiveShadow = true;
    s.add(floor);
  }

  /**
   * Places the characters side by side (1 or 2) and frames them. `torsoPivots` are the heights (m)
   * of each figure's torso bone, when known, so the framing shows what the laugh moves.
   */
  setCharacters(objects: THREE.Object3D[], torsoPivots: (number | undefined)[] = []): void {
    for (const o of this.slots) this.scene.remove(o);
    this.slots = objects;
    this.pivots = torsoPivots.filter((y): y is number => y !== undefined && Number.isFinite(y));
    const gap = 0.85;
    objects.forEach((o, i) => {
      o.position.x = (i - (objects.length - 1) / 2) * gap;
      // The same slight 3/4 turn for every figure, so two takes compare like for like; a turned body
      // shows the torso's forward bend and the shoulders' hunch, which a frontal view flattens.
      o.rotation.y = this.yaw;
      this.scene.add(o);
      this.shade(o);
    });
    this.frame();
  }

  /** The figures' turn from frontal (radians, + towards the viewer's right): a slight 3/4 view. */
  yaw = 0.38;

  /**
   * Upper-body framing that keeps every figure's width in view: from just above the head down to the
   * hips (0.95 m below the top), or lower when a torso pivot sits low (a big-headed robot), to a quarter
   * of the head-to-pivot span below the pivot, so the torso the laugh bends is always in the picture.
   * The figure fills about 90% of the canvas height.
   */
  frame(): void {
    const box = new THREE.Box3();
    for (const o of this.slots) {
      o.updateMatrixWorld(true);
      box.expandByObject(o, true);
    }
    if (box.isEmpty()) box.set(new THREE.Vector3(-0.4, 0.8, -0.2), new THREE.Vector3(0.4, 1.9, 0.2));
    const top = box.max.y + 0.035;
    let bottom = top - 0.95;
    for (const y of this.pivots) bottom = Math.min(bottom, y - 0.25 * (top - y));
    bottom = Math.max(box.min.y, bottom);
    const cy = (top + bottom) / 2;
    const halfH = (top - bottom) / 2 / 0.96;
    const halfW = Math.max(Math.abs(box.min.x), Math.abs(box.max.x)) * 0.92 + 0.04;
    const tanV = Math.tan((this.camera.fov * Math.PI) / 360);
    // Framed at the body's mid-depth: the chest and hands stand a little nearer than z = 0.
    const nearer = Math.min(0.3, Math.max(0.08, box.max.z * 0.5));
    const dist = Math.max(halfH / tanV, halfW / (tanV * this.camera.aspect)) + nearer;
    this.camera.position.set(0, cy + 0.1, dist);
    this.camera.lookAt(0, cy, 0);
  }

  resize(width: number, height: number): void {
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / Math.max(1, height);
    this.camera.updateProjectionMatrix();
    this.frame();
  }

  /**
   * Render quality (see quality-governor.ts): pixel ratio and the key light's shadow. Without shadows
   * (the cheapest level) the standard materials are drawn with Lambert shading: in software GL the
   * standard (PBR) programs take about half a second more to compile on the first frame, and each
   * frame costs more to draw.
   */
  setQuality(q: QualityLevel): void {
    this.renderer.setPixelRatio(q.pixelRatio);
    // Toggling the caster changes the lights' state, so three recompiles the lit materials.
    this.renderer.shadowMap.enabled = q.shadows;
    this.keyLight.castShadow = q.shadows;
    if (this.simple !== !q.shadows) {
      this.simple = !q.shadows;
      this.shade(this.scene);
    }
    // The floor is there to catch the shadow: in the framing it is a faint band behind the hips, and
    // without the shadow it is left out (one program fewer to compile and one draw fewer per frame).
    this.floor.visible = q.shadows;
  }

  /** Whether the standard materials are drawn with Lambert shading (setQuality). */
  get simpleShading(): boolean {
    return this.simple;
  }

  /** Puts every mesh under `root` on the materials of the current shading. */
  private shade(root: THREE.Object3D): void {
    root.traverse((o) => {
      const mesh = o as THREE.Mesh;
      if (!mesh.isMesh) return;
      mesh.material = Array.isArray(mesh.material)
        ? mesh.material.map((m) => this.shaded(m))
        : this.shaded(mesh.material);
    });
  }

  private shaded(m: THREE.Material): THREE.Material {
    if (!this.simple) return this.standardOf.get(m) ?? m;
    if (!(m as THREE.MeshStandardMaterial).isMeshStandardMaterial) return m;
    let twin = this.lambertOf.get(m);
    if (!twin) {
      twin = lambertTwin(m as THREE.MeshStandardMaterial);
      this.lambertOf.set(m, twin);
      this.standardOf.set(twin, m);
    }
    return twin;
  }

  render(): void {
    this.renderer.render(this.scene, this.camera);
  }
}

/** A Lambert material with a standard material's colour, maps and blending (no metalness or roughness). */
function lambertTwin(m: THREE.MeshStandardMaterial): THREE.MeshLambertMaterial {
  const l = new THREE.MeshLambertMaterial({
    color: m.color,
    map: m.map,
    vertexColors: m.vertexColors,
    emissive: m.emissive,
    emissiveMap: m.emissiveMap,
    emissiveIntensity: m.emissiveIntensity,
    normalMap: m.normalMap,
    normalScale: m.normalScale,
    aoMap: m.aoMap,
    alphaMap: m.alphaMap,
    flatShading: m.flatShading,
  });
  for (const k of [
    'name',
    'side',
    'transparent',
    'opacity',
    'alphaTest',
    'depthWrite',
    'depthTest',
    'visible',
  ] as const)
    (l as unknown as Record<string, unknown>)[k] = m[k];
  l.userData = m.userData;
  return l;
}

function backdrop(): THREE.Mesh {
  const g = new THREE.SphereGeometry(12, 32, 16);
  const top = new THREE.Color(0xcfe3f2);
  const bottom = new THREE.Color(0xfbeee0);
  const pos = g.getAttribute('position');
  const colors = new Float32Array(pos.count * 3);
  const c = new THREE.Color();
  for (let i = 0; i < pos.count; i++) {
    const t = Math.min(1, Math.max(0, (pos.getY(i) + 1) / 8));
    c.copy(bottom)
      .lerp(top, t)
      .toArray(colors, i * 3);
  }
  g.setAttribute('color', new THREE.BufferAttribute(colors, 3));
  return new THREE.Mesh(
    g,
    new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.BackSide, fog: false }),
  );
}
