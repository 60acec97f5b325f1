/**
 * What a panel draws for one motion: the sticks, the body, or both (the body see-through over the sticks).
 * The contact shadow stays in every mode; the body is built the first time it is asked for.
 */
import { Group } from 'three';
import type { Skeleton } from '../kinematics/skeleton';
import { BodyFigure } from './body-figure';
import { SkeletonFigure } from './skeleton-figure';

export const FIGURES = ['body', 'sticks', 'both'] as const;
export type FigureMode = (typeof FIGURES)[number];

export class PanelFigure extends Group {
  private readonly sticks: SkeletonFigure;
  private body: BodyFigure | null = null;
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
    if (mode !== 'sticks' && !this.body) {
      this.body = new BodyFigure(this.skel);
      this.add(this.body);
    }
    if (this.body) {
      this.body.visible = mode !== 'sticks';
      this.body.setTranslucent(mode === 'both');
    }
  }

  update(points: Float32Array, withEnds: boolean): void {
    this.sticks.update(points, withEnds);
    if (this.mode !== 'sticks') this.body!.update(points, withEnds);
  }

  override dispose(): void {
    this.sticks.dispose();
    this.body?.dispose();
  }
}
