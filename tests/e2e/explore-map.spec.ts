// The latent map (view=map) in real Chromium: a click generates from the clicked point (the decoded code
// projects back onto it), a training sequence's dot plays its reconstruction, the URL round-trips, and a folder
// opened from disk shows its own map — or, exported before maps, says plainly that it has none.
import { createHash } from 'node:crypto';
import { cpSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import type { Page } from '@playwright/test';
import { afterRegeneration, appUrl, expect, panels, test, waitReady } from './fixtures';

const SHIPPED = resolve('public/models', process.env['INR_E2E_MODEL'] ?? 'default');
const mapFile = (decoder = 'mlp') => JSON.parse(readFileSync(join(SHIPPED, decoder, 'latent_map.json'), 'utf8')) as { actions: Record<string, { count: number; lengths: number[]; sources: string[] }> };
const explore = (page: Page) => page.evaluate(() => {
  const e = window.inrMotion!.explore!;
  return { map: { ...e.map, toClient: undefined }, panels: e.panels };
});
const QUERY = 'view=map&action=walk&length=60&seed=3&decoder=mlp';

let scratch = '';
test.beforeAll(() => (scratch = mkdtempSync(join(tmpdir(), 'inr-map-'))));
test.afterAll(() => rmSync(scratch, { recursive: true, force: true }));

async function openMap(page: Page, query = QUERY): Promise<void> {
  await page.goto(appUrl(query));
  await waitReady(page);
  await expect.poll(async () => (await explore(page)).map.state).not.toBe('loading');
}

test('the map shows the action\'s training sequences; a click anywhere generates from that point', async ({ page }) => {
  await openMap(page);
  const file = mapFile().actions['walk']!;
  let e = await explore(page);
  expect(e.map.state).toBe('ready');
  expect(e.map.points).toBe(file.count);
  await expect(page.locator('#latent-map .map-point')).toHaveCount(file.count);
  expect(e.map.code).not.toBeNull(); // the plain draw's code is marked
  const plain = e.panels[0]!.digest;

  // Click an empty spot of the map: 30 % from the left, 25 % from the top of the SVG.
  const box = (await page.locator('#latent-map svg').boundingBox())!;
  const [cx, cy] = [box.x + box.width * 0.3, box.y + box.height * 0.25];
  const hit = await page.evaluate(([x, y]) => document.elementFromPoint(x!, y!)?.getAttribute('data-index') ?? null, [cx, cy]);
  expect(hit).toBeNull();
  await afterRegeneration(page, () => page.mouse.click(cx, cy));
  const url = new URL(page.url());
  const point = url.searchParams.get('point')!.split(',').map(Number) as [number, number];
  e = await explore(page);
  // The probe: the decoded code's projection is the clicked point, and that point is where the click landed.
  expect(e.map.requested).toEqual(point);
  expect(Math.abs(e.map.code![0] - point[0])).toBeLessThan(1e-6);
  expect(Math.abs(e.map.code![1] - point[1])).toBeLessThan(1e-6);
  const px = await page.evaluate((p) => window.inrMotion!.explore!.map.toClient(p), point);
  expect(Math.hypot(px![0] - cx, px![1] - cy)).toBeLessThan(1);
  expect(e.panels[0]!.digest).not.toBe(plain);
  expect(e.panels[0]!.plausibility).toBeGreaterThan(0);
  await expect(page.locator('.panel-details')).toContainText(`map point (${point[0]}, ${point[1]})`);

  // The URL round-trips: the same point, the same motion, bit for bit.
  const digest = e.panels[0]!.digest;
  await page.goto(page.url());
  await waitReady(page);
  await expect.poll(async () => (await explore(page)).panels[0]?.digest).toBe(digest);
  expect((await explore(page)).map.requested).toEqual(point);
});

test('hovering a training sequence names it; clicking plays its reconstruction at its own length', async ({ page }) => {
  await openMap(page);
  const file = mapFile().actions['walk']!;
  const i = file.lengths.findIndex((n) => n !== 60);
  const dot = page.locator(`#latent-map .map-point[data-index="${i}"]`);
  await dot.hover();
  await expect(page.locator('#latent-map .map-tip')).toHaveText(`${file.lengths[i]} frames · ${file.sources[i]}`);
  await afterRegeneration(page, () => dot.click());
  expect(new URL(page.url()).searchParams.get('real')).toBe(String(i));
  const p = (await panels(page))[0]!;
  expect(p.frames).toBe(file.lengths[i]);
  const e = await explore(page);
  expect(e.panels[0]!.plausibility).toBe(0); // the code is the sequence's own posterior mean
  await expect(dot).toHaveClass(/selected/);
  // Round trip.
  await page.goto(page.url());
  await waitReady(page);
  expect((await panels(page))[0]!.frames).toBe(file.lengths[i]);
  await expect.poll(async () => (await explore(page)).panels[0]?.digest).toBe(e.panels[0]!.digest);
});

test('a bad point or sequence in the URL is a notice, and the plain draw plays', async ({ page }) => {
  await openMap(page, `${QUERY}&real=9999`);
  await expect(page.locator('#notices')).toContainText('sequence 9999 does not exist');
  await openMap(page, `${QUERY.replace('view=map', 'view=map&point=abc')}`);
  await expect(page.locator('#notices')).toContainText('Map point "abc" is not two numbers');
  expect(new URL(page.url()).searchParams.get('point')).toBeNull();
});

function copyFolder(name: string, edit: (manifest: Record<string, any>, dir: string) => void): string {
  const dir = join(scratch, name);
  cpSync(SHIPPED, dir, { recursive: true });
  const manifest = JSON.parse(readFileSync(join(dir, 'manifest.json'), 'utf8'));
  manifest.name = name;
  edit(manifest, dir);
  writeFileSync(join(dir, 'manifest.json'), JSON.stringify(manifest));
  return dir;
}

test('a folder opened from disk shows its own map', async ({ page }) => {
  // Its own: this folder's MLP map of "walk" keeps only the first 7 sequences.
  const dir = copyFolder('own-map', (manifest, d) => {
    const path = join(d, 'mlp', 'latent_map.json');
    const m = JSON.parse(readFileSync(path, 'utf8'));
    const w = m.actions.walk;
    const keep = 7;
    w.codes = Buffer.from(w.codes, 'base64').subarray(0, keep * m.beta_dim * 4).toString('base64');
    Object.assign(w, { count: keep, lengths: w.lengths.slice(0, keep), sources: w.sources.slice(0, keep) });
    const bytes = Buffer.from(JSON.stringify(m));
    writeFileSync(path, bytes);
    const ref = manifest.decoders.find((x: { id: string }) => x.id === 'mlp').latent_map;
    Object.assign(ref, { bytes: bytes.length, sha256: createHash('sha256').update(bytes).digest('hex') });
  });
  await page.goto(appUrl(QUERY));
  await waitReady(page);
  await page.locator('#model-files').setInputFiles(dir);
  await page.waitForURL(/model=disk%3Aown-map/);
  await waitReady(page);
  await afterRegeneration(page, () => page.locator('.view-tab[data-view="map"]').click());
  await expect.poll(async () => (await explore(page)).map.points).toBe(7);
  await expect(page.locator('#latent-map .map-point')).toHaveCount(7);
});

test('a folder exported before maps says the map is not available, and still plays', async ({ page }) => {
  const dir = copyFolder('no-map', (manifest) => {
    for (const d of manifest.decoders) delete d.latent_map;
  });
  await page.goto(appUrl(QUERY));
  await waitReady(page);
  await page.locator('#model-files').setInputFiles(dir);
  await page.waitForURL(/model=disk%3Ano-map/);
  await waitReady(page);
  await afterRegeneration(page, () => page.locator('.view-tab[data-view="map"]').click());
  await expect.poll(async () => (await explore(page)).map.state).toBe('unavailable');
  await expect(page.locator('#latent-map .map-notice')).toContainText('No latent map is available for this model folder ("no-map", MLP)');
  expect((await panels(page))[0]!.frames).toBe(60);
  // A shared link with a map point still plays (the plain draw) and says why.
  await page.goto(`${page.url().replace(/&point=[^&]*/, '')}&point=1,2`);
  await waitReady(page);
  await expect(page.locator('#notices')).toContainText('Showing the plain draw');
});
