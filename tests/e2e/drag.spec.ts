// Dragging the length slider regenerates while it moves (rounds coalesced to animation frames, the newest value
// wins), in the compare view with 6 panels, and the decoders run in their own worker (decoder/decode-worker.ts).
// The drag is 60 `input` events 16 ms apart from page timers: timers keep their order even when a slow frame
// delays them, so a 120 ms debounce (the app before) never fires during the drag, whatever the machine's load;
// real mouse drags are timed by `npm run bench -- --only drag` (scripts/bench-drag.mjs).
import { appUrl, expect, test, waitReady } from './fixtures';

test('the motion follows a drag of the length slider while it moves', async ({ page }) => {
  test.setTimeout(120_000);
  await page.goto(appUrl('view=compare&preset=seeds&panels=6&action=walk&length=40'));
  await waitReady(page);
  const r = await page.evaluate(
    () =>
      new Promise<{ before: number; during: number; shown: number[] }>((done) => {
        const slider = document.querySelector<HTMLInputElement>('#length')!;
        const probe = window.inrMotion!;
        const shown: number[] = [];
        let recording = true;
        const frame = () => {
          const p = probe.panels;
          if (p.length === 6 && p.every((q) => q.frames === p[0]!.frames)) shown.push(p[0]!.frames);
          if (recording) requestAnimationFrame(frame);
        };
        requestAnimationFrame(frame);
        const before = probe.generations;
        let v = 40;
        const step = () => {
          slider.value = String(++v);
          slider.dispatchEvent(new Event('input', { bubbles: true }));
          if (v < 100) return void setTimeout(step, 16);
          recording = false;
          done({ before, during: probe.generations, shown }); // read before the last value's round can finish
        };
        setTimeout(step, 16);
      }),
  );
  // during the drag the motions were regenerated, and shown at lengths in between
  expect(r.during).toBeGreaterThan(r.before + 1);
  expect(new Set(r.shown.filter((L) => L > 40 && L < 100)).size).toBeGreaterThan(1);
  await page.waitForFunction(() => window.inrMotion!.panels.length === 6 && window.inrMotion!.panels.every((p) => p.frames === 100));
  await expect(page).toHaveURL(/length=100\b/);
  expect(page.workers().map((w) => w.url()).some((u) => /decode-worker/.test(u)), 'the decoder worker runs').toBe(true);
});
