/**
 * A user's character as the retargeter sees it: its bones (names, parents) and their rest transforms in the
 * world of the loaded file, whatever its units, axes or per-bone orientations — plus which bone plays which
 * role (bone-map.ts). Built from any three.js object tree; nothing here draws.
 */
import { Matrix4, Quaternion, Vector3, type Bone, type Object3D } from 'three';
import { mapBones, REQUIRED, type BoneMap, type Role } from './bone-map';

export interface Rig {
  names: string[];
  /** Index of each bone's parent bone, -1 when its parent is not a bone (or it has none). */
  parents: Int32Array;
  /** Bone indices, parents before children. */
  order: number[];
  restLocalPosition: Vector3[];
  restLocalRotation: Quaternion[];
  restWorldPosition: Vector3[];
  restWorldRotation: Quaternion[];
  /** World matrix of each bone's parent object at rest (a non-bone parent never moves). */
  parentRestWorld: Matrix4[];
  /** Role → bone index. */
  roles: Partial<Record<Role, number>>;
  map: BoneMap;
}

/** The bones under `root` (depth-first, as three.js traverses), mapped by name or by an explicit role table. */
export function rigFromObject(root: Object3D, explicit?: { scheme: BoneMap['scheme']; bones: Partial<Record<Role, Object3D>> }): Rig {
  root.updateMatrixWorld(true);
  const bones: Bone[] = [];
  root.traverse((o) => {
    if ((o as Bone).isBone) bones.push(o as Bone);
  });
  const index = new Map<Object3D, number>(bones.map((b, i) => [b, i]));
  const names = bones.map((b) => b.name);
  const parents = Int32Array.from(bones, (b) => (b.parent && index.has(b.parent) ? index.get(b.parent)! : -1));
  const order: number[] = [];
  const visit = (i: number) => {
    order.push(i);
    for (let c = 0; c < bones.length; c++) if (parents[c] === i) visit(c);
  };
  for (let i = 0; i < bones.length; i++) if (parents[i] === -1) visit(i);

  let map: BoneMap;
  let roles: Partial<Record<Role, number>> = {};
  if (explicit) {
    const named: Partial<Record<Role, string>> = {};
    for (const [role, node] of Object.entries(explicit.bones) as [Role, Object3D][]) {
      if (node && index.has(node)) {
        roles[role] = index.get(node)!;
        named[role] = node.name;
      }
    }
    map = { scheme: explicit.scheme, bones: named, missing: REQUIRED.filter((r) => roles[r] === undefined) };
  } else {
    map = mapBones(names);
    for (const [role, name] of Object.entries(map.bones) as [Role, string][]) roles[role] = names.indexOf(name);
  }
  roles = Object.fromEntries(Object.entries(roles).filter(([, i]) => i !== undefined && i >= 0));

  const pos = new Vector3(), scale = new Vector3(), q = new Quaternion();
  return {
    names, parents, order, roles, map,
    restLocalPosition: bones.map((b) => b.position.clone()),
    restLocalRotation: bones.map((b) => b.quaternion.clone()),
    restWorldPosition: bones.map((b) => new Vector3().setFromMatrixPosition(b.matrixWorld)),
    restWorldRotation: bones.map((b) => (b.matrixWorld.decompose(pos, q, scale), q.clone())),
    parentRestWorld: bones.map((b) => (b.parent ? b.parent.matrixWorld.clone() : new Matrix4())),
  };
}
