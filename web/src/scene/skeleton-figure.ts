/**
 * A skeleton drawn as bones (cylinders) and joints (spheres), instanced: two draw calls per figure.
 * Left side blue, right side orange, spine neutral; the head end site is a larger sphere.
 */
import {
  Color, CylinderGeometry, Group, InstancedMesh, Matrix4, MeshStandardMaterial, type Material, Quaternion, SphereGeometry, Vector3,
} from 'three';
import type { Skeleton } from '../kinematics/skeleton';
import { sideOf } from '../kinematics/skeleton';
import { ContactShadow } from './contact-shadow';
import { palette } from './palette';

const JOINT_RADIUS = 0.034;
const HEAD_RADIUS = 0.082;
const BONE_RADIUS = 0.022;
const UP = new Vector3(0, 1, 0);

export class SkeletonFigure extends Group {
  private readonly joints: InstancedMesh;
  private readonly bones: InstancedMesh;
  private readonly shadow: ContactShadow;
  /** Pairs of point indices (joints first, then end sites). */
  private readonly bonePairs: [number, number][] = [];
  private readonly radii: number[] = [];
  private readonly numJoints: number;
  private readonly numEnds: number;
  private readonly m = new Matrix4();
  private readonly q = new Quaternion();
  private readonly a = new Vector3();
  private readonly b = new Vector3();
  private readonly s = new Vector3();

  constructor(skel: Skeleton, tint?: number) {
    super();
    this.numJoints = skel.numJoints;
    this.numEnds = skel.endSites.length;
    const points = this.numJoints + this.numEnds;
    for (let j = 1; j < skel.numJoints; j++) this.bonePairs.push([skel.parents[j]!, j]);
    skel.endSites.forEach((e, i) => this.bonePairs.push([e.parent, skel.numJoints + i]));

    const material = new MeshStandardMaterial({ roughness: 0.55, metalness: 0.05 });
    this.joints = new InstancedMesh(new SphereGeometry(1, 20, 14), material, points);
    this.bones = new InstancedMesh(new CylinderGeometry(1, 1, 1, 14, 1), material, this.bonePairs.length);
    this.shadow = new ContactShadow(points);

    const sides = [...skel.sides, ...skel.endSites.map((e) => (sideOf(e.name) === 'centre' ? skel.sides[e.parent]! : sideOf(e.name)))];
    const colourOf = (i: number) => new Color(tint ?? palette.side[sides[i]!]);
    for (let i = 0; i < points; i++) {
      const isHead = i >= this.numJoints && /head/i.test(skel.endSites[i - this.numJoints]!.name);
      this.radii.push(isHead ? HEAD_RADIUS : JOINT_RADIUS);
      this.joints.setColorAt(i, colourOf(i));
    }
    this.bonePairs.forEach(([, child], k) => this.bones.setColorAt(k, colourOf(child)));
    for (const mesh of [this.joints, this.bones, this.shadow]) mesh.frustumCulled = false;
    this.add(this.shadow, this.bones, this.joints);
  }

  /** Hides the bones and joints but keeps the contact shadow (the body view draws its own figure). */
  set sticksVisible(on: boolean) {
    this.joints.visible = this.bones.visible = on;
  }

  get sticksVisible(): boolean {
    return this.joints.visible;
  }

  /** points: [numJoints (+ numEnds when withEnds), 3] world positions of one display frame. */
  update(points: Float32Array, withEnds: boolean): void {
    const count = this.numJoints + (withEnds ? this.numEnds : 0);
    if (!this.joints.visible) {
      this.shadow.update(points, count);
      return;
    }
    for (let i = 0; i < count; i++) {
      const r = this.radii[i]!;
      this.m.makeScale(r, r, r).setPosition(points[i * 3]!, points[i * 3 + 1]!, points[i * 3 + 2]!);
      this.joints.setMatrixAt(i, this.m);
    }
    this.joints.count = count;
    let k = 0;
    for (const [p, c] of this.bonePairs) {
      if (c >= count) continue;
      this.a.fromArray(points, p * 3);
      this.b.fromArray(points, c * 3);
      const len = this.a.distanceTo(this.b);
      this.s.subVectors(this.b, this.a);
      if (len > 1e-9) this.q.setFromUnitVectors(UP, this.s.divideScalar(len));
      this.a.add(this.b).multiplyScalar(0.5);
      this.m.compose(this.a, this.q, this.s.set(BONE_RADIUS, len, BONE_RADIUS));
      this.bones.setMatrixAt(k++, this.m);
    }
    this.bones.count = k;
    this.joints.instanceMatrix.needsUpdate = true;
    this.bones.instanceMatrix.needsUpdate = true;
    this.shadow.update(points, count);
  }

  override dispose(): void {
    this.joints.geometry.dispose();
    this.bones.geometry.dispose();
    this.shadow.geometry.dispose();
    (this.joints.material as Material).dispose();
    (this.shadow.material as Material).dispose();
  }
}
