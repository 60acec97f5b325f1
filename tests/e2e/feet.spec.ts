// Planted feet in real Chromium: a generated motion is drawn with its feet locked by default, the "Clean feet"
// toggle (URL state feet=raw) draws it as decoded without regenerating, the drawn foot points move between the
// two, discs light up under planted feet, and each panel shows its skate figure, lower when locked.
import type { Page } from '@playwright/test';
import { appUrl, expect, framesDrawn, test, waitReady } from './fixtures';

type Feet = { points: number[]; planted: boolean[]; skate: string } | null;
const feet = (page: Page) => page.evaluate(() => window.inrMotion!.feet()) as Promise<Feet[]>;

/** Pauses, then visits frames 0..n−1 one by one: each frame's drawn feet of panel 0. */
async function frames(page: Page, n: number): Promise<NonNullable<Feet>[]> {
  if (await page.evaluate(() => window.inrMotion!.playing)) await page.keyboard.press('Space');
  await page.waitForFunction(() => !window.inrMotion!.playing);
  await page.locator('#timeline').focus();
  await page.keyboard.press('Home');
  const out: NonNullable<Feet>[] = [];
  for (let i = 0; i < n; i++) {
    await framesDrawn(page, 2);
    out.push((await feet(page))[0]!);
    await page.getByRole('button', { name: 'Next frame' }).click();
  }
  return out;
}

const skate = (f: NonNullable<Feet>) => Number(/([\d.]+) m\/s/.exec(f.skate)?.[1]);

test('feet are locked by default; the toggle shows them as decoded, in the URL, without regenerating', async ({ page }) => {
  await page.goto(appUrl('?action=walk&length=60&seed=0'));
  await waitReady(page);
  await expect(page.locator('#clean-feet')).toBeChecked();
  expect(new URL(page.url()).searchParams.get('feet')).toBeNull();
  const locked = await frames(page, 24);
  expect(locked[0]!.skate).toMatch(/^feet skate [\d.]+ m\/s \(locked\)$/);
  // a walk plants its feet: some frame lights a disc, and not every frame lights both
  expect(locked.some((f) => f.planted.some(Boolean))).toBe(true);
  expect(locked.every((f) => f.planted.every(Boolean))).toBe(false);

  const generations = await page.evaluate(() => window.inrMotion!.generations);
  await page.locator('#clean-feet').uncheck();
  await expect.poll(() => new URL(page.url()).searchParams.get('feet')).toBe('raw');
  const raw = await frames(page, 24);
  expect(await page.evaluate(() => window.inrMotion!.generations)).toBe(generations); // display only
  expect(raw[0]!.skate).toMatch(/^feet skate [\d.]+ m\/s$/);
  expect(skate(raw[0]!)).toBeGreaterThan(skate(locked[0]!));
  // the same frames, other foot positions: the clean-up moved the drawn feet by millimetres at least
  const moved = raw.map((r, i) => Math.max(...r.points.map((v, k) => Math.abs(v - locked[i]!.points[k]!))));
  expect(Math.max(...moved)).toBeGreaterThan(0.002);
  // while a foot is locked, its drawn points stand still from one frame to the next (horizontal, < 1 mm)
  const still = locked.slice(1).some((f, i) => f.planted[0] && locked[i]!.planted[0]
    && Math.hypot(f.points[0]! - locked[i]!.points[0]!, f.points[2]! - locked[i]!.points[2]!) < 1e-3);
  expect(still).toBe(true);

  await page.reload();
  await waitReady(page);
  await expect(page.locator('#clean-feet')).not.toBeChecked();
  expect(await page.evaluate(() => window.inrMotion!.state!.feet)).toBe('raw');
  await page.locator('#clean-feet').check();
  await expect.poll(() => new URL(page.url()).searchParams.get('feet')).toBeNull();
});
