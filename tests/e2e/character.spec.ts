// A user's own character in real Chromium: a rig the test builds (tests/web/rig-fixture.ts) with Mixamo's
// names, an A-pose, long legs and short arms, centimetres and random bone axes, written as a .glb and picked
// in the Character group. Frame by frame, each of its driven bones points where the source motion's bone
// points (within 1°); it plays in compare and gallery panels (pixels of its colour inside every figure); a rig
// without a forearm gets the notice naming it; the skinned .glb download passes the Khronos validator with
// 0 errors and, reloaded by three.js's GLTFLoader, plays the same animation (every bone within 1 mm).
import { mkdtempSync, writeFileSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { AnimationMixer, LoopOnce, Vector3 } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { validateBytes } from 'gltf-validator';
import type { Page } from '@playwright/test';
import { testRigGlb, type RigOptions } from '../web/rig-fixture';
import { afterRegeneration, appUrl, expect, framesDrawn, panelRects, test, waitReady } from './fixtures';

const MAX_DEG = 1;
/** Role (VRM's names) → the rig's Mixamo bone, and the role's child; the humanoid's two points for that bone. */
const BONES: [string, string, string, [string, string]][] = [
  ['hips', 'Hips', 'spine', ['root', 'chest']], ['spine', 'Spine', 'chest', ['chest', 'neck']], ['neck', 'Neck', 'head', ['neck', 'head']],
  ...(['left', 'right'] as const).flatMap((s): [string, string, string, [string, string]][] => {
    const S = s === 'left' ? 'Left' : 'Right';
    return [
      [`${s}UpperArm`, `${S}Arm`, `${s}LowerArm`, [`${s}_shoulder`, `${s}_elbow`]], [`${s}LowerArm`, `${S}ForeArm`, `${s}Hand`, [`${s}_elbow`, `${s}_wrist`]],
      [`${s}UpperLeg`, `${S}UpLeg`, `${s}LowerLeg`, [`${s}_hip`, `${s}_knee`]], [`${s}LowerLeg`, `${S}Leg`, `${s}Foot`, [`${s}_knee`, `${s}_ankle`]],
      [`${s}Foot`, `${S}Foot`, `${s}Toes`, [`${s}_ankle`, `${s}_toe`]],
    ];
  }),
];
const MIXAMO: Record<string, string> = Object.fromEntries([...BONES.map(([r, n]) => [r, n]), ['chest', 'Spine1'], ['head', 'Head'], ['leftHand', 'LeftHand'], ['rightHand', 'RightHand'], ['leftToes', 'LeftToeBase'], ['rightToes', 'RightToeBase']]);

async function pickCharacter(page: Page, o: RigOptions): Promise<void> {
  const dir = mkdtempSync(join(tmpdir(), 'inr-character-'));
  const file = join(dir, 'test-rig.glb');
  writeFileSync(file, await testRigGlb(o));
  await page.locator('#character-file').setInputFiles(file);
  await expect(page.locator('#character-status')).toHaveAttribute('data-state', 'ready');
}

type Poses = ({ bones: Record<string, number[]>; source: number[] } | null)[];
const poses = (page: Page) => page.evaluate(() => window.inrMotion!.characterPoses()) as Promise<Poses>;

function worstAngle(pose: NonNullable<Poses[number]>, names: string[]): number {
  let worst = 0;
  for (const [role, , child, [a, b]] of BONES) {
    const [p, c] = [pose.bones[role], pose.bones[child]];
    expect(p && c, `${role} and ${child} drawn`).toBeTruthy();
    const got = new Vector3(...(c as [number, number, number])).sub(new Vector3(...(p as [number, number, number])));
    const [i, k] = [names.indexOf(a), names.indexOf(b)];
    const want = new Vector3(pose.source[k * 3]! - pose.source[i * 3]!, pose.source[k * 3 + 1]! - pose.source[i * 3 + 1]!, pose.source[k * 3 + 2]! - pose.source[i * 3 + 2]!);
    worst = Math.max(worst, (got.angleTo(want) * 180) / Math.PI);
  }
  return worst;
}

/** Pixels of the test rig's green (0x2e9e6b, shaded) inside a rectangle of the canvas (CSS px). */
async function greenPixels(page: Page, r: { x: number; y: number; w: number; h: number }): Promise<number> {
  return page.evaluate((r) => {
    const c = document.getElementById('canvas') as HTMLCanvasElement;
    const s = c.width / c.clientWidth;
    // Cells scrolled out of the canvas (the gallery) are not drawn: -1
    if (r.y < 0 || r.x < 0 || r.y + r.h > c.clientHeight + 1 || r.x + r.w > c.clientWidth + 1) return -1;
    const [x, y, w, h] = [r.x * s, r.y * s, Math.max(1, r.w * s), Math.max(1, r.h * s)].map(Math.round) as [number, number, number, number];
    const out = Object.assign(document.createElement('canvas'), { width: w, height: h });
    const ctx = out.getContext('2d')!;
    ctx.drawImage(c, x, y, w, h, 0, 0, w, h);
    const px = ctx.getImageData(0, 0, w, h).data;
    let n = 0;
    // dark green; the light green discs of planted feet (R above 90) do not count
    for (let i = 0; i < px.length; i += 4) if (px[i]! < 90 && px[i + 1]! > px[i]! + 40 && px[i + 1]! > px[i + 2]! + 15 && px[i + 1]! < 200) n++;
    return n;
  }, r);
}

test.describe('your own character', () => {
  test.describe.configure({ timeout: 180_000 });

  test('a Mixamo-named A-pose rig follows the motion frame by frame, plays in compare and gallery, and downloads as a skinned .glb that reloads with the same animation', async ({ page }) => {
    // feet=raw: the panels draw the motion as decoded, which is what the downloads keep
    await page.goto(appUrl('action=walk&length=60&seed=3&feet=raw'));
    await waitReady(page);
    const names = await page.evaluate(async () => {
      const s = (await (await fetch('models/default/skeleton.json')).json()) as { joint_names: string[]; end_sites: { name: string }[] };
      return [...s.joint_names, ...s.end_sites.map((e) => e.name)];
    });
    await pickCharacter(page, { names: 'mixamo', pose: 'A', legScale: 1.25, armScale: 0.85 });
    await expect(page.locator('#character-status')).toContainText('test-rig.glb');
    await expect(page.locator('#character-status')).toContainText('mixamo names');
    // Every frame of the motion, one arrow press each (the clock wraps round)
    const { frames, fps } = await page.evaluate(() => window.inrMotion!.panels[0]!);
    const drawn: Record<string, number[]>[] = [];
    let worst = 0;
    for (let k = 0; k < frames; k++) {
      await page.keyboard.press('ArrowRight');
      await framesDrawn(page, 2);
      const t = Math.round((await page.evaluate(() => window.inrMotion!.time)) * fps);
      const [pose] = await poses(page);
      expect(pose, `frame ${t}: the character is drawn`).toBeTruthy();
      worst = Math.max(worst, worstAngle(pose!, names));
      drawn[t] = pose!.bones;
    }
    expect(drawn.filter(Boolean).length).toBe(frames);
    expect(worst, `largest angle between a rig bone and its source bone over ${frames} frames (degrees)`).toBeLessThan(MAX_DEG);
    // The body is replaced: the rig's green in the panel (the mannequin has none: blue, orange, beige)
    const [cell] = await panelRects(page);
    expect(await greenPixels(page, cell!), 'pixels of the character\'s colour in the panel').toBeGreaterThan(200);
    // The README's picture: INR_CHARACTER_SHOT=PATH writes it there
    await page.locator('#viewport').screenshot({ path: process.env['INR_CHARACTER_SHOT'] ?? 'test-results/character.png' });

    // The skinned .glb: validator-clean, and three.js's GLTFLoader plays the same animation
    const [file] = await Promise.all([page.waitForEvent('download'), page.locator('.panel').first().locator('button[data-format="character-glb"]').click()]);
    expect(file.suggestedFilename()).toBe('walk-60f-seed3-mlp-test-rig.glb');
    const bytes = new Uint8Array(await readFile((await file.path())!));
    const report = await validateBytes(bytes);
    expect(report.issues.messages.filter((m) => m.severity === 0)).toEqual([]);
    expect(report.issues.numErrors).toBe(0);
    expect(report.info?.animationCount).toBe(1);
    expect(report.info?.hasSkins).toBe(true);
    const gltf = await new GLTFLoader().parseAsync(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer, '');
    const mixer = new AnimationMixer(gltf.scene);
    const action = mixer.clipAction(gltf.animations[0]!).setLoop(LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    let far = 0;
    const v = new Vector3();
    for (let t = 0; t < frames; t++) {
      mixer.setTime(t / fps);
      gltf.scene.updateMatrixWorld(true);
      for (const [role, bone] of Object.entries(MIXAMO)) {
        const node = gltf.scene.getObjectByName(`mixamorig${bone}`);
        expect(node, `mixamorig${bone} in the reloaded file`).toBeTruthy();
        far = Math.max(far, node!.getWorldPosition(v).distanceTo(new Vector3(...(drawn[t]![role] as [number, number, number]))));
      }
    }
    expect(far, 'largest distance (m) between a reloaded bone and the same bone as the app drew it').toBeLessThan(1e-3);

    // Compare and gallery: every panel draws the character
    for (const [view, button] of [['compare', 'Compare'], ['gallery', 'Gallery']] as const) {
      await afterRegeneration(page, () => page.getByRole('button', { name: button, exact: true }).click());
      await framesDrawn(page, 3);
      const ps = await poses(page);
      const cells = await panelRects(page);
      const bs = await page.evaluate(() => window.inrMotion!.figureBounds());
      const shown = cells.map((c, i) => [c, ps[i]] as const).filter(([, p], i) => bs[i] && p !== undefined);
      expect(shown.length, `${view}: panels with a figure`).toBeGreaterThan(1);
      for (const [i, [c, p]] of shown.entries()) {
        expect(p, `${view} panel ${i}: a character`).toBeTruthy();
        expect(worstAngle(p!, names), `${view} panel ${i}: angle`).toBeLessThan(MAX_DEG);
        const green = await greenPixels(page, c);
        if (green >= 0) expect(green, `${view} panel ${i}: the character's colour`).toBeGreaterThan(30);
      }
    }
  });

  test('a rig without a bone says which, and the rest of it still plays', async ({ page }) => {
    await page.goto(appUrl('action=walk&length=60&seed=3'));
    await waitReady(page);
    await pickCharacter(page, { names: 'mixamo', pose: 'A', omit: ['mixamorig:LeftForeArm'] });
    await expect(page.locator('#notices')).toContainText('has no bone for leftLowerArm (LeftForeArm)');
    await expect(page.locator('#character-status')).toContainText('some bones are missing');
    await framesDrawn(page, 2);
    const [pose] = await poses(page);
    expect(pose?.bones['rightLowerArm']).toBeTruthy();
    expect(pose?.bones['leftLowerArm']).toBeUndefined();
    // A file that is no character: a clear reason, and nothing else changes
    const bad = join(mkdtempSync(join(tmpdir(), 'inr-character-')), 'broken.glb');
    writeFileSync(bad, 'not a glb');
    await page.locator('#character-file').setInputFiles(bad);
    await expect(page.locator('#character-status')).toHaveAttribute('data-state', 'failed');
    await expect(page.locator('#character-status')).toContainText('broken.glb could not be read as glTF');
  });
});
