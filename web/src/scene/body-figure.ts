/**
 * The body: one skinned mesh per figure, bound to the model's own skeleton (one three.js bone per joint).
 * Each frame the joint rotations are recovered from the joint positions (kinematics/joint-frames.ts) and
 * written straight into the bones' world matrices; the GPU does the skinning. One draw call per figure.
 */
import { Bone, Group, Matrix4, MeshLambertMaterial, Skeleton as ThreeSkeleton, SkinnedMesh, Vector3 } from 'three';
import { JointFrames } from '../kinematics/joint-frames';
import type { Skeleton } from '../kinematics/skeleton';
import { buildBodyGeometry } from './body-shape';

const ONE = new Vector3(1, 1, 1);

export class BodyFigure extends Group {
  readonly mesh: SkinnedMesh;
  private readonly frames: JointFrames;
  private readonly bones: Bone[];
  private readonly material: MeshLambertMaterial;
  private readonly at = new Vector3();

  constructor(skel: Skeleton) {
    super();
    this.frames = new JointFrames(skel);
    const rest = this.frames.rest;
    // Lambert, not PBR: six skinned bodies on a software renderer spend most of their time shading pixels
    this.material = new MeshLambertMaterial({ vertexColors: true });
    this.mesh = new SkinnedMesh(buildBodyGeometry(skel, rest), this.material);
    this.bones = Array.from({ length: skel.numJoints }, (_, j) => {
      const b = new Bone();
      b.name = skel.jointNames[j]!;
      b.matrixWorld.makeTranslation(rest[j * 3]!, rest[j * 3 + 1]!, rest[j * 3 + 2]!);
      return b;
    });
    // Bind at the rest pose; the bones stay out of the scene graph, so nothing overwrites their matrices.
    const inverses = this.bones.map((b) => new Matrix4().copy(b.matrixWorld).invert());
    this.mesh.bind(new ThreeSkeleton(this.bones, inverses), new Matrix4());
    this.mesh.frustumCulled = false;
    this.add(this.mesh);
  }

  /** See-through, for drawing the sticks inside the body ("both"). */
  setTranslucent(on: boolean): void {
    this.material.transparent = on;
    this.material.opacity = on ? 0.38 : 1;
    this.material.depthWrite = !on;
    this.material.needsUpdate = true;
  }

  /** points: [numJoints (+ numEnds when withEnds), 3] world positions of one display frame. */
  update(points: Float32Array, withEnds: boolean): void {
    this.frames.solve(points, withEnds);
    for (let j = 0; j < this.bones.length; j++) {
      this.at.set(points[j * 3]!, points[j * 3 + 1]!, points[j * 3 + 2]!);
      this.bones[j]!.matrixWorld.compose(this.at, this.frames.rotations[j]!, ONE);
    }
  }

  override dispose(): void {
    this.mesh.geometry.dispose();
    this.material.dispose();
    this.mesh.skeleton.dispose();
  }
}
