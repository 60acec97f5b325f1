/** zod schemas for every shipped JSON file (docs/artifacts.md). Parsing never trusts a field it has not checked. */
import { z } from 'zod';
import { DTYPES, FLOAT32_MAX } from './binary';

// The site's Content-Security-Policy allows no eval (vite.config.ts): zod's compiled parsers would probe for
// it with `Function('')` and be refused; its interpreted parsers check the same schemas without it.
z.config({ jitless: true });

const int = z.number().int();
const posInt = int.min(1);
/**
 * Impossible values, finite as they may be (zod's number already refuses NaN and ±Infinity): a motion longer
 * than this many frames (5.5 min at 30 fps; the shipped ones are at most ~200), a bone or end site farther than
 * this from its parent, a joint (real or generated) this far from the origin, a code value that float32 (the
 * decoder's input type) cannot hold.
 */
export const MAX_FRAMES = 10_000;
export const MAX_OFFSET_M = 1_000;
export const MAX_COORD_M = 10_000;
const frames = posInt.max(MAX_FRAMES, `must be at most ${MAX_FRAMES} frames`);
const offset = z.number().refine((v) => Math.abs(v) <= MAX_OFFSET_M, `must be within ±${MAX_OFFSET_M} m`);
const float32 = z.number().refine((v) => Math.abs(v) <= FLOAT32_MAX, 'does not fit float32 (the decoder input)');
const sha256 = z.string().regex(/^[0-9a-f]{64}$/, 'must be 64 lowercase hex digits');
/** A path inside the model folder: relative, no parent steps, no scheme. */
const relativePath = z
  .string()
  .min(1)
  .refine((p) => !p.startsWith('/') && !p.split('/').includes('..') && !/^[a-z]+:/i.test(p), {
    message: 'must be a relative path inside the model folder',
  });

export const fileRefSchema = z.object({ file: relativePath, bytes: int.min(0), sha256 });
export type FileRef = z.infer<typeof fileRefSchema>;

export const actionSchema = z
  .object({ name: z.string().min(1), label: z.string().min(1), min_length: frames, max_length: frames })
  .refine((a) => a.max_length >= a.min_length, { message: 'max_length is below min_length', path: ['max_length'] });

export const decoderSchema = z.object({
  id: z.string().regex(/^[a-z0-9_-]+$/, 'must be lowercase letters, digits, - or _'),
  label: z.string().min(1),
  architecture: z.string().min(1),
  composition: z.enum(['concat', 'add']),
  code_dim: posInt,
  beta_dim: posInt,
  alpha_dim: posInt,
  num_joints: posInt,
  output_dim: posInt,
  onnx: fileRefSchema.extend({ opset: int.min(1).optional() }),
  gmm: z.record(z.string(), fileRefSchema),
  /** The ACTOR baseline (docs/artifacts.md, "ACTOR decoder"): codes from N(0, I) + an action bias, no GMMs. */
  prior: fileRefSchema.extend({ kind: z.literal('standard_normal_plus_bias') }).optional(),
  /** The latent map (docs/sampling.md §7): absent in folders exported before it, and for ACTOR. */
  latent_map: fileRefSchema.optional(),
  training: z.record(z.string(), z.unknown()).optional(),
});

export const manifestSchema = z
  .object({
    format_version: z.literal(1),
    name: z.string().min(1),
    created: z.string().optional(),
    dataset: z.object({ name: z.string(), fps: z.number().positive() }).loose(),
    skeleton: fileRefSchema,
    real_samples: fileRefSchema.optional(),
    actions: z.array(actionSchema).min(1),
    decoders: z.array(decoderSchema).min(1),
  })
  .superRefine((m, ctx) => {
    const names = new Set<string>();
    m.actions.forEach((a, i) => {
      if (names.has(a.name)) ctx.addIssue({ code: 'custom', path: ['actions', i, 'name'], message: `duplicate action "${a.name}"` });
      names.add(a.name);
    });
    const ids = new Set<string>();
    m.decoders.forEach((d, i) => {
      const at = (...p: (string | number)[]) => ['decoders', i, ...p];
      if (ids.has(d.id)) ctx.addIssue({ code: 'custom', path: at('id'), message: `duplicate decoder "${d.id}"` });
      ids.add(d.id);
      if (d.output_dim !== 3 + 6 * d.num_joints) {
        ctx.addIssue({ code: 'custom', path: at('output_dim'), message: `must be 3 + 6·num_joints = ${3 + 6 * d.num_joints}` });
      }
      const want = d.composition === 'concat' ? d.beta_dim + d.alpha_dim : d.beta_dim;
      if (d.code_dim !== want || (d.composition === 'add' && d.alpha_dim !== d.beta_dim)) {
        ctx.addIssue({ code: 'custom', path: at('code_dim'), message: `does not fit composition "${d.composition}" of beta_dim ${d.beta_dim} and alpha_dim ${d.alpha_dim}` });
      }
      for (const a of m.actions) {
        if (!d.prior && !d.gmm[a.name]) ctx.addIssue({ code: 'custom', path: at('gmm', a.name), message: `no GMM file for action "${a.name}"` });
      }
    });
  });
export type Manifest = z.infer<typeof manifestSchema>;
export type ActionInfo = Manifest['actions'][number];
export type DecoderInfo = Manifest['decoders'][number];

/** actor/prior.json: one float32 bias of `dim` values per action (docs/sampling.md §6). */
export const actorPriorSchema = z
  .object({
    format_version: z.literal(1),
    kind: z.literal('standard_normal_plus_bias'),
    dim: posInt,
    bias: z.record(z.string(), z.array(float32)),
  })
  .loose()
  .superRefine((p, ctx) => {
    for (const [action, b] of Object.entries(p.bias)) {
      if (b.length !== p.dim) ctx.addIssue({ code: 'custom', path: ['bias', action], message: `has ${b.length} values, dim is ${p.dim}` });
    }
  });
export type ActorPriorFile = z.infer<typeof actorPriorSchema>;

const vec3 = z.tuple([offset, offset, offset]);

export const skeletonSchema = z
  .object({
    format_version: z.literal(1),
    joint_names: z.array(z.string().min(1)).min(1),
    parents: z.array(int),
    offsets: z.array(vec3),
    mirror: z.array(int).optional(),
    fps: z.number().positive().optional(),
    end_sites: z.array(z.object({ name: z.string(), parent: int.min(0), offset: vec3 })).default([]),
  })
  .superRefine((s, ctx) => {
    const J = s.joint_names.length;
    if (s.parents.length !== J) ctx.addIssue({ code: 'custom', path: ['parents'], message: `has ${s.parents.length} entries for ${J} joints` });
    if (s.offsets.length !== J) ctx.addIssue({ code: 'custom', path: ['offsets'], message: `has ${s.offsets.length} entries for ${J} joints` });
    if (s.mirror && s.mirror.length !== J) ctx.addIssue({ code: 'custom', path: ['mirror'], message: `has ${s.mirror.length} entries for ${J} joints` });
    s.parents.forEach((p, j) => {
      const ok = j === 0 ? p === -1 : p >= 0 && p < j;
      if (!ok) ctx.addIssue({ code: 'custom', path: ['parents', j], message: j === 0 ? 'the root must have parent -1' : 'a parent must come before its child' });
    });
    s.end_sites.forEach((e, i) => {
      if (e.parent >= J) ctx.addIssue({ code: 'custom', path: ['end_sites', i, 'parent'], message: `no joint ${e.parent}` });
    });
  });
export type SkeletonFile = z.infer<typeof skeletonSchema>;

// Padded base64 (what Python's base64 writes): whole groups of 4 characters, so atob never throws.
const base64 = z.string().regex(/^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/]{2}==|[A-Za-z0-9+/]{3}=)?$/, 'must be padded base64');

const gmmComponentSchema = z
  .object({
    weight: z.number().min(0).max(1),
    mean: base64,
    cholesky: base64.optional(),
    scale: base64.optional(),
    // Length-conditional files (conditioning "length", docs/sampling.md §4b) only:
    length_mean: z.number().optional(),
    length_scale: z.number().optional(),
    slope: base64.optional(),
  });

export const gmmSchema = z
  .object({
    // 1: before the covariance field (always full); 2: `covariance` says how components store their factor;
    // 3: `conditioning` says how a length picks the GMM ("intervals": Algorithm 1; "length": §4b).
    format_version: z.union([z.literal(1), z.literal(2), z.literal(3)]),
    action: z.string(),
    decoder: z.string().optional(),
    composition: z.enum(['concat', 'add']),
    beta_dim: posInt,
    alpha_dim: posInt,
    alpha_mean: z.array(float32),
    dtype: z.enum(DTYPES),
    covariance: z.enum(['full', 'diag']).optional(),
    conditioning: z.enum(['intervals', 'length']).optional(),
    length_standardisation: z.object({ mean: z.number(), scale: z.number() }).loose().optional(),
    intervals: z
      .array(
        z.object({
          start: frames,
          end: frames,
          components: z.array(gmmComponentSchema).min(1),
        }).loose(),
      )
      .min(1),
  })
  .loose()
  .superRefine((g, ctx) => {
    if (g.format_version >= 2 && g.covariance === undefined) {
      ctx.addIssue({ code: 'custom', path: ['covariance'], message: `is missing (format_version ${g.format_version} needs "full" or "diag")` });
    }
    if (g.format_version >= 3 && g.conditioning === undefined) {
      ctx.addIssue({ code: 'custom', path: ['conditioning'], message: 'is missing (format_version 3 needs "intervals" or "length")' });
    }
    const factor = g.covariance === 'diag' ? 'scale' : 'cholesky';
    g.intervals.forEach((iv, i) =>
      iv.components.forEach((c, k) => {
        if (c[factor] === undefined) {
          ctx.addIssue({ code: 'custom', path: ['intervals', i, 'components', k, factor], message: `is missing (covariance "${g.covariance ?? 'full'}")` });
        }
      }),
    );
    if (g.conditioning === 'length') {
      const st = g.length_standardisation;
      if (st === undefined) {
        ctx.addIssue({ code: 'custom', path: ['length_standardisation'], message: 'is missing (conditioning "length" needs {mean, scale})' });
      } else if (!(Number.isFinite(st.mean) && Number.isFinite(st.scale) && st.scale > 0)) {
        ctx.addIssue({ code: 'custom', path: ['length_standardisation'], message: 'must be {mean, scale} with finite numbers and scale > 0' });
      }
      if (g.intervals.length !== 1) {
        ctx.addIssue({ code: 'custom', path: ['intervals'], message: `has ${g.intervals.length} entries; a length-conditional file holds exactly one (the trained length range)` });
      }
      g.intervals.forEach((iv, i) =>
        iv.components.forEach((c, k) => {
          const at = (f: string) => ['intervals', i, 'components', k, f];
          if (c.length_mean === undefined) ctx.addIssue({ code: 'custom', path: at('length_mean'), message: 'is missing (conditioning "length")' });
          else if (!Number.isFinite(c.length_mean)) ctx.addIssue({ code: 'custom', path: at('length_mean'), message: 'must be a finite number' });
          if (c.length_scale === undefined) ctx.addIssue({ code: 'custom', path: at('length_scale'), message: 'is missing (conditioning "length")' });
          else if (!(Number.isFinite(c.length_scale) && c.length_scale > 0)) ctx.addIssue({ code: 'custom', path: at('length_scale'), message: `must be a finite number > 0, got ${c.length_scale}` });
          if (g.covariance !== 'diag' && c.slope === undefined) {
            ctx.addIssue({ code: 'custom', path: at('slope'), message: 'is missing (conditioning "length", covariance "full")' });
          }
        }),
      );
    }
    if (g.alpha_mean.length !== g.alpha_dim) {
      ctx.addIssue({ code: 'custom', path: ['alpha_mean'], message: `has ${g.alpha_mean.length} values, alpha_dim is ${g.alpha_dim}` });
    }
    // Together the intervals cover the trained range without gaps (a length in a gap would have no GMM).
    let covered = -Infinity;
    [...g.intervals.keys()].sort((a, b) => g.intervals[a]!.start - g.intervals[b]!.start).forEach((i) => {
      const iv = g.intervals[i]!;
      if (covered !== -Infinity && iv.start > covered + 1) {
        ctx.addIssue({ code: 'custom', path: ['intervals', i, 'start'], message: `leaves lengths ${covered + 1}–${iv.start - 1} without a GMM` });
      }
      covered = Math.max(covered, iv.end);
    });
    g.intervals.forEach((iv, i) => {
      if (iv.end < iv.start) ctx.addIssue({ code: 'custom', path: ['intervals', i, 'end'], message: 'is before start' });
      const total = iv.components.reduce((s, c) => s + c.weight, 0);
      if (Math.abs(total - 1) > 1e-6) ctx.addIssue({ code: 'custom', path: ['intervals', i, 'components'], message: `weights sum to ${total}, not 1` });
    });
  });
export type GmmFile = z.infer<typeof gmmSchema>;

export const realSamplesSchema = z.object({
  format_version: z.literal(1),
  fps: z.number().positive(),
  dtype: z.enum(DTYPES),
  num_joints: posInt.optional(),
  samples: z.array(z.object({ action: z.string(), length: frames, source: z.string().default(''), joints: base64 }).loose()),
});
export type RealSamplesFile = z.infer<typeof realSamplesSchema>;

/** <decoder>/latent_map.json (docs/sampling.md §7): per action, a PCA of the training sequence codes. */
export const latentMapSchema = z.object({
  format_version: z.literal(1),
  projection: z.literal('pca'),
  beta_dim: posInt,
  actions: z.record(
    z.string(),
    z
      .object({
        count: posInt,
        mean: base64,
        axes: base64,
        explained: z.array(z.number().min(0).max(1)).length(2),
        plausibility_reference: z.number().positive(),
        plausibility_seeds: posInt,
        codes: base64,
        lengths: z.array(frames),
        sources: z.array(z.string()),
      })
      .loose()
      .superRefine((a, ctx) => {
        if (a.lengths.length !== a.count) ctx.addIssue({ code: 'custom', path: ['lengths'], message: `has ${a.lengths.length} entries, count is ${a.count}` });
        if (a.sources.length !== a.count) ctx.addIssue({ code: 'custom', path: ['sources'], message: `has ${a.sources.length} entries, count is ${a.count}` });
      }),
  ),
}).loose();
export type LatentMapFile = z.infer<typeof latentMapSchema>;
