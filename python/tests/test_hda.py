"""The hda package against the hda command of the same build: the same
documents for analyze, design and verify, the same numbers for modes and frf,
the same located messages and exit statuses for bad input, and the example
of docs/python.md run as written.  Run from the repository root with BUILD set
to the build tree (make check does: tests/cli/python.sh)."""

import json
import os
import random
import re
import subprocess

import numpy as np
import pytest
import yaml

import hda

BUILD = os.environ.get("BUILD", "build")
HDA = os.path.join(BUILD, "bin", "hda")
EX = "configs/examples"
# Several kinds of example: CLD, AD, ACLD, a hybrid, a temperature range, a clamped beam.
ANALYZED = ["paper-cantilever", "slow-amplifier", "acld-hybrid", "ad-tuned", "temperature-range",
            "clamped-steel", "table3-ISD112-full"]
DESIGNED = ["paper-cantilever", "experiment-2020", "temperature-20C"]


def cli(*args, status=(0,)):
    p = subprocess.run([HDA, *args], capture_output=True, text=True, timeout=600)
    assert p.returncode in status, f"hda {' '.join(args)}: exit {p.returncode}\n{p.stderr}"
    return p


def cli_json(*args, status=(0,)):
    return json.loads(cli(*args, status=status).stdout)


def config(name):
    return os.path.join(EX, name + ".yaml")


def without(doc, keys=("seconds",)):
    """doc without the members a run may change (design's run time)."""
    if isinstance(doc, dict):
        return {k: without(v, keys) for k, v in doc.items() if k not in keys}
    if isinstance(doc, list):
        return [without(v, keys) for v in doc]
    return doc


def test_library_is_the_build_trees():
    assert os.path.samefile(hda.library_path(), os.path.join(BUILD, "lib", "libhda.so"))


@pytest.mark.parametrize("name", ANALYZED)
def test_analyze_is_the_cli_document(name):
    got = hda.analyze(config(name))
    want = cli_json("analyze", "--json", config(name))
    assert got == want


def test_analyze_modes_option():
    got = hda.analyze(config("paper-cantilever"), modes=2)
    assert [m["index"] for m in got["modes"]] == [1, 2]
    assert got == cli_json("analyze", "--json", "--modes", "2", config("paper-cantilever"))


@pytest.mark.parametrize("name", ["paper-cantilever", "acld-hybrid"])
def test_analyze_of_a_dict_is_that_of_its_file(name):
    with open(config(name)) as f:
        d = yaml.safe_load(f)
    assert hda.analyze(d) == hda.analyze(config(name))


@pytest.mark.parametrize("name", DESIGNED)
def test_design_and_verify_are_the_cli_documents(name, tmp_path):
    layout = tmp_path / "layout.yaml"
    want = cli_json("design", "--json", "-o", str(layout), config(name), status=(0, 1))
    got = hda.design(config(name))
    assert without(got) == without(want)
    assert got["seconds"] >= 0 and got["evaluated"] == want["evaluated"]
    assert all(r["severity"] in ("error", "warning") for r in got["rules"])
    assert hda.verify(str(layout)) == cli_json("verify", "--json", str(layout), status=(0, 1))


def test_design_jobs_give_the_same_design():
    one = hda.design(config("experiment-2020"), jobs=1)
    two = hda.design(config("experiment-2020"), jobs=2)
    assert without(one) == without(two)


def test_recommend_is_the_cli_document():
    assert hda.recommend(config("paper-cantilever")) == cli_json("recommend", "--json",
                                                                  config("paper-cantilever"))


@pytest.mark.parametrize("name", ["paper-cantilever", "acld-hybrid", "clamped-steel"])
def test_modes_are_the_cli_frequencies(name):
    got = hda.modes(config(name))
    doc = cli_json("modes", "--json", config(name))
    want = np.array([m["frequency_hz"] for m in doc["modes"] if m["kind"] == "bending"])
    assert isinstance(got, np.ndarray) and got.dtype == float and got.shape == want.shape
    # The CLI prints 9 significant digits.
    np.testing.assert_allclose(got, want, rtol=1e-8)
    got3 = hda.modes(config(name), n=3)
    np.testing.assert_allclose(got3, want[:3], rtol=1e-8)


def frf_csv(*args):
    rows = cli("frf", "--csv", *args).stdout.splitlines()
    assert rows[0] == "frequency_hz,magnitude_m_per_n,phase_deg"
    return np.array([[float(x) for x in r.split(",")] for r in rows[1:]])


def cli_grid(lo, hi, n):
    """The frequencies of `hda frf --points n --band lo:hi`, computed as
    hda_frf_log_grid() does (the CSV's 9 digits are too few at a sharp peak)."""
    return np.array([lo * (hi / lo) ** (k / (n - 1)) for k in range(n)])


def assert_frf_matches(H, table):
    assert isinstance(H, np.ndarray) and H.dtype == np.complex128
    # The CSV prints |H| to 9 significant digits (relative error up to 5e-9)
    # and the phase to 6; phases compare on the circle, where -180 is 180.
    np.testing.assert_allclose(np.abs(H), table[:, 1], rtol=6e-9, atol=0)
    dphase = np.angle(np.exp(1j * (np.angle(H) - np.radians(table[:, 2]))))
    np.testing.assert_array_less(np.degrees(np.abs(dphase)), 1e-5 * np.maximum(1, np.abs(table[:, 2])))


@pytest.mark.parametrize("name", ["paper-cantilever", "slow-amplifier", "acld-hybrid"])
def test_frf_at_the_cli_grid(name):
    table = frf_csv("--points", "60", "--band", "1:1000", config(name))
    f = cli_grid(1.0, 1000.0, 60)
    np.testing.assert_allclose(f, table[:, 0], rtol=1e-8)  # 9 digits
    assert_frf_matches(hda.frf(config(name), f), table)


def test_frf_open_loop():
    table = frf_csv("--points", "40", "--band", "2:500", "--open", config("ad-tuned"))
    f = cli_grid(2.0, 500.0, 40)
    assert_frf_matches(hda.frf(config("ad-tuned"), f, open_loop=True), table)
    closed = hda.frf(config("ad-tuned"), f)
    assert np.max(np.abs(closed - table[:, 1])) > 0  # the loop changes the response


def test_frf_seeded_grids():
    """Random grids (points, band) against the CLI's; the seed is in the message."""
    seed = int(os.environ.get("HDA_PY_SEED", random.randrange(1 << 30)))
    rnd = random.Random(seed)
    for _ in range(5):
        n = rnd.randint(2, 80)
        lo = 10 ** rnd.uniform(0, 2)
        hi = lo * 10 ** rnd.uniform(0.3, 1.5)
        table = frf_csv("--points", str(n), "--band", f"{lo:.17g}:{hi:.17g}",
                        config("paper-cantilever"))
        H = hda.frf(config("paper-cantilever"), cli_grid(lo, hi, n))
        try:
            assert_frf_matches(H, table)
        except AssertionError as e:
            raise AssertionError(f"HDA_PY_SEED={seed}: {n} points {lo}-{hi} Hz: {e}") from None


def cli_error(*args):
    p = subprocess.run([HDA, *args], capture_output=True, text=True, timeout=60)
    lines = [line for line in p.stderr.splitlines() if line.startswith("hda: ") and "warning" not in line]
    return p.returncode, lines[-1][len("hda: "):]


def test_bad_key_raises_the_cli_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    text = open(config("paper-cantilever")).read().replace("  thickness: 2 mm", "  thicknes: 2 mm", 1)
    assert text != open(config("paper-cantilever")).read()
    bad.write_text(text)
    status, message = cli_error("analyze", str(bad))
    assert status == 2 and re.search(r"bad\.yaml:\d+:\d+: beam\.thicknes: unknown key", message)
    for call in (hda.analyze, hda.design, hda.verify, hda.modes):
        with pytest.raises(hda.HdaError) as e:
            call(str(bad))
        assert e.value.status == 2 and e.value.message == message
    with pytest.raises(hda.HdaError) as e:
        hda.frf(str(bad), [10.0])
    assert e.value.status == 2 and e.value.message == message


def test_bad_dict_is_located():
    with pytest.raises(hda.HdaError) as e:
        hda.analyze({"hda": 1, "beam": {"lenght": 1}})
    assert e.value.status == 2
    assert re.match(r"<dict>:1:\d+: beam\.lenght: unknown key 'lenght'", e.value.message)
    assert "exit status 2" in str(e.value)


def test_missing_file():
    with pytest.raises(hda.HdaError) as e:
        hda.analyze("no-such-config.yaml")
    assert e.value.status == 2 and "no-such-config.yaml" in e.value.message


def test_bad_options_are_refused():
    with pytest.raises(hda.HdaError) as e:
        hda.analyze(config("paper-cantilever"), modes=0)
    assert e.value.status == 2 and "options:1:" in e.value.message and "modes" in e.value.message
    with pytest.raises(hda.HdaError) as e:
        hda.design(config("paper-cantilever"), jobs=100000)
    assert e.value.status == 2 and "jobs" in e.value.message
    with pytest.raises(ValueError):
        hda.frf(config("paper-cantilever"), [])
    with pytest.raises(ValueError):
        hda.frf(config("paper-cantilever"), [10.0, float("nan")])
    with pytest.raises(TypeError):
        hda.analyze(42)


def test_no_plugins_unknown_method(tmp_path, monkeypatch):
    """With no plugins on the path, a config naming cld is bad input (2)."""
    empty = tmp_path / "plugins"
    empty.mkdir()
    monkeypatch.setenv("HDA_PLUGIN_PATH", str(empty))
    with pytest.raises(hda.HdaError) as e:
        hda.analyze(config("table3-ISD112-full"))
    assert e.value.status == 2
    assert re.search(r"table3-ISD112-full\.yaml:\d+:\d+: patches\[0\]\.method: unknown method 'cld'",
                     e.value.message)


def test_broken_plugin_is_exit_status_4(tmp_path, monkeypatch):
    """A cld.so that is no shared object: the message and status 4 of the
    command given the same plugin directory."""
    d = tmp_path / "plugins"
    d.mkdir()
    (d / "cld.so").write_text("not a shared object\n")
    status, message = cli_error("--plugin-dir", str(d), "analyze", config("table3-ISD112-full"))
    assert status == 4 and "cld" in message
    monkeypatch.setenv("HDA_PLUGIN_PATH", str(d))
    with pytest.raises(hda.HdaError) as e:
        hda.analyze(config("table3-ISD112-full"))
    assert (e.value.status, e.value.message) == (status, message)


def test_docs_python_md_runs(tmp_path):
    """Every ```python block of docs/python.md, in order, in one namespace."""
    text = open("docs/python.md").read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "docs/python.md has no python block"
    ns = {}
    for b in blocks:
        exec(compile(b, "docs/python.md", "exec"), ns)
