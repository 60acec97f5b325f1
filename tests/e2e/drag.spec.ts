// Dragging the length slider regenerates while the mouse is still down (rounds coalesced to animation frames, the
// newest value wins), in the compare view with 6 panels, and the decoders run in their own worker
// (web/src/decoder/decode-worker.ts), so the page keeps drawing.
import { appUrl, expect, panels, test, waitReady } from './fixtures';

test('the motion follows a drag of the length slider before the mouse is released', async ({ page }) => {
  await page.goto(appUrl('view=compare&preset=seeds&panels=6&action=walk&length=40'));
  await waitReady(page);
  const box = (await page.locator('#length').boundingBox())!;
  const [min, max] = await page.evaluate(() => {
    const s = document.querySelector<HTMLInputElement>('#length')!;
    return [Number(s.min), Number(s.max)];
  });
  const x = (v: number) => box.x + 8 + ((v - min) / (max - min)) * (box.width - 16);
  const y = box.y + box.height / 2;
  await page.mouse.move(x(40), y);
  await page.mouse.down();
  const before = await page.evaluate(() => window.inrMotion!.generations);
  const seen = new Set<number>();
  for (let v = 41; v <= 100; v++) {
    await page.mouse.move(x(v), y);
    await page.waitForTimeout(16); // ~60 moves a second: never a 120 ms pause
    const p = await panels(page);
    if (p.length === 6 && p.every((q) => q.frames === p[0]!.frames)) seen.add(p[0]!.frames);
  }
  const during = await page.evaluate(() => window.inrMotion!.generations);
  // still dragging: the motions were regenerated, and at lengths in between, not only at the end
  expect(during).toBeGreaterThan(before + 1);
  expect([...seen].filter((L) => L > 40 && L < 100).length).toBeGreaterThan(1);
  await page.mouse.up();
  const final = await page.evaluate(() => Number(document.querySelector<HTMLInputElement>('#length')!.value));
  await page.waitForFunction((f) => window.inrMotion!.panels.length === 6 && window.inrMotion!.panels.every((p) => p.frames === f), final);
  await expect(page).toHaveURL(new RegExp(`length=${final}\\b`));
  expect(page.workers().map((w) => w.url()).some((u) => /decode-worker/.test(u)), 'the decoder worker runs').toBe(true);
});
