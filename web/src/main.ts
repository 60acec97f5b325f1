/**
 * Entry point: open the model folder (manifest + skeleton), then hand over to the app. A model that cannot
 * be opened leaves an error panel saying which file and why, instead of a blank page.
 */
import './styles.css';
import { App } from './app/app';
import { openPickedFolder } from './app/open-model';
import { installDecoderBench } from './app/bench';
import { browserOrt, runtimeBackend, runtimeThreads } from './decoder/ort-browser';
import { DecoderWorker } from './decoder/worker-decoder';
import { MotionGenerator } from './generator/motion-generator';
import { ModelFolder } from './manifest/model-folder';
import { openLocation } from './manifest/disk-store';
import { modelLocation } from './manifest/source';
import { fitToContainer, createRenderer } from './scene/renderer';
import { byId } from './ui/dom';
import { ErrorPanel } from './ui/error-panel';
import { Notices } from './ui/notices';
import { OpenModel } from './ui/open-model';

async function main(): Promise<void> {
  const loadStart = performance.now();
  const notices = new Notices(byId('notices'));
  const errors = new ErrorPanel(byId('errors'));
  // ?model= picks the folder: NAME under models/, a URL of a hosted one, or disk:NAME (kept in shared links).
  const where = modelLocation(new URLSearchParams(location.search).get('model'), document.baseURI);
  if (where.notice) notices.show(where.notice);
  const extra = where.param === null ? '' : `&model=${encodeURIComponent(where.param)}`;
  const openModel = new OpenModel(
    (files) => openPickedFolder(files).then((url) => location.assign(url), (err: unknown) => errors.report(err)),
    (err) => errors.report(err),
  );

  // The decoders' own thread (decoder/decode-worker.ts) starts the runtime's WASM download now, alongside the manifest.
  const decoders = new DecoderWorker(runtimeBackend(), runtimeThreads(), browserOrt);
  void runtimeBackend().then((choice) => {
    document.body.dataset['backend'] = choice.backend;
    if (choice.notice) notices.show(choice.notice);
  });
  const loading = byId('loading');
  let folder: ModelFolder;
  try {
    folder = await ModelFolder.open(await openLocation(where));
    openModel.show(`${folder.manifest.name} · ${where.kind === 'disk' ? 'opened from disk' : where.param === null ? 'shipped' : where.param}`);
    performance.mark('inr:model-opened');
  } catch (err) {
    errors.report(err);
    byId('loading-text').textContent = 'No model could be loaded.';
    loading.querySelector('.spinner')?.remove();
    if (where.param !== null) loading.append(shippedModelOffer(where.param)); // the error panel says why
    document.body.dataset['state'] = 'failed';
    return;
  }

  const canvas = byId<HTMLCanvasElement>('canvas');
  let renderer;
  try {
    renderer = createRenderer(canvas);
  } catch (err) {
    errors.report(new Error(`WebGL is not available in this browser (${(err as Error).message}); motions cannot be drawn.`));
    return;
  }
  installDecoderBench(browserOrt, folder.skeleton); // npm run bench's hooks (window.inrMotionBench), on this thread
  const generator = new MotionGenerator(folder, decoders.create);
  const app = new App(generator, renderer, notices, errors, extra, loadStart);
  fitToContainer(renderer, byId('viewport'), () => app.invalidate());
}

/** A link to this page without `?model=`: the shipped model, keeping the other URL state (action, seed…). */
function shippedModelOffer(param: string): HTMLElement {
  const url = new URL(location.href);
  url.searchParams.delete('model');
  const offer = document.createElement('span');
  offer.className = 'loading-offer';
  const link = document.createElement('a');
  link.id = 'open-shipped-model';
  link.href = url.href;
  link.textContent = 'Open the shipped model instead';
  offer.append(`"${param}" did not open (the error panel says why). `, link);
  return offer;
}

main().catch((err: unknown) => {
  // Last resort: still visible on the page, never an uncaught rejection.
  new ErrorPanel(byId('errors')).report(err);
});
