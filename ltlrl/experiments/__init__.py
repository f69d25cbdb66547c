"""The experiment layer: experiment files, sweeps on Ray and their events, adoption, reports."""
