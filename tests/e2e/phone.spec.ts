// Phones and small windows (issue 17, item 3): the new-user walk-through on a 390 × 844 touch screen (and the
// layout at 360 px): no horizontal scrolling, every control inside the viewport once scrolled to, touch
// scrubbing on the timeline, touch orbit on the viewport, compare and gallery panels stacked.
// INR_SCREENSHOTS=docs/screenshots writes phone-main.png, phone-compare.png and phone-gallery.png there.
import { join } from 'node:path';
import type { CDPSession, Page } from '@playwright/test';
import { afterRegeneration, appUrl, canvasPixels, expect, framesDrawn, manifestOf, panelRects, panels, pixelDiff, test, waitReady } from './fixtures';

const SHOTS = process.env['INR_SCREENSHOTS'];

/** Every control the user needs, visible in the current view. */
const CONTROLS = [
  '.view-tab', '#play', '#step-back', '#step-forward', '#timeline', '#speed', '#loop',
  '#action', '#length', '#seed', '#new-sample', '#decoders label', '#follow', '#trail', '#reset-camera', '#copy-link',
  '#open-model',
];

/** No horizontal scrolling, and each visible control lies inside the viewport once scrolled into view. */
async function expectFits(page: Page, where: string): Promise<void> {
  // A mobile browser widens its layout viewport to content that overflows, so innerWidth must stay the device's.
  const device = page.viewportSize()!;
  const { scrollWidth, innerWidth } = await page.evaluate(() => ({ scrollWidth: document.documentElement.scrollWidth, innerWidth: window.innerWidth }));
  expect(innerWidth, `${where}: layout viewport widened by overflowing content`).toBe(device.width);
  expect(scrollWidth, `${where}: horizontal overflow`).toBeLessThanOrEqual(innerWidth);
  // In one evaluate (no per-control round trips): scroll each control into view as a user would, then measure.
  const outside = await page.evaluate((selectors) => {
    const bad: string[] = [];
    for (const selector of selectors) {
      document.querySelectorAll<HTMLElement>(selector).forEach((el, i) => {
        if (el.offsetParent === null && getComputedStyle(el).position !== 'fixed') return; // not shown in this view
        el.scrollIntoView({ block: 'nearest', inline: 'nearest' });
        const r = el.getBoundingClientRect();
        if (r.left < -0.5 || r.top < -0.5 || r.right > window.innerWidth + 0.5 || r.bottom > window.innerHeight + 0.5 || r.width === 0) { // half a pixel: fractional layout
          bad.push(`${selector}[${i}] at x ${r.left.toFixed(0)}–${r.right.toFixed(0)}, y ${r.top.toFixed(0)}–${r.bottom.toFixed(0)}`);
        }
      });
    }
    window.scrollTo(0, 0);
    return bad;
  }, CONTROLS);
  expect(outside, `${where}: controls outside the ${innerWidth}-px viewport`).toEqual([]);
}

/** A one-finger drag through Chromium's touch input (what a phone sends: touch, then pointer events). */
async function touchDrag(cdp: CDPSession, from: { x: number; y: number }, to: { x: number; y: number }, steps = 8): Promise<void> {
  const point = (t: number) => [{ x: from.x + (to.x - from.x) * t, y: from.y + (to.y - from.y) * t }];
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: point(0) });
  for (let s = 1; s <= steps; s++) await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: point(s / steps) });
  await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
}

async function shot(page: Page, name: string): Promise<void> {
  if (!SHOTS) return;
  await page.evaluate(() => window.scrollTo(0, 0));
  await framesDrawn(page, 3);
  await page.screenshot({ path: join(SHOTS, `phone-${name}.png`) });
}

test.describe('phone, 390 × 844, touch', () => {
  test.use({ viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true });

  test('walk-through: cartwheel → length → touch scrub and orbit → Compare → Fig. 4 → Gallery, all without horizontal scrolling', async ({ page }) => {
    await page.goto(appUrl());
    await waitReady(page);
    await expectFits(page, 'single');
    const m = await manifestOf(page);
    const a = m.actions.find((x) => x.name === 'cartwheel') ?? m.actions[0]!;
    await afterRegeneration(page, () => page.getByLabel('Action', { exact: true }).selectOption(a.name));
    const slider = page.getByLabel('Length', { exact: true });
    await afterRegeneration(page, async () => {
      await slider.focus();
      await page.keyboard.press('End');
    });
    expect((await panels(page))[0]!.frames).toBe(a.max_length);
    await page.evaluate(() => window.scrollTo(0, 0));

    // Touch scrubbing: a finger dragged along the timeline pauses playback and moves to the frame under it.
    const cdp = await page.context().newCDPSession(page);
    const timeline = page.locator('#timeline');
    await timeline.scrollIntoViewIfNeeded();
    const tb = (await timeline.boundingBox())!;
    const y = tb.y + tb.height / 2;
    await touchDrag(cdp, { x: tb.x + tb.width * 0.1, y }, { x: tb.x + tb.width * 0.75, y });
    await expect(page.getByRole('button', { name: 'Play', exact: true })).toBeVisible();
    const frame = Number(await timeline.inputValue());
    expect(frame).toBeGreaterThan(a.max_length * 0.55);
    expect(frame).toBeLessThan(a.max_length * 0.95);
    const fps = (await panels(page))[0]!.fps;
    await expect.poll(() => page.evaluate(() => window.inrMotion!.time)).toBeCloseTo(frame / fps, 1);

    // Touch orbit: a one-finger drag on the viewport turns the camera (the paused figure moves on screen).
    await page.evaluate(() => window.scrollTo(0, 0));
    await framesDrawn(page, 3);
    const before = await canvasPixels(page);
    const vb = (await page.locator('#viewport').boundingBox())!;
    await touchDrag(cdp, { x: vb.x + vb.width * 0.3, y: vb.y + vb.height * 0.5 }, { x: vb.x + vb.width * 0.8, y: vb.y + vb.height * 0.5 });
    await framesDrawn(page, 6);
    expect(pixelDiff(before.data, (await canvasPixels(page)).data), 'orbit changed the picture').toBeGreaterThan(50);
    expect(await page.evaluate(() => window.scrollX)).toBe(0);
    await page.getByRole('button', { name: 'Reset camera' }).click();
    await shot(page, 'main');

    await afterRegeneration(page, () => page.getByRole('button', { name: 'Compare' }).click());
    await afterRegeneration(page, () => page.getByRole('button', { name: /Fig\. 4/ }).click());
    expect((await panels(page)).map((p) => p.title)).toEqual([a.label, a.label, a.label]);
    await expectFits(page, 'compare');
    // Stacked: on a phone the three panels are rows of the full width, not three slivers.
    const rects = await panelRects(page);
    for (const r of rects) expect(r.w, 'a compare panel spans the width').toBeGreaterThan(300);
    expect(new Set(rects.map((r) => Math.round(r.y))).size).toBe(rects.length);
    await shot(page, 'compare');

    await afterRegeneration(page, () => page.getByRole('button', { name: 'Gallery' }).click());
    await expectFits(page, 'gallery');
    const cells = await panelRects(page);
    expect(cells.length).toBe(m.actions.length);
    for (const r of cells) expect(r.x + r.w, 'a gallery cell inside the viewport').toBeLessThanOrEqual(390);
    await shot(page, 'gallery');
  });
});

test.describe('phone, touch cancelled', () => {
  test.use({ viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true });

  test('a touch on the scrubber that the browser cancels (a scroll) does not leave the scrubber frozen', async ({ page }) => {
    await page.goto(appUrl('length=90'));
    await waitReady(page);
    const timeline = page.locator('#timeline');
    const tb = (await timeline.boundingBox())!;
    const cdp = await page.context().newCDPSession(page);
    const at = [{ x: tb.x + tb.width * 0.2, y: tb.y + tb.height / 2 }];
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: at });
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchCancel', touchPoints: [] });
    // The touch paused playback where it landed; played again (Space: no pointer event that could end the
    // scrub by itself), the scrubber must follow the clock.
    await expect(page.getByRole('button', { name: 'Play', exact: true })).toBeVisible();
    await page.keyboard.press('Space');
    await expect(page.getByRole('button', { name: 'Pause', exact: true })).toBeVisible();
    const v0 = Number(await timeline.inputValue());
    await expect.poll(async () => Number(await timeline.inputValue())).not.toBe(v0);
  });

  test('a touch that lands on the frame the scrubber already shows still pauses playback', async ({ page }) => {
    // The cause of an intermittent failure of the test above: when the clock happened to show the touched
    // frame, the touch changed no value, fired no 'input' and playback ran on. Made certain here: the page's
    // animation frames are stopped (Playwright's clock), so playing does not move the shown frame.
    await page.clock.install();
    await page.goto(appUrl('length=90'));
    await waitReady(page);
    const timeline = page.locator('#timeline');
    const tb = (await timeline.boundingBox())!;
    const cdp = await page.context().newCDPSession(page);
    const at = [{ x: tb.x + tb.width * 0.2, y: tb.y + tb.height / 2 }];
    const tap = async () => {
      await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: at });
      await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
    };
    await tap(); // moves the scrubber to the touched frame and pauses
    await expect(page.getByRole('button', { name: 'Play', exact: true })).toBeVisible();
    const touched = await timeline.inputValue();
    await page.clock.pauseAt((await page.evaluate(() => Date.now())) + 1000);
    await page.keyboard.press('Space');
    await expect(page.getByRole('button', { name: 'Pause', exact: true })).toBeVisible();
    await tap(); // the same frame: no value change
    await expect(page.getByRole('button', { name: 'Play', exact: true })).toBeVisible();
    expect(await timeline.inputValue()).toBe(touched);
    await page.clock.resume();
  });
});

test.describe('small window, 360 × 740', () => {
  test.use({ viewport: { width: 360, height: 740 }, hasTouch: true, isMobile: true });

  test('every view fits 360 px without horizontal scrolling', async ({ page }) => {
    for (const view of ['single', 'compare', 'gallery']) {
      await page.goto(appUrl(`view=${view}`));
      await waitReady(page);
      await expectFits(page, view);
    }
  });
});
