"""The experiment layer: a paper experiment from its file to its report, one module per step.

::

    experiments/fig3.toml ──files.load_experiment──▶ Experiment
            │  files.expand: methods × variants × seeds × families, pretrainings first
            ▼
        [Trial, ...] ──sweep.run_sweep──▶ an executor: RayExecutor (one Ray task per trial,
            │               a pretraining's module passed to its *-pre trials) or LocalExecutor
            │  adopt: finished runs or recorded results of the same trials, taken over
            │  events: the workers' start / frames / end lines, printed in causal order
            ▼
        runs/<experiment>/<trial>/     checkpoints, models (not committed)
        results/<experiment>/<trial>/  log.csv, config.json, eval-*.json, trial.json
            │  portable: what is committed holds no machine path
            ▼
        report.write_report ──▶ figures beside the authors' curves, Table 1, a docs section
            │  plotting: learning curves pooled over seeds (mean, 90% CI), also ``ltlrl plot``

Below this layer: ``ltlrl.training`` (one run), ``ltlrl.evaluation`` (its held-out tasks);
nothing below imports from here.
"""
