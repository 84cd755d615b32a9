"""Meta-tests of the package's shape (issue 15): options, keywords, one check path, caches, code size.

In python-control's manner: every simulator option is documented and has one
default; every public function rejects an unknown keyword with a TypeError
(and a did-you-mean where it can); the check function reports every problem
at once; the caches hand out read-only arrays and one call clears them all.
The last tests read the source: no scheme identity by substring, no import of
another module's private names, no function over 80 lines and no class over
300 (docstrings aside).
"""
from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import pathlib
import re
from collections import OrderedDict

import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import checks, kernel_free, model, options, reproduce, sampled, tuning
from ehdob_core.options import DEFAULTS, OPTION_NAMES, SimOptions, UnknownKeywordError
from ehdob_core.params import PAPER

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "ehdob_core"
# the modules of the simulator and its users (the chapter preamble, the sympy derivations and the
# explorers of other contributors follow their own rules)
MODULES = ("analysis", "blas", "cache", "checks", "digital", "discretise", "dob", "engines", "errors", "frames", "gsmc",
           "kernels", "measurement", "model", "montecarlo", "options", "params", "pid", "plant", "plotting",
           "reference", "reproduce", "results", "sampled", "simulate", "tuning", "widgets", "__main__")


# --------------------------------------------------------------------------- options
def _parameters_section(doc: str) -> set:
    body = doc.split("Parameters\n    ----------\n", 1)[1].split("\n    Returns", 1)[0]
    names = set()
    for line in body.splitlines():
        m = re.match(r"^    (\w[\w, ]*) :", line)
        if m:
            names.update(n.strip() for n in m.group(1).split(","))
    return names


def test_every_simulator_option_is_documented_in_the_docstring():
    documented = _parameters_section(eh.simulate.__doc__)
    missing = set(OPTION_NAMES) - documented
    assert not missing, f"options of simulate() without a docstring entry: {sorted(missing)}"
    assert {"scheme", "params"} <= documented


def test_simulate_takes_every_option_with_the_one_default():
    sig = inspect.signature(eh.simulate)
    keywords = {n: p.default for n, p in sig.parameters.items() if n not in ("scheme", "params", "overrides")}
    assert set(keywords) == set(OPTION_NAMES)
    defaults = DEFAULTS.to_kwargs()
    for name, value in keywords.items():
        assert value == defaults.get(name, value), name      # Ts has no default in SimOptions' flat view
    assert keywords["Ts"] is None


def test_options_are_frozen_validated_and_hashable():
    o = SimOptions.from_kwargs(Ts=1e-4, switch="sat", phi=2.0, measurement="observer")
    with pytest.raises(dataclasses.FrozenInstanceError):
        o.switch = "sgn"
    assert hash(o) == hash(SimOptions.from_kwargs(**o.to_kwargs())) and o == SimOptions.from_kwargs(**o.to_kwargs())
    assert o.replace(switch="sgn").switch == "sgn" and o.switch == "sat"
    # estimator options not in use do not make two equal estimators differ (one cache entry)
    assert (options.MeasurementOptions("exact", omega_f=1e4) == options.MeasurementOptions("exact"))
    with pytest.raises(ValueError, match="switch must be one of"):
        SimOptions(switch="tanh")
    with pytest.raises(TypeError, match="seed must be an integer"):
        SimOptions(seed=1.5)


@pytest.mark.parametrize("call, suggestion", [
    (lambda: eh.simulate("pid", swtich="sat"), "switch"),
    (lambda: eh.simulate("pid", taux=0.1), "tau"),
    (lambda: PAPER.replace(omega_hh=90.0), "omega_h"),
    (lambda: SimOptions.from_kwargs(discretization="zoh"), "discretisation"),
    (lambda: eh.controller_system("pid", measurment="observer"), "measurement"),
    (lambda: tuning.try_simulate("pid", dict(t_fnal=1.0)), None),      # never raises: reported
])
def test_unknown_keywords_are_type_errors_with_a_suggestion(call, suggestion):
    if suggestion is None:
        entry = call()
        assert not entry["ok"] and "t_fnal" in entry["problems"][0] and "t_final" in entry["problems"][0]
        return
    with pytest.raises(TypeError, match=f"did you mean '{suggestion}'"):
        call()
    with pytest.raises(UnknownKeywordError):          # a ValueError too, for callers of earlier versions
        call()


@pytest.mark.parametrize("bad", [{}, None, "paper", PAPER.as_dict()])
def test_params_of_the_wrong_type_are_type_errors(bad):
    with pytest.raises(TypeError, match="params must be a PaperParams"):
        eh.simulate("pid", 0.1, params=bad)
    with pytest.raises(TypeError, match="params must be a PaperParams"):
        eh.simulate("pid", 0.1, params=bad, tau=0.02)         # (with an override: an AttributeError before)
    with pytest.raises(TypeError, match="params must be a PaperParams"):
        eh.check("pid", bad)


def _fs():
    from ehdob_core.frames import FrameSet
    return FrameSet(axes=OrderedDict(tau=(0.01, 0.02)))


#: An example call of every public function that takes **keywords (a new one must be added here).
KEYWORD_CALLS = {
    "analysis.critical_eigenvalue": lambda **k: importlib.import_module("ehdob_core.analysis").critical_eigenvalue(
        "pid", **k),
    "analysis.broken_loop": lambda **k: importlib.import_module("ehdob_core.analysis").broken_loop("pid", **k),
    "analysis.noise_gain": lambda **k: importlib.import_module("ehdob_core.analysis").noise_gain("pid", "v", **k),
    "analysis.slowest_observer_scale": lambda **k: importlib.import_module(
        "ehdob_core.analysis").slowest_observer_scale("pid", 1.0, t_final=0.01, window=(0, 0.01), **k),
    "analysis.fastest_equal_poles": lambda **k: importlib.import_module("ehdob_core.analysis").fastest_equal_poles(
        10.0, 50.0, 100.0, window=(0.0, 0.01), **k),
    "analysis.equal_poles_rms_gap": lambda **k: importlib.import_module("ehdob_core.analysis").equal_poles_rms_gap(
        50.0, t_final=0.01, **k),
    "analysis.ranking_by_measure": lambda **k: importlib.import_module("ehdob_core.analysis").ranking_by_measure(
        {}, **k),
    "montecarlo.parameter_sweeps": lambda **k: importlib.import_module("ehdob_core.montecarlo").parameter_sweeps(
        (1.0,), ("K_a",), ("pid",), t_final=0.01, window=(0.0, 0.01), **k),
    "analysis.equal_poles_beating": lambda **k: importlib.import_module("ehdob_core.analysis").equal_poles_beating(
        30.0, 70.0, t_final=0.01, **k),
    "analysis.boundary_layer_sweep": lambda **k: importlib.import_module("ehdob_core.analysis").boundary_layer_sweep(
        [1.0], t_final=0.01, window=(0.0, 0.01), **k),
    "analysis.noise_sweep": lambda **k: importlib.import_module("ehdob_core.analysis").noise_sweep(
        "pid", [1e-3], (0.0, 0.01), t0=0.0, t_final=0.01, **k),
    "analysis.simulate_refusal": lambda **k: importlib.import_module("ehdob_core.analysis").simulate_refusal(
        "pid", 0.01, **k),
    "analysis.noise_part_std": lambda **k: importlib.import_module("ehdob_core.analysis").noise_part_std(
        "pid", 1e-3, t0=0.0, t_final=0.01, **k),
    "analysis.noise_seed_check": lambda **k: importlib.import_module("ehdob_core.analysis").noise_seed_check(
        "pid+dob", 1e-3, t0=0.0, t_final=0.01, **k),
    "digital.sampled_loop": lambda **k: importlib.import_module("ehdob_core.digital").sampled_loop("pid", 1e-3, **k),
    "digital.spectral_radius": lambda **k: importlib.import_module("ehdob_core.digital").spectral_radius("pid", 1e-3, **k),
    "digital.critical_sample_time": lambda **k: importlib.import_module("ehdob_core.digital").critical_sample_time("pid", **k),
    "digital.simulate_sampled": lambda **k: importlib.import_module("ehdob_core.digital").simulate_sampled("pid", 1e-3, 0.01, **k),
    "digital.diverges": lambda **k: importlib.import_module("ehdob_core.digital").diverges("pid", 1e-3, 0.01, **k),
    "digital.largest_held_offset": lambda **k: importlib.import_module("ehdob_core.digital").largest_held_offset(
        "pid", 1e-3, 0.5, 1.0, t_final=0.01, **k),
    "digital.critical_sample_time_by_simulation": lambda **k: importlib.import_module(
        "ehdob_core.digital").critical_sample_time_by_simulation("pid", 1e-3, 1e-2, t_final=0.01, **k),
    "digital.in_layer_spectral_radius": lambda **k: importlib.import_module(
        "ehdob_core.digital").in_layer_spectral_radius("gsmc", 1e-4, 1.0, **k),
    "digital.critical_boundary_layer": lambda **k: importlib.import_module(
        "ehdob_core.digital").critical_boundary_layer("gsmc", 1e-4, **k),
    "digital.sampled_chattering": lambda **k: importlib.import_module("ehdob_core.digital").sampled_chattering(
        "pid", [1e-3], t_final=0.01, **k),
    "digital.growth_per_sample": lambda **k: importlib.import_module("ehdob_core.digital").growth_per_sample(
        "pid", 1e-3, 10, **k),
    "digital.compare_sigma_rules": lambda **k: importlib.import_module("ehdob_core.digital").compare_sigma_rules(
        "gsmc", [1e-4], t_final=0.01, **k),
    "digital.dob_held_vs_emulation": lambda **k: importlib.import_module("ehdob_core.digital").dob_held_vs_emulation(
        [1e-3], t_final=0.01, window=(0.0, 0.01), **k),
    "digital.refusal_message": lambda **k: importlib.import_module("ehdob_core.digital").refusal_message(
        "pid", 1e-3, t_final=0.01, **k),
    "digital.critical_sample_times_by_method": lambda **k: importlib.import_module(
        "ehdob_core.digital").critical_sample_times_by_method(["pid"], ("zoh",), **k),
    "digital.sigma_rules_against": lambda **k: importlib.import_module("ehdob_core.digital").sigma_rules_against(
        "gsmc", [1e-4], t_final=0.01, **k),
    "digital.digital_boundary_layer": lambda **k: importlib.import_module("ehdob_core.digital").digital_boundary_layer(
        1e-4, grid=[1.0], around=(1.0,), t_final=0.01, window=(0.0, 0.01), **k),
    "analysis.boundary_layer_references": lambda **k: importlib.import_module(
        "ehdob_core.analysis").boundary_layer_references(t_final=0.01, window=(0.0, 0.01), **k),
    "analysis.switching_gain_sweep": lambda **k: importlib.import_module("ehdob_core.analysis").switching_gain_sweep(
        [2.0], [1.0], t_final=0.01, window=(0.0, 0.01), **k),
    "dob.G_UY": lambda **k: eh.dob.G_UY(**k),
    "dob.G_DY": lambda **k: eh.dob.G_DY(**k),
    "frames.FrameSet.index_of": lambda **k: _fs().index_of(tau=0.01, **k),
    "frames.TuningFrames": lambda **k: importlib.import_module("ehdob_core.frames").TuningFrames(
        [kernel_free.Axis(name="tau", label="τ", values=(0.01,))],
        [kernel_free.Frame(image=b"\x89PNG", alt="a frame")], **k),
    "frames.FrameSet.frame": lambda **k: _fs().frame(tau=0.01, **k),
    "model.controller_options": lambda **k: model.controller_options(**k),
    "model.controller_system": lambda **k: model.controller_system("pid", **k),
    "model.closed_loop_system": lambda **k: model.closed_loop_system("pid", **k),
    "model.closed_loop_interconnect": lambda **k: model.closed_loop_interconnect("pid", **k),
    "model.closed_loop_poles": lambda **k: model.closed_loop_poles("pid", **k),
    "montecarlo.run_monte_carlo": lambda **k: importlib.import_module("ehdob_core.montecarlo").run_monte_carlo(
        "pid", [PAPER], t_final=0.01, window=(0.0, 0.01), progress=False, **k),
    "options.SimOptions.from_kwargs": lambda **k: SimOptions.from_kwargs(**k),
    "options.SimOptions.replace": lambda **k: SimOptions().replace(**k),
    "params.PaperParams.replace": lambda **k: PAPER.replace(**k),
    "reproduce.cached_run": lambda **k: reproduce.cached_run("pid", 0.01, **k),
    "reproduce.simulate": lambda **k: reproduce.simulate("pid", 0.01, **k),
    "reproduce.run_paper_scenario": lambda **k: reproduce.run_paper_scenario(0.01, ("pid",), **k),
    "reproduce.lqr_scan": lambda **k: reproduce.lqr_scan(weights=(0.1,), t_final=0.01, **k),
    "sampled.sampled_controller": lambda **k: sampled.sampled_controller("pid", 1e-3, **k),
    "sampled.sampled_poles": lambda **k: sampled.sampled_poles("pid", 1e-3, **k),
    "sampled.sampled_spectral_radius": lambda **k: sampled.sampled_spectral_radius("pid", 1e-3, **k),
    "sampled.critical_sample_time": lambda **k: sampled.critical_sample_time("pid", **k),
    "sampled.sampled_loop": lambda **k: sampled.sampled_loop("pid", 1e-3, **k),
    "sampled.in_layer_spectral_radius": lambda **k: sampled.in_layer_spectral_radius("gsmc", 1e-4, 1.0, **k),
    "sampled.critical_boundary_layer": lambda **k: sampled.critical_boundary_layer("gsmc", 1e-4, **k),
    "simulate.simulate": lambda **k: eh.simulate("pid", 0.01, **k),
    "simulate.run": lambda **k: importlib.import_module("ehdob_core.simulate").run("pid", **k),
    "widgets.TuningDashboard": lambda **k: importlib.import_module("ehdob_core.widgets").TuningDashboard(**k),
    "widgets.TuningDashboard.update": lambda **k: importlib.import_module("ehdob_core.widgets").TuningDashboard(
        cache_size=0).update(**k),
}
#: **keywords passed on to another library, which validates them itself.
PASSED_ON = {"plotting.style": "matplotlib's Line2D keywords", "schemes.style": "matplotlib's Line2D keywords"}
#: Re-exports: the same function as the one checked under its home module.
_REEXPORTED_FROM = ("simulate", "reproduce")


def _public_functions_with_keywords():
    found = {}
    for modname in MODULES:
        mod = importlib.import_module(f"ehdob_core.{modname}")
        for name in getattr(mod, "__all__", []):
            obj = getattr(mod, name)
            items = [(name, obj)]
            if inspect.isclass(obj):
                items += [(f"{name}.{k}", getattr(obj, k)) for k, v in vars(obj).items()
                          if not k.startswith("_") and (callable(v) or isinstance(v, classmethod))]
            for qual, fn in items:
                try:
                    params = inspect.signature(fn).parameters.values()
                except (TypeError, ValueError):
                    continue
                if any(p.kind == p.VAR_KEYWORD for p in params):
                    found[f"{modname}.{qual}"] = fn
    return found


def test_every_public_function_with_keywords_has_an_example_call():
    found = _public_functions_with_keywords()
    missing = [n for n, fn in found.items() if n not in KEYWORD_CALLS and n not in PASSED_ON
               and not (n.split(".")[0] in _REEXPORTED_FROM and getattr(fn, "__module__", "").split(".")[-1]
                        != n.split(".")[0])]
    assert not missing, f"add an example call to KEYWORD_CALLS for {missing}"


@pytest.mark.parametrize("name", sorted(KEYWORD_CALLS))
def test_every_public_function_rejects_unknown_keywords(name):
    with pytest.raises(TypeError, match="bogus_keyword"):
        KEYWORD_CALLS[name](bogus_keyword=1.0)


# --------------------------------------------------------------------------- one check path
def test_check_reports_every_problem_at_once():
    opts = SimOptions.from_kwargs(Ts=1e-4, switch="eq", t_final=5e-5)
    report = eh.check("dob+gsmc", PAPER.replace(tau=1e-5, k=(-0.3, 0.2, 0.1)), opts)
    topics = {p.topic for p in report.errors}
    assert {"switch", "Ts", "tau", "theorem1"} <= topics, topics
    with pytest.raises(eh.SimulationRefused) as ei:
        report.raise_errors()
    assert all(p.message in str(ei.value) for p in report.errors) and ei.value.report is report
    assert isinstance(ei.value, ValueError)


def test_check_warns_without_refusing_and_the_result_carries_the_report():
    p = PAPER.replace(omega_h=50.0, tau=0.02)     # small-gain test fails (‖QΔ‖∞ ≈ 1.3), loop stable all the same
    warn = eh.check("pid+dob", p, SimOptions(robustness="warn"))
    assert warn.ok and [w.topic for w in warn.warnings if w.topic != "actuator"] == ["small_gain"] and warn.small_gain >= 1
    assert eh.check("pid+dob", p, SimOptions(robustness="refuse")).errors[0].topic == "small_gain"
    assert eh.check("pid+dob", p).small_gain is None      # robustness="ignore": not even computed
    with pytest.raises(eh.SimulationRefused, match="small-gain"):
        eh.simulate("pid+dob", 0.1, params=p, robustness="refuse")
    r = eh.simulate("pid+dob", 0.1, params=p, robustness="warn")
    assert r.report.small_gain == warn.small_gain and "small_gain" in [p.topic for p in r.problems]


def test_the_step_refinement_and_the_stability_test_come_from_the_check():
    fast = SimOptions.from_kwargs(t_final=0.2, measurement="differentiator", omega_f=1e6)
    rep = eh.check("pid", PAPER, fast)
    assert rep.ok and rep.h < options.DEFAULT_H and eh.simulate("pid", 0.2, measurement="differentiator",
                                                                 omega_f=1e6).h == rep.h
    bad = eh.check("pid+dob", PAPER.replace(omega_hn=30.0))
    assert bad.errors[0].topic == "stability" and np.max(bad.eigenvalues.real) > 0


# --------------------------------------------------------------------------- caches
def test_one_cache_policy_read_only_arrays_and_clear_caches():
    r = eh.simulate("pid+dob", 0.1)
    for name in ("t", "y", "v", "d_hat"):
        with pytest.raises(ValueError):
            getattr(r, name)[0] = 1.0                       # a run may be shared (memo): it is read-only
    ctrl = model.controller_block("pid+dob", PAPER, options.ControllerOptions())
    with pytest.raises(ValueError):
        ctrl.A[0, 0] = 1.0
    assert model.controller_block.cache_info().currsize > 0 and reproduce.cached_run("pid", 0.01) is not None
    eh.clear_caches()
    assert model.controller_block.cache_info().currsize == 0 and not reproduce._CACHE
    np.testing.assert_array_equal(eh.simulate("pid+dob", 0.1).y, r.y)     # rebuilt: the same run


# --------------------------------------------------------------------------- the source itself
def _sources():
    """Source of every module checked here: MODULES, and every module of the figures subpackage."""
    src = {f.stem: f.read_text(encoding="utf-8") for f in sorted(PACKAGE.glob("*.py")) if f.stem in MODULES}
    src.update({f"figures.{f.stem}": f.read_text(encoding="utf-8") for f in sorted(PACKAGE.glob("figures/*.py"))})
    return src


def test_no_scheme_is_identified_by_a_substring_of_its_name():
    pattern = re.compile(r"""["'](pid|dob|gsmc)["']\s+(not\s+)?in\s+\w|\.startswith\(["'](pid|dob|gsmc)""")
    hits = [f"{name}: {m.group(0)}" for name, src in _sources().items() for m in pattern.finditer(src)]
    assert not hits, hits


def test_no_module_imports_another_modules_private_names():
    bad = []
    for name, src in _sources().items():
        tree = ast.parse(src)
        modules = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level >= 1:
                bad += [f"{name}: from .{node.module} import {a.name}" for a in node.names
                        if a.name.startswith("_")]
                if node.module is None:
                    modules.update(a.asname or a.name for a in node.names)
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in modules \
                    and node.attr.startswith("_") and not node.attr.startswith("__"):
                bad.append(f"{name}: {node.value.id}.{node.attr}")
    assert not bad, bad


def test_no_function_over_80_lines_and_no_class_over_300():
    long_ = []
    for name, src in _sources().items():
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                n = node.end_lineno - node.lineno + 1
                first = node.body[0]
                if isinstance(first, ast.Expr) and isinstance(getattr(first, "value", None), ast.Constant) \
                        and isinstance(first.value.value, str):
                    n -= first.end_lineno - first.lineno + 1          # docstrings aside
                if n > (300 if isinstance(node, ast.ClassDef) else 80):
                    long_.append(f"{name}.{node.name}: {n} lines")
    assert not long_, long_


def test_checks_is_what_every_caller_uses():
    # the dashboard, the frames and the CLI do not test stability on their own (the Monte Carlo reports
    # the small-gain number of every drawn plant as a result, not as a check)
    for name, src in _sources().items():
        if name in ("widgets", "frames", "__main__", "tuning"):
            for needle in ("sampled_spectral_radius(", "small_gain_margin(", "check_theorem1(", "closed_loop_poles("):
                assert needle not in src, f"{name} calls {needle} itself"
    assert checks.check is eh.check


def test_one_blas_thread_limits_every_loaded_blas():
    # numpy and scipy wheels bundle one OpenBLAS each: the limit must reach both (a controller created before
    # scipy.linalg was imported missed scipy's, and small expm/eig calls ran 10x slower on a busy machine)
    from threadpoolctl import threadpool_info
    from ehdob_core.blas import single_blas_thread
    with single_blas_thread():
        threads = [d["num_threads"] for d in threadpool_info() if d["user_api"] == "blas"]
    assert threads and all(n == 1 for n in threads), threads
