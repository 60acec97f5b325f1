/**
 * Retargeting, step one ("your own character"): which bone of a rig plays which part of the body.
 * The roles are VRM's humanoid bone names (the one published vocabulary); each naming scheme the app meets —
 * Mixamo's `mixamorig:*`, CMU/BVH captures, HumanAct12's SMPL-24 and the embedded 15-joint humanoid — maps its
 * names onto them. What a rig lacks is named in one line, so a user knows which bone to add or rename.
 * A source skeleton's end sites count as bones here (the embedded humanoid's head and toes are end sites).
 */

export const ROLES = [
  'hips', 'spine', 'chest', 'upperChest', 'neck', 'head',
  'leftShoulder', 'leftUpperArm', 'leftLowerArm', 'leftHand', 'rightShoulder', 'rightUpperArm', 'rightLowerArm', 'rightHand',
  'leftUpperLeg', 'leftLowerLeg', 'leftFoot', 'leftToes', 'rightUpperLeg', 'rightLowerLeg', 'rightFoot', 'rightToes',
] as const;
export type Role = (typeof ROLES)[number];

/** Roles without which a motion cannot drive a rig (VRM 1.0's required humanoid bones, less the optional ones). */
export const REQUIRED: readonly Role[] = [
  'hips', 'spine', 'head', 'leftUpperArm', 'leftLowerArm', 'leftHand', 'rightUpperArm', 'rightLowerArm', 'rightHand',
  'leftUpperLeg', 'leftLowerLeg', 'leftFoot', 'rightUpperLeg', 'rightLowerLeg', 'rightFoot',
];

export type Scheme = 'mixamo' | 'cmu' | 'smpl' | 'humanoid' | 'vrm';

const sided = (l: string, r: string, roles: [Role, Role], table: Partial<Record<Role, string>>) => {
  table[roles[0]] = l;
  table[roles[1]] = r;
};

/** Role → bone name, per scheme (names after normalise()). */
export const SCHEMES: Record<Scheme, Partial<Record<Role, string>>> = (() => {
  const mixamo: Partial<Record<Role, string>> = { hips: 'Hips', spine: 'Spine', chest: 'Spine1', upperChest: 'Spine2', neck: 'Neck', head: 'Head' };
  const cmu: Partial<Record<Role, string>> = { hips: 'Hips', spine: 'Spine', chest: 'Spine1', neck: 'Neck1', head: 'Head' };
  for (const t of [mixamo, cmu]) {
    sided('LeftShoulder', 'RightShoulder', ['leftShoulder', 'rightShoulder'], t);
    sided('LeftArm', 'RightArm', ['leftUpperArm', 'rightUpperArm'], t);
    sided('LeftForeArm', 'RightForeArm', ['leftLowerArm', 'rightLowerArm'], t);
    sided('LeftHand', 'RightHand', ['leftHand', 'rightHand'], t);
    sided('LeftUpLeg', 'RightUpLeg', ['leftUpperLeg', 'rightUpperLeg'], t);
    sided('LeftLeg', 'RightLeg', ['leftLowerLeg', 'rightLowerLeg'], t);
    sided('LeftFoot', 'RightFoot', ['leftFoot', 'rightFoot'], t);
    sided('LeftToeBase', 'RightToeBase', ['leftToes', 'rightToes'], t);
  }
  const smpl: Partial<Record<Role, string>> = { hips: 'pelvis', spine: 'spine1', chest: 'spine2', upperChest: 'spine3', neck: 'neck', head: 'head' };
  const humanoid: Partial<Record<Role, string>> = { hips: 'root', spine: 'chest', neck: 'neck', head: 'head' }; // head and toes: end sites
  for (const [side, L] of [['left', 'left'], ['right', 'right']] as const) {
    Object.assign(smpl, {
      [`${side}Shoulder`]: `${L}_collar`, [`${side}UpperArm`]: `${L}_shoulder`, [`${side}LowerArm`]: `${L}_elbow`, [`${side}Hand`]: `${L}_wrist`,
      [`${side}UpperLeg`]: `${L}_hip`, [`${side}LowerLeg`]: `${L}_knee`, [`${side}Foot`]: `${L}_ankle`, [`${side}Toes`]: `${L}_foot`,
    });
    Object.assign(humanoid, {
      [`${side}UpperArm`]: `${L}_shoulder`, [`${side}LowerArm`]: `${L}_elbow`, [`${side}Hand`]: `${L}_wrist`,
      [`${side}UpperLeg`]: `${L}_hip`, [`${side}LowerLeg`]: `${L}_knee`, [`${side}Foot`]: `${L}_ankle`, [`${side}Toes`]: `${L}_toe`,
    });
  }
  const vrm = Object.fromEntries(ROLES.map((r) => [r, r])) as Record<Role, string>;
  return { mixamo, cmu, smpl, humanoid, vrm };
})();

/** Mixamo rigs come as `mixamorig:Hips`, `mixamorig_Hips` (Blender) or `mixamorig1:Hips` (a second import). */
export function normalise(name: string): string {
  return name.replace(/^mixamorig\d*[:_]?/, '');
}

export interface BoneMap {
  scheme: Scheme;
  /** Role → the rig's own bone name (as given, prefix kept). */
  bones: Partial<Record<Role, string>>;
  /** Required roles the rig has no bone for. */
  missing: Role[];
}

/** The scheme that names most of the rig's bones, and the role of each; `missing` lists what it lacks. */
export function mapBones(names: readonly string[]): BoneMap {
  const byNormal = new Map(names.map((n) => [normalise(n), n]));
  let best: BoneMap | null = null;
  let bestHits = -1;
  for (const scheme of Object.keys(SCHEMES) as Scheme[]) {
    const bones: Partial<Record<Role, string>> = {};
    let hits = 0;
    for (const [role, name] of Object.entries(SCHEMES[scheme]) as [Role, string][]) {
      const own = byNormal.get(name);
      if (own !== undefined) {
        bones[role] = own;
        hits++;
      }
    }
    // Ties (CMU and Mixamo share most names) go to the scheme that leaves fewer of its own names unused.
    const score = hits - 0.01 * (Object.keys(SCHEMES[scheme]).length - hits);
    if (score > bestHits) {
      bestHits = score;
      best = { scheme, bones, missing: REQUIRED.filter((r) => SCHEMES[scheme][r] !== undefined && bones[r] === undefined) };
    }
  }
  return best!;
}

/** The one-line notice for a rig with missing bones, naming each by the scheme's own name. */
export function missingNotice(map: BoneMap): string | null {
  if (!map.missing.length) return null;
  const list = map.missing.map((r) => `${r} (${SCHEMES[map.scheme][r]})`).join(', ');
  return `The character's rig (${map.scheme} names) has no bone for ${list}; those parts keep their rest pose. Add or rename the bones in your 3D tool and load it again.`;
}
