/**
 * "Download": a generated motion saved by the browser as BVH or glTF binary. The exporters load on the
 * first click, so three.js's GLTFExporter stays out of the start-up bundle.
 */
import type { MotionClip } from './motion-clip';

export type DownloadFormat = 'bvh' | 'glb';

export async function exportClip(clip: MotionClip, format: DownloadFormat): Promise<Blob> {
  if (format === 'bvh') {
    const { motionToBvh } = await import('./bvh');
    return new Blob([motionToBvh(clip)], { type: 'text/plain' });
  }
  const { motionToGlb } = await import('./glb');
  return new Blob([await motionToGlb(clip)], { type: 'model/gltf-binary' });
}

/** Saves through a temporary link: the browser's own download, no server. */
export async function downloadClip(clip: MotionClip, format: DownloadFormat): Promise<string> {
  const name = `${clip.name}.${format}`;
  saveBlob(await exportClip(clip, format), name);
  return name;
}

/** The browser's own download of `blob` as `name`. */
export function saveBlob(blob: Blob, name: string): void {
  const url = URL.createObjectURL(blob);
  const a = Object.assign(document.createElement('a'), { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 0);
}
