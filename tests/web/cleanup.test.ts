// The browser's decode-time clean-ups against Python's (tests/vectors/sixd_repair.json, foot_lock.json).
import { describe, expect, it } from 'vitest';
import { footSkating, lockFeet, legsOf } from '../../web/src/kinematics/foot-lock';
import { buildSkeleton } from '../../web/src/kinematics/skeleton';
import { sixdToMatrix } from '../../web/src/kinematics/sixd';
import { repairUnreliableSixd } from '../../web/src/kinematics/sixd-repair';
import { skeletonSchema } from '../../web/src/manifest/schema';
import { modelJson, vectors } from './helpers';

const skeleton = buildSkeleton(skeletonSchema.parse(modelJson('skeleton.json')));
const J = skeleton.numJoints;

interface RepairCase { action: string; length: number; seed: number; motion: number[][]; repaired_sixd: number[][][] }
interface LockCase {
  action: string; length: number; joints: number[][][]; end_sites: number[][][];
  locked_joints: number[][][]; locked_end_sites: number[][][]; planted: number[][];
  skating_m_s: number; locked_skating_m_s: number;
}

const maxAbs = (a: ArrayLike<number>, b: ArrayLike<number>) => {
  expect(a.length).toBe(b.length);
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i]! - b[i]!));
  return m;
};
const matrices = (motion: Float32Array | Float64Array, T: number, offset: number, stride: number) => {
  const out = new Float64Array(T * J * 9);
  for (let t = 0; t < T; t++) for (let j = 0; j < J; j++) sixdToMatrix(motion, t * stride + offset + 6 * j, out, (t * J + j) * 9);
  return out;
};
const rootStep = (R: Float64Array, t: number) => { // degrees turned by the root from frame t to t + 1
  let tr = 0;
  for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) tr += R[(t * J) * 9 + r * 3 + c]! * R[((t + 1) * J) * 9 + r * 3 + c]!;
  return (Math.acos(Math.min(1, Math.max(-1, (tr - 1) / 2))) * 180) / Math.PI;
};

describe('6D repair reproduces tests/vectors/sixd_repair.json', () => {
  const { cases } = vectors<{ cases: RepairCase[] }>('sixd_repair.json');
  for (const c of cases) {
    const T = c.length;
    const motion = Float32Array.from(c.motion.flat());
    it(`${c.action} @${T} s${c.seed}: repaired rotations within 1e-5, and no flip left`, () => {
      const repaired = repairUnreliableSixd(motion, T, J);
      const ours = matrices(repaired, T, 3, 3 + 6 * J);
      const python = matrices(Float64Array.from(c.repaired_sixd.flat(2)), T, 0, 6 * J);
      expect(maxAbs(ours, python)).toBeLessThan(1e-5);
      const raw = matrices(motion, T, 3, 3 + 6 * J);
      const steps = (R: Float64Array) => Math.max(...Array.from({ length: T - 1 }, (_, t) => rootStep(R, t)));
      expect(steps(raw)).toBeGreaterThan(100); // the case was picked for its flip
      expect(steps(ours)).toBeLessThan(60);
      for (let i = 0; i < T * (3 + 6 * J); i += 3 + 6 * J) expect(repaired.slice(i, i + 3)).toEqual(motion.slice(i, i + 3));
    });
  }
});

describe('foot locking reproduces tests/vectors/foot_lock.json', () => {
  const data = vectors<{ fps: number; cases: LockCase[] }>('foot_lock.json');
  it('finds both legs of the shipped skeleton', () => {
    const legs = legsOf(skeleton);
    expect(legs.map((l) => skeleton.jointNames[l.ankle])).toEqual(['left_ankle', 'right_ankle']);
    expect(legs.map((l) => l.feet.length)).toEqual([2, 2]);
  });
  for (const c of data.cases) {
    const T = c.length;
    it(`${c.action} @${T}: the same contacts exactly, positions within 1e-5 m, feet above the floor`, () => {
      const out = lockFeet(skeleton, Float32Array.from(c.joints.flat(2)), Float32Array.from(c.end_sites.flat(2)), T, data.fps);
      expect(Array.from(out.planted)).toEqual(c.planted.flat());
      expect(maxAbs(out.joints, c.locked_joints.flat(2))).toBeLessThan(1e-5);
      expect(maxAbs(out.endSites, c.locked_end_sites.flat(2))).toBeLessThan(1e-5);
      const E = skeleton.endSites.length;
      const raw = [Float32Array.from(c.joints.flat(2)), Float32Array.from(c.end_sites.flat(2))] as const;
      expect(footSkating(skeleton, raw[0], raw[1], T, data.fps)).toBeCloseTo(c.skating_m_s, 4);
      expect(footSkating(skeleton, out.joints, out.endSites, T, data.fps)).toBeCloseTo(c.locked_skating_m_s, 4);
      for (let t = 0; t < T; t++) for (const e of [1, 2, 3, 4]) expect(out.endSites[(t * E + e) * 3 + 1]!).toBeGreaterThan(-1e-5);
    });
  }
});
