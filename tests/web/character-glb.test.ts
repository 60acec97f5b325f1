// The retargeted motion on a user's character as a skinned .glb: the Khronos validator finds no errors, and
// three.js's GLTFLoader reloads a skinned character whose animation puts every driven bone where the
// retargeter put it (1 mm) — so on each frame its bones point where the source motion's bones point.
import { AnimationMixer, LoopOnce, Matrix4, Vector3 } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { validateBytes } from 'gltf-validator';
import { describe, expect, it } from 'vitest';
import { characterToGlb } from '../../web/src/export/character-glb';
import { forwardKinematics } from '../../web/src/kinematics/fk';
import { buildSkeleton } from '../../web/src/kinematics/skeleton';
import { skeletonSchema } from '../../web/src/manifest/schema';
import { Retargeter } from '../../web/src/retarget/retarget';
import { rigFromObject } from '../../web/src/retarget/rig';
import { mulberry } from './body-helpers';
import { modelJson } from './helpers';
import { buildTestRig, fileReaderForNode } from './rig-fixture';

const skel = buildSkeleton(skeletonSchema.parse(modelJson('skeleton.json')));

function motion(frames: number) {
  const rnd = mulberry(21);
  const J = skel.numJoints;
  const m = new Float64Array(frames * (3 + 6 * J));
  const r = new Matrix4();
  for (let t = 0; t < frames; t++) {
    const o = t * (3 + 6 * J);
    m.set([0.03 * t, 0.9 + 0.05 * Math.sin(t / 3), -0.01 * t], o);
    for (let j = 0; j < J; j++) {
      const e = r.makeRotationAxis(new Vector3(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize(), 0.8 * (rnd() * 2 - 1)).elements;
      m.set([e[0]!, e[4]!, e[1]!, e[5]!, e[2]!, e[6]!], o + 3 + 6 * j);
    }
  }
  const p = forwardKinematics(skel, m, frames);
  return { frames, fps: 30, joints: p.joints, endSites: p.endSites };
}

describe('skinned .glb of the retargeted motion', () => {
  it('passes the Khronos validator and reloads with the same animation', async () => {
    fileReaderForNode();
    const { root } = buildTestRig({ names: 'mixamo', pose: 'A', legScale: 1.2 });
    const character = { name: 'test-rig.glb', template: root, rig: rigFromObject(root), notice: null };
    const mo = motion(24);
    const glb = await characterToGlb(character, skel, mo, 'walk-test');
    const report = await validateBytes(new Uint8Array(glb));
    expect(report.issues.messages.filter((m) => m.severity === 0)).toEqual([]);
    expect(report.issues.numErrors).toBe(0);
    expect(report.info?.animationCount).toBe(1);
    expect(report.info?.hasSkins).toBe(true);

    const gltf = await new GLTFLoader().parseAsync(glb, '');
    expect(gltf.animations[0]!.duration).toBeCloseTo((mo.frames - 1) / mo.fps, 5);
    let skinned = 0;
    gltf.scene.traverse((o) => { if ((o as { isSkinnedMesh?: boolean }).isSkinnedMesh) skinned++; });
    expect(skinned).toBe(1);
    const mixer = new AnimationMixer(gltf.scene);
    const action = mixer.clipAction(gltf.animations[0]!).setLoop(LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();

    // The reference: the retargeter's own bone positions, frame by frame, on the rig as built
    const rt = new Retargeter(character.rig, skel);
    const J = skel.numJoints, E = skel.endSites.length;
    const pts = new Float32Array((J + E) * 3);
    const v = new Vector3();
    let far = 0;
    for (let t = 0; t < mo.frames; t++) {
      pts.set(mo.joints.subarray(t * J * 3, (t + 1) * J * 3));
      pts.set(mo.endSites.subarray(t * E * 3, (t + 1) * E * 3), J * 3);
      rt.solve(pts, true);
      const want = rt.positions();
      mixer.setTime(t / mo.fps);
      gltf.scene.updateMatrixWorld(true);
      for (const [, i] of Object.entries(character.rig.roles)) {
        const name = character.rig.names[i]!.replace(':', ''); // GLTFLoader drops PropertyBinding's reserved ':'
        const node = gltf.scene.getObjectByName(name);
        expect(node, name).toBeTruthy();
        far = Math.max(far, node!.getWorldPosition(v).distanceTo(want[i]!));
      }
    }
    expect(far).toBeLessThan(1e-3);
  });
});
