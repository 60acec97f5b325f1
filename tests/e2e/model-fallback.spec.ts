// A `?model=` that cannot load (issue 30): the error panel says which file and why, and beside it the page offers
// the shipped model (the same URL without `model`, the rest of its state kept) instead of a dead end.
import { expect, panels, test, waitReady } from './fixtures';

test('?model=nosuch shows the error and offers the shipped model', async ({ page, consoleLog }) => {
  consoleLog.allow('Failed to load resource');
  await page.goto('./?model=nosuch&seed=3');
  const error = page.locator('.error');
  await expect(error).toContainText('models/nosuch/manifest.json');
  await expect(error).toContainText(/missing \(HTTP 404/);
  await expect(page.locator('#loading-text')).toHaveText('No model could be loaded.');
  const offer = page.locator('#loading').getByRole('link', { name: 'Open the shipped model instead' });
  await expect(offer).toBeVisible();
  await expect(page.locator('#loading')).toContainText('"nosuch" did not open');

  await offer.click();
  await page.waitForURL((url) => !url.searchParams.has('model'));
  expect(new URL(page.url()).searchParams.get('seed')).toBe('3');
  await waitReady(page);
  await expect(page.locator('.error')).toHaveCount(0);
  const [panel] = await panels(page);
  expect(panel!.frames).toBeGreaterThan(0);
  expect(panel!.details).toContain('seed 3');
});

test('when the shipped model itself fails there is nothing to offer', async ({ page, consoleLog }) => {
  consoleLog.allow('Failed to load resource');
  await page.route('**/models/default/manifest.json', (r) => r.fulfill({ status: 404, body: 'not found' }));
  await page.goto('./');
  await expect(page.locator('.error')).toContainText('manifest.json');
  await expect(page.locator('#loading-text')).toHaveText('No model could be loaded.');
  await expect(page.locator('#open-shipped-model')).toHaveCount(0);
});
