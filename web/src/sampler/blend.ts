/**
 * Blending two sequence codes (docs/sampling.md §8): linear, (1 − t)·a + t·b, and spherical, Shoemake's slerp
 * about the origin of β — the codes' prior N(0, I) is centred there, and slerp keeps a blend on the shell where
 * the codes' norms lie instead of cutting through the middle. Both give a and b bit for bit at t = 0 and 1.
 */
export type BlendMode = 'linear' | 'spherical';
export const BLEND_MODES: readonly BlendMode[] = ['linear', 'spherical'];

export function lerpCodes(a: ArrayLike<number>, b: ArrayLike<number>, t: number): Float64Array {
  const out = new Float64Array(a.length);
  const s = 1 - t;
  for (let i = 0; i < a.length; i++) out[i] = s * a[i]! + t * b[i]!;
  return out;
}

/** Below this angle (radians) between a and b slerp is the linear blend (sin Ω → 0). */
const MIN_ANGLE = 1e-6;

export function slerpCodes(a: ArrayLike<number>, b: ArrayLike<number>, t: number): Float64Array {
  let ab = 0, aa = 0, bb = 0;
  for (let i = 0; i < a.length; i++) {
    ab += a[i]! * b[i]!;
    aa += a[i]! * a[i]!;
    bb += b[i]! * b[i]!;
  }
  const cos = aa > 0 && bb > 0 ? Math.min(1, Math.max(-1, ab / Math.sqrt(aa * bb))) : 1;
  const omega = Math.acos(cos);
  if (omega < MIN_ANGLE) return lerpCodes(a, b, t);
  const sin = Math.sin(omega);
  // sin(Ω)/sin(Ω) is exactly 1 and sin(0) exactly 0, so t = 0 gives a and t = 1 gives b, bit for bit.
  const wa = Math.sin((1 - t) * omega) / sin;
  const wb = Math.sin(t * omega) / sin;
  const out = new Float64Array(a.length);
  for (let i = 0; i < a.length; i++) out[i] = wa * a[i]! + wb * b[i]!;
  return out;
}

export function blendCodes(a: ArrayLike<number>, b: ArrayLike<number>, t: number, mode: BlendMode): Float64Array {
  if (!(t >= 0 && t <= 1)) throw new RangeError(`blend t must be in [0, 1], got ${t}`);
  return mode === 'spherical' ? slerpCodes(a, b, t) : lerpCodes(a, b, t);
}
