/**
 * Opening a model folder from disk: the picked files → a FilesSource → the same checks as a shipped folder
 * (manifest and skeleton schemas, then every listed file's size and sha256, every GMM's and the real samples'
 * schema, the latent maps) → kept in IndexedDB → the page reloads into it with `?model=disk:NAME`. A broken folder leaves the
 * current model playing and the error panel naming the file.
 */
import { ArtifactError } from '../manifest/errors';
import { saveOpenedFolder } from '../manifest/disk-store';
import { ModelFolder, readVerified } from '../manifest/model-folder';
import { DISK_PREFIX, folderFromFiles } from '../manifest/source';
import type { PickedFile } from '../ui/open-model';

/** Checks everything the app will ever read from `folder`, so a broken file shows now, not on first use. */
export async function checkEveryFile(folder: ModelFolder): Promise<void> {
  const m = folder.manifest;
  for (const d of m.decoders) await readVerified(folder.source, d.onnx);
  // A GMM per action for the INR decoders; ACTOR's prior (a bias per action) for a decoder that has one
  for (const d of m.decoders) {
    for (const a of m.actions) await (d.prior ? folder.actorBias(d.id, a.name) : folder.gmm(d.id, a.name));
  }
  await folder.realSamples();
  for (const d of m.decoders) await folder.latentMap(d.id); // null where the folder has none (older exports)
}

/** Resolves to the URL to load, or throws the error to report. */
export async function openPickedFolder(files: PickedFile[]): Promise<string> {
  const source = folderFromFiles(files);
  if (!source) {
    throw new ArtifactError(`${files[0]?.path.split('/')[0] ?? 'the opened files'}`, 'holds no manifest.json', 'Open the exported model folder itself (inrmotion export --out FOLDER): the one holding manifest.json, skeleton.json and a folder per decoder.');
  }
  await checkEveryFile(await ModelFolder.open(source));
  await saveOpenedFolder(source);
  return `?model=${encodeURIComponent(DISK_PREFIX + source.folder)}`;
}
