/**
 * A user's own character: a rigged humanoid .glb / .gltf (with its files) or .vrm, read in the browser
 * (nothing is uploaded) by three.js's GLTFLoader, with @pixiv/three-vrm for VRM's humanoid bone table;
 * character-figure.ts poses one clone of it per panel. Loaded on first use, so GLTFLoader stays out of the
 * start-up bundle.
 */
import { LoadingManager, type Object3D } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { ROLES, missingNotice, type Role } from '../retarget/bone-map';
import { rigFromObject, type Rig } from '../retarget/rig';
import { CHARACTER_FILE as MODEL } from './character-file';

export interface Character {
  /** The file's name, as picked. */
  name: string;
  /** The loaded scene at its rest pose; panels draw clones of it. */
  template: Object3D;
  rig: Rig;
  /** The bones that could not be mapped, in one line; null when every required bone was found. */
  notice: string | null;
}

/** Reads the character from the picked files: one .glb/.vrm, or a .gltf with the files it refers to. */
export async function loadCharacter(files: File[]): Promise<Character> {
  const main = files.find((f) => MODEL.test(f.name));
  if (!main) throw new Error(`None of ${files.map((f) => f.name).join(', ')} is a character: pick a rigged humanoid .glb, .gltf or .vrm file.`);
  const urls = new Map<string, string>();
  const manager = new LoadingManager();
  // A .gltf's buffers and textures come from the files picked with it, by name.
  manager.setURLModifier((url) => {
    const base = decodeURIComponent(url.split(/[\\/]/).pop() ?? url);
    const f = files.find((x) => x.name === base);
    if (!f) return url;
    if (!urls.has(base)) urls.set(base, URL.createObjectURL(f));
    return urls.get(base)!;
  });
  const loader = new GLTFLoader(manager);
  const vrm = /\.vrm$/i.test(main.name);
  if (vrm) {
    const { VRMLoaderPlugin } = await import('@pixiv/three-vrm');
    loader.register((parser) => new VRMLoaderPlugin(parser, { autoUpdateHumanBones: false }));
  }
  let gltf;
  try {
    gltf = await loader.parseAsync(await main.arrayBuffer(), '');
  } catch (err) {
    const why = err instanceof Error ? err.message : String(err);
    throw new Error(`${main.name} could not be read as glTF (${why}). A .gltf needs the files it refers to picked or dropped with it; a single .glb or .vrm carries everything.`);
  } finally {
    for (const u of urls.values()) URL.revokeObjectURL(u);
  }
  const template = gltf.scene;
  let rig: Rig;
  const v = (gltf.userData as { vrm?: import('@pixiv/three-vrm').VRM }).vrm;
  if (vrm && !v) throw new Error(`${main.name} has no VRM humanoid (VRMC_vrm or VRM extension): load it as .glb instead, with Mixamo- or CMU-named bones.`);
  if (v) {
    v.humanoid.normalizedHumanBonesRoot.removeFromParent(); // only the raw bones are posed and saved
    const bones: Partial<Record<Role, Object3D>> = {};
    for (const r of ROLES) {
      const node = v.humanoid.getRawBoneNode(r);
      if (node) bones[r] = node;
    }
    rig = rigFromObject(template, { scheme: 'vrm', bones });
  } else {
    rig = rigFromObject(template);
  }
  if (!rig.names.length) throw new Error(`${main.name} has no skeleton (no bones): export the character with its armature and skin.`);
  if (rig.roles.hips === undefined) {
    throw new Error(`${main.name}: no hips bone was recognised among its ${rig.names.length} bones (${rig.names.slice(0, 6).join(', ')}…). Name the bones as Mixamo (mixamorig:Hips…), CMU/BVH (Hips, LeftUpLeg…) or VRM does.`);
  }
  return { name: main.name, template, rig, notice: missingNotice(rig.map) };
}

