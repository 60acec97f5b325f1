/**
 * The retargeted motion on the user's own character as a skinned glTF binary: the character's meshes, skin
 * and armature as loaded, and one animation — a rotation channel per bone the motion drives and the hips'
 * translation, one key per frame of the motion (the same frames the panels play) — written by three.js's
 * GLTFExporter, so Blender, Unity or Unreal import it as an animated, skinned character.
 */
import { AnimationClip, QuaternionKeyframeTrack, Scene, VectorKeyframeTrack, type Bone, type Object3D } from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import { clone as cloneSkinned } from 'three/examples/jsm/utils/SkeletonUtils.js';
import type { Motion } from '../generator/motion-generator';
import type { Skeleton } from '../kinematics/skeleton';
import { Retargeter } from '../retarget/retarget';
import type { Character } from '../scene/load-character';

/** The character's clone with the animation, as three.js objects (the .glb is this, exported). */
export function buildCharacterAnimation(character: Character, skel: Skeleton, motion: Motion, name: string): { scene: Scene; animation: AnimationClip } {
  const root = cloneSkinned(character.template);
  const scene = new Scene();
  scene.name = name;
  // The loaded scene's children become the file's root nodes (a skinned mesh's node must be one).
  for (const child of [...root.children]) scene.add(child);
  const bones: Bone[] = [];
  scene.traverse((o) => {
    if ((o as Bone).isBone) bones.push(o as Bone);
  });
  const rt = new Retargeter(character.rig, skel);
  const J = skel.numJoints, E = skel.endSites.length;
  const withEnds = E > 0 && motion.endSites.length === motion.frames * E * 3;
  const points = new Float32Array((J + E) * 3);
  const driven = [...new Set([character.rig.roles.hips!, ...rt.report.driven.map((r) => character.rig.roles[r]!)])];
  const rotations = driven.map(() => new Float32Array(motion.frames * 4));
  const hips = new Float32Array(motion.frames * 3);
  for (let t = 0; t < motion.frames; t++) {
    points.set(motion.joints.subarray(t * J * 3, (t + 1) * J * 3));
    if (withEnds) points.set(motion.endSites.subarray(t * E * 3, (t + 1) * E * 3), J * 3);
    rt.solve(points, withEnds);
    driven.forEach((b, k) => {
      const q = rt.local[b]!;
      const v = rotations[k]!;
      // q and −q are one rotation; keep neighbours on one side so interpolation takes the short way
      const s = t > 0 && q.x * v[t * 4 - 4]! + q.y * v[t * 4 - 3]! + q.z * v[t * 4 - 2]! + q.w * v[t * 4 - 1]! < 0 ? -1 : 1;
      v.set([s * q.x, s * q.y, s * q.z, s * q.w], t * 4);
    });
    rt.hipsPosition.toArray(hips, t * 3);
  }
  const times = Float32Array.from({ length: motion.frames }, (_, t) => t / motion.fps);
  const track = (b: number) => `${bones[b]!.uuid}`;
  const tracks = [
    new VectorKeyframeTrack(`${track(character.rig.roles.hips!)}.position`, times, hips),
    ...driven.map((b, k) => new QuaternionKeyframeTrack(`${track(b)}.quaternion`, times, rotations[k]!)),
  ];
  return { scene, animation: new AnimationClip(name, (motion.frames - 1) / motion.fps, tracks) };
}

export async function characterToGlb(character: Character, skel: Skeleton, motion: Motion, name: string): Promise<ArrayBuffer> {
  const { scene, animation } = buildCharacterAnimation(character, skel, motion, name);
  const out = await new GLTFExporter().parseAsync(scene as Object3D, { binary: true, animations: [animation], onlyVisible: false });
  return out as ArrayBuffer;
}
