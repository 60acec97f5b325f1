// Open your own model (issue 17, item 4): an exported folder picked from disk (the folder input, as the
// picker's fallback) or dropped onto the page is checked like the shipped one and plays; a copy with one flipped byte shows the named
// checksum error and the current model keeps playing; `?model=` takes a relative or absolute URL of a hosted
// folder, and a disk folder this browser does not hold is a named error.
import { cpSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import type { Page } from '@playwright/test';
import { expect, framesDrawn, panels, test, waitReady } from './fixtures';

const SHIPPED = resolve('public/models', process.env['INR_E2E_MODEL'] ?? 'default');
let scratch = '';

test.beforeAll(() => {
  scratch = mkdtempSync(join(tmpdir(), 'inr-open-model-'));
});
test.afterAll(() => rmSync(scratch, { recursive: true, force: true }));

/** A copy of the shipped folder under `name`, its manifest renamed so the page can tell which one it shows. */
function exportCopy(name: string): string {
  const dir = join(scratch, name);
  cpSync(SHIPPED, dir, { recursive: true });
  const manifest = JSON.parse(readFileSync(join(dir, 'manifest.json'), 'utf8'));
  manifest.name = name; // the manifest itself carries no checksum
  writeFileSync(join(dir, 'manifest.json'), JSON.stringify(manifest));
  return dir;
}

/** Playback runs: the probe's clock advances while frames are drawn. */
async function expectPlaying(page: Page): Promise<void> {
  const t0 = await page.evaluate(() => window.inrMotion!.time);
  await framesDrawn(page, 6);
  await expect.poll(() => page.evaluate(() => window.inrMotion!.time)).not.toBe(t0);
}

const QUERY = 'action=walk&length=60&seed=3&decoder=mlp';

test('a folder opened from disk is checked, plays, and reproduces the shipped motion bit for bit', async ({ page }) => {
  const dir = exportCopy('my-model');
  await page.goto(`./?${QUERY}`);
  await waitReady(page);
  await expect(page.locator('#model-name')).toHaveText(/ · shipped$/);
  const shipped = (await panels(page))[0]!;

  await page.locator('#model-files').setInputFiles(dir);
  await page.waitForURL(/model=disk%3Amy-model/);
  await waitReady(page);
  await expect(page.locator('#model-name')).toHaveText('my-model · opened from disk');
  const opened = (await panels(page))[0]!;
  expect(opened.frames).toBeGreaterThan(0);
  await expectPlaying(page);
  // Same files, same pipeline: the same motion from the same URL state.
  await page.goto(`./?${QUERY}&model=disk%3Amy-model`);
  await waitReady(page);
  const again = (await panels(page))[0]!;
  expect([again.title, again.details, again.frames]).toEqual([shipped.title, shipped.details, shipped.frames]);
  expect(again.firstFrame).toEqual(shipped.firstFrame);
});

test('Open model… uses the directory picker where the browser has one, the folder input where not', async ({ page }) => {
  const name = process.env['INR_E2E_MODEL'] ?? 'default';
  await page.goto(`./?${QUERY}`);
  await waitReady(page);
  // The picker's answer is a real directory handle: the shipped files copied into the origin-private file system
  // (a native picker dialog cannot be driven headless).
  await page.evaluate(async (model) => {
    const dir = await (await navigator.storage.getDirectory()).getDirectoryHandle('picked-model', { create: true });
    const m = await (await fetch(`models/${model}/manifest.json`)).json();
    const files: string[] = ['manifest.json', m.skeleton.file, ...(m.real_samples ? [m.real_samples.file] : [])];
    for (const d of m.decoders) {
      files.push(d.onnx.file, ...Object.values(d.gmm as Record<string, { file: string }>).map((g) => g.file));
      if (d.prior) files.push(d.prior.file); // ACTOR: its prior instead of GMMs
      if (d.latent_map) files.push(d.latent_map.file); // the latent map (optional in a folder)
    }
    for (const f of files) {
      const parts = f.split('/');
      let at = dir;
      for (const p of parts.slice(0, -1)) at = await at.getDirectoryHandle(p, { create: true });
      const w = await (await at.getFileHandle(parts.at(-1)!, { create: true })).createWritable();
      await w.write(await (await fetch(`models/${model}/${f}`)).blob());
      await w.close();
    }
    (window as unknown as { showDirectoryPicker: () => Promise<unknown> }).showDirectoryPicker = async () => dir;
  }, name);
  await page.getByRole('button', { name: 'Open model…' }).click();
  await page.waitForURL(/model=disk%3Apicked-model/);
  await waitReady(page);
  await expect(page.locator('#model-name')).toHaveText(/ · opened from disk$/);

  // Without showDirectoryPicker (Firefox, Safari) the same button opens the folder input.
  const dir = exportCopy('input-model');
  await page.addInitScript(() => delete (window as unknown as { showDirectoryPicker?: unknown }).showDirectoryPicker);
  await page.goto(`./?${QUERY}`);
  await waitReady(page);
  const chooser = page.waitForEvent('filechooser');
  await page.getByRole('button', { name: 'Open model…' }).click();
  await (await chooser).setFiles(dir);
  await page.waitForURL(/model=disk%3Ainput-model/);
  await waitReady(page);
  await expectPlaying(page);
});

test('a folder dropped onto the page opens the same way', async ({ page }) => {
  const dir = exportCopy('dropped-model');
  await page.goto(`./?${QUERY}`);
  await waitReady(page);
  // Chromium's own drag input with the folder's path: the page sees a real directory entry, as from a file manager.
  const cdp = await page.context().newCDPSession(page);
  const data = { items: [], files: [dir], dragOperationsMask: 1 };
  for (const type of ['dragEnter', 'dragOver', 'drop'] as const) await cdp.send('Input.dispatchDragEvent', { type, x: 700, y: 300, data });
  await page.waitForURL(/model=disk%3Adropped-model/);
  // A fresh load of that URL: the emulated drag session does not outlive the navigation cleanly.
  await page.goto(page.url());
  await waitReady(page);
  await expect(page.locator('#model-name')).toHaveText('dropped-model · opened from disk');
  await expectPlaying(page);
});

test('a copy with one flipped byte shows the named checksum error; the shipped model keeps playing', async ({ page }) => {
  const dir = exportCopy('broken-model');
  const manifest = JSON.parse(readFileSync(join(dir, 'manifest.json'), 'utf8'));
  const gmm: string = manifest.decoders[0].gmm[manifest.actions[0].name].file;
  const bytes = readFileSync(join(dir, gmm));
  bytes[Math.floor(bytes.length / 2)]! ^= 0x01; // same size: only the sha256 can tell
  writeFileSync(join(dir, gmm), bytes);

  await page.goto(`./?${QUERY}`);
  await waitReady(page);
  const url = page.url();
  await page.locator('#model-files').setInputFiles(dir);
  const error = page.locator('.error');
  await expect(error).toContainText(`broken-model/${gmm}`);
  await expect(error).toContainText('checksum mismatch');
  expect(page.url()).toBe(url);
  await expectPlaying(page);
});

test('when the shipped model cannot be loaded, Open model… still opens one', async ({ page, consoleLog }) => {
  consoleLog.allow('Failed to load resource');
  const dir = exportCopy('rescue-model');
  await page.route('**/models/*/manifest.json', (r) => r.fulfill({ status: 404, body: 'not found' }));
  await page.goto(`./?${QUERY}`);
  await expect(page.locator('#loading-text')).toHaveText('No model could be loaded.');
  await page.locator('#model-files').setInputFiles(dir);
  await page.waitForURL(/model=disk%3Arescue-model/);
  await waitReady(page);
  await expectPlaying(page);
});

test('a folder without manifest.json is refused by name', async ({ page }) => {
  const dir = join(scratch, 'not-a-model');
  cpSync(join(SHIPPED, 'skeleton.json'), join(dir, 'skeleton.json'));
  await page.goto(`./?${QUERY}`);
  await waitReady(page);
  await page.locator('#model-files').setInputFiles(dir);
  await expect(page.locator('.error')).toContainText('not-a-model holds no manifest.json');
});

test('?model= takes a relative or an absolute URL of a hosted folder; an unknown disk folder is a named error', async ({ page, baseURL, consoleLog }) => {
  const name = process.env['INR_E2E_MODEL'] ?? 'default';
  for (const where of [`./models/${name}/`, `${baseURL}models/${name}`]) {
    await page.goto(`./?${QUERY}&model=${encodeURIComponent(where)}`);
    await waitReady(page);
    await expect(page.locator('#model-name')).toContainText(where);
    expect((await panels(page))[0]!.frames).toBe(60);
    expect(new URL(page.url()).searchParams.get('model'), 'kept in the shared link').toBe(where);
  }
  consoleLog.allow('Failed to load resource');
  await page.goto(`./?${QUERY}&model=${encodeURIComponent('./no/such/folder/')}`);
  await expect(page.locator('.error')).toContainText(/no\/such\/folder\/manifest\.json.*missing \(HTTP 404/s);
  await page.goto(`./?model=${encodeURIComponent('disk:never-opened')}`);
  await expect(page.locator('.error')).toContainText('disk:never-opened');
  await expect(page.locator('.error')).toContainText('is not stored in this browser');
});
