/**
 * The Character group: load a rigged humanoid (.glb, .gltf with its files, .vrm) from disk — picked, or
 * dropped anywhere on the page — show which one plays and what could not be mapped, and remove it. It only
 * gathers the files; the app loads and retargets.
 */
import { isCharacterFile } from '../scene/character-file';
import { byId } from './dom';

export class CharacterControls {
  private readonly input = byId<HTMLInputElement>('character-file');
  private readonly status = byId('character-status');
  private readonly remove = byId<HTMLButtonElement>('remove-character');

  constructor(onFiles: (files: File[]) => void, onRemove: () => void) {
    byId('load-character').addEventListener('click', () => this.input.click());
    this.input.addEventListener('change', () => {
      const files = [...(this.input.files ?? [])];
      this.input.value = '';
      if (files.length) onFiles(files);
    });
    this.remove.addEventListener('click', onRemove);
    // A dropped character file is for this group, not for "Open model" (which takes folders): catch it first.
    window.addEventListener('drop', (e) => {
      const files = [...(e.dataTransfer?.files ?? [])];
      if (!files.some((f) => isCharacterFile(f.name))) return;
      e.preventDefault();
      e.stopPropagation();
      delete document.body.dataset['dropping'];
      onFiles(files);
    }, { capture: true });
  }

  loading(name: string): void {
    this.status.dataset['state'] = 'loading';
    this.status.textContent = `Loading ${name}…`;
  }

  /** What plays now: the character's name and bones, or why it could not be used. */
  show(text: string, state: 'ready' | 'failed' | 'none'): void {
    this.status.dataset['state'] = state;
    this.status.textContent = text;
    if (state !== 'failed') this.remove.hidden = state === 'none'; // a failed load leaves the last character playing
  }
}
