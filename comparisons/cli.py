"""The ``xval`` command line.

    xval list                                   the built-in scenario library
    xval show SCENARIO [--set k=v ...]          the validated scenario, as the models see it
    xval run SCENARIO --model reference --out DIR [--set k=v ...]

Exit codes: 0 success, 1 a model failed, 2 bad input (unknown scenario, bad key or value).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from scenarios import ScenarioError, list_library, load

MODELS = ("reference", "exudyn")


def _simulator(model: str):
    """Import a model lazily: exudyn is an optional, heavy dependency."""
    if model == "reference":
        from reference_model import simulate
    elif model == "exudyn":
        from exudyn_model import simulate  # type: ignore[attr-defined]
    else:  # argparse restricts the choices
        raise ValueError(model)
    return simulate


def _cmd_list(args: argparse.Namespace) -> int:
    scenarios = list_library()
    width = max(len(s.name) for s in scenarios)
    for sc in scenarios:
        if args.tag and args.tag not in sc.tags:
            continue
        print(f"{sc.name:<{width}}  {sc.title}  [{sc.source}]")
    return 0


def _cmd_show(args: argparse.Namespace) -> int:
    sc = load(args.scenario, args.set)
    print(json.dumps(sc.raw, indent=2, sort_keys=True))
    print(f"# duration {sc.output.duration_s:.1f} s, {len(sc.times_s())} output samples, hash {sc.content_hash[:12]}")
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from scenarios import trajectory

    sc = load(args.scenario, args.set)
    simulate = _simulator(args.model)
    try:
        df = simulate(sc, progress=not args.quiet)
    except Exception as exc:  # a model failure: report it, keep what was computed
        partial = getattr(exc, "partial", None)
        print(f"error: {exc}", file=sys.stderr)
        if partial is not None and len(partial):
            path, _ = trajectory.write(partial, Path(args.out) / "partial")
            print(f"the part computed before the failure is in {path}", file=sys.stderr)
        return 1
    traj_path, meta_path = trajectory.write(df, Path(args.out))
    print(f"{args.model} {sc.name}: {len(df)} samples in {df.attrs['wall_time_s']:.2f} s -> {traj_path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="xval", description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("list", help="list the built-in scenarios")
    p.add_argument("--tag", help="only scenarios with this tag (paper, analytic, fig3, ...)")
    p.set_defaults(func=_cmd_list)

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
    p.add_argument("--model", choices=MODELS, default="reference")
    p.add_argument("--out", required=True, help="output folder (trajectory.parquet, meta.json)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_set(p)
    p.set_defaults(func=_cmd_run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into head and closed
        return 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
