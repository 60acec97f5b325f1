// The body (issue 27) in real Chromium: for each skeleton kind the app loads — the shipped 15-joint humanoid,
// HumanAct12's SMPL-24 and a BVH folder's CMU-31, both trained from the CLI here as in humanact12.spec.ts and
// bvh.spec.ts — the canvas inside the figure's projected bounds holds pixels of the body's colour, and none
// with figure=sticks; the figure choice is URL state that survives a reload and never regenerates the motion;
// compare and gallery panels draw bodies too.
import { existsSync } from 'node:fs';
import type { Page } from '@playwright/test';
import { exportFromCli, removeModel } from './cli-models';
import { appUrl, expect, framesDrawn, test, waitReady } from './fixtures';

type Rect = { x: number; y: number; w: number; h: number };
const CAPTURES = '/usr/share/assimp/models/BVH/01_01.bvh';

/** Pixels inside `r` (CSS px of the canvas, full resolution) in the body's torso colour and in its side tints. */
async function bodyPixels(page: Page, r: Rect): Promise<{ torso: number; left: number; right: number; area: number }> {
  return page.evaluate((r) => {
    const c = document.getElementById('canvas') as HTMLCanvasElement;
    const s = c.width / c.clientWidth;
    const [x, y, w, h] = [Math.max(0, r.x * s), Math.max(0, r.y * s), Math.max(1, r.w * s), Math.max(1, r.h * s)].map(Math.round) as [number, number, number, number];
    const out = document.createElement('canvas');
    [out.width, out.height] = [w, h];
    const ctx = out.getContext('2d')!;
    ctx.drawImage(c, x, y, w, h, 0, 0, w, h);
    const px = ctx.getImageData(0, 0, w, h).data;
    let torso = 0, left = 0, right = 0;
    for (let i = 0; i < px.length; i += 4) {
      const [R, G, B] = [px[i]!, px[i + 1]!, px[i + 2]!];
      // palette.body: centre 0xd8c3a5 (warm beige), shaded: red > green > blue by a margin, not saturated
      if (R > 90 && R > G && G > B + 5 && R - B > 25 && R - B < 95 && R - G < 40) torso++;
      if (B > R + 60 && B > G + 20) left++;
      if (R > B + 80 && R > G + 30) right++;
    }
    return { torso, left, right, area: w * h };
  }, r);
}

async function pausedFigure(page: Page): Promise<(Rect | null)[]> {
  await page.keyboard.press('Space');
  await page.waitForFunction(() => !window.inrMotion!.playing);
  await framesDrawn(page, 3);
  return page.evaluate(() => window.inrMotion!.figureBounds());
}

async function expectBodyDrawn(page: Page, what: string): Promise<void> {
  const bounds = await pausedFigure(page);
  const drawn = bounds.filter((b): b is Rect => b !== null);
  expect(drawn.length, `${what}: panels with a figure`).toBeGreaterThan(0);
  for (const [i, b] of drawn.entries()) {
    const px = await bodyPixels(page, b);
    expect(px.torso / px.area, `${what} panel ${i}: torso-coloured share of the figure's bounds`).toBeGreaterThan(0.04);
    expect(px.left, `${what} panel ${i}: left (blue) body pixels`).toBeGreaterThan(10);
    expect(px.right, `${what} panel ${i}: right (orange) body pixels`).toBeGreaterThan(10);
  }
  // The same frame as sticks: the body's colour is gone (the check sees the body, not the background).
  await page.locator('#figures label', { hasText: 'Sticks' }).click();
  await framesDrawn(page, 3);
  const sticks = await bodyPixels(page, drawn[0]!);
  expect(sticks.torso / sticks.area, `${what}: torso-coloured share with figure=sticks`).toBeLessThan(0.005);
}

test.describe('the shipped humanoid', () => {
  test('draws a body by default; figure is URL state that survives a reload and does not regenerate', async ({ page }) => {
    await page.goto(appUrl('action=walk&length=60&seed=3'));
    await waitReady(page);
    expect(await page.evaluate(() => window.inrMotion!.state!.figure)).toBe('body');
    await expect(page.getByRole('radio', { name: 'Body' })).toBeChecked();
    expect(new URL(page.url()).searchParams.get('figure')).toBeNull();
    const generations = await page.evaluate(() => window.inrMotion!.generations);
    await expectBodyDrawn(page, 'humanoid-15');
    // Sticks (checked by expectBodyDrawn) went into the URL without a new generation round
    await expect.poll(() => new URL(page.url()).searchParams.get('figure')).toBe('sticks');
    expect(await page.evaluate(() => window.inrMotion!.generations)).toBe(generations);
    await page.locator('#figures label', { hasText: 'Both' }).click();
    await expect.poll(() => new URL(page.url()).searchParams.get('figure')).toBe('both');
    await page.reload();
    await waitReady(page);
    await expect(page.getByRole('radio', { name: 'Both' })).toBeChecked();
    expect(await page.evaluate(() => window.inrMotion!.state!.figure)).toBe('both');
    // An unknown value is corrected with a notice
    await page.goto(appUrl('figure=mesh'));
    await waitReady(page);
    await expect(page.locator('#notices')).toContainText('Unknown figure "mesh"');
    expect(new URL(page.url()).searchParams.get('figure')).toBeNull();
  });

  test('compare (6 panels) and gallery draw bodies in every visible panel', async ({ page }) => {
    await page.goto(appUrl('view=compare&preset=seeds&panels=6'));
    await page.waitForFunction(() => window.inrMotion?.panels.length === 6 && window.inrMotion.panels.every((p) => p.frames > 0), null, { timeout: 60_000 });
    await expectBodyDrawn(page, 'compare');
    await page.goto(appUrl('view=gallery&figure=body'));
    await page.waitForFunction(() => (window.inrMotion?.panels.length ?? 0) > 1 && window.inrMotion!.panels.every((p) => p.frames > 0), null, { timeout: 60_000 });
    await expectBodyDrawn(page, 'gallery');
  });
});

test.describe('skeletons trained from the CLI', () => {
  test.describe.configure({ timeout: 600_000 });
  const models: [string, string, string, boolean][] = [
    ['SMPL-24 (HumanAct12)', 'tests/e2e/humanact12_model.py', 'action=walk&length=60&seed=2', true],
    ['CMU-31 (BVH folder)', 'tests/e2e/bvh_model.py', 'action=jump&length=40&seed=1', existsSync(CAPTURES)],
  ];
  for (const [kind, script, query, available] of models) {
    test(`${kind}: a body in the body's colour inside the figure's bounds`, async ({ page }) => {
      test.skip(!available, `${CAPTURES} is missing: scripts/setup.sh installs Debian's assimp-testmodels`);
      const name = `e2e-body-${kind.startsWith('SMPL') ? 'smpl' : 'cmu'}`;
      const out = exportFromCli(script, name);
      try {
        await page.goto(`./?model=${name}&${query}&figure=body`);
        await waitReady(page);
        await expectBodyDrawn(page, kind);
      } finally {
        removeModel(out);
      }
    });
  }
});
