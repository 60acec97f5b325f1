// Retargeting onto a user's rig: a rig the test builds with another naming scheme (Mixamo's, CMU's), another
// rest pose (A or T), other proportions, centimetres and random bone axes plays motions of the three skeletons
// the app loads, and each of its driven bones points where the source's same bone points, frame by frame,
// within 0.5°; the root path scales by leg length; a rig without a bone is told which.
import { readFileSync } from 'node:fs';
import { Matrix4, Vector3 } from 'three';
import { describe, expect, it } from 'vitest';
import { forwardKinematics } from '../../web/src/kinematics/fk';
import { buildSkeleton, type Skeleton } from '../../web/src/kinematics/skeleton';
import { skeletonSchema } from '../../web/src/manifest/schema';
import { missingNotice } from '../../web/src/retarget/bone-map';
import { Retargeter } from '../../web/src/retarget/retarget';
import { rigFromObject } from '../../web/src/retarget/rig';
import { mulberry } from './body-helpers';
import { modelJson } from './helpers';
import { buildTestRig, type RigOptions } from './rig-fixture';

const MAX_DEG = 0.5;
const fixture = (f: string) => buildSkeleton(skeletonSchema.parse(JSON.parse(readFileSync(f, 'utf8'))));
const humanoid = buildSkeleton(skeletonSchema.parse(modelJson('skeleton.json')));

/** Rig bone (Mixamo's name, unprefixed) → its child, and the source's two points for that bone, per skeleton. */
const PAIRS: Record<string, [string, string, [string, string]][]> = {
  humanoid: [
    ['Hips', 'Spine', ['root', 'chest']], ['Spine', 'Spine1', ['chest', 'neck']], ['Spine2', 'Neck', ['chest', 'neck']], ['Neck', 'Head', ['neck', 'head']],
    ...(['Left', 'Right'] as const).flatMap((S): [string, string, [string, string]][] => {
      const s = S.toLowerCase();
      return [
        [`${S}Arm`, `${S}ForeArm`, [`${s}_shoulder`, `${s}_elbow`]], [`${S}ForeArm`, `${S}Hand`, [`${s}_elbow`, `${s}_wrist`]],
        [`${S}UpLeg`, `${S}Leg`, [`${s}_hip`, `${s}_knee`]], [`${S}Leg`, `${S}Foot`, [`${s}_knee`, `${s}_ankle`]], [`${S}Foot`, `${S}ToeBase`, [`${s}_ankle`, `${s}_toe`]],
      ];
    }),
  ],
  smpl: [
    ['Hips', 'Spine', ['pelvis', 'spine1']], ['Spine1', 'Spine2', ['spine2', 'spine3']], ['Neck', 'Head', ['neck', 'head']],
    ...(['Left', 'Right'] as const).flatMap((S): [string, string, [string, string]][] => {
      const s = S.toLowerCase();
      return [
        [`${S}Shoulder`, `${S}Arm`, [`${s}_collar`, `${s}_shoulder`]], [`${S}Arm`, `${S}ForeArm`, [`${s}_shoulder`, `${s}_elbow`]],
        [`${S}UpLeg`, `${S}Leg`, [`${s}_hip`, `${s}_knee`]], [`${S}Leg`, `${S}Foot`, [`${s}_knee`, `${s}_ankle`]], [`${S}Foot`, `${S}ToeBase`, [`${s}_ankle`, `${s}_foot`]],
      ];
    }),
  ],
  cmu: [
    ['Neck', 'Head', ['Neck1', 'Head']],
    ...(['Left', 'Right'] as const).flatMap((S): [string, string, [string, string]][] => [
      [`${S}Shoulder`, `${S}Arm`, [`${S}Shoulder`, `${S}Arm`]], [`${S}Arm`, `${S}ForeArm`, [`${S}Arm`, `${S}ForeArm`]], [`${S}ForeArm`, `${S}Hand`, [`${S}ForeArm`, `${S}Hand`]],
      [`${S}UpLeg`, `${S}Leg`, [`${S}UpLeg`, `${S}Leg`]], [`${S}Leg`, `${S}Foot`, [`${S}Leg`, `${S}Foot`]], [`${S}Foot`, `${S}ToeBase`, [`${S}Foot`, `${S}ToeBase`]],
    ]),
  ],
};

/** Frames of random local rotations (up to ±1 rad per joint, any root turn) through our FK, with end sites. */
function randomPoses(skel: Skeleton, frames: number, seed: number): Float32Array[] {
  const rnd = mulberry(seed);
  const J = skel.numJoints, E = skel.endSites.length;
  const motion = new Float64Array(frames * (3 + 6 * J));
  const m = new Matrix4();
  for (let t = 0; t < frames; t++) {
    const o = t * (3 + 6 * J);
    motion.set([rnd() * 4 - 2, 0.8 + rnd() * 0.3, rnd() * 4 - 2], o);
    for (let j = 0; j < J; j++) {
      const axis = new Vector3(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
      const e = m.makeRotationAxis(axis, (j === 0 ? Math.PI : 1) * (rnd() * 2 - 1)).elements;
      motion.set([e[0]!, e[4]!, e[1]!, e[5]!, e[2]!, e[6]!], o + 3 + 6 * j);
    }
  }
  const p = forwardKinematics(skel, motion, frames);
  return Array.from({ length: frames }, (_, t) => {
    const out = new Float32Array((J + E) * 3);
    out.set(p.joints.subarray(t * J * 3, (t + 1) * J * 3));
    out.set(p.endSites.subarray(t * E * 3, (t + 1) * E * 3), J * 3);
    return out;
  });
}

/** Plays `poses` on a test rig; the largest angle (degrees) between a rig bone and its source bone, and the hips. */
function play(skel: Skeleton, pairs: [string, string, [string, string]][], o: RigOptions, poses: Float32Array[]) {
  const { root } = buildTestRig(o);
  const rig = rigFromObject(root);
  const rt = new Retargeter(rig, skel);
  const bones: { quaternion: { copy(q: unknown): unknown }; position: Vector3 }[] = [];
  root.traverse((b) => { if ((b as { isBone?: boolean }).isBone) bones.push(b as never); });
  const prefix = o.names === 'mixamo' ? 'mixamorig:' : '';
  const cmuName = (n: string) => (o.names === 'cmu' ? ({ Neck: 'Neck1' } as Record<string, string>)[n] ?? n : n);
  const node = (n: string) => root.getObjectByName(prefix + cmuName(n))!;
  const names = [...skel.jointNames, ...skel.endSites.map((e) => e.name)];
  let worst = 0;
  const hips: [Vector3, Vector3][] = [];
  const a = new Vector3(), b = new Vector3();
  for (const pts of poses) {
    rt.solve(pts, true);
    bones.forEach((bone, i) => bone.quaternion.copy(rt.local[i]!));
    bones[rig.roles.hips!]!.position.copy(rt.hipsPosition);
    root.updateMatrixWorld(true);
    for (const [from, to, [sf, st]] of pairs) {
      const got = node(to).getWorldPosition(b).sub(node(from).getWorldPosition(a)).normalize();
      const [i, k] = [names.indexOf(sf), names.indexOf(st)];
      expect(i >= 0 && k >= 0, `${sf}, ${st} in the source`).toBe(true);
      const want = new Vector3(pts[k * 3]! - pts[i * 3]!, pts[k * 3 + 1]! - pts[i * 3 + 1]!, pts[k * 3 + 2]! - pts[i * 3 + 2]!).normalize();
      worst = Math.max(worst, (got.angleTo(want) * 180) / Math.PI);
    }
    hips.push([node('Hips').getWorldPosition(new Vector3()), new Vector3(pts[0]!, pts[1]!, pts[2]!)]);
  }
  return { worst, hips, rig, rt, root };
}

describe('retargeting onto a rig with its own names, rest pose, axes and proportions', () => {
  const cases: [string, Skeleton, string, RigOptions][] = [
    ['humanoid-15 → Mixamo A-pose, long legs, short arms', humanoid, 'humanoid', { names: 'mixamo', pose: 'A', legScale: 1.3, armScale: 0.8 }],
    ['humanoid-15 → CMU-named T-pose', humanoid, 'humanoid', { names: 'cmu', pose: 'T', legScale: 0.9, seed: 3 }],
    ['SMPL-24 → Mixamo A-pose', fixture('tests/web/fixtures/skeleton-smpl24.json'), 'smpl', { names: 'mixamo', pose: 'A', legScale: 1.1, seed: 5 }],
    ['CMU-31 → Mixamo T-pose', fixture('tests/web/fixtures/skeleton-cmu31.json'), 'cmu', { names: 'mixamo', pose: 'T', armScale: 1.2, seed: 9 }],
  ];
  it.each(cases)('%s: every driven bone within 0.5° of the source, every frame', (_, skel, kind, o) => {
    // CMU's names have no upper chest: Spine2 is not driven there, it rides on Spine1
    const pairs = PAIRS[kind]!.filter(([f]) => !(o.names === 'cmu' && f === 'Spine2'));
    const { worst, rig } = play(skel, pairs, o, randomPoses(skel, 40, 11));
    expect(rig.map.missing).toEqual([]);
    expect(worst).toBeLessThan(MAX_DEG);
  });

  it('the root path is the source\'s scaled by the ratio of leg lengths', () => {
    const o: RigOptions = { names: 'mixamo', pose: 'A', legScale: 1.3 };
    const { hips, rt } = play(humanoid, [], o, randomPoses(humanoid, 20, 4));
    // Source legs: 0.4215 + 0.4099 m; the rig's: (0.44 + 0.42) × 1.3 (plus the small offsets of layout())
    expect(rt.report.scale).toBeGreaterThan(1.3 * 0.86 / 0.8314 - 0.01);
    expect(rt.report.scale).toBeLessThan(1.3 * 0.86 / 0.8314 + 0.01);
    for (const [got, src] of hips) {
      expect(got.x).toBeCloseTo(src.x * rt.report.scale, 4);
      expect(got.z).toBeCloseTo(src.z * rt.report.scale, 4);
    }
    // Heights: a frame's rise of the source's root is the rig's rise, scaled
    const dy = (k: number) => hips[k]![0].y - hips[0]![0].y - rt.report.scale * (hips[k]![1].y - hips[0]![1].y);
    for (let k = 1; k < hips.length; k++) expect(Math.abs(dy(k))).toBeLessThan(1e-4);
  });

  it('at the source\'s rest pose an A-posed rig is brought to the source\'s hanging arms', () => {
    const J = humanoid.numJoints, E = humanoid.endSites.length;
    const rest = forwardKinematics(humanoid, Float64Array.from({ length: 3 + 6 * J }, (_, i) => (i < 3 ? [0, 0.9, 0][i]! : [1, 0, 0, 1, 0, 0][(i - 3) % 6]!)), 1);
    const pts = new Float32Array((J + E) * 3);
    pts.set(rest.joints);
    pts.set(rest.endSites, J * 3);
    const o: RigOptions = { names: 'mixamo', pose: 'A', legScale: 1.2 };
    const { worst, rt, root } = play(humanoid, PAIRS['humanoid']!, o, [pts]);
    expect(worst).toBeLessThan(MAX_DEG);
    // Feet stay on the floor: the rig's lowest foot bone (ankle or toes) is as high as the source's, scaled
    const names = [...humanoid.jointNames, ...humanoid.endSites.map((e) => e.name)];
    const srcLow = Math.min(...['left_ankle', 'left_toe'].map((n) => pts[names.indexOf(n) * 3 + 1]!));
    const rigLow = Math.min(...['mixamorig:LeftFoot', 'mixamorig:LeftToeBase'].map((n) => root.getObjectByName(n)!.getWorldPosition(new Vector3()).y));
    expect(rigLow).toBeCloseTo(srcLow * rt.report.scale, 3);
  });

  it('a rig without a bone names it in its own scheme; the rest still follows', () => {
    const o: RigOptions = { names: 'mixamo', pose: 'A', omit: ['mixamorig:LeftForeArm'] };
    const pairs = PAIRS['humanoid']!.filter(([f, t]) => f !== 'LeftArm' && f !== 'LeftForeArm' && t !== 'LeftForeArm');
    const { worst, rig } = play(humanoid, pairs, o, randomPoses(humanoid, 10, 2));
    expect(rig.map.missing).toEqual(['leftLowerArm']);
    expect(missingNotice(rig.map)).toContain('leftLowerArm (LeftForeArm)');
    expect(worst).toBeLessThan(MAX_DEG);
  });
});

describe('a VRM character', () => {
  it('is mapped by its VRMC_vrm humanoid table (whatever its bone names) and retargeted within 0.5°', async () => {
    const { testRigVrm } = await import('./rig-fixture');
    const { loadCharacter } = await import('../../web/src/scene/load-character');
    const o: RigOptions = { names: 'cmu', pose: 'A', legScale: 1.15, seed: 13 };
    const c = await loadCharacter([new File([(await testRigVrm(o)) as Uint8Array<ArrayBuffer>], 'test-rig.vrm')]);
    expect(c.rig.map.scheme).toBe('vrm');
    expect(c.notice).toBeNull();
    expect(c.rig.names[c.rig.roles.upperChest!]).toBe('Spine2'); // a CMU name the CMU table does not map
    const rt = new Retargeter(c.rig, humanoid);
    const bones: { quaternion: { copy(q: unknown): unknown }; position: Vector3 }[] = [];
    c.template.traverse((b) => { if ((b as { isBone?: boolean }).isBone) bones.push(b as never); });
    const names = [...humanoid.jointNames, ...humanoid.endSites.map((e) => e.name)];
    let worst = 0;
    for (const pts of randomPoses(humanoid, 20, 8)) {
      rt.solve(pts, true);
      bones.forEach((b, i) => b.quaternion.copy(rt.local[i]!));
      bones[c.rig.roles.hips!]!.position.copy(rt.hipsPosition);
      c.template.updateMatrixWorld(true);
      const at = (role: string) => bones[c.rig.roles[role as 'hips']!] as unknown as { getWorldPosition(v: Vector3): Vector3 };
      for (const [role, child, src] of [['leftUpperArm', 'leftLowerArm', ['left_shoulder', 'left_elbow']], ['rightLowerLeg', 'rightFoot', ['right_knee', 'right_ankle']], ['upperChest', 'neck', ['chest', 'neck']]] as const) {
        const got = at(child).getWorldPosition(new Vector3()).sub(at(role).getWorldPosition(new Vector3()));
        const [i, k] = [names.indexOf(src[0]), names.indexOf(src[1])];
        const want = new Vector3(pts[k * 3]! - pts[i * 3]!, pts[k * 3 + 1]! - pts[i * 3 + 1]!, pts[k * 3 + 2]! - pts[i * 3 + 2]!);
        worst = Math.max(worst, (got.angleTo(want) * 180) / Math.PI);
      }
    }
    expect(worst).toBeLessThan(MAX_DEG);
  });
});
