// README screenshots (docs/screenshots/main.png, compare.png, body.png) from the built app in headless Chromium.
// Usage: npx vite build && node scripts/screenshots.mjs [--model NAME] [--action NAME] [--only main|compare|body]
import { renameSync } from 'node:fs';
import { chromium } from '@playwright/test';
import { preview } from 'vite';

const args = process.argv.slice(2);
const opt = (name, dflt) => (args.includes(`--${name}`) ? args[args.indexOf(`--${name}`) + 1] : dflt);
const MODEL = opt('model', 'default');
const ACTION = opt('action', 'cartwheel');
const ONLY = opt('only', null);
const PORT = 4177;

const server = await preview({ preview: { port: PORT, strictPort: true, open: false }, logLevel: 'warn' });
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--disable-gpu', '--disable-quic', '--disable-sync'] });
const model = `&quality=high${MODEL === 'default' ? '' : `&model=${MODEL}`}`;

async function shot(query, frameFraction, out) {
  const page = await browser.newPage({ viewport: { width: 1360, height: 820 }, deviceScaleFactor: 1 });
  await page.goto(`http://127.0.0.1:${PORT}/?${query}${model}`);
  await page.waitForFunction(() => window.inrMotion?.ready && window.inrMotion.panels.every((p) => p.frames > 0), null, { timeout: 120_000 });
  await page.getByRole('button', { name: 'Pause' }).click();
  const frames = await page.evaluate(() => Math.max(...window.inrMotion.panels.map((p) => p.frames)));
  await page.locator('#timeline').focus();
  await page.keyboard.press('Home');
  for (let i = 0; i < Math.round(frames * frameFraction); i++) await page.keyboard.press('ArrowRight');
  await page.mouse.move(0, 0);
  await page.evaluate(() => (document.activeElement instanceof HTMLElement ? document.activeElement.blur() : undefined));
  await page.waitForTimeout(400);
  const tmp = `${out}.tmp.png`;
  await page.screenshot({ path: tmp });
  renameSync(tmp, out);
  console.log(`[screenshots] wrote ${out}`);
  await page.close();
}

try {
  const shots = {
    main: [`action=${ACTION}&length=90&seed=3&decoder=mlp&view=single`, 0.45],
    compare: [`action=${ACTION}&length=60&seed=3&decoder=mlp&view=compare&preset=fig4`, 0.3],
    // The body (issue 27) in the gallery: every action at once, as the mannequin
    body: ['length=60&seed=3&decoder=mlp&view=gallery&figure=body', 0.35],
  };
  for (const [name, [query, at]] of Object.entries(shots)) if (!ONLY || ONLY === name) await shot(query, at, `docs/screenshots/${name}.png`);
} finally {
  await browser.close();
  await new Promise((r) => server.httpServer.close(r));
}
