// The body (issue 27) on the three skeletons the app loads — the shipped 15-joint humanoid, HumanAct12's SMPL-24
// and a BVH folder's CMU-31 (tests/web/fixtures, as exported by the e2e specs' CLI runs): joint rotations
// recovered from FK positions put every drawn bone exactly on its child, and the skinned surface wraps the pose.
import { readFileSync } from 'node:fs';
import { Matrix4, Vector3 } from 'three';
import { describe, expect, it } from 'vitest';
import { forwardKinematics } from '../../web/src/kinematics/fk';
import { JointFrames } from '../../web/src/kinematics/joint-frames';
import { buildSkeleton } from '../../web/src/kinematics/skeleton';
import type { Skeleton } from '../../web/src/kinematics/skeleton';
import { skeletonSchema } from '../../web/src/manifest/schema';
import { buildBodyGeometry } from '../../web/src/scene/body-shape';
import { mulberry } from './body-helpers';
import { modelJson } from './helpers';

const kinds: [string, Skeleton][] = [
  ['humanoid-15 (shipped)', buildSkeleton(skeletonSchema.parse(modelJson('skeleton.json')))],
  ['SMPL-24 (HumanAct12)', buildSkeleton(skeletonSchema.parse(JSON.parse(readFileSync('tests/web/fixtures/skeleton-smpl24.json', 'utf8'))))],
  ['CMU-31 (BVH folder)', buildSkeleton(skeletonSchema.parse(JSON.parse(readFileSync('tests/web/fixtures/skeleton-cmu31.json', 'utf8'))))],
];

/** Frames of random local rotations (up to `spread` rad about a random axis per joint) and a random root. */
function randomPoses(skel: Skeleton, frames: number, spread: number, seed: number): Float32Array[] {
  const rnd = mulberry(seed);
  const J = skel.numJoints;
  const motion = new Float64Array(frames * (3 + 6 * J));
  const m = new Matrix4();
  for (let t = 0; t < frames; t++) {
    const o = t * (3 + 6 * J);
    motion.set([rnd() * 2 - 1, 0.9 + rnd() * 0.2, rnd() * 2 - 1], o);
    for (let j = 0; j < J; j++) {
      const axis = new Vector3(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
      const e = m.makeRotationAxis(axis, (j === 0 ? Math.PI : spread) * (rnd() * 2 - 1)).elements; // column-major
      motion.set([e[0]!, e[4]!, e[1]!, e[5]!, e[2]!, e[6]!], o + 3 + 6 * j);
    }
  }
  const poses = forwardKinematics(skel, motion, frames);
  const E = skel.endSites.length;
  return Array.from({ length: frames }, (_, t) => {
    const out = new Float32Array((J + E) * 3);
    out.set(poses.joints.subarray(t * J * 3, (t + 1) * J * 3));
    out.set(poses.endSites.subarray(t * E * 3, (t + 1) * E * 3), J * 3);
    return out;
  });
}

const boneMatrices = (f: JointFrames, points: Float32Array) =>
  f.rotations.map((q, j) => new Matrix4().compose(new Vector3().fromArray(points, j * 3), q, new Vector3(1, 1, 1))
    .multiply(new Matrix4().makeTranslation(-f.rest[j * 3]!, -f.rest[j * 3 + 1]!, -f.rest[j * 3 + 2]!)));

function distanceToSegment(p: Vector3, a: Vector3, b: Vector3): number {
  const ab = b.clone().sub(a);
  const t = Math.min(1, Math.max(0, p.clone().sub(a).dot(ab) / (ab.lengthSq() || 1)));
  return p.distanceTo(a.clone().addScaledVector(ab, t));
}

describe.each(kinds)('body on %s', (_, skel) => {
  const J = skel.numJoints;
  const frames = new JointFrames(skel);
  const parentOf = (i: number) => (i < J ? skel.parents[i]! : skel.endSites[i - J]!.parent);
  const N = J + skel.endSites.length;
  const drawnBones = [...Array(N).keys()].filter((c) => parentOf(c) >= 0).filter((c) => {
    const p = parentOf(c);
    return Math.hypot(frames.rest[c * 3]! - frames.rest[p * 3]!, frames.rest[c * 3 + 1]! - frames.rest[p * 3 + 1]!, frames.rest[c * 3 + 2]! - frames.rest[p * 3 + 2]!) > 1e-6;
  });

  it('recovered rotations carry every drawn bone onto its child (random poses, within 1e-4 m)', () => {
    let worst = 0;
    for (const points of randomPoses(skel, 20, 1.2, 7)) {
      frames.solve(points, true);
      const M = boneMatrices(frames, points);
      for (const c of drawnBones) {
        const p = parentOf(c);
        const got = new Vector3().fromArray(frames.rest, c * 3).applyMatrix4(M[p]!);
        worst = Math.max(worst, got.distanceTo(new Vector3().fromArray(points, c * 3)));
      }
    }
    expect(drawnBones.length).toBeGreaterThan(J / 2);
    expect(worst).toBeLessThan(1e-4);
  });

  it('the rest pose gives identity rotations', () => {
    frames.solve(Float32Array.from(frames.rest), true);
    for (const q of frames.rotations) expect(Math.abs(q.w)).toBeCloseTo(1, 5);
  });

  const geometry = buildBodyGeometry(skel, frames.rest);
  const pos = geometry.getAttribute('position');
  const idx = geometry.getAttribute('skinIndex');
  const wt = geometry.getAttribute('skinWeight');

  it('has smooth skin weights: four per vertex, summing to 1, on real joints, blended at the joints', () => {
    let blended = 0;
    for (let v = 0; v < pos.count; v++) {
      let sum = 0;
      let nonzero = 0;
      for (let k = 0; k < 4; k++) {
        const w = wt.getComponent(v, k);
        expect(w).toBeGreaterThanOrEqual(0);
        sum += w;
        if (w > 1e-6) {
          nonzero++;
          expect(idx.getComponent(v, k)).toBeLessThan(J);
        }
      }
      expect(sum).toBeCloseTo(1, 6);
      if (nonzero > 1) blended++;
    }
    expect(blended / pos.count).toBeGreaterThan(0.2);
  });

  it('the skinned surface wraps the posed skeleton: every vertex near a bone, none far', () => {
    const height = Math.max(...Array.from({ length: N }, (_, i) => frames.rest[i * 3 + 1]!)) - Math.min(...Array.from({ length: N }, (_, i) => frames.rest[i * 3 + 1]!));
    for (const points of randomPoses(skel, 5, 0.8, 11)) {
      frames.solve(points, true);
      const M = boneMatrices(frames, points);
      const segs = drawnBones.map((c) => [new Vector3().fromArray(points, parentOf(c) * 3), new Vector3().fromArray(points, c * 3)] as const);
      const d: number[] = [];
      for (let v = 0; v < pos.count; v += 3) {
        const rest = new Vector3().fromBufferAttribute(pos, v);
        const x = new Vector3();
        for (let k = 0; k < 4; k++) x.addScaledVector(rest.clone().applyMatrix4(M[idx.getComponent(v, k)]!), wt.getComponent(v, k));
        d.push(Math.min(...segs.map(([a, b]) => distanceToSegment(x, a, b))));
      }
      d.sort((a, b) => a - b);
      expect(d[d.length - 1]! / height, 'farthest vertex / height').toBeLessThan(0.16);
      expect(d[d.length >> 1]! / height, 'median vertex / height').toBeLessThan(0.06);
    }
  });
});
