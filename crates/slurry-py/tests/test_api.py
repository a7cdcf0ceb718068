"""The Python package against the CLI: for the same input, the same summary.json values.

The CLI binary is $SLURRY_MPS_BIN, else target/release/slurry-mps of the repository
(built by `cargo build --release` or the CI's `cargo test --release`); a missing binary
fails the tests instead of skipping them.
"""

import csv
import json
import os
import subprocess
import threading
import time
from pathlib import Path

import pytest

import slurry_mps as sm

ROOT = Path(__file__).resolve().parents[3]
BIN = Path(os.environ.get("SLURRY_MPS_BIN", ROOT / "target" / "release" / "slurry-mps"))

# Keys that measure the machine, not the result.
TIMING_KEYS = {"wall_time_s", "particle_steps_per_s", "time_split_s"}


def cli(*args, out=None, expect_ok=True):
    """Run the CLI (in the repository root, as a user would) and return (process,
    summary.json of OUT or None)."""
    assert BIN.exists(), f"the CLI binary {BIN} is missing: run cargo build --release"
    cmd = [str(BIN), *map(str, args)]
    if out is not None:
        cmd += ["--out", str(out)]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if expect_ok:
        assert p.returncode == 0, p.stderr
    summary = None
    if out is not None and (Path(out) / "summary.json").exists():
        summary = json.loads((Path(out) / "summary.json").read_text())
    return p, summary


def strip(v, drop=()):
    """`v` without the timing keys (recursively) and the top-level keys in `drop`."""
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k not in TIMING_KEYS and k not in drop}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {h: [float(r[j]) for r in body] for j, h in enumerate(header)}


def test_mix_case_equals_cli(tmp_path):
    _, want = cli("mix", "--case", "Case-2", out=tmp_path)
    got = sm.mix("Case-2")
    assert dict(got) == want
    # Table 2's density of Case-2 from its proportions (recorded).
    assert got["density_kg_m3"] == pytest.approx(1191.65, abs=0.5)


def test_mix_dict_equals_cli_file(tmp_path):
    m = {"name": "trial", "cement_kg_m3": 250.0, "bentonite_kg_m3": 25.0,
         "accelerator_kg_m3": 10.0, "water_kg_m3": 906.65}
    f = tmp_path / "mix.toml"
    f.write_text("".join(
        f'{k} = "{v}"\n' if isinstance(v, str) else f"{k} = {v!r}\n" for k, v in m.items()))
    _, want = cli("mix", f, out=tmp_path / "out")
    assert dict(sm.mix(m)) == want


def test_emulator_predict_equals_cli(tmp_path):
    _, want = cli("emulator", "predict", "--yield-stress", 10, "--plastic-viscosity", 2,
                  "--density", 1191, "--quiet", out=tmp_path)
    got = sm.emulator_predict(10.0, 2.0, 1191.0)
    assert dict(got) == want
    assert got["spread_mm"] > 0 and got["spread_std_mm"] > 0


def test_invert_paper_data_equals_cli(tmp_path):
    _, want = cli("invert", "--case", "all", "--quiet", out=tmp_path)
    got = sm.invert(case="all")
    assert strip(dict(got)) == strip(want, drop={"figures"})
    frame = got.to_frame()
    assert list(frame["case"]) == ["Case-1", "Case-1", "Case-2", "Case-2", "Case-2"]
    # Where the spread falls with age, the yield stress rises (issue 16), in both cases.
    assert all(a["yield_stress_rises_where_spread_falls"] for a in got["ageing"])


def test_invert_user_records_equal_cli_csv(tmp_path):
    records = [
        {"case": "Case-1", "age_min": 0.0, "spread_mm": 245.0, "stop_time_s": 0.35},
        {"case": "Case-1", "age_min": 30.0, "spread_mm": 230.0, "stop_time_s": None},
        {"case": "Case-1", "age_min": 60.0, "spread_mm": 215.0, "stop_time_s": float("nan")},
    ]
    f = tmp_path / "spreads.csv"
    f.write_text("case,age_min,spread_mm,stop_time_s\nCase-1,0,245,0.35\n"
                 "Case-1,30,230,\nCase-1,60,215,\n")
    _, want = cli("invert", "--data", f, "--quiet", out=tmp_path / "out")
    got = sm.invert(records, out_dir=tmp_path / "py")
    assert strip(got["entries"]) == strip(want["entries"])
    py_written = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert strip(py_written["entries"]) == strip(want["entries"])
    assert (tmp_path / "py" / "posterior.csv").read_text() == \
        (tmp_path / "out" / "posterior.csv").read_text()


def test_bleed_1d_equals_cli(tmp_path):
    _, want = cli("bleed-1d", "--case", "Case-1", "--band-samples", 0, "--quiet",
                  out=tmp_path)
    got = sm.bleed_1d("Case-1", "time-dependent", band_samples=0)
    assert strip(dict(got)) == strip(want)
    # The consolidation model's calibration point: 2.5 % after 24 h (recorded 2.49995).
    assert got["bleeding_rate_percent"] == pytest.approx(2.49995, abs=1e-4)
    kin = read_csv(tmp_path / "bleeding_kinetics.csv")
    series = got.series["kinetics"]
    assert list(series) == ["time_h", "bleeding_percent"]
    for k in series:
        assert series[k] == pytest.approx(kin[k], rel=1e-12, abs=1e-12)


def test_bleed_1d_is_deterministic():
    a = sm.bleed_1d("Case-2", "time-dependent", band_samples=4, seed=3)
    b = sm.bleed_1d("Case-2", "time-dependent", band_samples=4, seed=3)
    assert strip(dict(a)) == strip(dict(b))


def test_assess_equals_cli(tmp_path):
    example = ROOT / "examples" / "mix-assess.toml"
    _, want = cli("assess", example, "--samples", 200, "--quiet", out=tmp_path)
    got = sm.assess(example, samples=200)
    assert strip(dict(got)) == strip(want)


def test_assess_out_dir_writes_the_cli_directory(tmp_path):
    example = ROOT / "examples" / "mix-assess.toml"
    cli("assess", example, "--samples", 200, "--quiet", out=tmp_path / "cli")
    got = sm.assess(example, samples=200, out_dir=tmp_path / "py")
    names = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert sorted(p.name for p in (tmp_path / "py").iterdir()) == names
    assert "inverted_rheology.csv" in names and "report.html" in names
    assert (tmp_path / "py" / "inverted_rheology.csv").read_text() == \
        (tmp_path / "cli" / "inverted_rheology.csv").read_text()
    written = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert strip(written) == strip(dict(got))
    # The report names the emulator, and Case-2's 50 min tau_y is invert's 40.07 Pa.
    assert "flow-test emulator" in (tmp_path / "py" / "report.md").read_text()
    assert got["inverted_rheology"][1]["yield_stress_pa"] == pytest.approx(40.068, abs=5e-3)


def _interrupted(code, tmp_path, after_s):
    """Run `code` in a fresh interpreter, send SIGINT after `after_s` seconds; return
    (return code, stderr, seconds from the signal to the exit)."""
    import signal
    import sys

    # A shell starts background jobs with SIGINT ignored, and Python installs its
    # KeyboardInterrupt handler only where SIGINT has its default action: restore it in
    # the child, so the test sees what a user's Ctrl-C does however the suite was started.
    p = subprocess.Popen([sys.executable, "-c", code], cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(after_s)
    assert p.poll() is None, "the call ended before the signal"
    p.send_signal(signal.SIGINT)
    t0 = time.perf_counter()
    _, err = p.communicate(timeout=120)
    return p.returncode, err, time.perf_counter() - t0


def test_ctrl_c_interrupts_a_long_flow(tmp_path):
    """SIGINT during a 2 mm flow test (minutes) raises KeyboardInterrupt within seconds."""
    code = ("import slurry_mps as sm\n"
            "try:\n    sm.flow(yield_stress_pa=15.0, plastic_viscosity_pa_s=0.5)\n"
            "except KeyboardInterrupt:\n    print('interrupted'); raise\n")
    rc, err, dt = _interrupted(code, tmp_path, 6.0)
    assert rc != 0 and "KeyboardInterrupt" in err, err
    assert dt < 60.0, dt  # Ctrl-C is checked every 20 steps (about 0.4 s each at 2 mm)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_ctrl_c_interrupts_reproduce_and_leaves_no_files(tmp_path):
    code = "import slurry_mps as sm\nsm.reproduce('rep')\n"
    rc, err, dt = _interrupted(code, tmp_path, 10.0)
    assert rc != 0 and "KeyboardInterrupt" in err, err
    assert not (tmp_path / "rep").exists()


def test_flow_equals_cli(tmp_path):
    args = dict(dim=2, particle_size_mm=4.0, yield_stress_pa=30.0,
                plastic_viscosity_pa_s=1.0, max_time_s=1.0)
    flags = []
    for k, v in {"--dim": 2, "--particle-size": 4, "--yield-stress": 30,
                 "--plastic-viscosity": 1, "--max-time": 1}.items():
        flags += [k, v]
    _, want = cli("flow", *flags, "--quiet", "--threads", 1, out=tmp_path)
    seen = []
    got = sm.flow(progress=seen.append, **args)
    assert strip(dict(got)) == strip(want)
    assert seen and 0.0 <= seen[-1] <= 1.0
    ours = got.series["flow"]
    theirs = read_csv(tmp_path / "flow_series.csv")
    assert list(ours) == list(theirs)
    for k in ours:
        assert ours[k] == pytest.approx(theirs[k], rel=1e-12, abs=1e-12)


def test_flow_releases_the_gil():
    """A Python thread keeps running while a flow test runs in another."""
    ticks = []
    done = threading.Event()

    def run():
        sm.flow(dim=2, particle_size_mm=4.0, yield_stress_pa=30.0,
                plastic_viscosity_pa_s=1.0, max_time_s=1.0)
        done.set()

    t = threading.Thread(target=run)
    t.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.01)
    t.join()
    assert len(ticks) > 10


def test_bad_input_raises_the_cli_message(tmp_path):
    p, _ = cli("emulator", "predict", "--yield-stress", 1000, "--plastic-viscosity", 2,
               out=tmp_path, expect_ok=False)
    assert p.returncode == 1
    assert not (tmp_path / "summary.json").exists()
    with pytest.raises(sm.SlurryError) as e:
        sm.emulator_predict(1000.0, 2.0)
    assert "error: " + str(e.value) == p.stderr.strip()


def test_unknown_option_is_an_error():
    with pytest.raises(sm.SlurryError, match="unknown field `spread_sigma`"):
        sm.invert(spread_sigma=3)


@pytest.mark.slow
def test_reproduce_equals_cli(tmp_path):
    """The whole study from Python and from the CLI: the same summary and report."""
    got = sm.reproduce(tmp_path / "py")
    _, want = cli("reproduce", "--quiet", out=tmp_path / "cli")

    def clean(v):
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items() if k not in TIMING_KEYS}
        if isinstance(v, list):
            return [clean(x) for x in v]
        return v

    assert clean(dict(got)) == clean(want)
    assert json.loads((tmp_path / "py" / "summary.json").read_text()) == got
    for f in ["table8.csv", "posterior.csv"]:
        assert (tmp_path / "py" / f).read_text() == (tmp_path / "cli" / f).read_text()
    assert (tmp_path / "py" / "report.html").stat().st_size > 100_000


def test_flow_is_the_same_on_one_thread():
    """Determinism as in Rust: a flow test on one worker thread (set_threads(1), in a fresh
    interpreter) equals the same test on all cores."""
    import sys

    args = dict(dim=2, particle_size_mm=4.0, yield_stress_pa=30.0,
                plastic_viscosity_pa_s=1.0, max_time_s=1.0)
    code = ("import json, slurry_mps as sm; sm.set_threads(1); "
            f"r = sm.flow(**{args!r}); print(json.dumps([r, r.series]))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    one_summary, one_series = json.loads(p.stdout)
    many = sm.flow(**args)
    assert strip(one_summary) == strip(dict(many))
    assert one_series == many.series


def test_set_threads_rejects_zero():
    with pytest.raises(sm.SlurryError, match="threads must be >= 1"):
        sm.set_threads(0)


def test_invert_user_density_equals_cli(tmp_path):
    """A user's mix at its own density: the records' density_kg_m3 as in `--data`; by
    similarity τy scales with ρ at equal spread (recorded: 1500/1191 of the 1191 value)."""
    f = tmp_path / "mine.csv"
    f.write_text("case,age_min,spread_mm,density_kg_m3\nmine,0,245,1500\n")
    _, want = cli("invert", "--data", f, "--quiet", out=tmp_path / "out")
    got = sm.invert([{"case": "mine", "age_min": 0, "spread_mm": 245, "density_kg_m3": 1500}])
    assert strip(got["entries"]) == strip(want["entries"])
    base = sm.invert([{"case": "mine", "age_min": 0, "spread_mm": 245}])
    e, b = got["entries"][0], base["entries"][0]
    assert e["density_kg_m3"] == 1500.0 and b["density_kg_m3"] == 1191.0
    assert e["yield_stress_pa"] == pytest.approx(b["yield_stress_pa"] * 1500 / 1191, rel=1e-9)
    with pytest.raises(sm.SlurryError, match="outside the emulator's validated range"):
        sm.invert([{"case": "mine", "age_min": 0, "spread_mm": 245, "density_kg_m3": 2900}])
