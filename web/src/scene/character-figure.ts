/**
 * The user's character in one panel: a clone of the loaded scene, posed each frame by the retargeter from
 * the panel's pose points (the same points the sticks and the body are drawn from).
 */
import { Vector3, type Bone, type Object3D } from 'three';
import { clone as cloneSkinned } from 'three/examples/jsm/utils/SkeletonUtils.js';
import type { Role } from '../retarget/bone-map';
import type { Retargeter } from '../retarget/retarget';
import type { Character } from './load-character';

/** The character in one panel: a clone of the template posed from the panel's pose points. */
export class CharacterFigure {
  readonly root: Object3D;
  private readonly bones: Bone[] = [];
  private readonly hips: number;

  constructor(readonly character: Character, private readonly retargeter: Retargeter) {
    this.root = cloneSkinned(character.template);
    this.root.traverse((o) => {
      if ((o as Bone).isBone) this.bones.push(o as Bone);
      o.frustumCulled = false; // skinned: the rest pose's bounds say nothing about where it is now
    });
    this.hips = character.rig.roles.hips!;
  }

  /** points: [J (+E when withEnds), 3] world positions of one display frame of the source skeleton. */
  update(points: Float32Array, withEnds: boolean): void {
    const rt = this.retargeter;
    rt.solve(points, withEnds);
    for (let i = 0; i < this.bones.length; i++) this.bones[i]!.quaternion.copy(rt.local[i]!);
    this.bones[this.hips]!.position.copy(rt.hipsPosition);
  }

  /** World positions of the mapped bones as drawn (from three.js's own matrices), by role. */
  bonePositions(): Partial<Record<Role, number[]>> {
    this.root.updateMatrixWorld(true);
    const v = new Vector3();
    return Object.fromEntries(Object.entries(this.character.rig.roles).map(([r, i]) => [r, this.bones[i]!.getWorldPosition(v).toArray()]));
  }

  dispose(): void {
    this.root.removeFromParent();
  }
}
