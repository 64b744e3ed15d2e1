"""The campaign itself: the runs checked, then flown on Dask (a LocalCluster or a scheduler), journalled as they finish."""

import json
import os
import pathlib
import sys
import time

from .._atomic import write_atomically
from .spec import CampaignError, load_campaign
from .runs import fly_run
from .results import _Journal, runs_csv_text, totals
from .figures import campaign_figures


def _ensure_workers_import_sightline():
    """LocalCluster's worker processes import this package from the same place we did."""
    here = str(pathlib.Path(__file__).resolve().parents[2])  # the folder holding the package
    parts = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    if here not in parts:
        os.environ["PYTHONPATH"] = os.pathsep.join([here, *parts])


def campaign(campaign_file, out_dir=None, *, runs=None, scheduler=None, workers=None, keep_runs=False,
             progress=None, figures=True, quiet=True):
    """campaign(campaign_file, out_dir=None, *, runs=None, scheduler=None, workers=None, keep_runs=False, progress=None, figures=True) -> dict

    Runs the campaign file's runs (the first ``runs`` of them when given) on Dask and returns
    campaign.json as a dict. out_dir defaults to ``campaigns/<name>/``; runs already in its journal
    are skipped (a rerun of an interrupted campaign finishes it). scheduler: the address of a running
    Dask scheduler (its workers must import sightline and read the scenario files); without it a
    LocalCluster of ``workers`` processes (default: this machine's cores) is started and closed.
    progress: True for Dask's progress bar on the terminal, a callable given each journal record as
    it arrives, or None (the default: a bar when stderr is a terminal and quiet is false).
    """
    spec = load_campaign(campaign_file)
    count = spec.runs if runs is None else runs
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 1_000_000:
        raise CampaignError(f"campaign: runs must be an integer in [1, 1000000], got {runs!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 1024):
        raise CampaignError(f"campaign: workers must be an integer in [1, 1024], got {workers!r}")
    if scheduler is not None and workers is not None:
        raise CampaignError("campaign: workers is for the LocalCluster; a scheduler's cluster has its own")
    specs = [spec.check(i) for i in range(count)]  # every run's scenario is checked before any runs

    out = pathlib.Path(out_dir) if out_dir is not None else pathlib.Path("campaigns") / spec.name
    out.mkdir(parents=True, exist_ok=True)
    journal = _Journal(out / "runs.jsonl")
    for i, record in journal.records.items():
        if i < count and record.get("fingerprint") != spec.fingerprint(specs[i]):
            raise CampaignError(f"campaign: {out} holds results of another campaign (run {i} differs); "
                                f"give a new --out, or remove {out / 'runs.jsonl'}")
    names = [v.name for v in spec.variables]
    todo = [s for s in specs if s.index not in journal.records]
    if keep_runs:
        (out / "runs").mkdir(exist_ok=True)

    engine, worker_count, started, ran = {}, 0, time.perf_counter(), 0
    try:
        if todo:
            engine, worker_count, ran = _run_on_dask(spec, todo, journal, names, out, scheduler, workers,
                                                     keep_runs, progress, quiet, count)
    finally:
        # Also on Ctrl-C or a lost scheduler: runs.csv then holds every run the journal has.
        journal.close()
        records = [journal.records[i] for i in range(count) if i in journal.records]
        write_atomically(out / "runs.csv", runs_csv_text(records, names))
    elapsed = time.perf_counter() - started
    result = totals(records, elapsed, engine or {"name": "none: every run was already done"}, worker_count, ran)
    result["campaign"], result["out_dir"] = spec.source, str(out)
    write_atomically(out / "campaign.json", json.dumps(result, indent=2) + "\n")
    if figures:
        try:
            result["figures"] = [str(p) for p in campaign_figures(out, records, spec)]
        except ImportError as e:
            result["figures"] = []
            if not quiet:
                print(f"campaign figures: not drawn ({e})", file=sys.stderr)
    return result


def _run_on_dask(spec, todo, journal, names, out, scheduler, workers, keep_runs, progress, quiet, count):
    import logging

    import distributed

    _ensure_workers_import_sightline()
    cluster = None
    if scheduler is None:
        n = workers or os.cpu_count() or 1
        cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address=":0", silence_logs=logging.ERROR)
        client = distributed.Client(cluster)
        engine = {"name": "dask.distributed LocalCluster", "version": distributed.__version__}
    else:
        client = distributed.Client(scheduler, timeout="30s")
        engine = {"name": "dask.distributed", "scheduler": scheduler, "version": distributed.__version__}
    ran = 0
    try:
        worker_count = len(client.scheduler_info()["workers"])
        futures = []
        for s in todo:
            run_dir = str((out / "runs" / f"{s.index:04d}").resolve()) if keep_runs else None
            futures.append(client.submit(fly_run, spec.base, s, run_dir, key=f"sightline-run-{spec.fingerprint(s)}",
                                         pure=False, retries=2))
        bar = progress is True or (progress is None and not quiet and sys.stderr.isatty())
        if bar:
            import threading

            threading.Thread(target=distributed.progress, args=(futures,), kwargs={"multi": False},
                             daemon=True).start()
        last_csv = 0.0
        for future in distributed.as_completed(futures):
            record = future.result()
            record["fingerprint"] = spec.fingerprint(spec.run(record["run"]))
            if journal.append(record):
                ran += 1
                if callable(progress):
                    progress(record)
                now = time.perf_counter()
                if now - last_csv > 2.0:  # runs.csv follows the journal, at most every 2 s
                    records = [journal.records[i] for i in range(count) if i in journal.records]
                    write_atomically(out / "runs.csv", runs_csv_text(records, names))
                    last_csv = now
            future.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return engine, worker_count, ran


def report(result):
    """The paragraph the CLI prints about a campaign.json dict."""
    def num(v, digits=1):
        return "n/a" if v is None else f"{v:.{digits}f}"

    c, s = result["clearance_m"], result["this_session"]
    lines = [
        f"{result['runs']} runs ({result['completed']} completed, {result['errors']} failed with an error): "
        f"{result['collisions']} collisions, {result['avoided']} avoidances, {result['cannot_avoid']} flagged "
        f"cannot_avoid, {result['reached_final_waypoint']} reached the final waypoint.",
        f"Clearance p1 {num(c['p1'])} m, p5 {num(c['p5'])} m, median {num(c['p50'])} m; "
        f"at least half the safety margin in {num(100 * result['clearance_at_least_half_margin'] if result['clearance_at_least_half_margin'] is not None else None)}% "
        f"of the {result['runs_with_clearance']} runs with a built obstacle.",
        f"Outlier fraction median {num(100 * result['outlier_fraction']['p50'] if result['outlier_fraction']['p50'] is not None else None)}%; "
        f"avoided cylinder's centre error median {num(result['cylinder_centre_error_m']['p50'])} m, p95 "
        f"{num(result['cylinder_centre_error_m']['p95'])} m.",
        f"This session flew {s['runs']} runs in {num(s['elapsed_s'])} s ({num(s['runs_per_minute'])} runs/min) on "
        f"{result['engine'].get('name')} with {result['workers']} workers.",
        f"Results in {result['out_dir']}/ (runs.csv, campaign.json" + (", figures/*.png)" if result.get("figures") else ")"),
    ]
    return "\n".join(lines)


