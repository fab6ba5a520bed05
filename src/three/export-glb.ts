/**
 * A laugh as a GLB file: an object (default: our own character) with the laugh's clip, through
 * three's GLTFExporter. Works in the browser and in Node: GLTFExporter reads its output through
 * FileReader, which Node lacks, so a minimal one is provided there.
 */
import * as THREE from 'three';
import type { Laugh } from '../laugh.ts';
import { buildCharacter } from '../render/character.ts';
import { laughClip } from './laughter.ts';
import { attach } from './target.ts';

/** The part of FileReader that GLTFExporter uses. */
class BlobReader {
  result: ArrayBuffer | string | null = null;
  onload: (() => void) | null = null;
  onloadend: (() => void) | null = null;
  readAsArrayBuffer(blob: Blob): void {
    void blob.arrayBuffer().then((b) => this.done(b));
  }
  readAsDataURL(blob: Blob): void {
    void blob.arrayBuffer().then((b) => {
      let bin = '';
      const bytes = new Uint8Array(b);
      for (let i = 0; i < bytes.length; i += 0x8000)
        bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
      this.done(`data:${blob.type || 'application/octet-stream'};base64,${btoa(bin)}`);
    });
  }
  private done(r: ArrayBuffer | string): void {
    this.result = r;
    this.onload?.();
    this.onloadend?.();
  }
}

/** GLB bytes of `root` (default: a new laughmotion character) animated by the laugh. */
export async function laughToGlb(
  laugh: Pick<Laugh, 'motion' | 'face'>,
  options: { root?: THREE.Object3D; name?: string } = {},
): Promise<Uint8Array> {
  const root = options.root ?? buildCharacter().root;
  const target = attach(root);
  const clip = laughClip(laugh, target, { name: options.name ?? 'laugh' });
  return objectToGlb(root, [clip]);
}

/**
 * GLB bytes of `root` with `clips`. Its children are exported at the top of the scene, without
 * root's own placement, so skinned meshes that are root's children are glTF root nodes (the
 * validator warns about skinned meshes under transformed parents); they are put back after.
 */
export async function objectToGlb(
  root: THREE.Object3D,
  clips: THREE.AnimationClip[],
): Promise<Uint8Array<ArrayBuffer>> {
  const g = globalThis as { FileReader?: unknown };
  g.FileReader ??= BlobReader;
  const { GLTFExporter } = await import('three/examples/jsm/exporters/GLTFExporter.js');
  const scene = new THREE.Scene();
  const children = [...root.children];
  for (const c of children) scene.add(c);
  try {
    const out = await new GLTFExporter().parseAsync(scene, {
      binary: true,
      animations: clips,
      onlyVisible: true,
    });
    return new Uint8Array(out as ArrayBuffer);
  } finally {
    for (const c of children) root.add(c);
    root.updateMatrixWorld(true);
  }
}
