"""``sightline.campaign``: Monte-Carlo campaigns of closed-loop flights, distributed with Dask.

The package: ``spec`` (the campaign file, its variables and expressions), ``runs`` (one run on a
worker), ``results`` (runs.csv, the journal, the totals), ``runner`` (checked, then flown on Dask)
and ``figures``; files are written whole or not at all through ``sightline._atomic``.

A campaign file (YAML) names a base scenario, the random variables of the encounter and how they set
scenario keys; every run is ``sightline.simulate`` on one sampled scenario with its own seed::

    name: encounters
    base: paper_short.yaml          # a scenario file, relative to this file (omit: the built-in one)
    runs: 500
    seed: 2026                      # master seed: run i depends only on (seed, i)
    variables:                      # sampled in this order, each run
      kind: {choice: [box, cylinder]}
      offset_m: {uniform: [-40, 40]}
      airspeed: {normal: {mean: 13, sd: 2}, min: 9, max: 18}
      targets: {uniform: [100, 200], integer: true}
    set:                            # scenario key path: value, applied to every run in this order;
      vehicle.airspeed: =airspeed   # a string starting with '=' is an expression of the variables
      obstacles[0].north: =offset_m
    cases:                          # per value of a choice variable: more key paths to set
      kind:
        cylinder: {obstacles[0].shape: cylinder, obstacles[0].radius: 20,
                   obstacles[0].size_north: null, obstacles[0].size_east: null}

Distributions: ``uniform: [low, high]``, ``normal: {mean, sd}``, ``choice: [values]`` (with optional
``weights: [...]``); ``min``/``max`` clip a number, ``integer: true`` rounds it. Expressions use
numbers, the variables, ``+ - * / ** %``, parentheses, lists, and ``sin cos tan radians degrees sqrt
hypot atan2 abs min max round``. Key paths are the CLI's ``--set`` paths. A bad file is an error naming
the file, the line and the key path, before any run starts; so is a sampled scenario the simulator
would refuse (every run's scenario is checked first).

``campaign(path, out_dir, ...)`` runs it on a Dask ``LocalCluster`` (this machine's cores) or on the
cluster at ``scheduler``. Results go to ``out_dir``:

- ``runs.jsonl``: the journal, one line appended (and flushed to disk) per finished run; a rerun of
  the same command reads it and skips what is done, so an interrupted campaign loses nothing;
- ``runs.csv``: one row per run, sorted by run, rewritten atomically as runs finish: its seed, the
  sampled values, every summary figure, status (``ok``, ``collision`` or ``error``) and the error;
  a function of the campaign file alone (no wall-clock figures), so a rerun gives the same rows;
- ``campaign.json``: the totals (collisions, clearance and error percentiles, runs per minute, the
  engine and its workers), written at the end;
- ``figures/``: success against each variable, the clearance distribution, the cylinder error
  against the range of first sight, every flown path overhead (``campaign_figures``);
- ``runs/NNNN/``: each run's own folder, only with ``keep_runs``.
"""

from .figures import campaign_figures
from .results import runs_csv_text, totals
from .runner import campaign, report
from .runs import fly_run
from .spec import Campaign, CampaignError, RunSpec, load_campaign

__all__ = ["Campaign", "CampaignError", "RunSpec", "load_campaign", "campaign", "campaign_figures", "fly_run", "report",
           "runs_csv_text", "totals"]
