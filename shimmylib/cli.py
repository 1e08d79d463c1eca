"""The ``shimmylib`` command: ``shimmylib report GEAR.toml --out DIR``.

``report`` reads a gear description file (:func:`shimmylib.gear.load_gear`),
studies it with each of its tyre models (:func:`shimmylib.gear_study.study`),
printing which model and which part it is at and the time so far, and writes
the figures, the CSV tables and one self-contained HTML page into ``DIR``
(:func:`shimmylib.report.write_report`).

Exit codes: 0 when the report was written (even if a part failed for a model:
the page says which and why), 1 when any part failed and ``--strict`` was
given, 2 for a bad command line or a gear file that cannot be read.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

__all__ = ["main"]


def _grid(text: str) -> tuple[int, int]:
    try:
        parts = [int(v) for v in text.lower().replace("x", ",").split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a grid such as 25x25") from None
    if len(parts) == 1:
        parts = parts * 2
    if len(parts) != 2 or min(parts) < 3:
        raise argparse.ArgumentTypeError(f"{text!r}: a grid is two integers >= 3, e.g. 25x25")
    return parts[0], parts[1]


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="shimmylib", description="Shimmy analysis of a wheel suspension (shimmylib)."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser(
        "report",
        help="study a gear file and write figures, CSV tables and an HTML page",
        description="Study a gear description file (TOML; see data/gears/thesis.toml) with "
        "each of its tyre models and write figures (PNG, SVG), one CSV per table and a "
        "self-contained report.html into DIR.",
    )
    rep.add_argument("gear", type=Path, help="the gear description file (TOML)")
    rep.add_argument("--out", "-o", type=Path, required=True, help="output folder (created)")
    rep.add_argument(
        "--models", help="comma-separated tyre models, overriding the file's tyre_models"
    )
    rep.add_argument(
        "--grid", type=_grid, default=(25, 25), help="eigenvalue grid of the maps (25x25)"
    )
    rep.add_argument("--ntst", type=int, default=20, help="collocation intervals of cycles (20)")
    rep.add_argument(
        "--max-points", type=int, default=250, help="points per cycle branch and direction (250)"
    )
    rep.add_argument(
        "--time-limit", type=float, default=120.0, help="wall time per cycle branch, s (120)"
    )
    rep.add_argument("--quiet", "-q", action="store_true", help="no progress messages")
    rep.add_argument(
        "--strict", action="store_true", help="exit with 1 if any part failed for any model"
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (see the module docstring).

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after the program name; default ``sys.argv[1:]``.
    """
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits on --help and on errors; return its code
        return int(exc.code or 0)
    import matplotlib

    matplotlib.use("Agg")  # a command-line run never opens a window

    from .gear import load_gear
    from .gear_study import study
    from .parameters import ParameterError
    from .report import write_report

    def say(message: str) -> None:
        if not args.quiet:
            print(message, flush=True)

    t0 = time.perf_counter()
    try:
        gear = load_gear(args.gear)
    except (FileNotFoundError, ParameterError) as exc:
        print(f"shimmylib report: {exc}", file=sys.stderr)
        return 2
    models = None
    if args.models:
        models = [m.strip() for m in args.models.split(",") if m.strip()]
        from .models import TYRE_MODELS

        bad = [m for m in models if m not in TYRE_MODELS]
        if bad:
            print(
                f"shimmylib report: --models: unknown tyre model(s) {', '.join(bad)}; "
                f"the tyre models are {', '.join(TYRE_MODELS)}",
                file=sys.stderr,
            )
            return 2
    say(f"shimmylib report: {gear.name} ({args.gear})")
    result = study(
        gear,
        tyre_models=models,
        grid=args.grid,
        ntst=args.ntst,
        max_points=args.max_points,
        time_limit=args.time_limit,
        progress=say,
    )
    say(f"[{time.perf_counter() - t0:7.1f} s] writing the report into {args.out} ...")
    files = write_report(result, args.out)
    failed = [(tm, p.key, p.reason) for tm, ms in result.models.items() for p in ms.failed]
    say(f"[{time.perf_counter() - t0:7.1f} s] wrote {len(files)} files; open {files[-1]}")
    for tm, key, reason in failed:
        print(f"shimmylib report: {tm}: {key} failed: {reason}", file=sys.stderr)
    return 1 if failed and args.strict else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
