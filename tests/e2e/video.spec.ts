// Video out (issue 27) in real Chromium: Record writes every frame (frames × loops) at the motion's frame rate,
// MP4/H.264 where WebCodecs can encode it, else WebM; the file is read back with mediabunny's own reader
// (frame count, resolution, codec). Cancel stops a recording without a file. One panel and compare (three lengths).
import { readFileSync } from 'node:fs';
import { ALL_FORMATS, BufferSource, Input } from 'mediabunny';
import type { Page } from '@playwright/test';
import { appUrl, expect, test, waitReady } from './fixtures';

test.describe.configure({ timeout: 180_000 });

async function recordAndRead(page: Page, loops: number) {
  await page.locator('#video-repeats').selectOption(String(loops));
  const download = page.waitForEvent('download', { timeout: 150_000 });
  await page.getByRole('button', { name: 'Record video of this view' }).click();
  await expect(page.locator('#video-progress')).toBeVisible();
  const file = await download;
  const bytes = readFileSync((await file.path())!);
  const input = new Input({ source: new BufferSource(bytes), formats: ALL_FORMATS });
  const track = (await input.getPrimaryVideoTrack())!;
  const stats = await track.computePacketStats();
  const canvas = await page.evaluate(() => { const c = document.getElementById('canvas') as HTMLCanvasElement; return [c.width, c.height]; });
  return {
    name: file.suggestedFilename(),
    mime: await input.getMimeType(),
    codec: track.codec,
    width: track.displayWidth,
    height: track.displayHeight,
    packets: stats.packetCount,
    duration: await input.computeDuration(),
    canvas,
  };
}

test('one panel: frames × loops at the motion frame rate, the canvas size, MP4 H.264 or WebM', async ({ page }) => {
  await page.goto(appUrl('action=walk&length=40&seed=3'));
  await waitReady(page);
  const { frames, fps } = (await page.evaluate(() => window.inrMotion!.panels))[0]!;
  const v = await recordAndRead(page, 2);
  test.info().annotations.push({ type: 'codec', description: `${v.codec} in ${v.mime}` });
  console.log(`video.spec: recorded ${v.name}: ${v.codec} in ${v.mime}, ${v.width}x${v.height}, ${v.packets} frames`);
  expect(v.packets).toBe(frames! * 2);
  expect(v.duration).toBeCloseTo((frames! * 2) / fps!, 2);
  expect([v.width, v.height]).toEqual(v.canvas.map((n) => Math.floor(n / 2) * 2));
  expect(v.codec === 'avc' ? v.mime.startsWith('video/mp4') : ['vp9', 'vp8'].includes(v.codec!) && v.mime.startsWith('video/webm')).toBe(true);
  expect(v.name).toMatch(v.codec === 'avc' ? /^walk-40f-seed3-mlp\.mp4$/ : /^walk-40f-seed3-mlp\.webm$/);
  await expect(page.locator('#video-result')).toContainText(`${frames! * 2} frames`);
  await expect(page.locator('#video-progress')).toBeHidden();
});

test('compare (Fig. 4: 40 / 60 / 120 frames) records the longest motion once per loop; Cancel leaves no file', async ({ page }) => {
  await page.goto(appUrl('view=compare&preset=fig4&action=walk&seed=1'));
  await page.waitForFunction(() => window.inrMotion?.panels.length === 3 && window.inrMotion.panels.every((p) => p.frames > 0), null, { timeout: 60_000 });
  const longest = Math.max(...(await page.evaluate(() => window.inrMotion!.panels.map((p) => p.frames))));
  const v = await recordAndRead(page, 1);
  expect(v.packets).toBe(longest);
  expect(v.name).toMatch(/^compare-fig4-walk-/);

  let downloads = 0;
  page.on('download', () => downloads++);
  await page.locator('#video-repeats').selectOption('3');
  await page.getByRole('button', { name: 'Record video of this view' }).click();
  await expect(page.locator('#video-status')).toContainText('Frame');
  await page.getByRole('button', { name: 'Cancel' }).click();
  await expect(page.locator('#video-result')).toHaveText('Recording cancelled.');
  await expect(page.getByRole('button', { name: 'Record video of this view' })).toBeEnabled();
  expect(downloads).toBe(0);
  // The app draws again afterwards
  const t0 = await page.evaluate(() => window.inrMotion!.time);
  await expect.poll(() => page.evaluate(() => window.inrMotion!.time)).not.toBe(t0);
});
