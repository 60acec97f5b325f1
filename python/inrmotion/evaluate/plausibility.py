"""Code plausibility over the slider: do drawn sequence codes stay in the data at every length?

For an action, a length L and seeds 0..S−1, each draw β of ``sample_code`` (the sampler the browser runs) is
scored by its distance to the nearest training code of the action (the posterior means μ_i of its training
sequences, β part). A length's score is the median over its draws; the reference is the median over all
draws at *trained* lengths (lengths some training sequence of the action has). ratio(L) = score(L) / reference:
1 means codes at L sit as close to the data as at trained lengths; codes "from nowhere" (an extrapolated
conditional mean) give ratios of 2–4 (docs/sampling.md §4b, docs/evaluation.md "Code plausibility").
Bar: ratio ≤ 1.5 at every integer length of the action's range.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

RATIO_BAR = 1.5


@dataclass
class PlausibilitySweep:
    action: str
    reference: float  # median nearest-training-code distance over the draws at trained lengths
    lengths: list[int]
    ratios: list[float]  # per length: median distance / reference
    trained: list[bool]  # whether some training sequence of the action has that length

    def over_bar(self, bar: float = RATIO_BAR, trained: bool | None = None) -> list[int]:
        """Lengths whose ratio exceeds ``bar``: all, or only trained (True) / untrained (False) ones."""
        return [n for n, r, t in zip(self.lengths, self.ratios, self.trained)
                if r > bar and (trained is None or t == trained)]

    @property
    def worst(self) -> tuple[int, float]:
        i = int(np.argmax(self.ratios))
        return self.lengths[i], self.ratios[i]

    def as_dict(self) -> dict:
        length, ratio = self.worst
        return {"reference": self.reference, "worst_length": length, "worst_ratio": ratio,
                "over_bar_trained": self.over_bar(trained=True), "over_bar_untrained": self.over_bar(trained=False),
                "lengths": self.lengths, "ratios": self.ratios}


def nearest_code_distance(beta: np.ndarray, training_betas: np.ndarray) -> float:
    return float(np.min(np.linalg.norm(training_betas - beta[None, :], axis=1)))


def plausibility_sweep(gmm, training_betas: np.ndarray, training_lengths, seeds: int = 12,
                       sample=None) -> PlausibilitySweep:
    """Sweep every integer length of ``gmm``'s trained range. ``training_betas`` [N, beta_dim] and
    ``training_lengths`` [N] are the action's training sequences; ``sample`` (default ``sample_code``) lets a
    test sweep a mutant sampler through the same measure."""
    from inrmotion.generative.sampler import sample_code

    sample = sample or sample_code
    lo, hi = gmm.spans[0][0], gmm.spans[-1][1]
    trained_set = {int(n) for n in training_lengths}
    lengths = list(range(lo, hi + 1))
    dists = {n: [nearest_code_distance(sample(gmm, n, s, warn=False).beta, training_betas) for s in range(seeds)]
             for n in lengths}
    pooled = [d for n in lengths if n in trained_set for d in dists[n]]
    reference = float(np.median(pooled))
    return PlausibilitySweep(action=gmm.action, reference=reference, lengths=lengths,
                             ratios=[float(np.median(dists[n])) / reference for n in lengths],
                             trained=[n in trained_set for n in lengths])


def run_plausibility(run, gmms: dict, seeds: int = 12, sample=None) -> dict[str, PlausibilitySweep]:
    """Every action of a fitted run: ``gmms`` maps action name → GMMFile (the run's or an exported folder's)."""
    ds = run.dataset
    mu = run.sequence_mu.double().numpy()
    lengths, labels = ds.lengths(), ds.labels()
    out = {}
    for a, name in enumerate(ds.action_names):
        mask = labels == a
        if not mask.any() or name not in gmms:
            continue
        g = gmms[name]
        out[name] = plausibility_sweep(g, mu[mask, :g.beta_dim], lengths[mask], seeds=seeds, sample=sample)
    return out
