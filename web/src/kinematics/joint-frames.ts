/**
 * Joint rotations recovered from joint positions alone — every motion the app draws has positions (real
 * samples have nothing else), so the body is skinned from them rather than from the decoder's 6D output.
 *
 * A joint whose children span a plane (pelvis, chest) is turned by TRIAD: the rotation taking its two most
 * orthogonal rest bone directions onto the current ones. A chain joint (one child: knee, elbow) inherits its
 * parent's rotation and adds the smallest swing that points its bone at the child — parallel transport, so
 * the twist along a limb follows the torso and never flips. Zero-length bones (CMU's LHipJoint) are looked
 * through to the first child that is away from the joint.
 */
import { Matrix4, Quaternion, Vector3 } from 'three';
import type { Skeleton } from './skeleton';

const EPS = 1e-6;

/** Rest positions of the joints, then the end sites ([J + E, 3], metres): FK with every rotation the identity. */
export function restPoints(skel: Skeleton): Float64Array {
  const J = skel.numJoints;
  const out = new Float64Array((J + skel.endSites.length) * 3);
  for (let j = 0; j < J; j++) {
    const p = skel.parents[j]!;
    for (let k = 0; k < 3; k++) out[j * 3 + k] = (p >= 0 ? out[p * 3 + k]! : 0) + skel.offsets[j * 3 + k]!;
  }
  skel.endSites.forEach((e, i) => {
    for (let k = 0; k < 3; k++) out[(J + i) * 3 + k] = out[e.parent * 3 + k]! + e.offset[k]!;
  });
  return out;
}

/** Point indices that are children of each joint (joints, then end sites as J + i). */
export function childPoints(skel: Skeleton): number[][] {
  const kids: number[][] = Array.from({ length: skel.numJoints }, () => []);
  for (let j = 0; j < skel.numJoints; j++) if (skel.parents[j]! >= 0) kids[skel.parents[j]!]!.push(j);
  skel.endSites.forEach((e, i) => kids[e.parent]!.push(skel.numJoints + i));
  return kids;
}

/** Parents before children (the files are in that order already; this does not rely on it). */
export function topologicalOrder(skel: Skeleton): number[] {
  const kids = childPoints(skel);
  const order: number[] = [];
  const stack = [...Array(skel.numJoints).keys()].filter((j) => skel.parents[j]! < 0);
  while (stack.length) {
    const j = stack.pop()!;
    order.push(j);
    for (const c of kids[j]!) if (c < skel.numJoints) stack.push(c);
  }
  return order;
}

type Rule = { kind: 'inherit' } | { kind: 'chain'; target: number } | { kind: 'triad'; a: number; b: number; restBasisT: Matrix4 };

export class JointFrames {
  readonly rest: Float64Array;
  /** Current rotation of each joint (rest → now), written by solve(). */
  readonly rotations: Quaternion[];
  private readonly order: number[];
  private readonly rules: { withEnds: Rule[]; jointsOnly: Rule[] };
  private readonly u = new Vector3();
  private readonly v = new Vector3();
  private readonly w = new Vector3();
  private readonly q = new Quaternion();
  private readonly m = new Matrix4();

  constructor(private readonly skel: Skeleton) {
    this.rest = restPoints(skel);
    this.order = topologicalOrder(skel);
    this.rotations = Array.from({ length: skel.numJoints }, () => new Quaternion());
    this.rules = { withEnds: this.buildRules(true), jointsOnly: this.buildRules(false) };
  }

  private restVector(from: number, to: number, out: Vector3): Vector3 {
    return out.set(this.rest[to * 3]! - this.rest[from * 3]!, this.rest[to * 3 + 1]! - this.rest[from * 3 + 1]!, this.rest[to * 3 + 2]! - this.rest[from * 3 + 2]!);
  }

  /** Children away from j, looking through zero-length bones. */
  private targets(j: number, kids: number[][], withEnds: boolean): number[] {
    const out: number[] = [];
    const visit = (c: number) => {
      if (!withEnds && c >= this.skel.numJoints) return;
      if (this.restVector(j, c, this.u).length() > EPS) out.push(c);
      else if (c < this.skel.numJoints) kids[c]!.forEach(visit);
    };
    kids[j]!.forEach(visit);
    return out;
  }

  private buildRules(withEnds: boolean): Rule[] {
    const kids = childPoints(this.skel);
    return Array.from({ length: this.skel.numJoints }, (_, j): Rule => {
      const t = this.targets(j, kids, withEnds);
      // Direct children are rigid with each other under FK; ones looked through a zero-length bone are not,
      // so a pair of direct children is preferred, and otherwise a direct child goes first (TRIAD keeps the
      // first direction exact): every bone that is drawn then ends exactly on its child.
      const direct = (c: number) => kids[j]!.includes(c);
      const pairOf = (cands: number[]): [number, number] | null => {
        let best = 0.2; // below this |sin| the pair is too close to collinear to fix a twist
        let pair: [number, number] | null = null;
        for (let i = 0; i < cands.length; i++) {
          for (let k = i + 1; k < cands.length; k++) {
            const s = this.restVector(j, cands[i]!, this.u).normalize().cross(this.restVector(j, cands[k]!, this.v).normalize()).length();
            if (s > best) [best, pair] = [s, direct(cands[k]!) && !direct(cands[i]!) ? [cands[k]!, cands[i]!] : [cands[i]!, cands[k]!]];
          }
        }
        return pair;
      };
      const pair = pairOf(t.filter(direct)) ?? pairOf(t);
      if (pair) {
        basis(this.restVector(j, pair[0], this.u), this.restVector(j, pair[1], this.v), this.m);
        return { kind: 'triad', a: pair[0], b: pair[1], restBasisT: this.m.clone().transpose() };
      }
      return t.length ? { kind: 'chain', target: t.find(direct) ?? t[0]! } : { kind: 'inherit' };
    });
  }

  /** points: [J (+E when withEnds), 3] world positions of one frame. */
  solve(points: ArrayLike<number>, withEnds: boolean): void {
    const rules = withEnds ? this.rules.withEnds : this.rules.jointsOnly;
    for (const j of this.order) {
      const rule = rules[j]!;
      const p = this.skel.parents[j]!;
      const out = this.rotations[j]!;
      const parent = p >= 0 ? this.rotations[p]! : this.q.identity();
      if (rule.kind === 'triad') {
        basis(current(points, j, rule.a, this.u), current(points, j, rule.b, this.v), this.m);
        if (this.m.determinant() > 0.5) {
          out.setFromRotationMatrix(this.m.multiply(rule.restBasisT));
          continue;
        }
        out.copy(parent); // degenerate now (bones collapsed): keep the parent's turn
      } else if (rule.kind === 'chain') {
        const from = this.restVector(j, rule.target, this.u).normalize().applyQuaternion(parent);
        const to = current(points, j, rule.target, this.v);
        if (to.lengthSq() < EPS * EPS) out.copy(parent);
        else out.setFromUnitVectors(from, to.normalize()).multiply(parent);
      } else {
        out.copy(parent);
      }
    }
  }
}

function current(points: ArrayLike<number>, from: number, to: number, out: Vector3): Vector3 {
  return out.set(points[to * 3]! - points[from * 3]!, points[to * 3 + 1]! - points[from * 3 + 1]!, points[to * 3 + 2]! - points[from * 3 + 2]!);
}

/** An orthonormal basis (columns) from two directions: a, then a × b, then their cross. */
const bx = new Vector3(), by = new Vector3(), bz = new Vector3();
function basis(a: Vector3, b: Vector3, out: Matrix4): Matrix4 {
  bx.copy(a).normalize();
  by.copy(a).cross(b).normalize();
  bz.copy(bx).cross(by);
  return out.makeBasis(bx, by, bz);
}
