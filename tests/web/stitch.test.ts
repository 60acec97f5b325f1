// Sequences (generator/stitch.ts, docs/sampling.md §9): seam placement (position and heading), the blend's
// continuity, and — decoded by the shipped MLP in onnxruntime-web — the seam's velocity change against the real
// data's largest frame-to-frame change, and the root's largest step against the real data's.
import * as ort from 'onnxruntime-web';
import { beforeAll, describe, expect, it } from 'vitest';
import { MotionGenerator } from '../../web/src/generator/motion-generator';
import { generateSequence } from '../../web/src/generator/sequence';
import { expRotation, headingOf, logRotation, mul, rotY, seamWeight, SEAM_BLEND_FRAMES, stitchSegments } from '../../web/src/generator/stitch';
import { ModelFolder } from '../../web/src/manifest/model-folder';
import { sixdToMatrix } from '../../web/src/kinematics/sixd';
import { DirSource, MODEL_DIR } from './helpers';

/** The training data's largest root step from one frame to the next (all 600 sequences; docs/sampling.md §9). */
const REAL_MAX_ROOT_STEP_M = 0.2401;
const J = 2;
const S = 3 + 6 * J;
/** A synthetic motion: root walking along +x at `speed` per frame with heading `yaw`, joint 1 swinging. */
function synthetic(frames: number, speed: number, yaw: number, x0 = 0): Float32Array {
  const m = new Float32Array(frames * S);
  for (let t = 0; t < frames; t++) {
    const o = t * S;
    m[o] = x0 + Math.cos(yaw) * speed * t; m[o + 1] = 0.9 + 0.02 * Math.sin(t / 3); m[o + 2] = -Math.sin(yaw) * speed * t;
    const r = rotY(yaw), q = expRotation([0.3 * Math.sin(t / 5), 0, 0]);
    for (const [j, mat] of [[0, r], [1, q]] as const) m.set([mat[0]!, mat[1]!, mat[3]!, mat[4]!, mat[6]!, mat[7]!], o + 3 + 6 * j);
  }
  return m;
}
const rootOf = (m: Float32Array, t: number) => [m[t * S]!, m[t * S + 1]!, m[t * S + 2]!];
const matOf = (m: ArrayLike<number>, t: number, j: number) => {
  const out = new Float64Array(9);
  sixdToMatrix(m, t * S + 3 + 6 * j, out, 0);
  return out;
};

describe('seam placement and blend (synthetic)', () => {
  it('log/exp are inverse, heading is the twist about Y', () => {
    for (const w of [[0.1, -0.4, 0.2], [1.2, 0.3, -2.1], [0, 3.1, 0]] as [number, number, number][]) {
      const back = logRotation(expRotation(w));
      back.forEach((v, i) => expect(v).toBeCloseTo(w[i]!, 6));
    }
    expect(headingOf(rotY(0.7))).toBeCloseTo(0.7, 12);
    expect(headingOf(mul(rotY(-1.1), expRotation([0.2, 0, 0])))).toBeCloseTo(-1.1, 1);
    expect(seamWeight(0, 10)).toBe(1);
    expect(seamWeight(10, 10)).toBe(0);
  });

  it('the next segment starts one previous step on from where the previous ended, turned to its heading', () => {
    const a = synthetic(30, 0.04, 0.5), b = synthetic(20, 0.02, -1.0, 5);
    const out = stitchSegments([{ motion: a, frames: 30 }, { motion: b, frames: 20 }], J);
    expect(out.length).toBe(50 * S);
    expect(Array.from(out.subarray(0, 30 * S))).toEqual(Array.from(a)); // the first segment as decoded
    const [p28, p29, p30, p31] = [28, 29, 30, 31].map((t) => rootOf(out, t));
    // Horizontal: frame 30 = frame 29 + the previous step; the step 30→31 is still the previous step (blend w = 1).
    for (const k of [0, 2]) {
      expect(p30![k]! - p29![k]!).toBeCloseTo(p29![k]! - p28![k]!, 6);
      expect(p31![k]! - p30![k]!).toBeCloseTo(p29![k]! - p28![k]!, 5);
    }
    // Heading: the next segment's root turned onto the previous end's heading (its own is -1.0, the end's 0.5).
    expect(headingOf(matOf(out, 30, 0))).toBeCloseTo(0.5, 5);
    // Past the blend: the next segment's own motion, turned by 1.5 rad: local joints as decoded, steps turned.
    const t = 30 + SEAM_BLEND_FRAMES + 2;
    const j = t - 30;
    Array.from(matOf(out, t, 1)).forEach((v, i) => expect(v).toBeCloseTo(matOf(b, j, 1)[i]!, 5));
    const step = Math.hypot(out[(t + 1) * S]! - out[t * S]!, out[(t + 1) * S + 2]! - out[t * S + 2]!);
    expect(step).toBeCloseTo(0.02, 5);
    expect(headingOf(matOf(out, t, 0))).toBeCloseTo(0.5, 5);
  });

  it('without the blend the seam jumps; with it the pose continues', () => {
    const a = synthetic(30, 0.04, 0), b = synthetic(20, 0.04, 0);
    for (let t = 0; t < 20; t++) b[t * S + 1] = b[t * S + 1]! + 0.3; // the next segment starts 30 cm higher
    const height = (m: Float32Array, t: number) => m[t * S + 1]!;
    const blended = stitchSegments([{ motion: a, frames: 30 }, { motion: b, frames: 20 }], J);
    const raw = stitchSegments([{ motion: a, frames: 30 }, { motion: b, frames: 20 }], J, 0);
    expect(Math.abs(height(raw, 30) - height(raw, 29))).toBeGreaterThan(0.25);
    expect(Math.abs(height(blended, 30) - height(blended, 29))).toBeLessThan(0.01);
  });
});

describe('a decoded sequence: walk 60 → jump 40 → roll 60 (shipped MLP)', () => {
  let model: ModelFolder;
  let generator: MotionGenerator;
  beforeAll(async () => {
    ort.env.wasm.numThreads = 1;
    model = await ModelFolder.open(new DirSource(MODEL_DIR));
    generator = new MotionGenerator(model, ort as never);
  });

  it('the seam changes velocity less than the real data ever does from one frame to the next; the root never steps further', async () => {
    const segments = [{ action: 'walk', length: 60, seed: 0 }, { action: 'jump', length: 40, seed: 1 }, { action: 'roll', length: 60, seed: 2 }];
    const seq = await generateSequence(generator, segments, 'mlp');
    expect(seq.frames).toBe(160);
    expect(seq.segments.map((s) => s.start)).toEqual([0, 60, 100]);
    const Jm = model.skeleton.numJoints;
    const maxDv = (joints: ArrayLike<number>, frames: number, at?: number[]) => {
      let best = 0;
      for (const t of at ?? Array.from({ length: frames - 2 }, (_, i) => i + 1)) {
        for (let j = 0; j < Jm; j++) {
          let s = 0;
          for (let k = 0; k < 3; k++) {
            const x = (f: number) => joints[(f * Jm + j) * 3 + k]!;
            s += (x(t + 1) - 2 * x(t) + x(t - 1)) ** 2;
          }
          best = Math.max(best, Math.sqrt(s));
        }
      }
      return best;
    };
    const rootStep = (joints: ArrayLike<number>, t: number) => Math.hypot(...[0, 1, 2].map((k) => joints[(t + 1) * Jm * 3 + k]! - joints[t * Jm * 3 + k]!));
    const maxRootStep = (joints: ArrayLike<number>, frames: number, at?: number[]) => Math.max(...(at ?? Array.from({ length: frames - 1 }, (_, t) => t)).map((t) => rootStep(joints, t)));
    const real = await model.realSamples();
    const realDv = Math.max(...real.map((r) => maxDv(r.joints, r.length)));
    const realStep = Math.max(...real.map((r) => maxRootStep(r.joints, r.length)));
    // The velocity change at the frames around each seam (t = start − 1 and start), every joint.
    const seams = [59, 60, 99, 100];
    const seamDv = maxDv(seq.joints, seq.frames, seams);
    const ownDv = maxDv(seq.joints, seq.frames);
    console.log(`seam velocity change ${seamDv.toFixed(4)} m/frame (largest anywhere in the sequence ${ownDv.toFixed(4)}); real data's largest frame-to-frame change ${realDv.toFixed(4)} (${real.length} shipped real sequences); largest root step ${maxRootStep(seq.joints, seq.frames).toFixed(4)} m vs real ${realStep.toFixed(4)} m`);
    const alone = await Promise.all(segments.map((g) => generator.generate({ ...g, decoder: 'mlp' })));
    const inside = alone.map((m) => maxRootStep(m.joints, m.frames));
    const seamSteps = [[58, 59, 60], [98, 99, 100]].map((at) => maxRootStep(seq.joints, seq.frames, at));
    console.log(`root steps across the seams ${seamSteps.map((v) => v.toFixed(4)).join(', ')} m; largest step inside each segment as generated: ${inside.map((v) => v.toFixed(4)).join(', ')} m; the whole sequence ${maxRootStep(seq.joints, seq.frames).toFixed(4)} m`);
    expect(seamDv).toBeLessThan(realDv);
    // A seam continues the previous segment's last step: never more than 5 % past the steps of the two segments it joins.
    seamSteps.forEach((v, k) => expect(v).toBeLessThanOrEqual(1.05 * Math.max(inside[k]!, inside[k + 1]!)));
    // Anywhere: within the training data's largest root step (0.2401 m over its 600 sequences, docs/sampling.md §9).
    expect(maxRootStep(seq.joints, seq.frames)).toBeLessThanOrEqual(REAL_MAX_ROOT_STEP_M);
    // Each segment is its own generation: the first 60 frames are the walk exactly as generated alone.
    expect(Array.from(seq.joints.subarray(0, 60 * Jm * 3))).toEqual(Array.from(alone[0]!.joints));
  });
});
