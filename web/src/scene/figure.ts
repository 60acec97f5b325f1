/**
 * What a panel draws for one motion: the sticks, the body, or both (the body see-through over the sticks).
 * The contact shadow stays in every mode; the body is built the first time it is asked for. A user's
 * character, when one is loaded, takes the body's place (with the sticks inside it for "both").
 */
import { Group } from 'three';
import type { Skeleton } from '../kinematics/skeleton';
import type { Retargeter } from '../retarget/retarget';
import { BodyFigure } from './body-figure';
import { CharacterFigure } from './character-figure';
import type { Character } from './load-character';
import { SkeletonFigure } from './skeleton-figure';

export const FIGURES = ['body', 'sticks', 'both'] as const;
export type FigureMode = (typeof FIGURES)[number];

export class PanelFigure extends Group {
  private readonly sticks: SkeletonFigure;
  private body: BodyFigure | null = null;
  private character: CharacterFigure | null = null;
  private mode: FigureMode = 'sticks';

  constructor(private readonly skel: Skeleton, mode: FigureMode) {
    super();
    this.sticks = new SkeletonFigure(skel);
    this.add(this.sticks);
    this.setMode(mode);
  }

  setMode(mode: FigureMode): void {
    this.mode = mode;
    this.sticks.sticksVisible = mode !== 'body';
    if (mode !== 'sticks' && !this.body && !this.character) {
      this.body = new BodyFigure(this.skel);
      this.add(this.body);
    }
    if (this.body) {
      this.body.visible = mode !== 'sticks' && !this.character;
      this.body.setTranslucent(mode === 'both');
    }
    if (this.character) this.character.root.visible = mode !== 'sticks';
  }

  /** The user's character in place of the body (null: back to the body). */
  setCharacter(character: Character | null, retargeter: Retargeter | null): void {
    this.character?.dispose();
    this.character = character && retargeter ? new CharacterFigure(character, retargeter) : null;
    if (this.character) this.add(this.character.root);
    this.setMode(this.mode);
  }

  /** The character's bone positions as drawn, by role; null without a character or in sticks mode. */
  characterBones(): Record<string, number[]> | null {
    return this.character && this.mode !== 'sticks' ? this.character.bonePositions() : null;
  }

  update(points: Float32Array, withEnds: boolean): void {
    this.sticks.update(points, withEnds);
    if (this.mode === 'sticks') return;
    if (this.character) this.character.update(points, withEnds);
    else this.body!.update(points, withEnds);
  }

  override dispose(): void {
    this.sticks.dispose();
    this.body?.dispose();
    this.character?.dispose();
  }
}
