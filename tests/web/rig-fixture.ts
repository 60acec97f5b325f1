// A user's character as the tests build it: a skinned humanoid with another naming scheme (Mixamo's
// `mixamorig:*` or CMU's), an A- or T-pose, its own proportions, centimetres under a 0.01-scaled armature and
// every bone with its own random local axes (as rigs exported from DCC tools have), a box per bone bound to
// it. Shared by the vitest suite and the Playwright spec (which writes it as a .glb with three's exporter).
import { Bone, BoxGeometry, Float32BufferAttribute, Group, Matrix4, MeshStandardMaterial, Quaternion, Skeleton, SkinnedMesh, Uint16BufferAttribute, Vector3, type BufferGeometry } from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import { mergeGeometries } from 'three/examples/jsm/utils/BufferGeometryUtils.js';
import { mulberry } from './body-helpers';

export interface RigOptions {
  names: 'mixamo' | 'cmu';
  pose: 'A' | 'T';
  /** Leg and arm lengths against a 1.75 m adult's. */
  legScale?: number;
  armScale?: number;
  /** Bones (by their own name, prefix included) the rig is built without; their children hang from the parent. */
  omit?: string[];
  seed?: number;
}

type Spec = [name: string, parent: string | null, at: [number, number, number]];

/** World rest positions (metres, Y up, facing +Z, the character's left at +X) by Mixamo's names. */
function layout(o: RigOptions): Spec[] {
  const ls = o.legScale ?? 1, as = o.armScale ?? 1;
  const down = o.pose === 'A' ? Math.PI / 4 : 0;
  const spine: Spec[] = [
    ['Hips', null, [0, 0.08 + 0.86 * ls, 0]], ['Spine', 'Hips', [0, 0.1, -0.01]], ['Spine1', 'Spine', [0, 0.12, 0]],
    ['Spine2', 'Spine1', [0, 0.12, 0.01]], ['Neck', 'Spine2', [0, 0.16, 0]], ['Head', 'Neck', [0, 0.1, 0.02]], ['HeadTop_End', 'Head', [0, 0.19, 0]],
  ];
  const side = (s: 'Left' | 'Right', x: number): Spec[] => {
    const arm = (len: number): [number, number, number] => [x * len * Math.cos(down) * as, -len * Math.sin(down) * as, 0];
    return [
      [`${s}Shoulder`, 'Spine2', [x * 0.05, 0.11, 0]], [`${s}Arm`, `${s}Shoulder`, [x * 0.12, 0, 0]], [`${s}ForeArm`, `${s}Arm`, arm(0.28)],
      [`${s}Hand`, `${s}ForeArm`, arm(0.25)], [`${s}HandIndex1`, `${s}Hand`, arm(0.09)],
      [`${s}UpLeg`, 'Hips', [x * 0.09, -0.06, 0]], [`${s}Leg`, `${s}UpLeg`, [0, -0.44 * ls, 0.005]], [`${s}Foot`, `${s}Leg`, [0, -0.42 * ls, -0.02]],
      [`${s}ToeBase`, `${s}Foot`, [0, -0.06, 0.13]], [`${s}Toe_End`, `${s}ToeBase`, [0, 0, 0.06]],
    ];
  };
  return [...spine, ...side('Left', 1), ...side('Right', -1)];
}

const CMU: Record<string, string> = { Spine1: 'Spine1', Spine2: 'Spine2', Neck: 'Neck1', HeadTop_End: 'Head_End', HandIndex1: 'LFingers' };

function rename(name: string, scheme: RigOptions['names']): string {
  if (scheme === 'mixamo') return `mixamorig:${name}`;
  return CMU[name] ?? name.replace(/^(Left|Right)HandIndex1$/, (_, s: string) => `${s[0]}Fingers`);
}

export interface TestRig {
  root: Group;
  bones: Bone[];
  /** The bones' own names (prefixes included). */
  names: string[];
}

/** The rig, as three.js objects: a Group holding a 0.01-scaled armature and one skinned mesh. */
export function buildTestRig(o: RigOptions): TestRig {
  const rnd = mulberry(o.seed ?? 7);
  const specs = layout(o);
  const world = new Map<string, Vector3>();
  for (const [name, parent, at] of specs) world.set(name, new Vector3(...at).add(parent ? world.get(parent)! : new Vector3()));
  const omitted = new Set(o.omit ?? []);
  const kept = specs.filter(([n]) => !omitted.has(rename(n, o.names)));
  const parentOf = (n: string | null): string | null => {
    while (n && omitted.has(rename(n, o.names))) n = specs.find(([x]) => x === n)![1];
    return n;
  };

  const armature = new Group();
  armature.name = 'Armature';
  armature.scale.setScalar(0.01); // centimetres inside, as FBX-born rigs are
  const bones = new Map<string, Bone>();
  const worldRot = new Map<string, Quaternion>();
  for (const [name, p] of kept) {
    const parent = parentOf(p);
    const b = new Bone();
    b.name = rename(name, o.names);
    // Its own axes: a random world orientation, as if the tool had pointed each bone its own way.
    const q = new Quaternion().setFromAxisAngle(new Vector3(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize(), Math.PI * (rnd() * 2 - 1));
    worldRot.set(name, q);
    const pq = parent ? worldRot.get(parent)! : new Quaternion();
    const offset = world.get(name)!.clone().sub(parent ? world.get(parent)! : new Vector3()).divideScalar(0.01);
    b.position.copy(offset.applyQuaternion(pq.clone().invert()));
    b.quaternion.copy(pq.clone().invert().multiply(q));
    (parent ? bones.get(parent)! : armature).add(b);
    bones.set(name, b);
  }
  const root = new Group();
  root.name = 'character';
  root.add(armature);
  root.updateMatrixWorld(true);

  // A box along each bone (to its first kept child), rigidly bound to it.
  const list = [...bones.values()];
  const pieces: BufferGeometry[] = [];
  for (const [name, p] of kept) {
    const parent = parentOf(p);
    if (!parent) continue;
    const a = world.get(parent)!, b = world.get(name)!;
    const len = a.distanceTo(b);
    if (len < 1e-4) continue;
    const g = new BoxGeometry(0.05, len, 0.05);
    g.applyMatrix4(new Matrix4().compose(a.clone().add(b).multiplyScalar(0.5), new Quaternion().setFromUnitVectors(new Vector3(0, 1, 0), b.clone().sub(a).normalize()), new Vector3(1, 1, 1)));
    g.deleteAttribute('uv');
    const n = g.getAttribute('position').count;
    const bone = list.indexOf(bones.get(parent)!);
    g.setAttribute('skinIndex', new Uint16BufferAttribute(new Uint16Array(n * 4).map((_, i) => (i % 4 === 0 ? bone : 0)), 4));
    g.setAttribute('skinWeight', new Float32BufferAttribute(new Float32Array(n * 4).map((_, i) => (i % 4 === 0 ? 1 : 0)), 4));
    pieces.push(g);
  }
  const mesh = new SkinnedMesh(mergeGeometries(pieces)!, new MeshStandardMaterial({ color: 0x2e9e6b, roughness: 0.7 }));
  mesh.name = 'body';
  root.add(mesh);
  root.updateMatrixWorld(true);
  mesh.bind(new Skeleton(list), new Matrix4());
  return { root, bones: list, names: list.map((b) => b.name) };
}

/** GLTFExporter's binary path reads its Blob with the browser's FileReader, which Node lacks. */
export function fileReaderForNode(): void {
  if ('FileReader' in globalThis) return;
  (globalThis as Record<string, unknown>)['FileReader'] = class {
    result: ArrayBuffer | null = null;
    onloadend: (() => void) | null = null;
    readAsArrayBuffer(blob: Blob) {
      void blob.arrayBuffer().then((b) => { this.result = b; this.onloadend?.(); });
    }
  };
}

/** The rig as a .glb file's bytes. */
export async function testRigGlb(o: RigOptions): Promise<Uint8Array> {
  fileReaderForNode();
  const { root } = buildTestRig(o);
  return new Uint8Array((await new GLTFExporter().parseAsync(root, { binary: true })) as ArrayBuffer);
}

/** Role (VRM's humanoid bone names) → the test rig's bone, by Mixamo's unprefixed name. */
const VRM_BONES: Record<string, string> = {
  hips: 'Hips', spine: 'Spine', chest: 'Spine1', upperChest: 'Spine2', neck: 'Neck', head: 'Head',
  ...Object.fromEntries((['left', 'right'] as const).flatMap((s) => {
    const S = s === 'left' ? 'Left' : 'Right';
    return [[`${s}Shoulder`, `${S}Shoulder`], [`${s}UpperArm`, `${S}Arm`], [`${s}LowerArm`, `${S}ForeArm`], [`${s}Hand`, `${S}Hand`],
      [`${s}UpperLeg`, `${S}UpLeg`], [`${s}LowerLeg`, `${S}Leg`], [`${s}Foot`, `${S}Foot`], [`${s}Toes`, `${S}ToeBase`]];
  })),
};

/**
 * The rig as a VRM 1.0 file: the .glb with a VRMC_vrm extension whose humanoid table names its bones — so the
 * bone names themselves (CMU's, here) play no part in the mapping.
 */
export async function testRigVrm(o: RigOptions): Promise<Uint8Array> {
  const glb = await testRigGlb(o);
  const view = new DataView(glb.buffer, glb.byteOffset, glb.byteLength);
  const jsonLength = view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(glb.subarray(20, 20 + jsonLength))) as { nodes: { name?: string }[]; extensionsUsed?: string[]; extensions?: Record<string, unknown> };
  const bin = glb.subarray(20 + jsonLength);
  const humanBones = Object.fromEntries(Object.entries(VRM_BONES).flatMap(([role, mixamo]) => {
    const own = rename(mixamo, o.names);
    const node = json.nodes.findIndex((n) => n.name === own);
    return node >= 0 && !(o.omit ?? []).includes(own) ? [[role, { node }]] : [];
  }));
  json.extensionsUsed = [...(json.extensionsUsed ?? []), 'VRMC_vrm'];
  json.extensions = { ...json.extensions, VRMC_vrm: { specVersion: '1.0', meta: { name: 'test rig', version: '1', authors: ['INR-Motion tests'], licenseUrl: 'https://vrm.dev/licenses/1.0/' }, humanoid: { humanBones } } };
  let text = JSON.stringify(json);
  while (text.length % 4) text += ' ';
  const head = new TextEncoder().encode(text);
  const out = new Uint8Array(20 + head.length + bin.length);
  const w = new DataView(out.buffer);
  w.setUint32(0, 0x46546c67, true);
  w.setUint32(4, 2, true);
  w.setUint32(8, out.length, true);
  w.setUint32(12, head.length, true);
  w.setUint32(16, 0x4e4f534a, true);
  out.set(head, 20);
  out.set(bin, 20 + head.length);
  return out;
}
