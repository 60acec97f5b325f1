// Side by side: presets, one shared clock across panels, and the gallery of every action.
import { afterRegeneration, appUrl, canvasPixels, expect, framesDrawn, manifestOf, panelRects, panels, pixelDiff, test, waitReady } from './fixtures';

test('the Fig. 4 preset shows 3 synchronised panels', async ({ page }) => {
  await page.goto(appUrl());
  await waitReady(page);
  const m = await manifestOf(page);
  const a = m.actions[0]!;
  await afterRegeneration(page, () => page.getByRole('button', { name: 'Compare' }).click());
  await afterRegeneration(page, () => page.getByRole('button', { name: /Fig\. 4/ }).click());
  expect(new URL(page.url()).searchParams.get('view')).toBe('compare');
  expect(new URL(page.url()).searchParams.get('preset')).toBe('fig4');

  const ps = await panels(page);
  expect(ps).toHaveLength(3);
  const clamp = (v: number) => Math.min(a.max_length, Math.max(a.min_length, v));
  expect(ps.map((p) => p.frames)).toEqual([40, 60, 120].map(clamp));
  await expect(page.locator('.panel')).toHaveCount(3);
  for (const [i, p] of ps.entries()) {
    await expect(page.locator('.panel').nth(i)).toContainText(`${p.frames} frames`);
    await expect(page.locator('.panel').nth(i)).toContainText(a.label);
  }

  // One clock: pausing freezes every panel; a frame step moves every panel; stepping back restores them all.
  await page.getByRole('button', { name: 'Pause' }).click();
  await page.locator('#timeline').focus();
  await page.keyboard.press('Home'); // frame 0, where every panel (even the 40-frame one) still moves
  const rects = await panelRects(page);
  const shots = async () => Promise.all(rects.map((r) => canvasPixels(page, r)));
  await framesDrawn(page);
  const before = await shots();
  for (const s of before) expect(s.ink, 'every panel draws a skeleton').toBeGreaterThan(5);
  const STEPS = 4;
  for (let i = 0; i < STEPS; i++) await page.getByRole('button', { name: 'Next frame' }).click();
  await framesDrawn(page);
  const stepped = await shots();
  stepped.forEach((s, i) => expect(pixelDiff(before[i]!.data, s.data), `panel ${i} moved`).toBeGreaterThan(0));
  for (let i = 0; i < STEPS; i++) await page.getByRole('button', { name: 'Previous frame' }).click();
  await framesDrawn(page);
  const back = await shots();
  back.forEach((s, i) => expect(pixelDiff(before[i]!.data, s.data), `panel ${i} back in step`).toBe(0));
});

test('the other presets: decoders, seeds (2–6 panels), generated vs real', async ({ page }) => {
  await page.goto(appUrl('view=compare&preset=seeds&panels=6&seed=10'));
  await waitReady(page);
  const m = await manifestOf(page);
  let ps = await panels(page);
  expect(ps).toHaveLength(6);
  expect(ps.map((p) => p.details.match(/seed (\d+)/)![1])).toEqual(['10', '11', '12', '13', '14', '15']);
  expect(new Set(ps.map((p) => JSON.stringify(p.firstFrame))).size).toBeGreaterThan(1);

  await afterRegeneration(page, () => page.getByRole('button', { name: 'MLP vs Transformer' }).click());
  ps = await panels(page);
  expect(ps).toHaveLength(m.decoders.length);
  m.decoders.forEach((d, i) => expect(ps[i]!.details).toContain(d.label));

  await afterRegeneration(page, () => page.getByRole('button', { name: 'Generated vs real' }).click());
  ps = await panels(page);
  expect(ps.map((p) => p.kind)).toEqual(['generated', 'real']);
  expect(ps[1]!.frames).toBeGreaterThan(0);
  await expect(page.locator('.panel[data-kind="real"] .panel-details')).toContainText('real');
});

test('the gallery shows every action; a click opens it', async ({ page }) => {
  await page.goto(appUrl('view=gallery'));
  await waitReady(page);
  const m = await manifestOf(page);
  await expect(page.locator('.panel')).toHaveCount(m.actions.length);
  const ps = await panels(page);
  expect(ps.map((p) => p.title)).toEqual(m.actions.map((a) => a.label));
  expect((await canvasPixels(page)).ink).toBeGreaterThan(20);

  const target = m.actions[m.actions.length - 1]!;
  await afterRegeneration(page, () => page.getByRole('button', { name: `Open ${target.label}` }).click());
  expect(new URL(page.url()).searchParams.get('view')).toBe('single');
  expect(new URL(page.url()).searchParams.get('action')).toBe(target.name);
  expect((await panels(page))[0]!.title).toBe(target.label);
});
