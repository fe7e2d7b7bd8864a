"""A finished study's summary: statistics, Sobol or Morris indices, and the plots. SALib
and matplotlib are imported where used: each takes seconds to load."""

import json
import pathlib

import numpy as np

from ..paths import ROOT
from .design import design_matrix
from .run import read_results
from .spec import VERSION, problem_of


def summarise(spec, out):
    """OUT/summary.json and the plots, from OUT/results.csv."""
    rows, x, y = read_results(out, spec)
    matrix = design_matrix(spec)
    names = list(spec["parameters"])
    summary = {"name": spec["name"], "samples": len(matrix), "finished": len(rows),
               "bounded": [{"sample": int(r["sample"]), "bounds": r["bounds"]} for r in rows if r["bounds"]],
               "failed": [{"sample": int(r["sample"]), "error": r["error"]} for r in rows if r["error"]],
               "table": spec["table"], "table_sha256": rows[0]["table_sha256"] if rows else None,
               "version": VERSION, "quantities": {}}
    for q, values in y.items():
        ok = values[np.isfinite(values)]
        entry = {"count": int(ok.size)}
        if ok.size:
            entry.update(mean=float(ok.mean()), std=float(ok.std(ddof=1)) if ok.size > 1 else 0.0,
                         quantiles={p: float(np.quantile(ok, float(p))) for p in ("0.05", "0.25", "0.5", "0.75", "0.95")})
        complete = len(rows) == len(matrix) and ok.size == len(matrix)
        if complete and spec["design"]["method"] == "sobol":
            from SALib.analyze import sobol
            s = sobol.analyze(problem_of(spec), values, calc_second_order=spec["design"]["second_order"],
                              seed=spec["seed"])
            entry["sobol"] = {n: {"S1": float(s["S1"][i]), "S1_conf": float(s["S1_conf"][i]),
                                  "ST": float(s["ST"][i]), "ST_conf": float(s["ST_conf"][i])}
                              for i, n in enumerate(names)}
        elif complete and spec["design"]["method"] == "morris":
            from SALib.analyze import morris
            s = morris.analyze(problem_of(spec), matrix, values, num_levels=spec["design"]["levels"],
                               seed=spec["seed"])
            entry["morris"] = {n: {"mu_star": float(s["mu_star"][i]), "mu_star_conf": float(s["mu_star_conf"][i]),
                                   "sigma": float(s["sigma"][i])} for i, n in enumerate(names)}
        elif spec["design"]["method"] in ("sobol", "morris"):
            entry["indices"] = ("not computed: the study is incomplete, or some samples have no "
                                "value (a failure, or a bound such as v_S above the search's top)")
        summary["quantities"][q] = entry
    (pathlib.Path(out) / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    plot(spec, out, x, y, summary)
    return summary


# Each quantity's unit, as `bogie stability` and the FMU give it.
QUANTITY_UNITS = {"v_H": "m/s", "hunting_frequency": "Hz", "v_C": "m/s", "v_C_ramp": "m/s",
                  "v_C_ramp_decayed": "m/s", "v_S": "m/s", "amplitude": "m", "max_Y_over_Q": "1"}


def parameter_units():
    """Each settable variable's unit, from the FMU the study ships (its model description
    states the engine's units, tested against src/bogie/params.rs); none if not built."""
    from fmpy import read_model_description
    fmu = ROOT / "dist" / "CooperriderBogie.fmu"
    if not fmu.is_file():
        return {}
    return {v.name: v.unit or (v.declaredType.unit if v.declaredType else None) or "1"
            for v in read_model_description(str(fmu)).modelVariables}


def with_unit(name, units):
    return f"{name} [{units[name]}]" if name in units else name


def plot(spec, out, x, y, summary):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = list(spec["parameters"])
    units = {**parameter_units(), **QUANTITY_UNITS}
    for q, values in y.items():
        ok = np.isfinite(values)
        if not ok.any():  # no finished sample of it yet: no empty plots
            continue
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.hist(values[ok], bins=max(5, int(np.sqrt(ok.sum()))))
        ax.set_xlabel(with_unit(q, units))
        ax.set_ylabel("samples")
        ax.set_title(f"{spec['name']}: {q}")
        fig.tight_layout()
        fig.savefig(pathlib.Path(out) / f"histogram_{q}.png", dpi=100)
        plt.close(fig)
        fig, axes = plt.subplots(1, len(names), figsize=(3.2 * len(names), 3.2), squeeze=False)
        for i, n in enumerate(names):
            axes[0][i].scatter(x[ok, i], values[ok], s=6)
            axes[0][i].set_xlabel(with_unit(n, units))
            axes[0][i].ticklabel_format(axis="x", style="sci", scilimits=(-3, 4))
        axes[0][0].set_ylabel(with_unit(q, units))
        fig.tight_layout()
        fig.savefig(pathlib.Path(out) / f"scatter_{q}.png", dpi=100)
        plt.close(fig)
        morris = summary["quantities"][q].get("morris")
        if morris:
            fig, ax = plt.subplots(figsize=(1.2 * len(names) + 2, 4))
            at = np.arange(len(names))
            ax.bar(at, [morris[n]["mu_star"] for n in names], 0.6,
                   yerr=[morris[n]["mu_star_conf"] for n in names], label="mu* (mean |elementary effect|)")
            ax.plot(at, [morris[n]["sigma"] for n in names], "ko", label="sigma (non-linearity, interaction)")
            ax.set_xticks(at, names)
            ax.set_ylabel(f"Morris index of {with_unit(q, units)} (95 % confidence)")
            ax.set_title(f"{spec['name']}: {q}")
            ax.legend()
            fig.tight_layout()
            fig.savefig(pathlib.Path(out) / f"morris_{q}.png", dpi=100)
            plt.close(fig)
        indices = summary["quantities"][q].get("sobol")
        if indices:
            fig, ax = plt.subplots(figsize=(1.2 * len(names) + 2, 4))
            at = np.arange(len(names))
            ax.bar(at - 0.2, [indices[n]["S1"] for n in names], 0.4,
                   yerr=[indices[n]["S1_conf"] for n in names], label="first order S1")
            ax.bar(at + 0.2, [indices[n]["ST"] for n in names], 0.4,
                   yerr=[indices[n]["ST_conf"] for n in names], label="total ST")
            ax.set_xticks(at, names)
            ax.set_ylabel("Sobol index [1] (95 % confidence)")
            ax.set_title(f"{spec['name']}: {q}")
            ax.legend()
            fig.tight_layout()
            fig.savefig(pathlib.Path(out) / f"sobol_{q}.png", dpi=100)
            plt.close(fig)
