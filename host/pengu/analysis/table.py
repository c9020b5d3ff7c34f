"""Many trials → the locomotion-metrics table (Markdown, CSV, LaTeX).

Trial list (TOML; paths relative to the list's folder)::

    stride_method = "com"          # optional, for every trial
    mass_model = "default"         # optional: a file, C1..C6, a COM ratio; default = the trial's config

    [[trial]]
    config = "C1"                  # C1..C6 (docs/DESIGN.md §3), or one defined under [configs.<name>]
    surface = "0.1"                # friction level / surface name (grouping key)
    mocap = "c1_mu0.1_01.c3d"
    power = "c1_mu0.1_01_power.csv"   # optional (no COT without it)

    [configs.C7]                   # optional extra configurations
    gait = "U"
    com_ratio = 1.10

Per configuration and surface: mean ± SD (sample SD, n − 1) over trials of
forward speed, foot sideways speed and COT (plus the COM sideways speed, the
sideways path speeds and the mean power in the CSV).  Within each surface, per column: the best value (highest
speed; lowest foot sideways speed; lowest COT) and the worst are marked, and
so is every other row whose mean lies within one SD *of the extreme row* of
that extreme ("runner-up": not distinguishable from it at 1 SD).  A row is
never both; best/worst win over runner-up marks.
"""
from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pengu.study import CONFIG_COM_RATIO, CONFIG_GAIT
from pengu.errors import AnalysisError, TrialFileError

# column key, header, unit, higher-is-better, digits
COLUMNS = (
    ("fwd_speed_m_s", "Forward speed", "m/s", True, 3),
    ("foot_sideways_speed_m_s", "Foot sideways speed", "m/s", False, 3),
    ("cot", "COT", "", False, 2),
)
EXTRA = (("com_sideways_speed_m_s", 3), ("com_sideways_path_speed_m_s", 3), ("foot_sideways_path_speed_m_s", 3),
         ("mean_power_w", 2))
MARKS = ("best", "near_best", "worst", "near_worst")


@dataclass
class TrialEntry:
    config: str
    surface: str
    mocap: Path
    power: Path | None
    mass_model: str | None
    gait: str
    com_ratio: float


@dataclass
class TrialList:
    path: Path
    trials: list[TrialEntry]
    stride_method: str = "com"


@dataclass
class Row:
    surface: str
    config: str
    gait: str
    com_ratio: float
    n: int
    stats: dict[str, tuple[float, float]]           # key -> (mean, sd)
    marks: dict[str, str] = field(default_factory=dict)  # key -> one of MARKS or ""


#: A trial list is a page of TOML; a larger file is not one.
MAX_TRIAL_LIST_BYTES = 1024 * 1024


def _surface_key(value, where: str) -> str:
    """The surface label of a trial: a non-empty string or a finite number."""
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise TrialFileError(f"{where}: surface {value!r} is neither a name nor a number")
    if isinstance(value, float):
        if not math.isfinite(value):
            raise TrialFileError(f"{where}: surface {value!r} is not a finite number "
                                 f"(name the surface, e.g. \"wood\", or give its friction)")
        return f"{value:g}"
    text = str(value).strip()
    if not text:
        raise TrialFileError(f"{where}: surface is empty; name the surface")
    return text


def load_trial_list(path: str | Path) -> TrialList:
    """Read a trial list; every malformed list is a TrialFileError (exit 2)."""
    from pengu.files import input_file, read_toml

    path, doc = read_toml("trial list", path, "trial-list TOML", max_bytes=MAX_TRIAL_LIST_BYTES,
                          error=TrialFileError)
    gaits, ratios = dict(CONFIG_GAIT), dict(CONFIG_COM_RATIO)
    for name, c in (doc.get("configs") or {}).items():
        try:
            gaits[name.upper()], ratios[name.upper()] = str(c["gait"]), float(c["com_ratio"])
        except (KeyError, TypeError, ValueError) as exc:
            raise TrialFileError(f"{path}: configs.{name} needs gait and com_ratio") from exc
    base = path.parent
    default_mm = doc.get("mass_model")
    trials = []
    raw = doc.get("trial") or doc.get("trials")
    if not raw:
        raise TrialFileError(f"{path}: no [[trial]] entries")
    for i, t in enumerate(raw):
        where = f"{path}: trial {i + 1}"
        for key in ("config", "surface", "mocap"):
            if key not in t:
                raise TrialFileError(f"{where} has no {key!r}")
        cfg = str(t["config"]).upper()
        if cfg not in gaits:
            raise TrialFileError(f"{where}: unknown config {t['config']!r}; known: {sorted(gaits)} "
                                f"(add [configs.{t['config']}] gait/com_ratio)")
        mocap = base / str(t["mocap"])
        power = base / str(t["power"]) if t.get("power") else None
        for key, p in (("mocap", mocap), ("power", power)):
            if p is not None:
                input_file(f"{where}: {key}", p, key, error=TrialFileError)
        mm = t.get("mass_model", default_mm)
        if mm is not None and str(mm) not in ("", "default") and (base / str(mm)).is_file():
            mm = str(base / str(mm))
        trials.append(TrialEntry(cfg, _surface_key(t["surface"], where), mocap, power,
                                 None if mm is None else str(mm), gaits[cfg], ratios[cfg]))
    return TrialList(path, trials, str(doc.get("stride_method", "com")))


def _mean_sd(vals: list[float]) -> tuple[float, float]:
    v = np.array([x for x in vals if x is not None and math.isfinite(x)], dtype=float)
    if len(v) == 0:
        return float("nan"), float("nan")
    return float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else float("nan")


def _surface_order(s: str):
    try:
        return (0, float(s), s)
    except ValueError:
        return (1, 0.0, s)


def build_rows(entries: list[TrialEntry], results: list[dict]) -> list[Row]:
    """Aggregate per (surface, config) and mark extremes within each surface."""
    groups: dict[tuple[str, str], list[int]] = {}
    for i, e in enumerate(entries):
        groups.setdefault((e.surface, e.config), []).append(i)
    rows = []
    keys = [c[0] for c in COLUMNS] + [e[0] for e in EXTRA]
    for (surface, cfg), idx in sorted(groups.items(), key=lambda kv: (_surface_order(kv[0][0]), kv[0][1])):
        e = entries[idx[0]]
        stats = {k: _mean_sd([results[i].get(k) for i in idx]) for k in keys}
        rows.append(Row(surface, cfg, e.gait, e.com_ratio, len(idx), stats, {k: "" for k in keys}))
    mark_rows(rows)
    return rows


def mark_rows(rows: list[Row]) -> None:
    surfaces = sorted({r.surface for r in rows}, key=_surface_order)
    for s in surfaces:
        group = [r for r in rows if r.surface == s]
        for key, _h, _u, higher, _d in COLUMNS:
            valid = [r for r in group if math.isfinite(r.stats[key][0])]
            if len(valid) < 2:
                continue
            sign = 1.0 if higher else -1.0
            best = max(valid, key=lambda r: sign * r.stats[key][0])
            worst = min(valid, key=lambda r: sign * r.stats[key][0])
            if best is worst:
                continue
            for extreme, near in ((best, "near_best"), (worst, "near_worst")):
                m, sd = extreme.stats[key]
                if not math.isfinite(sd):
                    continue
                for r in valid:
                    if r is best or r is worst or r.marks[key]:
                        continue
                    if abs(r.stats[key][0] - m) <= sd:
                        r.marks[key] = near
            best.marks[key], worst.marks[key] = "best", "worst"


# --------------------------------------------------------------------------- rendering
def _fmt(mean: float, sd: float, digits: int, pm: str = " ± ") -> str:
    if not math.isfinite(mean):
        return "–"
    if not math.isfinite(sd):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f}{pm}{sd:.{digits}f}"


_MD_MARK = {"best": ("**", "** ▲"), "near_best": ("", " △"), "worst": ("*", "* ▼"), "near_worst": ("", " ▽"), "": ("", "")}
_TEX_MARK = {"best": "\\best", "near_best": "\\nearbest", "worst": "\\worst", "near_worst": "\\nearworst"}


def _header(key: str, name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else name


def to_markdown(rows: list[Row]) -> str:
    head = ["μ / surface", "Config", "Gait", "COM ratio", "n"] + [_header(*c[:3]) for c in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join(["---"] * 2 + [":-:"] * 2 + ["--:"] * (len(head) - 4)) + "|"]
    last = None
    for r in rows:
        cells = [r.surface if r.surface != last else "", r.config, r.gait, f"{r.com_ratio:.2f}", str(r.n)]
        last = r.surface
        for key, _h, _u, _hb, d in COLUMNS:
            a, b = _MD_MARK[r.marks[key]]
            cells.append(f"{a}{_fmt(*r.stats[key], d)}{b}")
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Mean ± SD over trials. Within each friction level: **▲** best, *▼* worst; "
              "△ / ▽ within one SD of the best / worst."]
    return "\n".join(lines) + "\n"


def to_csv(rows: list[Row]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    keys = [c[0] for c in COLUMNS] + [e[0] for e in EXTRA]
    head = ["surface", "config", "gait", "com_ratio", "n"]
    for k in keys:
        head += [f"{k}_mean", f"{k}_sd"] + ([f"{k}_mark"] if k in dict((c[0], 1) for c in COLUMNS) else [])
    w.writerow(head)
    for r in rows:
        row = [r.surface, r.config, r.gait, f"{r.com_ratio:.2f}", r.n]
        for k in keys:
            m, s = r.stats[k]
            row += ["" if not math.isfinite(m) else f"{m:.6g}", "" if not math.isfinite(s) else f"{s:.6g}"]
            if k in [c[0] for c in COLUMNS]:
                row.append(r.marks[k])
        w.writerow(row)
    return buf.getvalue()


def _tex_escape(s: str) -> str:
    return s.replace("\\", "\\textbackslash{}").replace("_", "\\_").replace("%", "\\%").replace("&", "\\&")


def to_latex(rows: list[Row], caption: str = "Locomotion metrics (mean $\\pm$ SD over trials).") -> str:
    out = [
        "% generated by `pengu analyze table`; needs \\usepackage{booktabs}",
        "% marks (redefine to taste, e.g. with \\cellcolor from colortbl):",
        "\\providecommand{\\best}[1]{\\textbf{#1}}",
        "\\providecommand{\\nearbest}[1]{\\underline{#1}}",
        "\\providecommand{\\worst}[1]{\\textit{#1}}",
        "\\providecommand{\\nearworst}[1]{\\textit{\\underline{#1}}}",
        "\\begin{table}[t]", "\\centering", f"\\caption{{{caption}}}", "\\label{tab:locomotion-metrics}",
        "\\begin{tabular}{llccr" + "c" * len(COLUMNS) + "}", "\\toprule",
        "$\\mu$ & Config & Gait & COM ratio & $n$ & "
        + " & ".join(_tex_escape(_header(*c[:3])).replace("[m/s]", "[m\\,s$^{-1}$]") for c in COLUMNS)
        + " \\\\", "\\midrule",
    ]
    last = None
    for r in rows:
        if last is not None and r.surface != last:
            out.append("\\midrule")
        cells = [_tex_escape(r.surface) if r.surface != last else "", r.config, r.gait, f"{r.com_ratio:.2f}", str(r.n)]
        last = r.surface
        for key, _h, _u, _hb, d in COLUMNS:
            v = _fmt(*r.stats[key], d, pm=" $\\pm$ ")
            mark = r.marks[key]
            cells.append(f"{_TEX_MARK[mark]}{{{v}}}" if mark else v)
        out.append(" & ".join(cells) + " \\\\")
    out += ["\\bottomrule", "\\end{tabular}",
            "\\\\[2pt]{\\footnotesize Within each friction level: \\best{best}, \\worst{worst}; "
            "\\nearbest{within 1 SD of the best}, \\nearworst{within 1 SD of the worst}.}",
            "\\end{table}"]
    return "\n".join(out) + "\n"


def rows_to_dicts(rows: list[Row]) -> list[dict]:
    out = []
    for r in rows:
        d = {"surface": r.surface, "config": r.config, "gait": r.gait, "com_ratio": r.com_ratio, "n": r.n}
        for k, (m, s) in r.stats.items():
            d[f"{k}_mean"] = m if math.isfinite(m) else None
            d[f"{k}_sd"] = s if math.isfinite(s) else None
        for k, mark in r.marks.items():
            if k in [c[0] for c in COLUMNS]:
                d[f"{k}_mark"] = mark
        out.append(d)
    return out


def analyze_list(trial_list: TrialList, plots_dir: Path | None = None,
                 allow_partial: bool = False) -> tuple[list[Row], list[dict]]:
    """Analyse every trial of a list; return (table rows, per-trial result dicts).
    ``allow_partial``: cut-off files are analysed up to the cut (see analyze_trial)."""
    from pengu.analysis.trial import analyze_trial

    results = []
    for e in trial_list.trials:
        try:
            res = analyze_trial(e.mocap, e.mass_model, e.power, stride_method=trial_list.stride_method,
                                config=e.config, allow_partial=allow_partial)
        except AnalysisError as exc:  # the same class: a malformed file stays exit 2
            raise type(exc)(f"{e.mocap.name} ({e.config}, surface {e.surface}): {exc}") from exc
        d = res.to_dict(per_stride=False)
        d.update(config=e.config, surface=e.surface, gait=e.gait, com_ratio=e.com_ratio,
                 source=os.path.relpath(e.mocap, trial_list.path.parent))
        if plots_dir is not None:
            from pengu.analysis.plots import plot_trial

            d["plots"] = [str(p) for p in plot_trial(res, plots_dir, e.mocap.stem)]
        results.append(d)
    return build_rows(trial_list.trials, results), results


def trials_csv(results: list[dict]) -> str:
    keys = ["config", "surface", "gait", "com_ratio", "source", "n_strides", "stride_freq_hz", "fwd_speed_m_s",
            "com_sideways_speed_m_s", "foot_sideways_speed_m_s", "com_sideways_path_speed_m_s",
            "foot_sideways_path_speed_m_s", "com_lateral_amp_m", "mean_power_w", "cot",
            "heading_err_max_deg", "gaps_filled"]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(keys)
    for r in results:
        w.writerow(["" if r.get(k) is None else r.get(k) for k in keys])
    return buf.getvalue()
