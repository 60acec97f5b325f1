// A plain static file server for the e2e suite: serves the production build (dist/) the way any static host
// would — no isolation headers, so the app runs single-threaded — and, unlike `vite preview`, it can run
// next to an `npm start` of the same checkout. It sends the site's Content-Security-Policy header (web/content-security-policy.json,
// joined as vite.config.ts joins it). Usage: node tests/e2e/static-server.mjs DIR PORT
import { createReadStream, readFileSync, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { extname, join, normalize, resolve } from 'node:path';

const [dir = 'dist', port = '4179'] = process.argv.slice(2);
const root = resolve(dir);
const directives = JSON.parse(readFileSync(new URL('../../web/content-security-policy.json', import.meta.url), 'utf8'));
const CSP = Object.entries(directives).map(([name, sources]) => `${name} ${sources.join(' ')}`).join('; ');
const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript', '.mjs': 'text/javascript', '.css': 'text/css',
  '.json': 'application/json', '.wasm': 'application/wasm', '.onnx': 'application/octet-stream',
  '.png': 'image/png', '.svg': 'image/svg+xml', '.ico': 'image/x-icon',
};

createServer((req, res) => {
  const path = decodeURIComponent(new URL(req.url ?? '/', 'http://x').pathname);
  let file = normalize(join(root, path));
  if (!file.startsWith(root)) return void res.writeHead(403).end();
  try {
    if (statSync(file).isDirectory()) file = join(file, 'index.html');
    const { size } = statSync(file);
    res.writeHead(200, { 'Content-Type': TYPES[extname(file)] ?? 'application/octet-stream', 'Content-Length': size, 'Cache-Control': 'no-cache', 'Content-Security-Policy': CSP });
    createReadStream(file).pipe(res);
  } catch {
    res.writeHead(404, { 'Content-Type': 'text/plain' }).end('not found');
  }
}).listen(Number(port), '127.0.0.1', () => console.log(`serving ${root} at http://127.0.0.1:${port}/`));
