/**
 * A sequence of segments (action, length, seed) as one motion: each segment generated through the one door
 * (MotionGenerator.generate), then stitched (stitch.ts) and posed (FK). The result is a GeneratedMotion, so the
 * panels play it and its Download buttons write one BVH / glTF for the whole timeline.
 */
import { approximateEndSites } from '../kinematics/end-sites';
import { forwardKinematics } from '../kinematics/fk';
import type { Segment } from '../ui/explore-state';
import type { GeneratedMotion, MotionGenerator } from './motion-generator';
import { stitchSegments } from './stitch';

export interface SequenceMotion extends GeneratedMotion {
  /** The segments as generated (lengths clamped to each action's range), and where each starts (frame). */
  segments: { action: string; length: number; seed: number; start: number }[];
}

export async function generateSequence(generator: MotionGenerator, segments: Segment[], decoder: string): Promise<SequenceMotion> {
  if (segments.length === 0) throw new RangeError('a sequence needs at least one segment');
  const t0 = performance.now();
  const parts = await Promise.all(segments.map((s) => generator.generate({ action: s.action, length: s.length, seed: s.seed, decoder })));
  const J = generator.model.skeleton.numJoints;
  const motion = stitchSegments(parts, J);
  const frames = parts.reduce((n, p) => n + p.frames, 0);
  const poses = forwardKinematics(generator.model.skeleton, motion, frames);
  const endSites = poses.endSites.length ? poses.endSites : approximateEndSites(generator.model.skeleton, poses.joints, frames);
  let start = 0;
  const placed = parts.map((p) => {
    const s = { action: p.request.action, length: p.frames, seed: p.request.seed, start };
    start += p.frames;
    return s;
  });
  return {
    request: { action: `sequence-${placed.map((s) => s.action).join('-')}`, length: frames, seed: segments[0]!.seed, decoder },
    segments: placed,
    motion,
    frames,
    fps: generator.model.fps,
    joints: poses.joints,
    endSites,
    clamped: parts.some((p) => p.clamped),
    interval: -1,
    component: -1,
    beta: new Float64Array(0),
    sampleMs: parts.reduce((n, p) => n + p.sampleMs, 0),
    inferenceMs: parts.reduce((n, p) => n + p.inferenceMs, 0),
    totalMs: performance.now() - t0,
  };
}
