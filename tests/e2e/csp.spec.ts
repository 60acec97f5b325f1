// The static site's Content-Security-Policy (vite.config.ts, web/content-security-policy.json) in real
// Chromium: the built page carries it as a <meta> and the server sends it as a header; the app runs under it
// with no violation (generation, the three views, a new sample); and a model folder whose labels carry markup
// shows that markup as text — no element is made from it, no script in it runs, nothing is even attempted
// that the policy would have to refuse. Violations are read from `securitypolicyviolation` events and from
// the console (the fixture fails a test on any console error).
import type { Page } from '@playwright/test';
import { appUrl, expect, modelPath, panels, test, waitReady } from './fixtures';

declare global {
  interface Window { cspViolations?: string[]; labelScriptRan?: number }
}

/** Records every CSP violation of the page (and its workers' reports to it) from before the first script. */
async function recordViolations(page: Page): Promise<() => Promise<string[]>> {
  await page.addInitScript(() => {
    window.cspViolations = [];
    document.addEventListener('securitypolicyviolation', (e) => {
      window.cspViolations!.push(`${e.effectiveDirective} refused ${e.blockedURI || '(inline)'} @ ${e.sourceFile}:${e.lineNumber}`);
    });
  });
  return () => page.evaluate(() => window.cspViolations ?? []);
}

test('the built app runs under its Content-Security-Policy with no violation', async ({ page }) => {
  const violations = await recordViolations(page);
  const response = await page.goto(appUrl());
  const header = response!.headers()['content-security-policy'] ?? '';
  expect(header).toContain("script-src 'self' 'wasm-unsafe-eval'");
  expect(header).toContain("connect-src 'self' https:");
  const meta = await page.locator('meta[http-equiv="Content-Security-Policy"]').getAttribute('content');
  expect(meta, 'the build carries the same policy as a <meta>').toBe(header);
  expect(await page.locator('script:not([src])').count(), 'no inline script in the page').toBe(0);

  await waitReady(page);
  for (const view of ['compare', 'gallery', 'single']) {
    await page.locator(`.view-tab[data-view="${view}"]`).click();
    await waitReady(page);
  }
  await page.locator('#new-sample').click();
  await waitReady(page);
  expect((await panels(page))[0]!.frames).toBeGreaterThan(0);
  expect(await violations()).toEqual([]);
});

const MARKUP_ACTION = '<img src="https://example.invalid/a.png" onerror="window.labelScriptRan=1">Walk<script>window.labelScriptRan=2</script>';
const MARKUP_DECODER = '<b>MLP</b><svg onload="window.labelScriptRan=3"></svg>';

test('a model folder whose labels carry markup shows it as text, with no CSP violation', async ({ page }) => {
  const violations = await recordViolations(page);
  let decoderId = '';
  await page.route(modelPath('manifest.json'), async (route) => {
    const manifest = await (await route.fetch()).json();
    manifest.actions[0].label = MARKUP_ACTION;
    manifest.decoders[0].label = MARKUP_DECODER;
    decoderId = manifest.decoders[0].id;
    await route.fulfill({ contentType: 'application/json', body: JSON.stringify(manifest) });
  });
  await page.goto(appUrl());
  await waitReady(page);

  await expect(page.locator('#action option').first()).toHaveText(MARKUP_ACTION);
  const [panel] = await panels(page);
  expect(panel!.title, 'the panel title is the label, character for character').toBe(MARKUP_ACTION);
  await expect(page.locator('.panel-title').first()).toHaveText(MARKUP_ACTION);
  await expect(page.locator('#decoders')).toContainText(MARKUP_DECODER);
  expect(decoderId).not.toBe('');
  // Nothing was parsed out of the labels: no <img>, <b>, handler attribute or inline <script> in the document.
  expect(await page.locator('img, b, [onerror], [onload], script:not([src])').count()).toBe(0);
  expect(await page.evaluate(() => window.labelScriptRan)).toBeUndefined();
  expect(await violations()).toEqual([]);
});

test('?model=javascript:… is not followed, and nothing is refused', async ({ page }) => {
  const violations = await recordViolations(page);
  await page.goto('./?model=javascript:window.labelScriptRan=4');
  await waitReady(page);
  await expect(page.locator('.notice-text').filter({ hasText: 'neither a folder name nor an http(s) URL' })).toBeVisible();
  expect(await page.evaluate(() => window.labelScriptRan)).toBeUndefined();
  expect(await violations()).toEqual([]);
});
