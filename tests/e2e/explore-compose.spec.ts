// Sequences and blends in real Chromium: walk 60 → jump 40 → roll 60 plays as one motion whose root never
// steps further than the training data ever does, round-trips through the URL and downloads as one BVH and one
// .glb; a blend of two seeds at t = 0 and t = 1 is A and B bit for bit (both modes), live under the slider, and
// the "A → B in 5 steps" preset shows the in-between codes' plausibility.
import { readFile } from 'node:fs/promises';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { validateBytes } from 'gltf-validator';
import type { Page } from '@playwright/test';
import { afterRegeneration, appUrl, expect, panels, test, waitReady } from './fixtures';

/** The training data's largest root step from one frame to the next (600 sequences; docs/sampling.md §9). */
const REAL_MAX_ROOT_STEP_M = 0.2401;
const SEQ = 'walk:60:0,jump:40:1,roll:60:2';
const probe = (page: Page) => page.evaluate(() => {
  const e = window.inrMotion!.explore!;
  return { panels: e.panels, sequence: e.sequence };
});

async function download(page: Page, format: 'bvh' | 'glb'): Promise<{ name: string; bytes: Buffer }> {
  const [file] = await Promise.all([page.waitForEvent('download'), page.locator('.panel').first().locator(`.panel-download button[data-format="${format}"]`).click()]);
  return { name: file.suggestedFilename(), bytes: await readFile((await file.path())!) };
}

test('a 3-segment sequence plays as one continuous motion, round-trips and downloads as one BVH and one .glb', async ({ page }) => {
  await page.goto(appUrl(`view=sequence&decoder=mlp&seq=${encodeURIComponent(SEQ)}`));
  await waitReady(page);
  const [p] = await panels(page);
  expect(p!.frames).toBe(160);
  expect(p!.title).toBe('Walk → Jump → Roll');
  const { sequence, panels: digests } = await probe(page);
  expect(sequence!.segments.map((s) => [s.action, s.length, s.seed, s.start])).toEqual([['walk', 60, 0, 0], ['jump', 40, 1, 60], ['roll', 60, 2, 100]]);
  const root = sequence!.root;
  let largest = 0;
  for (let t = 0; t + 1 < root.length / 3; t++) largest = Math.max(largest, Math.hypot(root[3 * t + 3]! - root[3 * t]!, root[3 * t + 4]! - root[3 * t + 1]!, root[3 * t + 5]! - root[3 * t + 2]!));
  expect(largest).toBeLessThanOrEqual(REAL_MAX_ROOT_STEP_M);
  // It plays through the seams: the clock runs past the second seam (100 frames = 3.33 s).
  await page.waitForFunction(() => window.inrMotion!.time > 3.5, undefined, { timeout: 30_000 });

  // The timeline in the controls: the UI edits the URL, which reproduces the motion after a reload.
  await expect(page.locator('#segments li')).toHaveCount(3);
  await afterRegeneration(page, () => page.locator('#segments li').nth(1).locator('input').first().fill('50').then(() => page.locator('#segments li').nth(1).locator('input').first().dispatchEvent('change')));
  expect(new URL(page.url()).searchParams.get('seq')).toBe('walk:60:0,jump:50:1,roll:60:2');
  expect((await panels(page))[0]!.frames).toBe(170);
  const edited = (await probe(page)).panels[0]!.digest;
  expect(edited).not.toBe(digests[0]!.digest);
  await page.goto(page.url());
  await waitReady(page);
  await expect.poll(async () => (await probe(page)).panels[0]?.digest).toBe(edited);

  const bvh = await download(page, 'bvh');
  expect(bvh.name).toBe('sequence-walk-jump-roll-170f-seed0-mlp.bvh');
  const { clip } = new BVHLoader().parse(bvh.bytes.toString('utf8'));
  expect(clip.tracks[0]!.times.length).toBe(170);
  const glb = await download(page, 'glb');
  const report = await validateBytes(new Uint8Array(glb.bytes));
  expect(report.issues.numErrors).toBe(0);
  expect(report.info?.animationCount).toBe(1);
});

test('blend: t = 0 is seed A and t = 1 is seed B bit for bit, linear and spherical; the slider blends live', async ({ page }) => {
  const digestOf = async (query: string) => {
    await page.goto(appUrl(query));
    await waitReady(page);
    await expect.poll(async () => (await probe(page)).panels[0]?.digest ?? '').not.toBe('');
    return (await probe(page)).panels[0]!.digest;
  };
  const base = 'action=walk&length=60&decoder=mlp';
  const a = await digestOf(`${base}&seed=3`);
  const b = await digestOf(`${base}&seed=7`);
  expect(a).not.toBe(b);
  for (const mode of ['linear', 'spherical']) {
    expect(await digestOf(`${base}&seed=3&blend=0&seedB=7&mode=${mode}`)).toBe(a);
    expect(await digestOf(`${base}&seed=3&blend=1&seedB=7&mode=${mode}`)).toBe(b);
  }
  const lin = await digestOf(`${base}&seed=3&blend=0.5&seedB=7&mode=linear`);
  const sph = await digestOf(`${base}&seed=3&blend=0.5&seedB=7&mode=spherical`);
  expect(new Set([a, b, lin, sph]).size).toBe(4);
  await expect(page.locator('#blend-plausibility')).toContainText(/Code plausibility \d+\.\d\d: (inside|outside) the data/);
  // The slider: a new t regenerates and lands in the URL.
  await afterRegeneration(page, () => page.locator('#blend-t').fill('0.8'));
  expect(new URL(page.url()).searchParams.get('blend')).toBe('0.8');
  expect((await probe(page)).panels[0]!.digest).not.toBe(sph);
});

test('"A → B in 5 steps": five panels from A to B, with each code\'s plausibility', async ({ page }) => {
  await page.goto(appUrl('action=walk&length=60&decoder=mlp&seed=3'));
  await waitReady(page);
  const a = (await probe(page)).panels[0]!.digest;
  await afterRegeneration(page, () => page.locator('#blend-on').check());
  await afterRegeneration(page, () => page.locator('#blend-steps').click());
  expect(new URL(page.url()).searchParams.get('preset')).toBe('blend');
  const ps = await panels(page);
  expect(ps).toHaveLength(5);
  expect(ps.map((p) => p.details)).toEqual([0, 0.25, 0.5, 0.75, 1].map((t) => `seed 3 → 4 · t = ${t} (linear)`));
  const e = await probe(page);
  expect(e.panels[0]!.digest).toBe(a);
  expect(e.panels.every((p) => typeof p.plausibility === 'number')).toBe(true);
  await expect(page.locator('#blend-plausibility')).toContainText(/t = 0 → 1: (\d+\.\d\d · ){4}\d+\.\d\d/);
  await page.goto(appUrl('action=walk&length=60&decoder=mlp&seed=4'));
  await waitReady(page);
  await expect.poll(async () => (await probe(page)).panels[0]?.digest).toBe(e.panels[4]!.digest);
});
