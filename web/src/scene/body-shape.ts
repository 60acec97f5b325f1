/**
 * The mannequin's surface for any skeleton the app loads, built in its rest pose: one tapered, rounded tube
 * per bone (elliptical through the torso), an ellipsoid head and pelvis, with smooth skin weights so the
 * surface bends at the joints instead of breaking there.
 *
 * Sizes come from the skeleton itself, so the 15-joint humanoid, SMPL-24 and CMU-31 get the same build:
 * stature from the shoulder height, limb girths by role — the two longest consecutive bones of a limb
 * (after its girdle bone) are upper and lower arm or leg, whatever the joint names are — and torso girth by
 * height between pelvis and shoulders.
 */
import { BufferAttribute, BufferGeometry, Color, Vector3 } from 'three';
import type { Skeleton } from '../kinematics/skeleton';
import { childPoints } from '../kinematics/joint-frames';
import { palette } from './palette';

const AROUND = 14; // vertices per ring
const CAP_ROWS = 4; // rings per rounded end
const EPS = 1e-6;

/** Torso half-widths (lateral, depth) / stature, by τ = height above the root / root-to-shoulder height. */
const TORSO: [number, number, number][] = [
  [-0.3, 0.07, 0.055], [-0.1, 0.092, 0.062], [0.12, 0.088, 0.06], [0.4, 0.074, 0.054], [0.72, 0.09, 0.064],
  [0.92, 0.082, 0.058], [1.02, 0.055, 0.045], [1.1, 0.03, 0.03], [9, 0.028, 0.028],
];
/** Limb radii / stature at: girdle, upper start, middle joint (knee/elbow), far joint (ankle/wrist), tip. */
const LEG = { girdle: 0.058, upper: 0.056, mid: 0.032, end: 0.021, tip: 0.014, bulgeUpper: 0.004, bulgeLower: 0.006 };
const ARM = { girdle: 0.036, upper: 0.032, mid: 0.022, end: 0.016, tip: 0.011, bulgeUpper: 0.002, bulgeLower: 0.004 };

export interface BodyParts {
  /** Which limb each point belongs to (-1: torso, neck, head). */
  limbOf: Int32Array;
  stature: number;
}

interface Segment {
  from: number; // point index (the joint whose rotation carries it)
  to: number; // point index
  lateral: (t: number) => number;
  depth: (t: number) => number;
  colour: number;
}

const lerp = (a: number, b: number, t: number) => a + (b - a) * t;

function torsoAt(tau: number, col: 1 | 2): number {
  if (tau <= TORSO[0]![0]) return TORSO[0]![col];
  for (let i = 1; i < TORSO.length; i++) {
    const [t1] = TORSO[i]!;
    if (tau <= t1) {
      const [t0] = TORSO[i - 1]!;
      const s = (tau - t0) / (t1 - t0);
      return lerp(TORSO[i - 1]![col], TORSO[i]![col], s * s * (3 - 2 * s));
    }
  }
  return TORSO[TORSO.length - 1]![col];
}

export function buildBodyGeometry(skel: Skeleton, rest: Float64Array): BufferGeometry {
  const J = skel.numJoints;
  const N = J + skel.endSites.length;
  const kids = childPoints(skel);
  const parentOf = (i: number) => (i < J ? skel.parents[i]! : skel.endSites[i - J]!.parent);
  const sides = [...skel.sides, ...skel.endSites.map((e) => skel.sides[e.parent]!)];
  const p = (i: number) => new Vector3(rest[i * 3]!, rest[i * 3 + 1]!, rest[i * 3 + 2]!);
  const len = (a: number, b: number) => p(a).distanceTo(p(b));
  let floor = Infinity;
  for (let i = 0; i < N; i++) floor = Math.min(floor, rest[i * 3 + 1]!);

  // Limbs: a point on a side whose parent is central starts one; everything below it belongs to it.
  const limbOf = new Int32Array(N).fill(-1);
  const limbs: { attach: number; first: number; side: 'left' | 'right' | 'centre' }[] = [];
  const order = [...Array(N).keys()].sort((a, b) => depth(a) - depth(b));
  function depth(i: number): number {
    let d = 0;
    for (let k = parentOf(i); k >= 0; k = parentOf(k)) d++;
    return d;
  }
  for (const i of order) {
    const par = parentOf(i);
    if (par < 0) continue;
    if (limbOf[par]! >= 0) limbOf[i] = limbOf[par]!;
    else if (sides[i] !== 'centre') {
      limbOf[i] = limbs.length;
      limbs.push({ attach: par, first: i, side: sides[i]! });
    }
  }
  const subtreeReach = (i: number): number => (i < J ? Math.max(0, ...kids[i]!.map((c) => len(i, c) + subtreeReach(c))) : 0);

  // Each limb's main path (the longest reach), and its upper and lower bones.
  const limbInfo = limbs.map((limb) => {
    const path = [limb.attach, limb.first];
    for (let i = limb.first; i < J && kids[i]!.length; ) {
      i = kids[i]!.reduce((a, b) => (len(i, a) + subtreeReach(a) >= len(i, b) + subtreeReach(b) ? a : b));
      path.push(i);
    }
    const bones: [number, number][] = [];
    for (let k = 1; k < path.length; k++) if (len(path[k - 1]!, path[k]!) > EPS) bones.push([path[k - 1]!, path[k]!]);
    let upper = Math.min(1, bones.length - 1);
    let best = -1;
    for (let k = 1; k + 1 < bones.length; k++) {
      const s = len(...bones[k]!) + len(...bones[k + 1]!);
      if (s > best) [best, upper] = [s, k];
    }
    let minY = Infinity;
    for (let i = 0; i < N; i++) if (limbOf[i] === limbs.indexOf(limb)) minY = Math.min(minY, rest[i * 3 + 1]!);
    return { ...limb, bones, upper, minY };
  });
  const rootY = rest[1]!;
  // Legs reach the floor in the rest pose; arms (hanging, A- or T-pose) stay well above it.
  const arms = limbInfo.filter((l) => l.bones.length > 0 && l.minY - floor > 0.35 * (rootY - floor));
  const shoulderY = arms.length ? arms.reduce((s, l) => s + rest[l.bones[l.upper]![0] * 3 + 1]!, 0) / arms.length : NaN;
  const stature = Number.isFinite(shoulderY) ? (shoulderY - floor) / 0.82 : (Math.max(...Array.from({ length: N }, (_, i) => rest[i * 3 + 1]!)) - floor) / 0.93;
  const torsoSpan = Number.isFinite(shoulderY) && shoulderY > rootY ? shoulderY - rootY : 0.29 * stature;

  const segments: Segment[] = [];
  const limbRadius = new Map<number, number>(); // point → radius at that point (for off-path branches)
  limbInfo.forEach((l, li) => {
    const isArm = arms.includes(l);
    const R = isArm ? ARM : LEG;
    const colour = l.side === 'right' ? palette.body.right : l.side === 'left' ? palette.body.left : palette.body.centre;
    const r = (v: number) => v * stature;
    l.bones.forEach(([a, b], k) => {
      let r0: number, r1: number, bulge = 0;
      if (k < l.upper) [r0, r1] = [r(R.girdle), r(R.girdle)];
      else if (k === l.upper) [r0, r1, bulge] = [r(R.upper), r(R.mid), r(R.bulgeUpper)];
      else if (k === l.upper + 1) [r0, r1, bulge] = [r(R.mid), r(R.end), r(R.bulgeLower)];
      else [r0, r1] = [k === l.upper + 2 ? r(R.end) : limbRadius.get(a)!, r(R.tip)];
      limbRadius.set(a, limbRadius.get(a) ?? r0);
      limbRadius.set(b, r1);
      const f = (t: number) => lerp(r0, r1, t) + bulge * Math.sin(Math.PI * Math.min(1, t * 1.4));
      segments.push({ from: a, to: b, lateral: f, depth: f, colour });
    });
    // Branches off the main path (heels, thumbs): thinner, tapering.
    for (let i = 0; i < N; i++) {
      if (limbOf[i] !== li) continue;
      const a = parentOf(i);
      if (l.bones.some(([x, y]) => x === a && y === i) || len(a, i) < EPS || !limbRadius.has(a)) continue;
      const r0 = 0.7 * limbRadius.get(a)!;
      segments.push({ from: a, to: i, lateral: (t) => lerp(r0, 0.6 * r0, t), depth: (t) => lerp(r0, 0.6 * r0, t), colour });
    }
  });

  // Torso and neck: every bone between two central points, girth by height.
  const tauOf = (y: number) => (y - rootY) / torsoSpan;
  let top = 0;
  for (let i = 0; i < N; i++) if (limbOf[i]! < 0 && rest[i * 3 + 1]! > rest[top * 3 + 1]!) top = i;
  for (let i = 0; i < N; i++) {
    const a = parentOf(i);
    if (a < 0 || limbOf[i]! >= 0 || len(a, i) < EPS) continue;
    const ya = rest[a * 3 + 1]!, yb = rest[i * 3 + 1]!;
    segments.push({
      from: a, to: i, colour: palette.body.centre,
      lateral: (t) => stature * torsoAt(tauOf(lerp(ya, yb, t)), 1),
      depth: (t) => stature * torsoAt(tauOf(lerp(ya, yb, t)), 2),
    });
  }

  const builder = new LatheBuilder(skel, rest, lateralAxis(rest, sides, N));
  for (const s of segments) builder.segment(s, parentOf);
  // Head: an ellipsoid on the bone that carries the highest central point; pelvis: one on the root.
  const headBone = top < J && kids[top]!.length === 0 ? top : parentOf(top);
  const headCentre = p(top).setY(floor + 0.925 * stature);
  if (headBone >= 0 && rest[top * 3 + 1]! - floor > 0.6 * stature) builder.ellipsoid(headBone, headCentre, [0.05 * stature, 0.068 * stature, 0.06 * stature], palette.body.centre);
  builder.ellipsoid(0, p(0).add(new Vector3(0, -0.02 * stature, 0)), [0.092 * stature, 0.07 * stature, 0.062 * stature], palette.body.centre);
  return builder.finish();
}

/** The rest pose's left-to-right direction (mean left point − mean right point), or +X. */
function lateralAxis(rest: Float64Array, sides: string[], N: number): Vector3 {
  const l = new Vector3(), r = new Vector3();
  let nl = 0, nr = 0;
  for (let i = 0; i < N; i++) {
    const v = new Vector3(rest[i * 3]!, rest[i * 3 + 1]!, rest[i * 3 + 2]!);
    if (sides[i] === 'left') { l.add(v); nl++; }
    if (sides[i] === 'right') { r.add(v); nr++; }
  }
  const d = nl && nr ? l.divideScalar(nl).sub(r.divideScalar(nr)).setY(0) : new Vector3(1, 0, 0);
  return d.lengthSq() > EPS ? d.normalize() : new Vector3(1, 0, 0);
}

/** Rows of AROUND vertices from one pole to the other, per piece; weights by position along the bone. */
class LatheBuilder {
  private readonly pos: number[] = [];
  private readonly col: number[] = [];
  private readonly idx: number[] = [];
  private readonly skinIndex: number[] = [];
  private readonly skinWeight: number[] = [];
  private readonly c = new Color();

  constructor(private readonly skel: Skeleton, private readonly rest: Float64Array, private readonly lateral: Vector3) {}

  private point(i: number): Vector3 {
    return new Vector3(this.rest[i * 3]!, this.rest[i * 3 + 1]!, this.rest[i * 3 + 2]!);
  }

  /** A tube from `from` to `to` with rounded ends, bound to `from`'s joint and blended with its neighbours. */
  segment(s: Segment, parentOf: (i: number) => number): void {
    const J = this.skel.numJoints;
    const a = this.point(s.from), b = this.point(s.to);
    const L = a.distanceTo(b);
    const axis = b.clone().sub(a).divideScalar(L);
    const bone = s.from;
    const before = parentOf(bone);
    const after = s.to < J ? s.to : -1;
    const r0 = Math.max(s.lateral(0), s.depth(0)), r1 = Math.max(s.lateral(1), s.depth(1));
    const blend0 = Math.min(0.45 * L, 1.5 * r0), blend1 = Math.min(0.45 * L, 1.5 * r1);
    const rows: { z: number; ru: number; rv: number }[] = [];
    for (let k = CAP_ROWS; k > 0; k--) {
      const phi = (k / CAP_ROWS) * (Math.PI / 2);
      rows.push({ z: -r0 * Math.sin(phi) * 0.8, ru: s.lateral(0) * Math.cos(phi), rv: s.depth(0) * Math.cos(phi) });
    }
    const tubeRows = Math.max(2, Math.ceil(L / (1.2 * Math.max(r0, r1, 0.01))) + 1);
    for (let k = 0; k <= tubeRows; k++) {
      const t = k / tubeRows;
      rows.push({ z: t * L, ru: s.lateral(t), rv: s.depth(t) });
    }
    for (let k = 1; k <= CAP_ROWS; k++) {
      const phi = (k / CAP_ROWS) * (Math.PI / 2);
      rows.push({ z: L + r1 * Math.sin(phi) * 0.8, ru: s.lateral(1) * Math.cos(phi), rv: s.depth(1) * Math.cos(phi) });
    }
    const weights = (z: number): [number, number][] => {
      const w: [number, number][] = [];
      let self = 1;
      if (before >= 0 && z < blend0) {
        const x = Math.max(0, z) / blend0;
        const wb = 0.5 * (1 - x) * (1 - x);
        w.push([before, wb]);
        self -= wb;
      }
      if (after >= 0 && z > L - blend1) {
        const x = Math.min(L, z);
        const u = (L - x) / blend1;
        const wa = 0.5 * (1 - u) * (1 - u);
        w.push([after, wa]);
        self -= wa;
      }
      w.push([bone, self]);
      return w;
    };
    this.lathe(a, axis, rows, weights, s.colour);
  }

  /** An ellipsoid (radii along lateral, up, depth) rigidly on one bone. */
  ellipsoid(bone: number, centre: Vector3, [rl, ry, rd]: [number, number, number], colour: number): void {
    const rows: { z: number; ru: number; rv: number }[] = [];
    const n = 2 * CAP_ROWS + 2;
    for (let k = 0; k <= n; k++) {
      const phi = -Math.PI / 2 + (k / n) * Math.PI;
      rows.push({ z: ry * Math.sin(phi), ru: rl * Math.cos(phi), rv: rd * Math.cos(phi) });
    }
    this.lathe(centre, new Vector3(0, 1, 0), rows, () => [[bone, 1]], colour);
  }

  private lathe(origin: Vector3, axis: Vector3, rows: { z: number; ru: number; rv: number }[], weights: (z: number) => [number, number][], colour: number): void {
    let u = this.lateral.clone().addScaledVector(axis, -this.lateral.dot(axis));
    if (u.lengthSq() < 0.09) u = new Vector3(0, 1, 0).cross(this.lateral).addScaledVector(axis, -new Vector3(0, 1, 0).cross(this.lateral).dot(axis));
    if (u.lengthSq() < EPS) u = new Vector3(0, 0, 1).cross(axis);
    u.normalize();
    const v = axis.clone().cross(u);
    const base = this.pos.length / 3;
    this.c.setHex(colour);
    for (const row of rows) {
      const w = weights(row.z);
      for (let k = 0; k < AROUND; k++) {
        const th = (k / AROUND) * Math.PI * 2;
        const x = origin.clone().addScaledVector(axis, row.z).addScaledVector(u, Math.cos(th) * row.ru).addScaledVector(v, Math.sin(th) * row.rv);
        this.pos.push(x.x, x.y, x.z);
        this.col.push(this.c.r, this.c.g, this.c.b);
        for (let i = 0; i < 4; i++) {
          this.skinIndex.push(w[i]?.[0] ?? 0);
          this.skinWeight.push(w[i]?.[1] ?? 0);
        }
      }
    }
    for (let r = 0; r + 1 < rows.length; r++) {
      for (let k = 0; k < AROUND; k++) {
        const a = base + r * AROUND + k, b = base + r * AROUND + ((k + 1) % AROUND);
        const c = a + AROUND, d = b + AROUND;
        this.idx.push(a, b, c, b, d, c); // outward-facing
      }
    }
  }

  finish(): BufferGeometry {
    const g = new BufferGeometry();
    g.setAttribute('position', new BufferAttribute(new Float32Array(this.pos), 3));
    g.setAttribute('color', new BufferAttribute(new Float32Array(this.col), 3));
    g.setAttribute('skinIndex', new BufferAttribute(new Uint16Array(this.skinIndex), 4));
    g.setAttribute('skinWeight', new BufferAttribute(new Float32Array(this.skinWeight), 4));
    g.setIndex(this.idx);
    g.computeVertexNormals();
    return g;
  }
}
