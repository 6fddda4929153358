"""`sweep(build, points, batch=...)`: the points built into diagrams,
grouped into ensembles, each chunk run as one ensemble on the sweep's
backends, and the chunks' tables joined."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Callable

import numpy as np

from ..core.arrays import positive_int
from .ensemble import ensemble
from .members import check_flags

__all__: list[str] = []

#: members per chunk for ``batch=True``
AUTO_BATCH = 200


def _step_info(ens, **options):
    return ens.step_info(**options)


def _stability_margins(ens, **options):
    out = []
    for m in ens.members:
        from ..linear import stability_margins
        gm, pm, sm, wpc, wgc, wms = stability_margins(m, **options)
        out.append(dict(gm=gm, pm=pm, sm=sm, wpc=wpc, wgc=wgc, wms=wms))
    return out


def _final_value(ens, timepts=None, **options):
    if timepts is None:
        raise ValueError("analysis='final_value' needs "
                         "analysis_options={'timepts': ...}")
    R = ens.simulate(timepts, **options)
    return [{f"final_{lab}": float(np.asarray(r.y)[k, -1])
             for k, lab in enumerate(r.output_labels)} for r in R]


#: the named analyses of a chunk: ensemble -> one dict per member
ANALYSES: dict[str, Callable] = {
    "step_info": _step_info,
    "stability_margins": _stability_margins,
    "final_value": _final_value,
}


class _Chunk:
    """Runs one chunk of points: builds the members, makes the ensemble,
    applies the analysis; returns {'rows': [dict per member]}."""

    def __init__(self, build, analysis, options, ens_options):
        self.build, self.analysis = build, analysis
        self.options, self.ens_options = options, ens_options

    def __call__(self, points):
        ens = ensemble(self.build, list(points), chunk=len(points),
                       **self.ens_options)
        fn = ANALYSES[self.analysis] if isinstance(self.analysis, str) \
            else self.analysis
        res = fn(ens, **self.options)
        rows = _rows(res, len(points))
        return {"rows": rows}


def _rows(res, n):
    """An analysis result as n dicts (a list of dicts, or a DataFrame)."""
    if hasattr(res, "to_dict") and hasattr(res, "columns"):
        res = res.drop(columns=[c for c in ("member",) if c in res.columns])
        res = res.to_dict("records")
    if not isinstance(res, (list, tuple)) or len(res) != n or not all(
            isinstance(r, Mapping) for r in res):
        raise TypeError(f"the analysis must return one dict per member ({n} "
                        "here) or a DataFrame with one row per member; got "
                        f"{type(res).__name__}")
    return [dict(r) for r in res]


def _check_option_names(analysis, analysis_options, ensemble_options):
    """Refuse option names the analysis or `ensemble` does not take (a
    typo would otherwise fail every chunk, each with the same error)."""
    from ..linear import stability_margins
    from .ensemble import Ensemble, keyword_names
    takes = {"step_info": keyword_names(Ensemble.step_info) + [
        "SettlingTimeThreshold", "RiseTimeLimits", "timepts_num", "T",
        "T_num"], "stability_margins": keyword_names(stability_margins)}
    known = [("ensemble_options", ensemble_options,
              [n for n in keyword_names(ensemble) if n != "points"],
              "ensemble")]
    if isinstance(analysis, str) and analysis in takes:
        known.append(("analysis_options", analysis_options,
                      takes[analysis], f"analysis={analysis!r}"))
    if analysis == "final_value" and "timepts" not in (analysis_options
                                                       or {}):
        raise ValueError("sweep: analysis='final_value' needs "
                         "analysis_options={'timepts': ...} (the times of "
                         "the simulation)")
    for name, options, names, who in known:
        unknown = sorted(set(options or {}) - set(names))
        if unknown:
            raise TypeError(f"sweep: {name} has the unknown name(s) "
                            f"{unknown}; {who} takes {sorted(names)}")
    eo = ensemble_options or {}
    check_flags(eo.get("linear"), eo.get("vectorised", False))
    if eo.get("chunk") is not None:
        positive_int(eo["chunk"], "sweep: ensemble_options['chunk']")


def _chunk_size(batch, n):
    if batch is True:
        return min(n, AUTO_BATCH)
    if isinstance(batch, (bool, np.bool_)) or not isinstance(
            batch, (int, np.integer)) or batch < 1:
        raise ValueError(f"batch must be True or a whole number >= 1 of "
                         f"members per ensemble; got {batch!r}")
    return int(batch)


def batched_sweep(function: Callable, points: list[dict], batch: Any,
                  analysis: Any, analysis_options: dict | None,
                  ensemble_options: dict | None, run_sweep: Callable,
                  sweep_kwargs: dict) -> Any:
    """The batched sweep (see `wavecontrol.sweep`): `run_sweep` is the
    plain sweep, run over the chunks with `sweep_kwargs` (backend, ...)."""
    import pandas as pd
    size = _chunk_size(batch, len(points))
    if analysis is None:
        raise TypeError("sweep: batch needs analysis=: a name ("
                        + ", ".join(repr(a) for a in ANALYSES)
                        + ") or a callable analysis(ensemble) returning one "
                        "dict per member")
    if isinstance(analysis, str) and analysis not in ANALYSES:
        raise ValueError(f"sweep: unknown analysis {analysis!r}; give one of "
                         + ", ".join(repr(a) for a in ANALYSES)
                         + " or a callable analysis(ensemble)")
    if not isinstance(analysis, str) and not callable(analysis):
        raise TypeError("sweep: analysis must be a name or a callable; got "
                        f"{type(analysis).__name__}")
    for name, d in (("analysis_options", analysis_options),
                    ("ensemble_options", ensemble_options)):
        if d is not None and not isinstance(d, Mapping):
            raise TypeError(f"sweep: {name} must be a dict; got "
                            f"{type(d).__name__}")
    _check_option_names(analysis, analysis_options, ensemble_options)
    chunks = [points[a:a + size] for a in range(0, len(points), size)]
    call = _Chunk(function, analysis, dict(analysis_options or {}),
                  dict(ensemble_options or {}))
    df = run_sweep(_ChunkCall(call), [dict(points=c) for c in chunks],
                   **sweep_kwargs)
    rows = []
    for c, res, err in zip(chunks, df["rows"] if "rows" in df else
                           [None] * len(chunks), df["error"]):
        for k, p in enumerate(c):
            row = dict(p)
            if not isinstance(err, str) and isinstance(res, list):
                clash = sorted(set(res[k]) & set(p))
                if clash or "error" in res[k]:
                    raise ValueError(
                        f"sweep: the analysis returned the column(s) "
                        f"{clash or ['error']}, which clash with the "
                        "parameters or the error column; rename them")
                row.update(res[k])
                row["error"] = None
            else:
                row["error"] = err
            rows.append(row)
    out = pd.DataFrame(rows)
    cols = list(points[0]) + [c for c in out.columns
                              if c not in points[0] and c != "error"]
    return out[cols + ["error"]]


class _ChunkCall:
    """The chunk runner as the plain sweep calls it: f(points=...)."""

    def __init__(self, call):
        self.call = call

    def __call__(self, points):
        return self.call(points)
