// Every file the browser loads is verified: the shipped folder, copied into memory and served through a faked
// fetch to the app's own HttpSource → ModelFolder path, loads as is; one flipped byte in decoder.onnx,
// real_samples.json or any other file the manifest lists gives an ArtifactError naming that file's URL and the
// checksum mismatch (same size, so only the sha256 check can catch it).
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { join, relative } from 'node:path';
import { afterEach, describe, expect, it, vi } from 'vitest';
import { ArtifactError } from '../../web/src/manifest/errors';
import { ModelFolder } from '../../web/src/manifest/model-folder';
import type { FileRef, Manifest } from '../../web/src/manifest/schema';
import { HttpSource } from '../../web/src/manifest/source';
import { MODEL_DIR, modelJson } from './helpers';

const BASE = 'http://app.test/models/default/';
const manifest = modelJson<Manifest>('manifest.json');

/** The model folder as the server would hold it: relative path → bytes, read once from disk. */
const onDisk = new Map<string, Uint8Array>();
{
  const walk = (dir: string): void => {
    for (const entry of readdirSync(dir)) {
      const p = join(dir, entry);
      if (statSync(p).isDirectory()) walk(p);
      else onDisk.set(relative(MODEL_DIR, p).split('\\').join('/'), new Uint8Array(readFileSync(p)));
    }
  };
  walk(MODEL_DIR);
}
/** A fresh in-memory copy of the folder, safe to alter. */
const folderInMemory = () => new Map([...onDisk].map(([k, v]) => [k, v.slice()] as const));

/** fetch() answered from `files` under BASE, 404 for anything else. */
function serve(files: Map<string, Uint8Array>): void {
  vi.stubGlobal('fetch', async (input: RequestInfo | URL) => {
    const url = String(input instanceof Request ? input.url : input);
    const body = url.startsWith(BASE) ? files.get(url.slice(BASE.length)) : undefined;
    if (!body) return new Response(null, { status: 404, statusText: 'Not Found' });
    return new Response(body.slice(), { status: 200 });
  });
}

function flipByte(files: Map<string, Uint8Array>, rel: string): void {
  const b = files.get(rel);
  if (!b) throw new Error(`${rel} is not in ${MODEL_DIR}`);
  const i = Math.floor(b.length / 2);
  b[i] = b[i]! ^ 0x01;
}

async function artifactError(p: Promise<unknown>): Promise<ArtifactError> {
  try {
    await p;
  } catch (err) {
    expect(err).toBeInstanceOf(ArtifactError);
    return err as ArtifactError;
  }
  throw new Error('loaded although a byte was flipped');
}

const open = () => ModelFolder.open(new HttpSource(BASE));
const escape = (s: string) => s.replace(/[.*+?^${}()|[\]\\/]/g, '\\$&');

function expectChecksumError(err: ArtifactError, ref: FileRef): void {
  expect(err.file).toBe(`${BASE}${ref.file}`);
  expect(err.problem).toMatch(/^checksum mismatch: sha256 is [0-9a-f]{12}…, the manifest says [0-9a-f]{12}…$/);
  expect(err.problem).toContain(ref.sha256.slice(0, 12));
  expect(err.message).toMatch(new RegExp(`^${escape(BASE + ref.file)}: checksum mismatch`));
}

afterEach(() => {
  vi.unstubAllGlobals();
});

describe('files served over the faked fetch', () => {
  it('the unmodified copy loads: ONNX bytes, real samples and a GMM', async () => {
    serve(folderInMemory());
    const f = await open();
    const d = manifest.decoders[0]!;
    expect((await f.onnxBytes(d.id)).length).toBe(d.onnx.bytes);
    if (manifest.real_samples) expect((await f.realSamples()).length).toBeGreaterThan(0);
    await expect(f.gmm(d.id, manifest.actions[0]!.name)).resolves.toMatchObject({ action: manifest.actions[0]!.name });
  });

  it('the manifest lists a checksum for decoder.onnx of every decoder and for real_samples.json', () => {
    expect(manifest.real_samples?.file).toBe('real_samples.json');
    for (const d of manifest.decoders) expect(d.onnx.file).toMatch(/(^|\/)decoder\.onnx$/);
  });
});

describe('one flipped byte is caught, naming the file and the checksum', () => {
  for (const d of manifest.decoders) {
    it(`${d.onnx.file}`, async () => {
      const files = folderInMemory();
      flipByte(files, d.onnx.file);
      serve(files);
      const f = await open(); // manifest and skeleton are intact
      expectChecksumError(await artifactError(f.onnxBytes(d.id)), d.onnx);
      // the other decoders still load
      for (const other of manifest.decoders.filter((o) => o.id !== d.id)) expect((await f.onnxBytes(other.id)).length).toBe(other.onnx.bytes);
    });
  }

  it('real_samples.json', async () => {
    const ref = manifest.real_samples!;
    const files = folderInMemory();
    flipByte(files, ref.file);
    serve(files);
    const f = await open();
    expectChecksumError(await artifactError(f.realSamples()), ref);
  });

  it('skeleton.json (checked when the folder opens)', async () => {
    const files = folderInMemory();
    flipByte(files, manifest.skeleton.file);
    serve(files);
    expectChecksumError(await artifactError(open()), manifest.skeleton);
  });

  it('every GMM file of every decoder', async () => {
    for (const d of manifest.decoders) {
      for (const [action, ref] of Object.entries(d.gmm)) {
        const files = folderInMemory();
        flipByte(files, ref.file);
        serve(files);
        const f = await open();
        expectChecksumError(await artifactError(f.gmm(d.id, action)), ref);
      }
    }
  });
});
