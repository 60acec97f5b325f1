/**
 * Repair of unreliable decoded 6D rotations (python/inrmotion/data/rotations.py, repair_unreliable_rotations).
 *
 * Where the decoder cannot tell rotations apart it averages them, and the two 6D columns shrink towards zero;
 * there Gram–Schmidt turns a small change into a flip of up to 180° between two frames. A joint's frame is
 * unreliable when |a1 × a2| falls below `fraction` × that joint's median over the motion; it then takes the
 * geodesic interpolation between the nearest reliable frames before and after it (a copy of the nearest one
 * at either end). Pinned against Python by tests/vectors/sixd_repair.json.
 */
import { Matrix4, Quaternion } from 'three';
import { sixdToMatrix } from './sixd';

export const SIXD_RELIABLE_FRACTION = 0.5;

function reliability(m: ArrayLike<number>, o: number): number {
  const a1x = m[o]!, a1y = m[o + 2]!, a1z = m[o + 4]!, a2x = m[o + 1]!, a2y = m[o + 3]!, a2z = m[o + 5]!;
  return Math.hypot(a1y * a2z - a1z * a2y, a1z * a2x - a1x * a2z, a1x * a2y - a1y * a2x);
}

function median(values: number[]): number {
  const s = [...values].sort((a, b) => a - b);
  const h = s.length >> 1;
  return s.length % 2 ? s[h]! : (s[h - 1]! + s[h]!) / 2;
}

function quaternionAt(motion: ArrayLike<number>, o: number, m9: Float64Array, m4: Matrix4): Quaternion {
  sixdToMatrix(motion, o, m9, 0);
  m4.set(m9[0]!, m9[1]!, m9[2]!, 0, m9[3]!, m9[4]!, m9[5]!, 0, m9[6]!, m9[7]!, m9[8]!, 0, 0, 0, 0, 1);
  return new Quaternion().setFromRotationMatrix(m4);
}

/** The 6D of rotation q (first two matrix columns, row by row) into out[o..o+5]. */
function writeSixd(q: Quaternion, out: Float32Array, o: number, m4: Matrix4): void {
  const e = m4.makeRotationFromQuaternion(q).elements; // column-major
  out[o] = e[0]!; out[o + 1] = e[4]!; out[o + 2] = e[1]!; out[o + 3] = e[5]!; out[o + 4] = e[2]!; out[o + 5] = e[6]!;
}

/** motion [T, 3 + 6J] → a copy whose unreliable 6D frames are replaced; the root translation is unchanged. */
export function repairUnreliableSixd(motion: Float32Array, frames: number, joints: number,
                                     fraction = SIXD_RELIABLE_FRACTION): Float32Array {
  const stride = 3 + 6 * joints;
  const out = motion.slice(0, frames * stride);
  const m9 = new Float64Array(9);
  const m4 = new Matrix4();
  for (let j = 0; j < joints; j++) {
    const at = (t: number) => t * stride + 3 + 6 * j;
    const conf = Array.from({ length: frames }, (_, t) => reliability(motion, at(t)));
    const bar = fraction * median(conf);
    const good = conf.flatMap((c, t) => (c >= bar ? [t] : []));
    if (good.length === 0 || good.length === frames) continue;
    let k = 0; // good[k] is the first reliable frame after t
    for (let t = 0; t < frames; t++) {
      while (k < good.length && good[k]! < t) k++;
      if (conf[t]! >= bar) continue;
      if (k === 0 || k === good.length) {
        const src = at(good[Math.min(k, good.length - 1)]!);
        for (let c = 0; c < 6; c++) out[at(t) + c] = motion[src + c]!;
        continue;
      }
      const g0 = good[k - 1]!, g1 = good[k]!;
      const q = quaternionAt(motion, at(g0), m9, m4).slerp(quaternionAt(motion, at(g1), m9, m4), (t - g0) / (g1 - g0));
      writeSixd(q, out, at(t), m4);
    }
  }
  return out;
}
