/**
 * Retargeting a motion onto a user's rig by matching bone directions in the world, so rest poses never have
 * to agree: a T-posed, A-posed or I-posed rig, bones with any local axes, any proportions.
 *
 * Each mapped bone of the rig is turned so that the line to its next mapped bone points where the source's
 * same two roles point this frame — the smallest swing after its parent's turn (parallel transport, so twist
 * follows the torso and never flips). The hips, and the torso bone the arms hang from, also take their twist
 * from the source: TRIAD on (their own bone, the left − right hip or upper-arm line). Bones without a source
 * direction (hands, head, fingers, anything unmapped) keep their rest pose relative to their parent.
 * The root path is the source's scaled by the ratio of leg lengths; the hips' height over the feet follows.
 *
 * Pure: the app's pose points in, local bone rotations and the hips' local position out.
 */
import { Matrix4, Quaternion, Vector3 } from 'three';
import { restPoints } from '../kinematics/joint-frames';
import type { Skeleton } from '../kinematics/skeleton';
import { mapBones, type Role } from './bone-map';
import type { Rig } from './rig';

const TORSO: Role[] = ['hips', 'spine', 'chest', 'upperChest', 'neck', 'head'];
const LIMBS: Role[][] = (['left', 'right'] as const).flatMap((s) => [
  [`${s}Shoulder`, `${s}UpperArm`, `${s}LowerArm`, `${s}Hand`],
  [`${s}UpperLeg`, `${s}LowerLeg`, `${s}Foot`, `${s}Toes`],
] as Role[][]);
const EPS = 1e-9;

/** Which of the source's points (joints, then end sites) plays each role. */
export function sourceRoles(skel: Skeleton): Partial<Record<Role, number>> {
  const names = [...skel.jointNames, ...skel.endSites.map((e) => e.name)];
  const map = mapBones(names);
  return Object.fromEntries(Object.entries(map.bones).map(([r, n]) => [r, names.indexOf(n)]));
}

/** Two source points: the direction from one to the other this frame. */
type Pair = [number, number];

type Rule =
  | { kind: 'inherit' }
  | { kind: 'swing'; child: number; src: Pair }
  | { kind: 'triad'; child: number; src: Pair; sideT: Pair; sideS: Pair; restBasisT: Matrix4 };

export interface RetargetReport {
  /** Rig bones that follow a source direction, by role (the rest keep their rest pose relative to the parent). */
  driven: Role[];
  /** Root path scale: the rig's leg length over the source's. */
  scale: number;
}

export class Retargeter {
  /** Local rotation of every rig bone, written by solve(). */
  readonly local: Quaternion[];
  /** The hips' local position, written by solve(). */
  readonly hipsPosition = new Vector3();
  readonly report: RetargetReport;
  private readonly world: Quaternion[];
  private readonly rules: Rule[];
  private readonly restInverse: Quaternion[];
  private readonly parentRestRotation: Quaternion[];
  private readonly hips: number;
  private readonly hipsParentInverse: Matrix4;
  private readonly numJoints: number;
  private dy: number;
  private readonly srcHips: number;
  private readonly hipsWorld = new Vector3();
  /** World positions of the rig's bones after positions() (metres of the loaded file's world). */
  readonly worldPosition: Vector3[];
  private readonly u = new Vector3();
  private readonly v = new Vector3();
  private readonly w = new Vector3();
  private readonly q = new Quaternion();
  private readonly delta = new Quaternion();
  private readonly m = new Matrix4();
  private readonly n = new Matrix4();

  constructor(private readonly rig: Rig, skel: Skeleton) {
    const B = rig.names.length;
    const src = sourceRoles(skel);
    const T = rig.roles;
    this.numJoints = skel.numJoints;
    if (T.hips === undefined) throw new Error('the rig has no hips bone: nothing to carry the motion');
    this.hips = T.hips;
    this.local = rig.restLocalRotation.map((q) => q.clone());
    this.world = rig.restWorldRotation.map((q) => q.clone());
    this.restInverse = rig.restWorldRotation.map((q) => q.clone().invert());
    this.parentRestRotation = rig.parentRestWorld.map((m) => new Quaternion().setFromRotationMatrix(new Matrix4().extractRotation(m)));
    this.hipsParentInverse = rig.parentRestWorld[this.hips]!.clone().invert();
    this.rules = Array.from({ length: B }, (): Rule => ({ kind: 'inherit' }));
    const srcRest = restPoints(skel);
    const sp = (i: number) => new Vector3(srcRest[i * 3]!, srcRest[i * 3 + 1]!, srcRest[i * 3 + 2]!);
    const tp = (i: number) => rig.restWorldPosition[i]!;

    // Torso: each rig bone towards the next torso bone; the source's segment that spans the same roles.
    const tChain = TORSO.filter((r) => T[r] !== undefined);
    const sChain = TORSO.filter((r) => src[r] !== undefined);
    const armsFrom = tChain.filter((r) => r !== 'hips' && r !== 'neck' && r !== 'head').at(-1);
    for (let k = 0; k + 1 < tChain.length; k++) {
      const role = tChain[k]!;
      const at = TORSO.indexOf(role);
      const s = sChain.filter((r) => TORSO.indexOf(r) <= at).at(-1);
      const sNext = s === undefined ? undefined : sChain[sChain.indexOf(s) + 1];
      if (s === undefined || sNext === undefined) continue;
      const child = T[tChain[k + 1]!]!;
      const pair: Pair = [src[s]!, src[sNext]!];
      const side = role === 'hips' ? (['leftUpperLeg', 'rightUpperLeg'] as const) : role === armsFrom ? (['leftUpperArm', 'rightUpperArm'] as const) : null;
      if (side && T[side[0]] !== undefined && T[side[1]] !== undefined && src[side[0]] !== undefined && src[side[1]] !== undefined) {
        const sideT: Pair = [T[side[0]]!, T[side[1]]!];
        const restBasisT = basis(tp(child).clone().sub(tp(T[role]!)), tp(sideT[0]).clone().sub(tp(sideT[1])), new Matrix4()).transpose();
        this.rules[T[role]!] = { kind: 'triad', child, src: pair, sideT, sideS: [src[side[0]]!, src[side[1]]!], restBasisT };
      } else {
        this.rules[T[role]!] = { kind: 'swing', child, src: pair };
      }
    }
    // Limbs: a bone towards the next bone of its limb the rig has, when the source has both roles.
    for (const limb of LIMBS) {
      const tl = limb.filter((r) => T[r] !== undefined);
      for (let k = 0; k + 1 < tl.length; k++) {
        const [a, b] = [tl[k]!, tl[k + 1]!];
        if (src[a] !== undefined && src[b] !== undefined) this.rules[T[a]!] = { kind: 'swing', child: T[b]!, src: [src[a]!, src[b]!] };
      }
    }
    this.report = {
      driven: (Object.entries(T) as [Role, number][]).filter(([, i]) => this.rules[i]!.kind !== 'inherit').map(([r]) => r),
      scale: 1,
    };

    // Proportions: the root path scales by leg length; the hips' height over the feet by the same, corrected.
    const legLength = (p: (i: number) => Vector3, roles: Partial<Record<Role, number>>) => {
      let sum = 0, n = 0;
      for (const s of ['left', 'right'] as const) {
        const [h, k, f] = [roles[`${s}UpperLeg`], roles[`${s}LowerLeg`], roles[`${s}Foot`]];
        if (h === undefined || k === undefined || f === undefined) continue;
        sum += p(h).distanceTo(p(k)) + p(k).distanceTo(p(f));
        n++;
      }
      return n ? sum / n : NaN;
    };
    const lt = legLength(tp, T), ls = legLength(sp, src);
    const scale = Number.isFinite(lt) && Number.isFinite(ls) && ls > EPS ? lt / ls : 1;
    this.report.scale = scale;
    // Feet on the floor: at the source's rest pose the rig's lowest foot bone is as high as the source's, scaled.
    this.srcHips = src.hips ?? 0;
    this.dy = 0;
    this.worldPosition = rig.restWorldPosition.map((p) => p.clone());
    const feet: Role[] = ['leftFoot', 'rightFoot', 'leftToes', 'rightToes'];
    const srcLow = Math.min(...feet.flatMap((r) => (src[r] === undefined ? [] : [srcRest[src[r]! * 3 + 1]!])));
    this.solve(Float32Array.from(srcRest), true);
    this.positions();
    const rigLow = Math.min(...feet.flatMap((r) => (T[r] === undefined ? [] : [this.worldPosition[T[r]!]!.y])));
    if (Number.isFinite(srcLow) && Number.isFinite(rigLow)) this.dy = scale * srcLow - rigLow;
  }

  /** points: the source's [J (+E when withEnds), 3] world positions of one frame. */
  solve(points: ArrayLike<number>, withEnds: boolean): void {
    const { rig } = this;
    const usable = (p: Pair) => withEnds || (p[0] < this.numJoints && p[1] < this.numJoints);
    for (const i of rig.order) {
      const parent = rig.parents[i]!;
      // The parent's turn from its rest (none above the rig's bones).
      if (parent >= 0) this.delta.multiplyQuaternions(this.world[parent]!, this.restInverse[parent]!);
      else this.delta.identity();
      const rule = this.rules[i]!;
      const out = this.world[i]!;
      out.multiplyQuaternions(this.delta, rig.restWorldRotation[i]!);
      if (rule.kind !== 'inherit' && usable(rule.src)) {
        const to = direction(points, rule.src, this.v);
        if (rule.kind === 'triad' && usable(rule.sideS)) {
          basis(to, direction(points, rule.sideS, this.w), this.m);
          if (this.m.determinant() > 0.5) {
            this.m.multiply(rule.restBasisT);
            out.setFromRotationMatrix(this.m).multiply(rig.restWorldRotation[i]!);
          }
        } else if (to.lengthSq() > EPS) {
          const from = this.u.subVectors(rig.restWorldPosition[rule.child]!, rig.restWorldPosition[i]!).normalize().applyQuaternion(this.delta);
          out.premultiply(this.q.setFromUnitVectors(from, to.normalize()));
        }
      }
      const parentWorld = parent >= 0 ? this.world[parent]! : this.parentRestRotation[i]!;
      this.local[i]!.copy(parentWorld).invert().multiply(out);
    }
    const h = this.srcHips;
    const s = this.report.scale;
    this.hipsWorld.set(points[h * 3]! * s, points[h * 3 + 1]! * s + this.dy, points[h * 3 + 2]! * s);
    this.hipsPosition.copy(this.hipsWorld).applyMatrix4(this.hipsParentInverse);
  }

  /** World positions of the rig's bones for the last solve() (each bone's rest offset turned by its parent). */
  positions(): Vector3[] {
    const { rig } = this;
    for (const i of rig.order) {
      const p = rig.parents[i]!;
      const out = this.worldPosition[i]!;
      if (i === this.hips) out.copy(this.hipsWorld);
      else if (p < 0) out.copy(rig.restWorldPosition[i]!);
      else {
        this.delta.multiplyQuaternions(this.world[p]!, this.restInverse[p]!);
        out.subVectors(rig.restWorldPosition[i]!, rig.restWorldPosition[p]!).applyQuaternion(this.delta).add(this.worldPosition[p]!);
      }
    }
    return this.worldPosition;
  }

  /** World rotation of a rig bone after the last solve(). */
  worldRotation(bone: number): Quaternion {
    return this.world[bone]!;
  }
}

function direction(points: ArrayLike<number>, [a, b]: Pair, out: Vector3): Vector3 {
  return out.set(points[b * 3]! - points[a * 3]!, points[b * 3 + 1]! - points[a * 3 + 1]!, points[b * 3 + 2]! - points[a * 3 + 2]!);
}

/** An orthonormal basis (columns): a, then a × b, then their cross — the first direction kept exactly. */
const bx = new Vector3(), by = new Vector3(), bz = new Vector3();
function basis(a: Vector3, b: Vector3, out: Matrix4): Matrix4 {
  bx.copy(a).normalize();
  by.copy(a).cross(b).normalize();
  bz.copy(bx).cross(by);
  return out.makeBasis(bx, by, bz);
}
