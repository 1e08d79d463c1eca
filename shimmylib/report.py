"""Write a :class:`~shimmylib.gear_study.GearStudy` to a folder: figures, CSV tables, one HTML page.

:func:`write_report` writes, into one folder,

* per tyre model the figures ``<model>_map_e_V``, ``<model>_map_e_F_z`` (the
  stability maps, unstable regions shaded) and ``<model>_cycles`` (limit-cycle
  amplitude and frequency against the trail), each as PNG and SVG;
* the tables as CSV, one file per table, all models in one file with a
  ``model`` column (:data:`TABLES`); numbers at full precision;
* ``report.html``: one self-contained page (figures embedded as base64 PNG,
  its style inline, no scripts, no links outside itself) that says what was
  computed, how long each part took, and, for a part that failed, why.

The study is SI; here, and only here, values become km/h, kN, degrees and Hz.
Figures are drawn on :class:`matplotlib.figure.Figure` objects with the Agg
canvas, so no GUI backend and no pyplot state is involved.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import io
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .gear import STUDY_PARAMETERS
from .gear_study import GearStudy, ModelStudy
from .parameters import load_parameters
from .plotting.bifurcation import plot_branch

__all__ = ["FIGURES", "TABLES", "write_report"]

#: CSV files written: name -> what it holds
TABLES: dict[str, str] = {
    "modes": "the linearised modes at the nominal point",
    "critical_speed": "the critical speed (lowest Hopf point along V) at the nominal e and F_z",
    "hopf_points": "every Hopf (H) and divergence (BP, LP) point along e, V and F_z through the "
    "nominal point",
    "margins": "the nearest Hopf and divergence point along each parameter, signed, and whether "
    "the nominal point is stable",
    "map_special_points": "special points of the stability maps (GH, BT, ZH, turning points)",
    "limit_cycles": "limit-cycle amplitude and frequency along e at the nominal speed",
    "cycle_folds": "folds of cycles (LPC) along e",
    "bistable_ranges": "trail ranges where a stable cycle coexists with stable straight running",
    "timings": "status and wall time of every part of the study",
}
#: figures written per model (PNG and SVG): name -> what it shows
FIGURES: dict[str, str] = {
    "map_e_V": "stability map in trail and speed",
    "map_e_F_z": "stability map in trail and load",
    "cycles": "limit-cycle amplitude and frequency against the trail",
}

_DEG = 180.0 / math.pi


def _unit(name: str) -> tuple[str, float]:
    unit, scale, _ = STUDY_PARAMETERS[name]
    return unit, scale


def _axis_label(name: str) -> str:
    unit, _ = _unit(name)
    return f"{name} ({unit})"


# ----------------------------------------------------------------------------- tables
def _tables(result: GearStudy) -> dict[str, pd.DataFrame]:
    """Every table of the report, in display units."""
    rows: dict[str, list[dict]] = {k: [] for k in TABLES}
    nominal = result.gear.nominal
    for tm, ms in result.models.items():
        p = ms["modes"]
        if p.ok:
            for i, r in p.result.iterrows():
                rows["modes"].append(
                    {
                        "model": tm,
                        "mode": i,
                        "name": r["name"],
                        "kind": r["kind"],
                        "frequency_Hz": r["frequency_Hz"],
                        "damping_ratio": r["damping_ratio"],
                        "eigenvalue_real": r["eigenvalue"].real,
                        "eigenvalue_imag": r["eigenvalue"].imag,
                        "stable": r["stable"],
                    }
                )
        c = ms["critical_speed"]
        crit = {
            "model": tm,
            "status": c.status,
            "e_m": nominal["e"],
            "F_z_kN": 1e-3 * nominal["F_z"],
            "critical_speed_kmh": np.nan,
            "frequency_Hz": np.nan,
            "l1": np.nan,
            "all_hopf_speeds_kmh": "",
            "reason": c.reason,
        }
        if c.ok:
            crit.update(
                critical_speed_kmh=3.6 * c.result["V"],
                frequency_Hz=c.result["omega"] / (2 * math.pi),
                l1=c.result["l1"],
                all_hopf_speeds_kmh=" ".join(f"{3.6 * v!r}" for v in c.result["all"]),
            )
        rows["critical_speed"].append(crit)
        m = ms["margins"]
        if m.ok:
            for _, r in m.result["points"].iterrows():
                unit, scale = _unit(r["parameter"])
                rows["hopf_points"].append(
                    {
                        "model": tm,
                        "parameter": r["parameter"],
                        "kind": r["kind"],
                        "value": scale * r["value"],
                        "unit": unit,
                        "frequency_Hz": r["omega"] / (2 * math.pi),
                        "l1": r["l1"],
                    }
                )
            for _, r in m.result["table"].iterrows():
                unit, scale = _unit(r["parameter"])
                rows["margins"].append(
                    {
                        "model": tm,
                        "parameter": r["parameter"],
                        "unit": unit,
                        "nominal": scale * r["nominal"],
                        "nearest_hopf": scale * r["nearest_hopf"],
                        "hopf_margin": scale * r["hopf_margin"],
                        "nearest_divergence": scale * r["nearest_divergence"],
                        "divergence_margin": scale * r["divergence_margin"],
                        "nominal_stable": m.result["stable"],
                    }
                )
        for key in ("map_e_V", "map_e_F_z"):
            s = ms[key]
            if s.ok:
                a, b = s.result.names
                ua, sa = _unit(a)
                ub, sb = _unit(b)
                for _, r in s.result.special.iterrows():
                    rows["map_special_points"].append(
                        {
                            "model": tm,
                            "map": key,
                            "kind": r["kind"],
                            "curve": r["curve"],
                            "e": sa * r[a],
                            "e_unit": ua,
                            "other": b,
                            "value": sb * r[b],
                            "unit": ub,
                            "frequency_Hz": r["omega"] / (2 * math.pi),
                        }
                    )
        lc = ms["limit_cycles"]
        if lc.ok:
            res = lc.result
            complete = {k: br.complete for k, br in enumerate(res["branches"])}
            for _, r in res["table"].iterrows():
                rows["limit_cycles"].append(
                    {
                        "model": tm,
                        "branch": int(r["branch"]),
                        "e_m": r["e"],
                        "psi_deg": r["psi_deg"],
                        "frequency_Hz": r["frequency_hz"],
                        "period_s": r["period"],
                        "stable": bool(r["stable"]),
                        "branch_complete": complete[int(r["branch"])],
                    }
                )
            for _, r in res["folds"].iterrows():
                rows["cycle_folds"].append(
                    {
                        "model": tm,
                        "branch": int(r["branch"]),
                        "e_m": r["e"],
                        "psi_deg": r["psi_deg"],
                        "frequency_Hz": r["frequency_hz"],
                    }
                )
            for _, r in res["bistable"].iterrows():
                rows["bistable_ranges"].append(
                    {
                        "model": tm,
                        "branch": int(r["branch"]),
                        "e_from_m": r["e_from"],
                        "from": r["from"],
                        "e_to_m": r["e_to"],
                        "to": r["to"],
                    }
                )
    columns = {
        "modes": [
            "model",
            "mode",
            "name",
            "kind",
            "frequency_Hz",
            "damping_ratio",
            "eigenvalue_real",
            "eigenvalue_imag",
            "stable",
        ],
        "critical_speed": [
            "model",
            "status",
            "e_m",
            "F_z_kN",
            "critical_speed_kmh",
            "frequency_Hz",
            "l1",
            "all_hopf_speeds_kmh",
            "reason",
        ],
        "hopf_points": ["model", "parameter", "kind", "value", "unit", "frequency_Hz", "l1"],
        "margins": [
            "model",
            "parameter",
            "unit",
            "nominal",
            "nearest_hopf",
            "hopf_margin",
            "nearest_divergence",
            "divergence_margin",
            "nominal_stable",
        ],
        "map_special_points": [
            "model",
            "map",
            "kind",
            "curve",
            "e",
            "e_unit",
            "other",
            "value",
            "unit",
            "frequency_Hz",
        ],
        "limit_cycles": [
            "model",
            "branch",
            "e_m",
            "psi_deg",
            "frequency_Hz",
            "period_s",
            "stable",
            "branch_complete",
        ],
        "cycle_folds": ["model", "branch", "e_m", "psi_deg", "frequency_Hz"],
        "bistable_ranges": ["model", "branch", "e_from_m", "from", "e_to_m", "to"],
    }
    out = {k: pd.DataFrame(v, columns=columns[k]) for k, v in rows.items() if k != "timings"}
    out["timings"] = result.timings()
    return out


# ----------------------------------------------------------------------------- figures
def _figure() -> Figure:
    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _map_figure(result: GearStudy, tm: str, key: str) -> Figure:
    smap = result[tm][key].result
    a, b = smap.names
    _, sa = _unit(a)
    _, sb = _unit(b)
    fig = _figure()
    ax = fig.add_subplot()
    smap.plot(ax, xscale=sa, yscale=sb, xlabel=_axis_label(a), ylabel=_axis_label(b))
    nom = result.gear.nominal
    ax.plot(sa * nom[a], sb * nom[b], "x", color="tab:red", ms=9, mew=2, label="nominal point")
    ax.plot([], [], "s", color="0.8", label="unstable (eigenvalue grid)")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{tm}: stability of straight running in ({a}, {b})", fontsize=10)
    return fig


def _cycles_figure(result: GearStudy, tm: str) -> Figure:
    ms = result[tm]
    res = ms["limit_cycles"].result
    fig = Figure(figsize=(6.4, 6.0), layout="constrained")
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for lo, hi in zip(res["bistable"]["e_from"], res["bistable"]["e_to"], strict=True):
        for ax in (ax1, ax2):
            ax.axvspan(lo, hi, color="tab:orange", alpha=0.2, lw=0)
    if ms["margins"].ok:
        eq = ms["margins"].result["table"]
        eq = eq[eq.parameter == "e"]
        if len(eq):
            plot_branch(
                eq["branch"].iloc[0],
                "e",
                "psi",
                ax=ax1,
                yscale=_DEG,
                color="0.4",
                label="straight running",
            )
    for k, br in enumerate(res["branches"]):
        color = f"C{k}" if br.complete else "tab:red"
        label = f"branch {k}" + ("" if br.complete else " (incomplete)")
        plot_branch(br, "e", amplitude_of="psi", ax=ax1, yscale=_DEG, color=color, label=label)
        plot_branch(
            br,
            "e",
            lambda df: 1.0 / df["period"].to_numpy(),
            ax=ax2,
            color=color,
            kinds=("LPC", "PD", "NS"),
        )
    nom = result.gear.nominal["e"]
    for ax in (ax1, ax2):
        ax.axvline(nom, color="tab:red", ls=":", lw=1)
        ax.set_xlim(result.gear.ranges["e"])
    ax1.set_xlabel("")
    ax1.set_ylabel("psi amplitude (deg)")
    ax2.set_ylabel("frequency (Hz)")
    ax2.set_xlabel("e (m)")
    ax1.plot([], [], "k-", label="stable")
    ax1.plot([], [], "k--", label="unstable")
    if len(res["bistable"]):
        ax1.axvspan(np.nan, np.nan, color="tab:orange", alpha=0.2, label="bistable")
    ax1.legend(loc="best", fontsize=8)
    V = 3.6 * result.gear.nominal["V"]
    ax1.set_title(f"{tm}: limit cycles along e at V = {V:g} km/h (o: fold LPC)", fontsize=10)
    return fig


def _save(fig: Figure, folder: Path, stem: str) -> tuple[list[Path], str]:
    """PNG and SVG files, and the PNG as a base64 string for the page."""
    files = []
    for ext in ("png", "svg"):
        path = folder / f"{stem}.{ext}"
        fig.savefig(path, dpi=110 if ext == "png" else None)
        files.append(path)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return files, base64.b64encode(buf.getvalue()).decode("ascii")


# ----------------------------------------------------------------------------- HTML
_STYLE = """
body { font-family: sans-serif; max-width: 70em; margin: 1em auto; padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; }
th { background: #eee; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.ok { color: #175; } .incomplete { color: #a60; } .failed { color: #b00; font-weight: bold; }
.skipped { color: #777; }
.reason { background: #fee; border-left: 4px solid #b00; padding: 0.3em 0.6em; }
.note { background: #ffd; border-left: 4px solid #a60; padding: 0.3em 0.6em; font-size: 0.9em; }
img { max-width: 100%; }
"""


def _e(x) -> str:
    return html.escape(str(x))


def _fmt(v, digits: int = 4) -> str:
    if isinstance(v, bool | np.bool_):
        return "yes" if v else "no"
    if isinstance(v, float | np.floating):
        return "&ndash;" if not np.isfinite(v) else f"{v:.{digits}g}"
    return _e(v)


def _html_table(df: pd.DataFrame, digits: int = 4) -> str:
    if df.empty:
        return "<p><em>none</em></p>"
    head = "".join(f"<th>{_e(c)}</th>" for c in df.columns)
    body = []
    for _, r in df.iterrows():
        cells = []
        for v in r:
            num = isinstance(v, float | np.floating | int | np.integer) and not isinstance(v, bool)
            cells.append(
                f'<td class="num">{_fmt(v, digits)}</td>' if num else f"<td>{_fmt(v, digits)}</td>"
            )
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def _status(part) -> str:
    return f'<span class="{_e(part.status)}">{_e(part.status)}</span>'


def _part_block(part, inner: Callable[[], str]) -> str:
    """A part's section: its result, or the reason it has none; its notes."""
    out = [f"<h3>{_e(part.title)} <small>({_status(part)}, {part.seconds:.1f} s)</small></h3>"]
    if part.status == "failed":
        out.append(f'<p class="reason">Not computed: {_e(part.reason)}</p>')
    elif part.status == "skipped":
        out.append(f"<p><em>Skipped: {_e(part.reason)}</em></p>")
    else:
        if part.status == "incomplete":
            out.append(f'<p class="note">Incomplete: {_e(part.reason)}</p>')
        out.append(inner())
    notes = [n for n in part.notes if part.status != "incomplete" or part.reason not in n]
    if notes:
        out.append(
            '<div class="note">Warnings while it ran:<ul>'
            + "".join(f"<li>{_e(n)}</li>" for n in notes)
            + "</ul></div>"
        )
    return "\n".join(out)


def _img(b64: str, alt: str) -> str:
    return f'<p><img alt="{_e(alt)}" src="data:image/png;base64,{b64}"></p>'


def _changed_parameters(result: GearStudy) -> pd.DataFrame:
    """The parameters in which the gear differs from the thesis baseline (SI)."""
    base = load_parameters()
    p = result.gear.params
    rows = [
        {"name": n, "value": p[n], "unit (SI)": p.unit(n), "thesis": base[n], "source": p.source(n)}
        for n in p
        if n in base and p[n] != base[n]
    ]
    return pd.DataFrame(rows, columns=["name", "value", "unit (SI)", "thesis", "source"])


def _model_section(result: GearStudy, tm: str, tables: dict, images: dict) -> str:
    ms: ModelStudy = result[tm]
    out = [f'<h2 id="model-{_e(tm)}">Tyre model {_e(tm)} <small>({ms.seconds:.1f} s)</small></h2>']
    t = tables["timings"]
    out.append(_html_table(t[t.model == tm][["part", "title", "status", "seconds", "reason"]], 3))

    def sel(name):
        df = tables[name]
        return df[df.model == tm].drop(columns="model")

    out.append(_part_block(ms["model"], lambda: ""))
    out.append(_part_block(ms["modes"], lambda: _html_table(sel("modes"))))
    for key in ("map_e_V", "map_e_F_z"):

        def show(key=key):
            sp = sel("map_special_points")
            return _img(images[(tm, key)], f"{tm} {key}") + _html_table(sp[sp["map"] == key])

        out.append(_part_block(ms[key], show))

    def crit():
        r = sel("critical_speed").iloc[0]
        return (
            f"<p>Critical speed (lowest Hopf point along V at e = {r['e_m']:g} m, "
            f"F_z = {r['F_z_kN']:g} kN): <b>{r['critical_speed_kmh']:.6g} km/h</b>, "
            f"shimmy at {r['frequency_Hz']:.4g} Hz (first Lyapunov coefficient "
            f"l1 = {r['l1']:.3g}: {'subcritical' if r['l1'] > 0 else 'supercritical'}). "
            f"All Hopf speeds in range (km/h): {_e(r['all_hopf_speeds_kmh'])}.</p>"
        )

    out.append(_part_block(ms["critical_speed"], crit))

    def margins():
        stable = ms["margins"].result["stable"]
        verdict = "stable" if stable else "<b>unstable</b> (shimmy grows from straight running)"
        return (
            f"<p>The nominal point is {verdict}. A margin is the nearest boundary minus "
            "the nominal value, along one parameter with the other two at their nominal "
            "values; &ndash; means no such point in the range.</p>"
            + _html_table(sel("margins"))
            + "<p>Every point found:</p>"
            + _html_table(sel("hopf_points"), 6)
        )

    out.append(_part_block(ms["margins"], margins))

    def cycles():
        lc = ms["limit_cycles"].result
        parts = [_img(images[(tm, "cycles")], f"{tm} limit cycles")]
        for k, br in enumerate(lc["branches"]):
            cls = "ok" if br.complete else "incomplete"
            parts.append(
                f"<p>Branch {k} ({len(br.points)} points): "
                f'<span class="{cls}">{_e(br.stop_reason)}</span></p>'
            )
        if not lc["branches"]:
            parts.append("<p>No Hopf point along e in the range: no limit cycles.</p>")
        parts.append("<p>Folds of cycles (LPC):</p>" + _html_table(sel("cycle_folds"), 6))
        parts.append(
            "<p>Bistable ranges (a stable cycle and stable straight running; each end "
            "at a located fold LPC or Hopf point H, else at the nearest point of the "
            "branch, 'mesh'):</p>" + _html_table(sel("bistable_ranges"), 6)
        )
        return "\n".join(parts)

    out.append(_part_block(ms["limit_cycles"], cycles))
    return "\n".join(out)


def _summary(result: GearStudy, tables: dict) -> pd.DataFrame:
    rows = []
    for tm, ms in result.models.items():
        c = tables["critical_speed"]
        c = c[c.model == tm].iloc[0]
        m = tables["margins"]
        m = m[m.model == tm]
        row = {"model": tm, "critical speed (km/h)": c["critical_speed_kmh"]}
        row["nominal stable"] = bool(m["nominal_stable"].iloc[0]) if len(m) else "?"
        for _, r in m.iterrows():
            row[f"Hopf margin in {r['parameter']} ({r['unit']})"] = r["hopf_margin"]
        b = tables["bistable_ranges"]
        row["bistable ranges"] = len(b[b.model == tm])
        row["failed parts"] = ", ".join(p.key for p in ms.failed) or "none"
        row["time (s)"] = ms.seconds
        rows.append(row)
    return pd.DataFrame(rows)


def _page(result: GearStudy, tables: dict, images: dict, written: list[Path]) -> str:
    g = result.gear
    nom = g.nominal
    s = result.settings
    ranges = ", ".join(
        f"{n} {sc * lo:g} to {sc * hi:g} {u}"
        for n, (u, sc, _) in STUDY_PARAMETERS.items()
        for lo, hi in [g.ranges[n]]
    )
    head = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>Shimmy report: {_e(g.name)}</title>",
        f"<style>{_STYLE}</style></head><body>",
        f"<h1>Shimmy report: {_e(g.name)}</h1>",
    ]
    if g.description:
        head.append(f"<p>{_e(g.description)}</p>")
    info = pd.DataFrame(
        [
            ("gear file", str(g.source)),
            ("tyre file", str(g.tyre)),
            ("base", "thesis baseline (shimmylib.load_parameters); changes listed below"),
            ("tyre models", ", ".join(s["tyre_models"])),
            ("zeta7, lateral flexibility", f"{g.zeta7}, {'yes' if g.lateral else 'no'}"),
            (
                "nominal point",
                f"e = {nom['e']:g} m, V = {3.6 * nom['V']:g} km/h, F_z = {1e-3 * nom['F_z']:g} kN",
            ),
            ("ranges", ranges),
            (
                "settings",
                f"stability maps on a {s['grid'][0]} x {s['grid'][1]} eigenvalue grid; "
                f"limit cycles ntst = {s['ntst']}, max_points = {s['max_points']}, "
                f"ds_max = {s['ds_max']}, time limit {s['time_limit']} s per branch",
            ),
            ("computed", f"{_dt.datetime.now():%Y-%m-%d %H:%M}, in {result.seconds:.1f} s"),
        ],
        columns=["", "value"],
    )
    what = (
        "<p>For each tyre model: the linearised <b>modes</b> at the nominal point "
        "(shimmylib.modes); the <b>stability maps</b> in (e, V) and (e, F_z) with the Hopf "
        "and divergence curves continued in two parameters, shaded where the eigenvalue "
        "grid is unstable (shimmylib.stability_map); the <b>critical speed</b>, the lowest "
        "Hopf point of straight running along V at the nominal trail and load "
        "(analysis.bifurcation.hopf_points); the <b>margins</b>, the Hopf and divergence "
        "points along each of e, V and F_z through the nominal point; the <b>limit "
        "cycles</b> born at the Hopf points along e at the nominal speed, with their "
        "stability, folds (LPC) and bistable ranges (shimmylib.limit_cycles). A part that "
        "failed says why; the others still ran.</p>"
    )
    files = ", ".join(_e(p.name) for p in written)
    body = [
        _html_table(info),
        "<h2>What was computed</h2>",
        what,
        "<h2>Summary</h2>",
        _html_table(_summary(result, tables)),
        "<h2>Parameters that differ from the thesis baseline (SI)</h2>",
        _html_table(_changed_parameters(result), 6),
    ]
    if g.notes:
        body.append(
            '<div class="note">On reading the tyre file:<ul>'
            + "".join(f"<li>{_e(n)}</li>" for n in g.notes)
            + "</ul></div>"
        )
    body += [_model_section(result, tm, tables, images) for tm in result.models]
    body += [
        "<h2>Time per part (s)</h2>",
        _html_table(tables["timings"].drop(columns="reason"), 3),
        f"<p>Files written next to this page: {files}.</p>",
        "</body></html>",
    ]
    return "\n".join(head + body)


def write_report(result: GearStudy, out: str | Path) -> list[Path]:
    """Write the figures, the CSV tables and ``report.html`` of a study into a folder.

    Parameters
    ----------
    result : GearStudy
        From :func:`shimmylib.gear_study.study`.
    out : str or Path
        The folder; created if needed. Files of the same names are overwritten.

    Returns
    -------
    list of Path
        Every file written, ``report.html`` last.
    """
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    tables = _tables(result)
    written: list[Path] = []
    for name, df in tables.items():
        path = folder / f"{name}.csv"
        df.to_csv(path, index=False)
        written.append(path)
    images: dict[tuple[str, str], str] = {}
    for tm, ms in result.models.items():
        for key in ("map_e_V", "map_e_F_z"):
            if ms[key].ok:
                files, images[(tm, key)] = _save(
                    _map_figure(result, tm, key), folder, f"{tm}_{key}"
                )
                written += files
        if ms["limit_cycles"].ok:
            files, images[(tm, "cycles")] = _save(
                _cycles_figure(result, tm), folder, f"{tm}_cycles"
            )
            written += files
    page = folder / "report.html"
    page.write_text(_page(result, tables, images, written), encoding="utf-8")
    written.append(page)
    return written
