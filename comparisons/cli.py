"""The ``xval`` command line.

    xval list [--tag TAG]                       the built-in scenario library
    xval show SCENARIO [--set k=v ...]          the validated scenario, as the models see it
    xval run SCENARIO --model reference --out DIR [--set k=v ...]   one model's trajectory
    xval certify MODEL --out DIR [--suites analytic,paper,capabilities] [--suite PATH]   conformance vs the reference
    xval verify DIR [--rerun --out DIR2]        does a certificate or validation folder still hold here?
    xval models                                 the registered models and their capabilities
    xval suites                                 the named suites
    xval validate [SCENARIO ...] [--suite NAME] --out DIR [--models A,B,...]   each model compared with the first
    xval compare A.parquet B.parquet --out DIR  the same for two stored trajectories
    xval gate DIR --baseline baselines/quick [--update]       fail on a regression against baselines
    xval paper RUN_DIR [--doc FILE]             paper figure pages and the claims table from a run
    xval sweep SPEC.toml --out DIR [--workers N | --scheduler tcp://HOST:PORT]   stability maps on Dask
    xval converge SCENARIO --out DIR            the distance of two models as each is refined
    xval converged --out DIR [--suite NAME] [--doc FILE]      whole histories of two models at their finest settings

Exit codes: 0 success (every scenario passes), 1 a model failed, a scenario failed or is incomplete,
or the gate failed, 2 bad input (unknown scenario or suite, bad key or value, mismatched or corrupt files,
an unusable or busy --out folder), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM); finished work is kept.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
from collections.abc import Sequence
from pathlib import Path

from comparisons.core.errors import InputError, interrupt_exit_code, raise_terminated
from comparisons.core.executor import WORKERS_ENV, default_workers
from comparisons.core.outdir import check_writable, output_folder
from comparisons.core.registry import DEFAULT_PAIR
from comparisons.core.registry import get as get_model
from scenarios import ScenarioError, list_library, load

RESUME_HINT = "finished work is kept; run the same command again to resume"


def _cmd_list(args: argparse.Namespace) -> int:
    from scenarios.tables import show_value

    scenarios = list_library()
    tags = sorted({t for sc in scenarios for t in sc.tags})
    if args.tag is not None and args.tag not in tags:
        raise InputError(f"--tag {show_value(args.tag)}: no scenario has this tag (tags: {', '.join(tags)})")
    width = max(len(s.name) for s in scenarios)
    for sc in scenarios:
        if args.tag and args.tag not in sc.tags:
            continue
        print(f"{sc.name:<{width}}  {sc.title}  [{sc.source}]")
    return 0


def _cmd_show(args: argparse.Namespace) -> int:
    sc = load(args.scenario, args.set)
    _check_tables(sc)
    print(json.dumps(sc.raw, indent=2, sort_keys=True))
    print(f"# duration {sc.output.duration_s:.1f} s, {len(sc.times_s())} output samples, hash {sc.content_hash[:12]}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from comparisons.cache import run_model
    from comparisons.core.registry import check_scenario
    from scenarios import trajectory

    sc = load(args.scenario, args.set)
    options = check_scenario(sc, [args.model])[args.model]
    with output_folder(Path(args.out), log=_stderr) as out:
        spec = get_model(args.model)
        missing = spec.missing(sc, options)
        if missing:
            print(f"error: {args.model} cannot represent {sc.name}: it lacks {'; '.join(missing)}", file=sys.stderr)
            return 1
        try:
            df, _ = run_model(args.model, sc, None, progress=not args.quiet, options=options)  # stamped
        except Exception as exc:  # noqa: BLE001 - a model failure: report it, keep what was computed
            partial = getattr(exc, "partial", None)
            print(f"error: {args.model} failed: {exc}", file=sys.stderr)
            if partial is not None and len(partial):
                path, _ = trajectory.write(partial, out / "partial")
                print(f"the part computed before the failure is in {path}", file=sys.stderr)
            return 1
        traj_path, _ = trajectory.write(df, out)
    print(f"{args.model} {sc.name}: {len(df)} samples in {df.attrs['wall_time_s']:.2f} s -> {traj_path}")
    return 0


def _check_tables(sc) -> None:
    """The scenario's options tables each name a registered model, and each is valid for it (exit 2)."""
    from comparisons.core.registry import check_scenario

    check_scenario(sc, list(sc.model_tables))


def _stderr(msg: str) -> None:
    print(msg, file=sys.stderr)


def _entries(args: argparse.Namespace):
    from scenarios.suites import SuiteEntry, suite

    entries = []
    if args.suite:
        entries += suite(args.suite)
    entries += [SuiteEntry(name) for name in args.scenarios]
    if not entries:
        raise ScenarioError("validate: name scenarios or a --suite")
    return [e.load(tuple(args.set)) for e in entries]


def _cmd_validate(args: argparse.Namespace) -> int:
    from comparisons.core.registry import parse_model_list
    from comparisons.core.verdict import NOT_APPLICABLE, PASS
    from comparisons.outputs.report import write_reports
    from comparisons.runner import check_unique_names, validate_scenarios

    scenarios = _entries(args)  # validate every input before running anything
    check_unique_names(scenarios)
    models = parse_model_list(args.models)
    title = args.title or f"Cross-validation: {args.suite or ', '.join(args.scenarios)}"
    with output_folder(Path(args.out), log=_stderr) as out:  # writable and ours before any model runs
        results = validate_scenarios(
            scenarios,
            out,
            models=models,  # type: ignore[arg-type]
            use_cache=not args.no_cache,
            resume=not args.no_resume,
            recording=not args.no_recording,
            plots=not args.no_plots,
            progress=not args.quiet,
            workers=args.workers,
            scheduler=args.scheduler,
        )
        paths = write_reports(results, out, title)
    n_pass = sum(r.verdict == PASS for r in results)
    n_na = sum(r.verdict == NOT_APPLICABLE for r in results)
    what = "scenarios" if len(models) == 2 else f"scenario-model pairs (each model vs {models[0]})"
    if models[0] in models[1:]:
        what += f" ({models[0]} against itself: a determinism check, not a validation)"
    if results and n_na == len(results):
        print(f"no verdict: nothing applicable (every pair lacks a capability its scenario needs, named below); "
              f"report: {paths['html']}")  # fmt: skip
    else:
        print(f"{n_pass}/{len(results)} {what} pass" + (f", {n_na} not applicable" if n_na else "")
              + f"; report: {paths['html']}")  # fmt: skip
    for r in results:
        vs = "" if len(models) == 2 else f" vs {r.compared}"
        print(f"  {r.verdict.upper():14s} {r.name}{vs}  {r.worst_text()}")
    # success: every pair passes, or is declared not applicable (named above), and at least one was compared
    return 0 if n_pass and n_pass + n_na == len(results) else 1


def _cmd_compare(args: argparse.Namespace) -> int:
    import math

    from comparisons.core.align import AlignmentError, align, check_of_scenario
    from comparisons.core.identity import trajectory_digest
    from comparisons.core.schema_files import read_schema_trajectory
    from comparisons.core.verdict import PASS
    from comparisons.external import load_column_map, read_external
    from comparisons.judge import compare_frames
    from comparisons.outputs.report import write_reports
    from comparisons.rundir import save_result

    maps = {k: load_column_map(Path(m)) if m else None for k, m in (("a", args.map_a), ("b", args.map_b))}
    files = {k: Path(getattr(args, k)) for k in ("a", "b")}
    if args.scenario:
        sc = load(args.scenario, args.set)  # typed by the user: a library name or a file
    else:
        sc = _scenario_of_file(files, maps, args.set)
    native = {k: read_schema_trajectory(files[k], sc, k.upper()) for k in ("a", "b") if maps[k] is None}
    _check_tables(sc)
    for k, df in native.items():  # evidence of this scenario, its duration and grid, or refused
        try:
            check_of_scenario(df, sc, f"{k.upper()} ({getattr(args, k)})")
        except AlignmentError as exc:
            raise InputError(str(exc)) from exc
    frames = {k: native[k] if maps[k] is None else read_external(Path(getattr(args, k)), maps[k], sc) for k in "ab"}
    a, b = frames["a"], frames["b"]
    try:  # the two comparable with each other, before anything is written
        align(a, b, math.radians(sc.criteria.large_excursion_angle_deg), sc.criteria.large_excursion_channels)
    except AlignmentError as exc:
        raise InputError(str(exc)) from exc
    identities = tuple(_file_identity(frames[k], Path(getattr(args, k)), trajectory_digest) for k in "ab")
    with output_folder(Path(args.out), log=_stderr) as out:
        result = compare_frames(sc, a, b, out, recording=not args.no_recording, plots=not args.no_plots,
                                identities=identities)  # fmt: skip
        save_result(out, result)
        paths = write_reports([result], out, args.title or f"Comparison: {sc.name}")
    print(f"{result.verdict.upper()} {sc.name}: {result.worst_text()}; {paths['html']}")
    return 0 if result.verdict == PASS else 1


def _scenario_of_file(files: dict, maps: dict, overrides: Sequence[str]):
    """The scenario a stored trajectory records (the first file in the schema): its library name and the overrides
    it was run with (never a path: a scenario file is given with --scenario), then the command's --set."""
    from comparisons.core.schema_files import stored_attrs
    from scenarios import load_library

    key = next((k for k in ("a", "b") if maps[k] is None), None)
    if key is None:
        raise ScenarioError("compare: both files come through column maps: name their scenario with --scenario")
    attrs, path = stored_attrs(files[key]), files[key]
    name = attrs.get("scenario")
    if not name or not isinstance(name, str):
        raise ScenarioError(f"{path}: no scenario in the trajectory metadata (give --scenario NAME)")
    origin = ((attrs.get("xval_identity") or {}).get("scenario") or {}).get("origin") or attrs.get("origin")
    origin = origin if isinstance(origin, dict) else {}
    if origin and not origin.get("library"):
        raise ScenarioError(f"{path}: it was run from a scenario file, not the library: give that file with --scenario")
    recorded = [o for o in origin.get("overrides", []) if isinstance(o, str)]
    return load_library(name, [*recorded, *overrides], what=f"{path}: the scenario its metadata names,")


def _file_identity(df, path: Path, digest) -> dict:
    """What a compared file's trajectory records of the model that made it, and the file and data it came from."""
    recorded = (df.attrs.get("xval_identity") or {}).get("model")
    ident = dict(recorded) if isinstance(recorded, dict) else {"name": str(df.attrs.get("model", "?")), "code": None}
    ident.update({"from_file": str(path), "trajectory": digest(df)})
    return ident


def _cmd_gate(args: argparse.Namespace) -> int:
    from comparisons.core.gate import check_drift, failed, gate, refused, update_baselines

    check_drift(args.drift)
    metrics = Path(args.run) / "metrics.json"
    if not metrics.is_file():
        raise InputError(f"{metrics}: no metrics.json (run xval validate first)")
    if args.update:
        check_writable(Path(args.baseline), option="--baseline")  # no lock file: the folder is committed
        for p in update_baselines(metrics, Path(args.baseline)):
            print(f"wrote {p}")
        return 0
    findings = gate(metrics, Path(args.baseline), args.drift)
    mismatches = refused(findings)
    if mismatches:
        raise InputError("the run is not evidence of what the baselines are of: " + "; ".join(
            f"{f.scenario}: {f.message}" for f in mismatches))  # fmt: skip
    for f in findings:
        if f.status != "ok":
            print(f"{f.status.upper():10s} {f.scenario} {f.channel} {f.message}")
    bad = failed(findings)
    n_ok = sum(f.status == "ok" for f in findings)
    print(f"gate FAILED ({len(findings)} findings, {n_ok} ok)" if bad else f"gate passed ({n_ok} metrics within drift)")
    return 1 if bad else 0


def _pair(text: str) -> tuple[str, str]:
    from comparisons.core.registry import parse_model_list

    models = parse_model_list(text)
    if len(models) != 2:
        raise InputError(f"--models: exactly two models for a convergence study, got {text!r}")
    if models[0] == models[1]:
        raise InputError(f"--models: {text!r} names one model twice: a model's distance to itself converges to nothing")
    return models  # type: ignore[return-value]


def _cmd_converge(args: argparse.Namespace) -> int:
    from comparisons.core.registry import check_scenario
    from comparisons.studies.refinement_distance import refinement_distance

    check_scenario(load(args.scenario, args.set), _pair(args.models))
    with output_folder(Path(args.out), log=_stderr) as out:
        refinement_distance(args.scenario, out, tuple(args.set), models=_pair(args.models))
    print(f"convergence table: {Path(args.out) / 'convergence.md'}")
    return 0


def _cmd_converged(args: argparse.Namespace) -> int:
    from comparisons.core.executor import check_workers
    from comparisons.core.registry import check_scenario
    from comparisons.outputs.doc_tables import update_doc_section
    from comparisons.studies.converged import BEGIN, END, converged_study
    from scenarios.suites import suite

    check_workers(args.workers)
    models = _pair(args.models)
    for value, option in ((args.limit, "--limit"), (args.fraction, "--fraction")):
        if not (value > 0 and value < 1e3):
            raise InputError(f"{option}: a positive number, got {value!r}")
    entries = suite(args.suite)
    for e in entries:  # every input checked before anything runs
        check_scenario(e.load(tuple(args.set)), models)
    with output_folder(Path(args.out), log=_stderr) as out:
        rows = converged_study(
            [(e.name, (*e.overrides, *args.set)) for e in entries], out, models, args.limit, args.fraction,
            workers=args.workers, scheduler=args.scheduler, progress=not args.quiet, log=_stderr,
        )  # fmt: skip
        if args.doc:
            update_doc_section(Path(args.doc), BEGIN, END, (out / "converged.md").read_text().strip())
    passed = sum(r["verdict"] == "pass" for r in rows)
    print(f"{passed} of {len(rows)} scenario channels within {args.limit:g}; {Path(args.out) / 'converged.md'}")
    return 0 if passed == len(rows) else 1


def _cmd_paper(args: argparse.Namespace) -> int:
    from comparisons.core.executor import check_workers
    from comparisons.studies.paper import write_paper_pages

    check_workers(args.workers)  # before any work
    if not Path(args.run).is_dir():
        raise InputError(f"{args.run}: not a folder (give the --out folder of xval validate)")
    try:
        with output_folder(Path(args.run), option="run folder", log=_stderr) as run:
            paths = write_paper_pages(
                run, Path(args.doc) if args.doc else None, args.switches, args.choices, args.readings,
                workers=args.workers, scheduler=args.scheduler, progress=not args.quiet,
            )  # fmt: skip
    except (FileNotFoundError, ValueError) as exc:
        raise InputError(str(exc)) from exc
    print(
        "; ".join(f"{k}: {v}" for k, v in paths.items())  # figure pages, claims table, studies
        + (f"; updated {args.doc}" if args.doc else "")
    )
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from comparisons.studies.stability_map import write_maps
    from comparisons.studies.sweep import load_spec, run_sweep

    spec = load_spec(args.spec)
    with output_folder(Path(args.out), log=_stderr) as out:
        table = run_sweep(spec, out, workers=args.workers, scheduler=args.scheduler,
                          progress=not args.quiet)  # fmt: skip
        paths = write_maps(spec, table, out)
    n_failed = int((table.status != "ok").sum()) if len(table) else 0
    print(f"{len(table)} cases ({n_failed} failed) -> {Path(args.out) / 'results'}; map: {paths['html']}")
    return 0


def _cmd_certify(args: argparse.Namespace) -> int:
    from comparisons.core.registry import check_scenario
    from comparisons.runner import check_unique_names
    from comparisons.studies.certify import CONFORMS, certify, resolve_suites

    if args.trajectories or args.map:
        from comparisons.external import load_column_map

        if args.map and load_column_map(Path(args.map)).model != args.model:
            raise InputError(f"--map {args.map}: its model is {load_column_map(Path(args.map)).model!r}, not "
                             f"{args.model!r}")  # fmt: skip
        _register_external(args)
    get_model(args.model)
    get_model(args.reference)
    if args.model == args.reference:
        raise InputError(f"certify: {args.model} against itself certifies nothing; give --reference another model")
    given = [x.strip() for x in args.suites.split(",")] if args.suites is not None else []
    if args.suites is not None and not any(given):
        raise InputError("--suites: no suite named (e.g. --suites analytic,paper; xval suites lists them)")
    specs = tuple(x for x in given if x) + tuple(args.suite)
    if not specs:
        from comparisons.studies.certify import DEFAULT_SUITES

        specs = DEFAULT_SUITES
    for s in resolve_suites(specs, option="--suites" if args.suites is not None else "--suite"):
        scenarios = s.scenarios(tuple(args.set))  # every input checked before anything runs
        check_unique_names(scenarios)
        for sc in scenarios:
            check_scenario(sc, [args.model, args.reference])
    with output_folder(Path(args.out), log=_stderr) as out:
        doc = certify(args.model, out, suites=specs, reference=args.reference, overrides=tuple(args.set),
                      resume=not args.no_resume, plots=not args.no_plots, progress=not args.quiet)  # fmt: skip
    s = doc["summary"]
    print(f"{args.model}: {doc['outcome']} ({s['passed']} passed, {s['failed']} failed, {s['incomplete']} incomplete, "
          f"{s['errors']} errors, {s['not_applicable']} not applicable): {doc['outcome_reason']}; "
          f"{Path(args.out) / 'conformance.md'}")  # fmt: skip
    return 0 if doc["outcome"] == CONFORMS else 1


def _cmd_verify(args: argparse.Namespace) -> int:
    from comparisons.studies.verify import rerun, verify_folder, write_verification

    if args.rerun and not args.out:
        raise InputError("verify --rerun: give --out DIR for the rerun (nothing is written into the reviewed folder)")
    if args.out and Path(args.out).resolve() == Path(args.run).resolve():
        raise InputError("verify --out: another folder than the one under review")
    if args.trajectories or args.map:
        _register_external(args)
    v = verify_folder(Path(args.run))
    if args.out:
        with output_folder(Path(args.out), log=_stderr) as out:
            if args.rerun:
                v.rerun = rerun(v, out, log=_stderr if not args.quiet else (lambda _m: None), progress=False)
            paths = write_verification(v, out)
    print(f"verify {args.run}: a {v.kind} folder, {len(v.cases)} results")
    for p in v.parts.values():
        first = p.changes[0] if p.changes else f"{p.checked} checked"
        more = f" (and {len(p.changes) - 1} more)" if len(p.changes) > 1 else ""
        print(f"  {p.name:13s} {'holds' if p.holds else 'CHANGED':8s} {first}{more}")
    if v.rerun is not None:
        r = v.rerun
        print(f"  rerun         {len(r['cases']) - r['differ']} of {len(r['cases'])} verdicts identical ({r['out']})")
    print(v.verdict + (f"; {paths['markdown']}" if args.out else ""))
    return 0 if v.verdicts_hold else 1


def _register_external(args: argparse.Namespace) -> None:
    """``--trajectories FOLDER --map MAP``: register the external tool's folder as a model for this run."""
    from comparisons.core import registry
    from comparisons.external import ExternalModelSpec, load_column_map

    if not (args.trajectories and args.map):
        raise InputError("--trajectories FOLDER and --map MAP.toml go together (external trajectories)")
    cmap = load_column_map(Path(args.map))
    if not Path(args.trajectories).is_dir():
        raise InputError(f"--trajectories {args.trajectories}: not a folder")
    registry.register(ExternalModelSpec(Path(args.trajectories), cmap).spec())


def _cmd_models(args: argparse.Namespace) -> int:
    from comparisons.core.registry import get, model_names

    for name in model_names():
        spec = get(name)
        print(f"{name:12s} {spec.version:10s} {spec.description}")
        (print(f"{'':12s} capabilities (default options): {', '.join(sorted(spec.default_capabilities()))}"),)
    return 0


def _cmd_suites(args: argparse.Namespace) -> int:
    from scenarios.suites import describe, suite, suite_names

    for name in suite_names():
        print(f"{name:10s} {len(suite(name)):3d} scenarios  {describe(name)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="xval", description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("list", help="list the built-in scenarios")
    p.add_argument("--tag", help="only scenarios with this tag (paper, analytic, fig3, ...)")
    p.set_defaults(func=_cmd_list)

    def add_parallel(p: argparse.ArgumentParser, task: str = "model run") -> None:
        p.add_argument("--workers", type=int, default=None,
                       help=f"local Dask worker processes, one task per {task} (0: serial, here; at most 4 per core; "
                       f"default: ${WORKERS_ENV} if set, else one per core)")  # fmt: skip
        p.add_argument("--scheduler", help="address of an existing Dask scheduler (tcp://HOST:PORT; it must greet "
                       "within 10 s)")  # fmt: skip

    def add_set(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--set",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help="override a scenario key (dotted; booms.*.key for every boom), validated like the file",
        )

    p = sub.add_parser("show", help="print a validated scenario")
    p.add_argument("scenario", help="library name or path to a .toml file")
    add_set(p)
    p.set_defaults(func=_cmd_show)

    p = sub.add_parser("run", help="run one model on one scenario and write its trajectory")
    p.add_argument("scenario", help="library name or path to a .toml file")
    p.add_argument("--model", default=DEFAULT_PAIR[0], help="a registered model (xval models)")
    p.add_argument("--out", required=True, help="output folder (trajectory.parquet, meta.json)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_set(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("certify", help="conformance of one model against the reference on the standard suites")
    p.add_argument("model", help="a registered model (xval models)")
    p.add_argument("--out", required=True)
    p.add_argument("--suites", default=None,
                   help="comma-separated suites: built-in names (xval suites) or paths to your own (a folder of "
                   "scenario files, a scenario file, a suite file); default analytic,paper,capabilities")  # fmt: skip
    p.add_argument("--suite", action="append", default=[], metavar="NAME_OR_PATH",
                   help="one more suite (repeatable), e.g. your own folder of scenario files")  # fmt: skip
    p.add_argument("--no-resume", action="store_true", help="judge every scenario again (no stored result reused)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots (the verdicts are the same)")
    p.add_argument("--reference", default=DEFAULT_PAIR[0], help="the model to compare with (default reference)")
    p.add_argument(
        "--trajectories",
        help="a folder of another tool's files, one per scenario NAME (.csv, .parquet, "
        ".mat, .npz, .aem, .xml; with --map)",
    )
    p.add_argument("--map", help="the column map (TOML) of those files: docs/external/column-maps.md")
    p.add_argument("--quiet", action="store_true")
    add_set(p)
    p.set_defaults(func=_cmd_certify)

    p = sub.add_parser("verify", help="does a certificate or validation folder still hold for the installed code?")
    p.add_argument("run", help="the --out folder of xval certify or xval validate")
    p.add_argument("--rerun", action="store_true", help="judge every scenario again here and compare the verdicts")
    p.add_argument("--out", help="folder for verify.md / verify.json and the rerun (never the folder under review)")
    p.add_argument("--trajectories", help="the external trajectories a certificate was made from (with --map)")
    p.add_argument("--map", help="their column map (TOML)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_verify)

    p = sub.add_parser("models", help="list the registered models and their capabilities")
    p.set_defaults(func=_cmd_models)

    p = sub.add_parser("suites", help="list the named suites")
    p.set_defaults(func=_cmd_suites)

    p = sub.add_parser("validate", help="run the models, compare each with the first, judge, report")
    p.add_argument("scenarios", nargs="*", help="library names or .toml paths")
    p.add_argument("--suite", help="a named suite (xval suites)")
    p.add_argument("--out", required=True)
    p.add_argument("--models", default=",".join(DEFAULT_PAIR),
                   help="registered models, the first the reference: A,B[,C...] (errors are B - A; default "
                   f"{','.join(DEFAULT_PAIR)})")  # fmt: skip
    p.add_argument("--title")
    p.add_argument("--no-cache", action="store_true", help="rerun models even if a cached trajectory matches")
    p.add_argument("--no-resume", action="store_true", help="redo scenarios finished in an earlier run")
    p.add_argument("--no-recording", action="store_true", help="skip the .rrd recordings")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots (the verdicts are the same)")
    p.add_argument("--quiet", action="store_true")
    add_parallel(p)
    add_set(p)
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("compare", help="compare two stored trajectories (schema Parquet, or CSV/Parquet with a map)")
    p.add_argument("a", help="the reference trajectory")
    p.add_argument("b", help="the compared trajectory")
    p.add_argument("--map-a", help="column map (TOML) of another tool's file A: docs/external/column-maps.md")
    p.add_argument("--map-b", help="column map (TOML) of another tool's file B: docs/external/column-maps.md")
    p.add_argument("--scenario", help="the scenario the trajectories ran (needed when no file carries it)")
    p.add_argument("--out", required=True)
    p.add_argument("--title")
    p.add_argument("--no-recording", action="store_true")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    add_set(p)
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser("gate", help="check a validate run against baselines")
    p.add_argument("run", help="the validate output folder")
    p.add_argument("--baseline", required=True, help="folder of NAME.json baselines")
    p.add_argument("--update", action="store_true", help="rewrite the baselines from this run")
    p.add_argument("--drift", type=float, default=0.10, help="allowed relative worsening (default 0.10)")
    p.set_defaults(func=_cmd_gate)

    p = sub.add_parser("paper", help="paper-style figure pages and the claims table from a validate run")
    p.add_argument("run", help="output folder of xval validate --suite paper")
    p.add_argument("--doc", help="markdown file whose generated claims table to replace (docs/paper-reproduction.md)")
    p.add_argument("--switches", action="store_true", help="also run the parameter study of conclusion 3")
    p.add_argument("--choices", action="store_true", help="also rerun with alternatives to the open choices")
    p.add_argument(
        "--readings", action="store_true", help="also run the readings study (reference model; needs no stored run)"
    )
    add_parallel(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_paper)

    p = sub.add_parser("sweep", help="parametric sweep on Dask with stability maps")
    p.add_argument("spec", help="sweep spec TOML (or the name of one in scenarios/sweeps/)")
    p.add_argument("--out", required=True)
    add_parallel(p, task="case")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("converge", help="distance between two models as each is refined")
    p.add_argument("scenario")
    p.add_argument(
        "--models", default=",".join(DEFAULT_PAIR), help=f"the two models (default {','.join(DEFAULT_PAIR)})"
    )
    p.add_argument("--out", required=True)
    add_set(p)
    p.set_defaults(func=_cmd_converge)

    p = sub.add_parser(
        "converged", help="whole histories of two models, each at its finest settings (the paper-converged table)"
    )
    p.add_argument("--suite", default="paper-converged", help="the scenarios (default paper-converged)")
    p.add_argument(
        "--models", default=",".join(DEFAULT_PAIR), help=f"the two models (default {','.join(DEFAULT_PAIR)})"
    )
    p.add_argument("--out", required=True)
    p.add_argument("--limit", type=float, default=0.02, help="normalized distance limit per channel (0.02)")
    p.add_argument("--fraction", type=float, default=0.25, help="own change below fraction x limit: converged")
    p.add_argument("--doc", help="markdown file whose generated converged table to replace")
    p.add_argument("--quiet", action="store_true")
    add_parallel(p)
    add_set(p)
    p.set_defaults(func=_cmd_converged)
    return parser


#: options and arguments that name a file or folder: an empty one would be the current folder (argparse dest ->
#: what the message calls it)
PATH_OPTIONS = {"out": "--out", "baseline": "--baseline", "trajectories": "--trajectories", "map": "--map",
                "map_a": "--map-a", "map_b": "--map-b", "doc": "--doc", "run": "the run folder",
                "spec": "the sweep spec", "a": "the trajectory A", "b": "the trajectory B",
                "scenario": "the scenario"}  # fmt: skip


def _check_argv(argv: Sequence[str]) -> None:
    """Every argument is text xval can write back (UTF-8): a byte that is not UTF-8 (``--title $'T\\xff'``) arrives as
    a surrogate escape, which no report, lock file or message could encode. InputError naming it, before anything
    is created."""
    import os

    from scenarios.tables import show_value

    for k, arg in enumerate(argv):
        try:
            arg.encode("utf-8")
        except UnicodeEncodeError:
            try:
                shown = show_value(os.fsencode(arg))
            except UnicodeError:
                shown = show_value(arg)
            if arg.startswith("-"):
                where = arg.split("=", 1)[0] if arg.startswith("--") else "an option"
            elif k and argv[k - 1].startswith("-"):
                where = argv[k - 1].split("=", 1)[0]
            else:
                where = f"argument {k + 1}"
            where = where if where.isascii() and where.isprintable() and len(where) < 40 else f"argument {k + 1}"
            message = f"{where}: {shown} is not UTF-8 text (argument {k + 1}); xval takes UTF-8 arguments"
            raise InputError(message) from None


def _check_options(args: argparse.Namespace) -> None:
    """Before any command runs: no empty path, a worker count within its bounds, a scheduler that is one."""
    from comparisons.core.executor import check_scheduler, check_workers

    for dest, name in PATH_OPTIONS.items():
        value = getattr(args, dest, None)
        if isinstance(value, str) and not value.strip():
            raise InputError(f"{name}: an empty path (give a folder or file; '.' for the current folder)")
    check_workers(getattr(args, "workers", None))
    check_scheduler(getattr(args, "scheduler", None))


def main(argv: Sequence[str] | None = None) -> int:
    from comparisons.core.identity import set_command

    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        _check_argv(argv)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    parser = build_parser()
    args = parser.parse_args(argv)
    set_command(["xval", *argv])
    previous = _install_sigterm()
    try:
        if getattr(args, "workers", 0) is None:  # the command takes --workers and none was given
            args.workers = default_workers()
        _check_options(args)
        return args.func(args)
    except (ScenarioError, InputError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into head and closed
        return 0
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM (comparisons.core.errors.Terminated)
        code = interrupt_exit_code(exc)
        print(f"{'terminated' if code == 143 else 'interrupted'}: {RESUME_HINT}", file=sys.stderr)
        return code
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _install_sigterm():
    """SIGTERM raises Terminated in the main thread, so writers clean up and the run exits 143 (only possible
    from the main thread; elsewhere, e.g. a test's worker thread, the default action stays)."""
    try:
        return signal.signal(signal.SIGTERM, raise_terminated)
    except ValueError:
        return None


if __name__ == "__main__":
    sys.exit(main())
