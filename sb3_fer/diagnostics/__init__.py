"""Diagnostics: how often each stored transition is drawn over training (paper Figures 2 and 4)."""

from sb3_fer.diagnostics.age_samplers import AgeSampler, buffer_age_sampler, uniform_age_sampler
from sb3_fer.diagnostics.sampling_frequency import imbalance, simulate_draw_counts, uniform_expected_counts

__all__ = [
    "AgeSampler",
    "buffer_age_sampler",
    "imbalance",
    "simulate_draw_counts",
    "uniform_age_sampler",
    "uniform_expected_counts",
]
