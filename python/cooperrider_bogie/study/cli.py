"""Parameter studies of the Cooperrider bogie on Dask: sensitivity and uncertainty of
the critical speeds and of time-domain quantities.

A study is described by a SPEC file (TOML or YAML): the parameters with their ranges or
distributions, the design (full factorial, Latin hypercube, Sobol/Saltelli or Morris,
through SALib), the quantities, the contact table (or a list of tables: the same design
on each, in OUT/TABLE-STEM/) and the number of samples. Each sample
is one task: `bogie stability --json --set ...` for the characteristic speeds, the FMU
through FMPy for the time-domain quantities. Tasks run on a Dask cluster: a LocalCluster
on all cores by default, or an existing one (--scheduler tcp://HOST:PORT); the workers
get the binary, the FMU and the table from the client. Results are appended to
OUT/results.csv as they arrive; an interrupted study resumes without recomputing a
finished sample; a failed sample is recorded with its error. At the end OUT/summary.json
holds the statistics and the Sobol (or Morris) indices, and OUT/*.png the plots.
"""

import argparse
import logging
import os
import pathlib
import sys
import time

from .. import cli_args
from ..paths import ROOT
from .design import design_matrix
from .run import check_parameter_names, check_table, payload_of, run_study
from .spec import SpecError, read_spec, study_per_table
from .summary import summarise


def connect(address):
    """A client of the Dask scheduler at `address`, or a SpecError that names it: an
    address Dask cannot read (no port), or a scheduler that does not answer within
    Dask's connect timeout (30 s by default, `distributed.comm.timeouts.connect`)."""
    from distributed import Client
    from distributed.comm.addressing import parse_address, parse_host_port
    try:
        scheme, location = parse_address(address, strict=False)
        if scheme in ("tcp", "tls"):
            parse_host_port(location)
    except ValueError as e:
        raise SpecError(f"--scheduler {address!r} is not a Dask address tcp://HOST:PORT ({e})") from None
    try:
        return Client(address)
    except OSError as e:
        raise SpecError(f"--scheduler {address}: no Dask scheduler answered ({e})") from None


def quiet_dask(client):
    """Dask's loggers to errors only, here and on every worker. The workers get the
    function by value (a closure), as a remote one has no copy of this package; one
    that cannot take it keeps its logs, which is no reason to hold up the interrupt."""
    names = ("distributed", "tornado", "asyncio")
    for name in names:
        logging.getLogger(name).setLevel(logging.ERROR)
    try:
        client.run(lambda: [logging.getLogger(name).setLevel(logging.ERROR) for name in names])
    except Exception:  # noqa: BLE001
        pass


def main(argv=None):
    p = cli_args.ArgumentParser(prog="scripts/study", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", type=pathlib.Path, help="the study (TOML or YAML)")
    p.add_argument("--out", type=pathlib.Path, help="results folder (default out/study-NAME)")
    p.add_argument("--scheduler", help="address of an existing Dask scheduler, tcp://HOST:PORT")
    p.add_argument("--workers", type=cli_args.whole_number(0),
                   help="workers of the local cluster (default: all cores); 0 runs the samples here, serially; "
                        "not with --scheduler, whose cluster has its own")
    p.add_argument("--limit", type=cli_args.whole_number(0),
                   help="compute at most this many of the missing samples (0: only summarise)")
    p.add_argument("--retry-failed", action="store_true", help="compute the failed samples again")
    args = p.parse_args(argv)
    if args.scheduler and args.workers is not None:
        raise cli_args.refused("study: error: --workers is the local cluster's; a --scheduler's cluster has its "
                         "own workers")
    workers = os.cpu_count() if args.workers is None else args.workers
    try:
        spec = read_spec(args.spec)
    except SpecError as e:
        raise cli_args.refused(f"study: error: {e}")
    out = args.out or ROOT / "out" / f"study-{spec['name'].replace(' ', '_')}"
    # Every table and every parameter name before a cluster starts, and before the first
    # study: not the second table after the first study, nor a misspelt name after the
    # cluster's start-up.
    try:
        for sub_spec, _ in study_per_table(spec, out):
            check_table(sub_spec["table"])
            payload_of(sub_spec)
            check_parameter_names(sub_spec, design_matrix(sub_spec))
    except SpecError as e:
        raise cli_args.refused(f"study: error: {e}")
    client = cluster = None
    try:
        if args.limit == 0:
            pass  # only the summary: no sample, no cluster
        elif args.scheduler:
            client = connect(args.scheduler)
        elif workers > 0:
            from distributed import Client, LocalCluster
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
            client = Client(cluster)
        if client is not None:
            print(f"study: Dask dashboard {client.dashboard_link}", file=sys.stderr)
        started = time.perf_counter()  # the study, not the cluster's start-up
        computed = {}
        for sub_spec, folder in study_per_table(spec, out):
            computed[folder] = run_study(sub_spec, folder, client=client, limit=args.limit,
                                         retry_failed=args.retry_failed)
        wall = time.perf_counter() - started
    except SpecError as e:
        raise cli_args.refused(f"study: error: {e}")
    except KeyboardInterrupt:
        # Closing the cluster cancels the running samples, and every worker and the
        # scheduler would log each cancellation: the one line of an interrupt is
        # `study: interrupted`.
        if client is not None:
            quiet_dask(client)
        raise
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    total = sum(computed.values())
    print(f"study: {total} samples computed in {wall:.1f} s ({total / wall if wall else 0:.1f} per s)")
    for sub_spec, folder in study_per_table(spec, out):
        summary = summarise(sub_spec, folder)
        bounded = f", {len(summary['bounded'])} with a bound instead of a value" if summary["bounded"] else ""
        print(f"study: {summary['finished']} of {summary['samples']} finished{bounded}, "
              f"{len(summary['failed'])} failed on {pathlib.Path(sub_spec['table']).name} -> {folder}")
        for q, entry in summary["quantities"].items():
            if "mean" in entry:
                print(f"study: {q}: mean {entry['mean']:.4g}, std {entry['std']:.3g}, "
                      f"5-95 % [{entry['quantiles']['0.05']:.4g}, {entry['quantiles']['0.95']:.4g}]")
            for n, s in entry.get("sobol", {}).items():
                print(f"study:   {n}: S1 {s['S1']:.3f} ± {s['S1_conf']:.3f}, ST {s['ST']:.3f} ± {s['ST_conf']:.3f}")


def command():
    """`scripts/study`: `main` with the scripts' handling of a closed pipe and of Ctrl-C."""
    cli_args.run(main, "study")


if __name__ == "__main__":
    command()
