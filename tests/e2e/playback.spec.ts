// The page loads, a motion plays (real pixels change), and playback answers the buttons and the keyboard.
import { appUrl, canvasPixels, expect, framesDrawn, panels, pixelDiff, test, waitReady } from './fixtures';

test('the page loads and a motion plays', async ({ page }) => {
  await page.goto(appUrl());
  await waitReady(page);
  await expect(page.locator('#loading')).toBeHidden();
  const [p] = await panels(page);
  expect(p!.frames).toBeGreaterThan(1);
  expect(p!.firstFrame.every(Number.isFinite)).toBe(true);

  const a = await canvasPixels(page);
  expect(a.ink, 'a skeleton is drawn').toBeGreaterThan(20);
  await expect
    .poll(async () => pixelDiff(a.data, (await canvasPixels(page)).data), { message: 'the canvas changes while playing', timeout: 10_000 })
    .toBeGreaterThan(10);
  await expect(page.locator('#perf')).toContainText(/ms/);

  // The canvas follows the window size and keeps drawing.
  const width = () => page.locator('#canvas').evaluate((c: HTMLCanvasElement) => c.width);
  const wide = await width();
  await page.setViewportSize({ width: 900, height: 700 });
  await expect.poll(width).toBeLessThan(wide);
  await framesDrawn(page);
  expect((await canvasPixels(page)).ink).toBeGreaterThan(20);
});

test('pause, step and scrub move the shared clock by whole frames', async ({ page }) => {
  await page.goto(appUrl());
  await waitReady(page);
  await page.getByRole('button', { name: 'Pause' }).click();
  await expect(page.getByRole('button', { name: 'Play' })).toBeVisible();
  const t0 = await page.evaluate(() => window.inrMotion!.time);
  await framesDrawn(page, 10); // the loop keeps ticking, the paused clock does not move
  expect(await page.evaluate(() => window.inrMotion!.time)).toBe(t0);

  const frozen = await canvasPixels(page);
  await page.getByRole('button', { name: 'Next frame' }).click();
  await page.getByRole('button', { name: 'Next frame' }).click();
  const fps = (await panels(page))[0]!.fps;
  const t1 = await page.evaluate(() => window.inrMotion!.time);
  expect(Math.round(t1 * fps)).toBe(Math.round(t0 * fps) + 2);
  await framesDrawn(page);
  expect(pixelDiff(frozen.data, (await canvasPixels(page)).data)).toBeGreaterThan(0);

  await page.getByRole('button', { name: 'Previous frame' }).click();
  expect(Math.round((await page.evaluate(() => window.inrMotion!.time)) * fps)).toBe(Math.round(t0 * fps) + 1);

  // Scrubbing the timeline to the start.
  await page.locator('#timeline').focus();
  await page.keyboard.press('Home');
  expect(await page.evaluate(() => window.inrMotion!.time)).toBe(0);
  await expect(page.locator('#time-out')).toContainText(/^1 \//);

  await page.locator('#speed').selectOption('0.25');
  await expect(page.locator('#speed')).toHaveValue('0.25');
});

test('keyboard: space plays and pauses, arrows step a frame', async ({ page }) => {
  await page.goto(appUrl());
  await waitReady(page);
  await page.locator('body').click({ position: { x: 5, y: 5 } });
  await page.keyboard.press('Space');
  expect(await page.evaluate(() => window.inrMotion!.playing)).toBe(false);
  const fps = (await panels(page))[0]!.fps;
  const f0 = Math.round((await page.evaluate(() => window.inrMotion!.time)) * fps);
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowLeft');
  const f1 = Math.round((await page.evaluate(() => window.inrMotion!.time)) * fps);
  const total = (await panels(page))[0]!.frames;
  expect(f1).toBe((f0 + 1) % total);
  await page.keyboard.press('Space');
  expect(await page.evaluate(() => window.inrMotion!.playing)).toBe(true);

  // Every control has an accessible name.
  for (const name of ['Action', 'Length', 'Seed', 'New sample', 'Timeline (frame)', 'Speed', 'Loop', 'Follow camera', 'Root trail']) {
    await expect(page.getByLabel(name, { exact: true }).or(page.getByRole('button', { name, exact: true })).first()).toBeVisible();
  }
});
