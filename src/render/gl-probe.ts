/**
 * Whether WebGL draws in software (SwiftShader, llvmpipe, WARP...), asked of a throwaway 1x1 context
 * before the page makes its own: multisampling can only be chosen when a context is made, and in
 * software it doubles the cost of every frame (and of the first one, which also compiles).
 */
const SOFTWARE = /swiftshader|llvmpipe|softpipe|software|basic render|warp/i;

/** The software renderer's name, or null on a GPU (or when WebGL says nothing). */
export function softwareRenderer(): string | null {
  if (typeof document === 'undefined') return null;
  const canvas = document.createElement('canvas');
  canvas.width = 1;
  canvas.height = 1;
  const gl = canvas.getContext('webgl2') ?? canvas.getContext('webgl');
  if (!gl) return null;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER) ?? '');
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return SOFTWARE.test(name) ? name : null;
}
