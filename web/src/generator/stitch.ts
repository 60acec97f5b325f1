/**
 * Stitching decoded segments into one motion (docs/web.md "Sequences", docs/sampling.md §9), on the decoder's
 * representation [T, 3 + 6J] (root translation, then each joint's local 6D rotation), so FK, the player and the
 * BVH / glTF writers take the result like any motion.
 *
 * Per seam, with the previous segment's last two frames as the reference:
 * 1. Placement: the next segment is turned about the vertical by the previous end's heading minus its own first
 *    heading (heading = the root rotation's twist about Y) and moved so its first root position is the previous
 *    last one plus the previous last step (horizontal: a constant-velocity continuation).
 * 2. Blend over the next segment's first `blend` frames, with w(j) = ½(1 + cos(π·j/blend)) (1 at the seam,
 *    0 from `blend` on, zero slope at both ends): every joint's rotation is pre-multiplied by w(j)·log of the
 *    offset between the previous pose continued one frame (constant local angular velocity) and the next first
 *    pose; the root height gets w(j)·its offset; the root's horizontal velocity gets w(j)·(previous last step −
 *    the next first step) and is integrated. At the seam the motion continues at the previous velocity and eases
 *    into the next segment's own motion.
 */

/** Frames of the blend after each seam (1/3 s at 30 fps). */
export const SEAM_BLEND_FRAMES = 10;

type M3 = Float64Array; // row-major 3×3

function sixdToM(x: ArrayLike<number>, o: number, out: M3): M3 {
  // Gram–Schmidt as kinematics/sixd.ts: columns a1 = (x0, x2, x4), a2 = (x1, x3, x5).
  let a1x = x[o]!, a1y = x[o + 2]!, a1z = x[o + 4]!;
  const a2x = x[o + 1]!, a2y = x[o + 3]!, a2z = x[o + 5]!;
  const n1 = Math.hypot(a1x, a1y, a1z) || 1;
  a1x /= n1; a1y /= n1; a1z /= n1;
  const d = a1x * a2x + a1y * a2y + a1z * a2z;
  let b2x = a2x - d * a1x, b2y = a2y - d * a1y, b2z = a2z - d * a1z;
  const n2 = Math.hypot(b2x, b2y, b2z) || 1;
  b2x /= n2; b2y /= n2; b2z /= n2;
  out.set([a1x, b2x, a1y * b2z - a1z * b2y, a1y, b2y, a1z * b2x - a1x * b2z, a1z, b2z, a1x * b2y - a1y * b2x]);
  return out;
}

function mToSixd(m: M3, x: Float32Array, o: number): void {
  x[o] = m[0]!; x[o + 1] = m[1]!; x[o + 2] = m[3]!; x[o + 3] = m[4]!; x[o + 4] = m[6]!; x[o + 5] = m[7]!;
}

export function mul(a: M3, b: M3): M3 {
  const o = new Float64Array(9);
  for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) o[3 * r + c] = a[3 * r]! * b[c]! + a[3 * r + 1]! * b[3 + c]! + a[3 * r + 2]! * b[6 + c]!;
  return o;
}

export function transpose(a: M3): M3 {
  return Float64Array.of(a[0]!, a[3]!, a[6]!, a[1]!, a[4]!, a[7]!, a[2]!, a[5]!, a[8]!);
}

export function rotY(theta: number): M3 {
  const c = Math.cos(theta), s = Math.sin(theta);
  return Float64Array.of(c, 0, s, 0, 1, 0, -s, 0, c);
}

/** Axis-angle vector (axis · angle) of a rotation matrix. */
export function logRotation(m: M3): [number, number, number] {
  const cos = Math.min(1, Math.max(-1, (m[0]! + m[4]! + m[8]! - 1) / 2));
  const angle = Math.acos(cos);
  const v: [number, number, number] = [m[7]! - m[5]!, m[2]! - m[6]!, m[3]! - m[1]!];
  const s = Math.sin(angle);
  if (angle < 1e-9) return [v[0] / 2, v[1] / 2, v[2] / 2];
  if (Math.PI - angle < 1e-6) {
    // Near a half turn: the axis from the symmetric part (the largest diagonal entry).
    const d = [m[0]!, m[4]!, m[8]!];
    const i = d.indexOf(Math.max(...d));
    const axis = [0, 0, 0];
    axis[i] = Math.sqrt(Math.max(0, (d[i]! + 1) / 2));
    for (let k = 0; k < 3; k++) if (k !== i) axis[k] = (m[3 * i + k]! + m[3 * k + i]!) / (4 * axis[i]!);
    return [axis[0]! * angle, axis[1]! * angle, axis[2]! * angle];
  }
  const f = angle / (2 * s);
  return [v[0] * f, v[1] * f, v[2] * f];
}

/** Rodrigues: the rotation of axis-angle vector w. */
export function expRotation(w: readonly [number, number, number]): M3 {
  const angle = Math.hypot(w[0], w[1], w[2]);
  if (angle < 1e-12) return Float64Array.of(1, -w[2], w[1], w[2], 1, -w[0], -w[1], w[0], 1);
  const [x, y, z] = [w[0] / angle, w[1] / angle, w[2] / angle];
  const c = Math.cos(angle), s = Math.sin(angle), t = 1 - c;
  return Float64Array.of(t * x * x + c, t * x * y - s * z, t * x * z + s * y, t * x * y + s * z, t * y * y + c, t * y * z - s * x, t * x * z - s * y, t * y * z + s * x, t * z * z + c);
}

/** The heading: the twist about the vertical (Y) of a rotation, in radians. */
export function headingOf(m: M3): number {
  // Twist of the quaternion about Y: 2·atan2(q_y, q_w), with q_w ∝ 1 + trace, q_y ∝ m02 − m20.
  return 2 * Math.atan2(m[2]! - m[6]!, 1 + m[0]! + m[4]! + m[8]!);
}

export const seamWeight = (j: number, blend: number) => (j >= blend ? 0 : 0.5 * (1 + Math.cos((Math.PI * j) / blend)));

export interface Part {
  /** [frames, 3 + 6J] */
  motion: ArrayLike<number>;
  frames: number;
}

/** The segments as one motion [Σ frames, 3 + 6J]; the first segment is kept as decoded. */
export function stitchSegments(parts: Part[], numJoints: number, blend = SEAM_BLEND_FRAMES): Float32Array {
  const S = 3 + 6 * numJoints;
  const total = parts.reduce((n, p) => n + p.frames, 0);
  const out = new Float32Array(total * S);
  let at = 0; // frames written
  const a = new Float64Array(9), b = new Float64Array(9);
  for (const [k, part] of parts.entries()) {
    const src = part.motion, T = part.frames;
    if (k === 0 || at < 2 || T < 2) {
      for (let i = 0; i < T * S; i++) out[at * S + i] = src[i]!;
      at += T;
      continue;
    }
    const last = (at - 1) * S, prev = (at - 2) * S;
    // 1. Placement: heading and horizontal position.
    const theta = headingOf(sixdToM(out, last + 3, a)) - headingOf(sixdToM(src, 3, b));
    const turn = rotY(theta);
    const step = [out[last]! - out[prev]!, out[last + 1]! - out[prev + 1]!, out[last + 2]! - out[prev + 2]!];
    // Joint offsets of the seam: the previous pose continued one frame, against the next first pose (turned).
    const offsets: [number, number, number][] = [];
    for (let j = 0; j < numJoints; j++) {
      const o = 3 + 6 * j;
      const rl = sixdToM(out, last + o, new Float64Array(9)), rp = sixdToM(out, prev + o, new Float64Array(9));
      const continued = mul(rl, mul(transpose(rp), rl));
      let first = sixdToM(src, o, new Float64Array(9));
      if (j === 0) first = mul(turn, first);
      offsets.push(logRotation(mul(continued, transpose(first))));
    }
    const heightOffset = out[last + 1]! + step[1]! - src[1]!;
    // Horizontal: the next segment's steps, turned, plus w·(previous last step − its own first step).
    const own = (i: number) => {
      const dx = src[(i + 1) * S]! - src[i * S]!, dz = src[(i + 1) * S + 2]! - src[i * S + 2]!;
      return [turn[0]! * dx + turn[2]! * dz, turn[6]! * dx + turn[8]! * dz];
    };
    const first = own(0);
    let x = out[last]! + step[0]!, z = out[last + 2]! + step[2]!;
    for (let j = 0; j < T; j++) {
      const w = seamWeight(j, blend);
      const d = (at + j) * S, s = j * S;
      if (j > 0) {
        const st = own(j - 1), wPrev = seamWeight(j - 1, blend);
        x += st[0]! + wPrev * (step[0]! - first[0]!);
        z += st[1]! + wPrev * (step[2]! - first[1]!);
      }
      out[d] = x;
      out[d + 1] = src[s + 1]! + w * heightOffset;
      out[d + 2] = z;
      for (let jj = 0; jj < numJoints; jj++) {
        const o = 3 + 6 * jj;
        let r = sixdToM(src, s + o, a);
        if (jj === 0) r = mul(turn, r);
        if (w > 0) {
          const v = offsets[jj]!;
          r = mul(expRotation([v[0] * w, v[1] * w, v[2] * w]), r);
        }
        mToSixd(r, out, d + o);
      }
    }
    at += T;
  }
  return out;
}
