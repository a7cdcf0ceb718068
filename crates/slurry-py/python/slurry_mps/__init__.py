"""slurry_mps: cement-bentonite backfill slurries by the MPS method, from Python.

Every function calls the Rust study API of slurry-mps (the same code as the
``slurry-mps`` CLI) with the GIL released and returns a :class:`Result`: a dict with the
keys of the CLI command's ``summary.json`` (units in the key names, e.g. ``spread_mm``).
Series the CLI writes as CSV files are in ``result.series``; ``result.to_frame(name)``
gives a table as a pandas DataFrame (pandas is optional). Errors raise
:class:`SlurryError` with the message the CLI prints.

Functions: :func:`mix`, :func:`flow`, :func:`emulator_predict`, :func:`emulator_loo`,
:func:`invert`, :func:`bleed_1d`, :func:`assess`, :func:`reproduce`,
:func:`set_threads`.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Callable, Iterable, Mapping, Optional, Union

from . import _native
from ._native import SlurryError

__all__ = [
    "Result",
    "SlurryError",
    "assess",
    "bleed_1d",
    "emulator_loo",
    "emulator_predict",
    "flow",
    "invert",
    "mix",
    "reproduce",
    "set_threads",
]

__version__ = _native.__version__

PathLike = Union[str, "os.PathLike[str]"]


class Result(dict):
    """A result: a dict with the keys of the CLI's summary.json.

    ``series`` holds the columns of the CSV series of the run (``{name: {column:
    [values]}}``); ``to_frame(name)`` gives a series, or a list of records of the result
    (e.g. ``"entries"`` of an inversion), as a pandas DataFrame.
    """

    def __init__(self, summary: Mapping[str, Any], series: Optional[Mapping] = None,
                 table: Optional[str] = None):
        super().__init__(summary)
        self.series = dict(series or {})
        self._table = table

    def to_frame(self, name: Optional[str] = None):
        """A series (``result.series[name]``) or a list of records (``result[name]``)
        as a pandas DataFrame; ``name`` defaults to the result's natural table."""
        import pandas as pd

        name = name or self._table
        if name is None:
            raise SlurryError("this result has no natural table: name one of "
                              f"{sorted(self.series) + sorted(self)}")
        if name in self.series:
            return pd.DataFrame(self.series[name])
        if name in self and isinstance(self[name], list):
            return pd.DataFrame(self[name])
        raise SlurryError(f"no table '{name}': series {sorted(self.series)}, "
                          f"lists {sorted(k for k, v in self.items() if isinstance(v, list))}")


def _columns(t: Mapping[str, Any]) -> dict:
    cols = list(zip(*t["rows"])) if t["rows"] else [()] * len(t["header"])
    return {h: list(c) for h, c in zip(t["header"], cols)}


def _result(text: str, table: Optional[str] = None) -> Result:
    v = json.loads(text)
    if set(v) == {"summary", "series"}:
        series = {k: _columns(t) for k, t in v["series"].items()}
        return Result(v["summary"], series, table)
    return Result(v, None, table)


def _options(options: Mapping[str, Any]) -> str:
    return json.dumps({k: v for k, v in options.items() if v is not None})


def mix(case_or_dict: Union[str, Mapping[str, Any]] = "Case-1") -> Result:
    """The mix design (``slurry-mps mix``): a paper case by name (``"Case-1"``,
    ``"Case-2"``), or a user mix as a dict of the mix file's keys (unit contents in
    kg/m³: ``name``, ``cement_kg_m3``, ``bentonite_kg_m3``, ``accelerator_kg_m3``,
    ``water_kg_m3``, optional ``specific_gravity``)."""
    if isinstance(case_or_dict, str):
        return _result(_native.mix_case(case_or_dict))
    return _result(_native.mix_dict(json.dumps(dict(case_or_dict))))


def flow(*, progress: Optional[Callable[[float], Any]] = None, **options: Any) -> Result:
    """One MPS cylinder flow test (``slurry-mps flow``; minutes at the paper's 2 mm).

    Keywords (all optional, SI or labelled units, defaults as the CLI's):
    ``yield_stress_pa``, ``plastic_viscosity_pa_s``, ``critical_shear_rate_per_s``,
    ``law`` (``"bi-viscosity"``, ``"herschel-bulkley"``, ``"papanastasiou"``),
    ``density_kg_m3``, ``particle_size_mm`` (default 2), ``cylinder_diameter_mm``,
    ``cylinder_height_mm``, ``lift_speed_mm_s``, ``plate`` / ``cylinder_wall``
    (``"no-slip"``, ``"free-slip"``), ``symmetry`` (``"quarter"``, ``"full"``),
    ``symmetry_pressure`` (``"auto"``, ``"walls"``, ``"images"``), ``plate_radius_mm``,
    ``max_time_s``, ``dim`` (3 or 2), ``case``, ``age_min``, ``temperature_c``. ``progress(fraction)`` is called every 20 steps if given.
    ``result.series["flow"]`` is flow_series.csv."""
    return _result(_native.flow(_options(options), progress), "flow")


def emulator_predict(tau_y_pa: float, eta_pa_s: float, density_kg_m3: float = 1191.0,
                     design: Optional[PathLike] = None) -> Result:
    """Spread and stop time of the flow-test emulator at (τy, η, ρ), with their error
    estimates (``slurry-mps emulator predict``); ``design`` is a design directory
    (``emulator build --out DIR``) instead of the built-in design."""
    return _result(_native.emulator_predict(float(tau_y_pa), float(eta_pa_s),
                                            float(density_kg_m3),
                                            None if design is None else os.fspath(design)))


def emulator_loo(design: Optional[PathLike] = None) -> Result:
    """Leave-one-out errors of the emulator over its design (``slurry-mps emulator
    loo``)."""
    return _result(_native.emulator_loo(None if design is None else os.fspath(design)),
                   "rows")


def _records(data: Any) -> list:
    if hasattr(data, "to_dict"):  # a pandas DataFrame
        data = data.to_dict("records")
    out = []
    for r in data:
        rec = {}
        for k, v in dict(r).items():
            if isinstance(v, float) and math.isnan(v):
                v = None
            elif hasattr(v, "item"):  # a numpy scalar
                v = v.item()
            rec[str(k)] = v
        out.append(rec)
    return out


def invert(data: Any = None, *, case: str = "all", design: Optional[PathLike] = None,
           temperature_c: Optional[float] = None,
           verify_particle_size_mm: Optional[float] = None,
           out_dir: Optional[PathLike] = None, **options: Any) -> Result:
    """The inverse analysis on the emulator, as a posterior (``slurry-mps invert``).

    ``data``: a pandas DataFrame or a list of dicts with ``case``, ``age_min``,
    ``spread_mm`` and optionally ``stop_time_s``; default: the paper's measured spreads of
    ``case`` (``"Case-1"``, ``"Case-2"`` or ``"all"``). Options: ``spread_sigma_mm``
    (default 5), ``stop_time_sigma_s`` (0.05), ``spread_only`` (False);
    ``temperature_c`` maps the ages to 20 °C equivalent ages;
    ``verify_particle_size_mm`` runs one MPS flow test at each posterior median;
    ``out_dir`` gets posterior.csv, the figures and summary.json as from the CLI.
    ``result.to_frame()`` is the table of ``result["entries"]``."""
    data_json = None if data is None else json.dumps(_records(data))
    return _result(_native.invert(data_json, case, _options(options),
                                  None if design is None else os.fspath(design),
                                  temperature_c, verify_particle_size_mm,
                                  None if out_dir is None else os.fspath(out_dir)),
                   "entries")


def bleed_1d(case: str = "Case-1", viscosity: str = "time-dependent", *,
             model: str = "consolidation", **options: Any) -> Result:
    """One 1-D bleeding run of a paper case (``slurry-mps bleed-1d``; seconds).

    ``viscosity``: ``"time-dependent"`` or ``"constant"``; ``model``:
    ``"consolidation"`` (default; options ``cells``, ``column_height_m``,
    ``duration_h``, ``calibrate``, ``temperature``, ``band_samples`` (default 16),
    ``seed``) or ``"kynch"`` (options ``cells``, ``settling_diameter_um``,
    ``calibrate``, ``temperature``). ``result.series["kinetics"]`` is
    bleeding_kinetics.csv."""
    opts = dict(options, case=case, viscosity=viscosity)
    return _result(_native.bleed_1d(model, _options(opts)), "kinetics")


def assess(mix_file: Union[PathLike, Mapping[str, Any]], *,
           out_dir: Optional[PathLike] = None, **options: Any) -> Result:
    """The screening of a new mix (``slurry-mps assess``): a TOML file (see
    examples/mix-assess.toml) or a dict of its tables (``mix``, ``spread`` (a list),
    optional ``bleeding``, ``criteria``, ``rheology``). Options: ``temperature``
    (°C, default 20), ``samples`` (2000), ``seed`` (1), ``uncertainty`` (a dict of the
    montecarlo uncertainty options, e.g. ``{"tau_y_std": 20}``). With ``out_dir`` it
    writes the directory ``assess --out`` writes (summary.json, report.md/.html,
    inverted_rheology.csv, hist_bleeding)."""
    out = None if out_dir is None else os.fspath(out_dir)
    if isinstance(mix_file, Mapping):
        text = _native.assess(None, json.dumps(dict(mix_file)), _options(options), out)
    else:
        text = _native.assess(os.fspath(mix_file), None, _options(options), out)
    return _result(text, "inverted_rheology")


def reproduce(out_dir: PathLike = "out/reproduce", **options: Any) -> Result:
    """The paper's whole study as a report (``slurry-mps reproduce``; minutes): writes
    report.md, report.html, figures/ and summary.json into ``out_dir`` and returns the
    summary. Option: ``temperature`` (site temperature, °C)."""
    return _result(_native.reproduce(os.fspath(out_dir), _options(options)))


def set_threads(n: int) -> None:
    """Worker threads of every later call (once per process, before the first
    simulation; default all cores). Results do not depend on it."""
    _native.set_threads(int(n))
