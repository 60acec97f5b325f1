/**
 * Foot contacts drawn: a disc on the floor under each foot that lights up while the foot is planted
 * (kinematics/foot-lock.ts decides when), so a viewer sees where the clean-up holds a foot still.
 */
import { CircleGeometry, Group, Mesh, MeshBasicMaterial } from 'three';
import type { Leg } from '../kinematics/foot-lock';

const PLANTED = 0x3ddc84;
const geometry = new CircleGeometry(0.09, 24).rotateX(-Math.PI / 2);

export class FootContacts extends Group {
  private readonly discs: Mesh<CircleGeometry, MeshBasicMaterial>[];

  constructor(private readonly legs: Leg[]) {
    super();
    this.discs = legs.map(() => {
      const disc = new Mesh(geometry, new MeshBasicMaterial({ color: PLANTED, transparent: true, opacity: 0.75, depthWrite: false }));
      disc.renderOrder = 1;
      disc.visible = false;
      this.add(disc);
      return disc;
    });
  }

  /** points: [J + E, 3] of the drawn pose; planted: [legs] of the nearest frame (null: none drawn). */
  update(points: Float32Array, planted: ArrayLike<number> | null): void {
    this.legs.forEach((leg, i) => {
      const disc = this.discs[i]!;
      disc.visible = Boolean(planted?.[i]);
      if (!disc.visible) return;
      let x = 0, z = 0;
      for (const p of leg.feet) { x += points[p * 3]!; z += points[p * 3 + 2]!; }
      disc.position.set(x / leg.feet.length, 0.002, z / leg.feet.length);
    });
  }

  /** Whether any disc is lit (for the probe). */
  lit(): boolean[] {
    return this.discs.map((d) => d.visible);
  }

  override dispose(): void {
    for (const d of this.discs) d.material.dispose();
  }
}
