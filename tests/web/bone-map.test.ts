// Retargeting's bone map: each naming scheme's rig is recognised and every role found;
// a rig without a bone gets a notice naming the role and the scheme's bone name.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { REQUIRED, mapBones, missingNotice, normalise } from '../../web/src/retarget/bone-map';
import { modelJson } from './helpers';

const mixamo = ['Hips', 'Spine', 'Spine1', 'Spine2', 'Neck', 'Head', 'HeadTop_End', ...['Left', 'Right'].flatMap((s) =>
  ['Shoulder', 'Arm', 'ForeArm', 'Hand', 'HandIndex1', 'UpLeg', 'Leg', 'Foot', 'ToeBase'].map((b) => `${s}${b}`))].map((n) => `mixamorig:${n}`);
const names = (file: string) => (JSON.parse(readFileSync(file, 'utf8')) as { joint_names: string[] }).joint_names;

describe('bone map', () => {
  it('normalises the Mixamo prefixes Blender and repeated imports write', () => {
    expect(['mixamorig:Hips', 'mixamorig_Hips', 'mixamorig1:Hips', 'Hips'].map(normalise)).toEqual(['Hips', 'Hips', 'Hips', 'Hips']);
  });

  it('maps a Mixamo rig: every role, names kept with their prefix', () => {
    const m = mapBones(mixamo);
    expect(m.scheme).toBe('mixamo');
    expect(m.missing).toEqual([]);
    expect(m.bones.leftLowerArm).toBe('mixamorig:LeftForeArm');
    expect(m.bones.rightUpperLeg).toBe('mixamorig:RightUpLeg');
    expect(m.bones.upperChest).toBe('mixamorig:Spine2');
    expect(missingNotice(m)).toBeNull();
  });

  it('maps the three skeletons the app loads (CMU-31, SMPL-24, the embedded humanoid)', () => {
    const cmu = mapBones(names('tests/web/fixtures/skeleton-cmu31.json'));
    expect([cmu.scheme, cmu.missing]).toEqual(['cmu', []]);
    expect(cmu.bones.neck).toBe('Neck1');
    const smpl = mapBones(names('tests/web/fixtures/skeleton-smpl24.json'));
    expect([smpl.scheme, smpl.missing]).toEqual(['smpl', []]);
    expect([smpl.bones.leftShoulder, smpl.bones.leftUpperArm]).toEqual(['left_collar', 'left_shoulder']);
    const skel = modelJson('skeleton.json') as { joint_names: string[]; end_sites: { name: string }[] };
    const humanoid = mapBones([...skel.joint_names, ...skel.end_sites.map((e) => e.name)]);
    expect([humanoid.scheme, humanoid.missing]).toEqual(['humanoid', []]);
    // Its head and toes are end sites, not joints: they count as the head and toes bones
    expect([humanoid.bones.head, humanoid.bones.leftToes]).toEqual(['head', 'left_toe']);
  });

  it('a VRM humanoid (role names as bone names) maps one to one', () => {
    const m = mapBones(REQUIRED);
    expect([m.scheme, m.missing]).toEqual(['vrm', []]);
  });

  it('a rig without a bone gets a notice naming it in its own scheme', () => {
    const m = mapBones(mixamo.filter((n) => n !== 'mixamorig:LeftForeArm'));
    expect(m.missing).toEqual(['leftLowerArm']);
    expect(missingNotice(m)).toBe("The character's rig (mixamo names) has no bone for leftLowerArm (LeftForeArm); those parts keep their rest pose. Add or rename the bones in your 3D tool and load it again.");
  });
});
