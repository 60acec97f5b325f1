// The Content-Security-Policy's one definition and where it is served from (vite.config.ts): `vite preview`
// (`npm start`) sends exactly the policy the build's <meta> carries, the policy allows no inline script and no
// eval, and the page's own HTML needs neither (no inline script, no handler attribute, no javascript: URL).
// tests/e2e/csp.spec.ts checks the built page and the e2e server's header in Chromium.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import config, { CONTENT_SECURITY_POLICY } from '../../vite.config';

const directives = JSON.parse(readFileSync(new URL('../../web/content-security-policy.json', import.meta.url), 'utf8')) as Record<string, string[]>;
const html = readFileSync(new URL('../../web/index.html', import.meta.url), 'utf8');

describe('Content-Security-Policy', () => {
  it('is served by vite preview (npm start) as a header, the same string as the build meta', () => {
    const headers = (config as { preview?: { headers?: Record<string, string> } }).preview?.headers ?? {};
    expect(headers['Content-Security-Policy']).toBe(CONTENT_SECURITY_POLICY);
    expect(CONTENT_SECURITY_POLICY).toBe(Object.entries(directives).map(([n, s]) => `${n} ${s.join(' ')}`).join('; '));
  });

  it('allows scripts from the site and WebAssembly compilation only; fetches from the site or https', () => {
    expect(directives['script-src']).toEqual(["'self'", "'wasm-unsafe-eval'"]);
    expect(directives['connect-src']).toEqual(["'self'", 'https:', 'blob:']);
    expect(directives['default-src']).toEqual(["'self'"]);
    expect(directives['object-src']).toEqual(["'none'"]);
    for (const sources of Object.values(directives)) {
      expect(sources).not.toContain("'unsafe-inline'");
      expect(sources).not.toContain("'unsafe-eval'");
      expect(sources).not.toContain('*');
    }
  });

  it('carries no directive a <meta> policy ignores (Chromium warns about frame-ancestors, report-uri, sandbox)', () => {
    for (const ignored of ['frame-ancestors', 'report-uri', 'sandbox']) expect(Object.keys(directives)).not.toContain(ignored);
  });

  it('is not needed to be loosened by web/index.html: no inline script, handler attribute or javascript: URL', () => {
    for (const tag of html.match(/<script\b[^>]*>/gi) ?? []) expect(tag, 'every script has a src').toMatch(/\bsrc=/);
    expect(html).not.toMatch(/\son[a-z]+\s*=/i);
    expect(html).not.toMatch(/javascript:/i);
    expect(html).not.toMatch(/\sstyle\s*=/i);
  });
});
