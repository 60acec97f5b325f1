/**
 * Foot contacts and the foot-locking clean-up, the browser's copy of python/inrmotion/generative/foot_lock.py
 * (same thresholds, same steps; pinned by tests/vectors/foot_lock.json; docs/evaluation.md).
 *
 * A foot is planted while its lowest foot point is within CONTACT_HEIGHT_M of the floor and its foot points'
 * centre moves slower than CONTACT_SPEED_M_S (runs shorter than MIN_CONTACT_FRAMES dropped). A contact span
 * holds the ankle at its mean horizontal position and the foot in its pose at the span's middle frame, fading
 * out over BLEND_FRAMES frames; every ankle is lifted to keep the foot above the floor; the knee follows by
 * two-bone IK in the plane it bent in. Before all that, a frame whose lowest point is below the floor is lifted
 * as a whole by that depth. Only positions change.
 */
import type { Skeleton } from './skeleton';

export const CONTACT_HEIGHT_M = 0.05;
export const CONTACT_SPEED_M_S = 2.0;
export const MIN_CONTACT_FRAMES = 2;
export const BLEND_FRAMES = 4;
const REACH = 0.999;

export interface Leg { hip: number; knee: number; ankle: number; feet: number[]; moved: number[] }

export interface LockedPoses {
  joints: Float32Array;
  endSites: Float32Array;
  /** [T, legs] 1 while the foot is planted */
  planted: Uint8Array;
  legs: Leg[];
}

/** Point indices: joints 0..J-1, then end sites J..J+E-1 (as in Python's joints ++ end sites). */
export function legsOf(skel: Skeleton): Leg[] {
  const J = skel.numJoints;
  const parents = Array.from(skel.parents);
  const pointParent = [...parents, ...skel.endSites.map((e) => e.parent)];
  const names = [...skel.jointNames, ...skel.endSites.map((e) => e.name)].map((n) => n.toLowerCase());
  const sites = skel.endSites.flatMap((e, i) => (e.name.includes('toe') || e.name.includes('heel') ? [J + i] : []));
  const footPoints = sites.length ? sites : skel.jointNames.flatMap((n, j) => (n.includes('ankle') || n.includes('foot') ? [j] : []));
  const depth = (j: number) => { let d = 0; while (parents[j]! >= 0) { j = parents[j]!; d++; } return d; };
  const below = (p: number, a: number) => { while (p >= 0) { p = pointParent[p]!; if (p === a) return true; } return false; };
  const out: Leg[] = [];
  for (const side of ['left', 'right']) {
    const feet = footPoints.filter((p) => names[p]!.includes(side));
    if (!feet.length) continue;
    let ankle = -1;
    for (const p of feet) {
      const j = p < J ? p : pointParent[p]!;
      if (ankle < 0 || depth(j) < depth(ankle)) ankle = j;
    }
    const knee = parents[ankle]!;
    const hip = knee >= 0 ? parents[knee]! : -1;
    if (hip < 0) continue;
    const moved = [ankle, ...pointParent.flatMap((_, p) => (p !== ankle && below(p, ankle) ? [p] : []))];
    out.push({ hip, knee, ankle, feet, moved });
  }
  return out;
}

/** [start, end) of every run of 1. */
export function spans(mask: ArrayLike<number>): [number, number][] {
  const out: [number, number][] = [];
  for (let t = 0; t < mask.length; t++) {
    if (!mask[t] || (t > 0 && mask[t - 1])) continue;
    let e = t;
    while (e < mask.length && mask[e]) e++;
    out.push([t, e]);
  }
  return out;
}

type Points = Float64Array; // [T, P, 3]

function plantedOf(pts: Points, P: number, T: number, leg: Leg, fps: number): Uint8Array {
  const cx = new Float64Array(T), cz = new Float64Array(T), low = new Float64Array(T);
  for (let t = 0; t < T; t++) {
    let x = 0, z = 0, y = Infinity;
    for (const p of leg.feet) {
      const o = (t * P + p) * 3;
      x += pts[o]!; z += pts[o + 2]!; y = Math.min(y, pts[o + 1]!);
    }
    cx[t] = x / leg.feet.length; cz[t] = z / leg.feet.length; low[t] = y;
  }
  const mask = new Uint8Array(T);
  for (let t = 0; t < T; t++) {
    let speed = 0;
    if (T > 1) {
      const [a, b, k] = t === 0 ? [0, 1, 1] : t === T - 1 ? [T - 2, T - 1, 1] : [t - 1, t + 1, 2];
      speed = (Math.hypot(cx[b]! - cx[a]!, cz[b]! - cz[a]!) / k) * fps;
    }
    mask[t] = low[t]! <= CONTACT_HEIGHT_M && speed <= CONTACT_SPEED_M_S ? 1 : 0;
  }
  for (const [s, e] of spans(mask)) if (e - s < MIN_CONTACT_FRAMES) mask.fill(0, s, e);
  return mask;
}

/** Knee and ankle for an ankle target: thigh and shin keep their lengths, the knee stays in its bend plane. */
function twoBone(h: number[], k: number[], a: number[], target: number[]): [number[], number[]] {
  const sub = (p: number[], q: number[]) => [p[0]! - q[0]!, p[1]! - q[1]!, p[2]! - q[2]!];
  const norm = (v: number[]) => Math.hypot(v[0]!, v[1]!, v[2]!);
  const l1 = norm(sub(k, h)), l2 = norm(sub(a, k));
  const to = sub(target, h);
  const d = norm(to);
  const far = Math.max(d, 1e-9);
  const dOk = Math.min(Math.max(d, Math.abs(l1 - l2) + 1e-6), (l1 + l2) * REACH);
  const u = to.map((c) => c / far);
  const newAnkle = h.map((c, i) => c + u[i]! * dOk);
  let pole = sub(k, h);
  const along = pole[0]! * u[0]! + pole[1]! * u[1]! + pole[2]! * u[2]!;
  pole = pole.map((c, i) => c - along * u[i]!);
  let n = norm(pole);
  if (n < 1e-9) { pole = [0, u[2]!, -u[1]!]; n = norm(pole); } // straight leg: u × (1, 0, 0)
  pole = pole.map((c) => c / n);
  const along2 = (l1 * l1 - l2 * l2 + dOk * dOk) / (2 * dOk);
  const up = Math.sqrt(Math.max(l1 * l1 - along2 * along2, 0));
  return [h.map((c, i) => c + u[i]! * along2 + pole[i]! * up), newAnkle];
}

export function lockFeet(skel: Skeleton, joints: Float32Array, endSites: Float32Array, frames: number, fps: number): LockedPoses {
  const J = skel.numJoints, E = skel.endSites.length, P = J + E, T = frames;
  const pts = new Float64Array(T * P * 3);
  for (let t = 0; t < T; t++) {
    pts.set(joints.subarray(t * J * 3, (t + 1) * J * 3), t * P * 3);
    pts.set(endSites.subarray(t * E * 3, (t + 1) * E * 3), (t * P + J) * 3);
    let low = Infinity;
    for (let p = 0; p < P; p++) low = Math.min(low, pts[(t * P + p) * 3 + 1]!);
    if (low < 0) for (let p = 0; p < P; p++) pts[(t * P + p) * 3 + 1] = pts[(t * P + p) * 3 + 1]! - low;
  }
  const out = pts.slice();
  const legs = legsOf(skel);
  const planted = new Uint8Array(T * legs.length);
  const at = (t: number, p: number) => [pts[(t * P + p) * 3]!, pts[(t * P + p) * 3 + 1]!, pts[(t * P + p) * 3 + 2]!];
  const c = (t: number, p: number, k: number) => pts[(t * P + p) * 3 + k]!;
  legs.forEach((leg, li) => {
    const mask = plantedOf(pts, P, T, leg, fps);
    mask.forEach((m, t) => { planted[t * legs.length + li] = m; });
    const moved = leg.moved.slice(1);
    const M = moved.length, a = leg.ankle;
    const rel = new Float64Array(T * M * 3); // the foot's points from its ankle
    for (let t = 0; t < T; t++) for (let m = 0; m < M; m++) for (let k = 0; k < 3; k++) rel[(t * M + m) * 3 + k] = c(t, moved[m]!, k) - c(t, a, k);
    const shiftX = new Float64Array(T), shiftZ = new Float64Array(T);
    const poseAt = new Int32Array(T).fill(-1); // the frame whose foot pose is held
    const weight = new Float64Array(T);
    const runs = spans(mask);
    for (const [s, e] of runs) {
      let mx = 0, mz = 0;
      for (let t = s; t < e; t++) { mx += c(t, a, 0); mz += c(t, a, 2); }
      mx /= e - s; mz /= e - s;
      for (let t = s; t < e; t++) {
        shiftX[t] = mx - c(t, a, 0); shiftZ[t] = mz - c(t, a, 2);
        poseAt[t] = (s + e - 1) >> 1; weight[t] = 1;
      }
    }
    const inside = weight.slice();
    for (const [s, e] of runs) {
      for (let k = 1; k <= BLEND_FRAMES; k++) {
        const w = 1 - k / (BLEND_FRAMES + 1);
        for (const [t, edge] of [[s - k, s], [e - 1 + k, e - 1]] as const) {
          if (t >= 0 && t < T && !inside[t] && w > weight[t]!) {
            weight[t] = w; shiftX[t] = w * shiftX[edge]!; shiftZ[t] = w * shiftZ[edge]!; poseAt[t] = poseAt[edge]!;
          }
        }
      }
    }
    const held = new Float64Array(M * 3);
    const feetIdx = leg.feet.map((p) => (p === a ? -1 : moved.indexOf(p)));
    for (let t = 0; t < T; t++) {
      const w = weight[t]!, src = poseAt[t]!;
      for (let m = 0; m < M; m++) {
        const o = (t * M + m) * 3;
        const vx = rel[o]!, vy = rel[o + 1]!, vz = rel[o + 2]!;
        let qx = vx, qy = vy, qz = vz;
        if (src >= 0) {
          const h = (src * M + m) * 3;
          qx = (1 - w) * vx + w * rel[h]!; qy = (1 - w) * vy + w * rel[h + 1]!; qz = (1 - w) * vz + w * rel[h + 2]!;
        }
        const sc = Math.hypot(vx, vy, vz) / Math.max(Math.hypot(qx, qy, qz), 1e-12);
        held[m * 3] = qx * sc; held[m * 3 + 1] = qy * sc; held[m * 3 + 2] = qz * sc;
      }
      const ankle = at(t, a);
      const target = [ankle[0]! + shiftX[t]!, ankle[1]!, ankle[2]! + shiftZ[t]!];
      let lowest = Infinity;
      for (const m of feetIdx) lowest = Math.min(lowest, target[1]! + (m < 0 ? 0 : held[m * 3 + 1]!));
      target[1] = target[1]! + Math.max(0, -lowest);
      // nothing to correct: the leg stays as decoded (IK would still straighten an over-reaching leg a little)
      if (w === 0 && target[0] === ankle[0] && target[1] === ankle[1] && target[2] === ankle[2]) continue;
      const [knee, newAnkle] = twoBone(at(t, leg.hip), at(t, leg.knee), ankle, target);
      out.set(knee, (t * P + leg.knee) * 3);
      out.set(newAnkle, (t * P + a) * 3);
      for (let m = 0; m < M; m++) {
        const o = (t * P + moved[m]!) * 3;
        out[o] = newAnkle[0]! + held[m * 3]!; out[o + 1] = newAnkle[1]! + held[m * 3 + 1]!; out[o + 2] = newAnkle[2]! + held[m * 3 + 2]!;
      }
    }
  });
  const outJoints = new Float32Array(T * J * 3), outSites = new Float32Array(T * E * 3);
  for (let t = 0; t < T; t++) {
    outJoints.set(out.subarray(t * P * 3, (t * P + J) * 3), t * J * 3);
    outSites.set(out.subarray((t * P + J) * 3, (t + 1) * P * 3), t * E * 3);
  }
  return { joints: outJoints, endSites: outSites, planted, legs };
}

/**
 * Foot skating as the evaluation measures it (python/inrmotion/evaluate/motion_metrics.py, foot_skating):
 * the mean horizontal speed (m/s) of each foot point over the steps t−1 → t where it is within
 * CONTACT_HEIGHT_M of the floor at both frames; null when no foot point ever touches.
 */
export function footSkating(skel: Skeleton, joints: Float32Array, endSites: Float32Array, frames: number, fps: number): number | null {
  const J = skel.numJoints, E = skel.endSites.length;
  const feet = legsOf(skel).flatMap((l) => l.feet);
  const at = (t: number, p: number, k: number) => (p < J ? joints[(t * J + p) * 3 + k]! : endSites[(t * E + p - J) * 3 + k]!);
  let sum = 0, steps = 0;
  for (let t = 1; t < frames; t++) {
    for (const p of feet) {
      if (at(t, p, 1) > CONTACT_HEIGHT_M || at(t - 1, p, 1) > CONTACT_HEIGHT_M) continue;
      sum += Math.hypot(at(t, p, 0) - at(t - 1, p, 0), at(t, p, 2) - at(t - 1, p, 2)) * fps;
      steps++;
    }
  }
  return steps ? sum / steps : null;
}
