"""`maglev report` (issue 27): its ISO zone, margins and ranges equal `maglev analyze --json`'s;
each format (html, json, pdf) is produced; bad input is one line and exit 2; every JSON key is
documented in docs/report.md; the standards' limits and the claim table's arithmetic."""

import json
import math
import re
from pathlib import Path

import pytest

from maglev_core.cli import main
from maglev_core.report import claims, standards

DOC = Path(__file__).resolve().parents[1] / "docs" / "report.md"


def _run(capsys, argv):
    code = main(argv)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


@pytest.fixture(scope="module")
def analyzed():
    """`maglev analyze xu2017 --json`, once."""
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        assert main(["analyze", "xu2017", "--json"]) == 0
    return json.loads(buf.getvalue())


@pytest.fixture(scope="module")
def reported():
    """`maglev report xu2017 --format json`, once."""
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        assert main(["report", "xu2017", "--format", "json"]) == 0
    return json.loads(buf.getvalue())


def test_iso_zone_margins_and_ranges_equal_analyze(analyzed, reported):
    m = analyzed["margins"]
    assert [a["axis"] for a in reported["axes"]] == ["x", "y"]
    for axis in reported["axes"]:
        for key, value in m.items():
            assert axis[key] == value, key          # the same function: equal, not close
    assert reported["axes"][0]["iso_zone"] == "C"
    assert reported["ranges"]["kg"] == analyzed["ranges"]["kg"]
    assert reported["ranges"]["krc"] == analyzed["ranges"]["krc"]
    assert reported["ranges"]["rc_stable_speed_hz"] == analyzed["rc_stable_speed_hz"]
    # the claim of Fig. 4 reads the same continuous k_g limit
    kg = next(c for c in reported["claims"] if c["claim"].startswith("k_g"))
    assert kg["simulated"] == analyzed["ranges"]["kg"]["continuous"][1]


def test_the_json_report_assesses_against_the_limits(reported):
    u = reported["unbalance_response"]
    assert u["at_set_speed"]["speed_hz"] == reported["values"]["speed_hz"]
    assert u["clearance_limit_um"] == pytest.approx(0.75 * 2 * reported["values"]["clearance_um"])
    for s, pp, avl, ok, stable in zip(u["speeds_hz"], u["pp_um"], u["allowable_um"], u["within_limits"], u["stable"]):
        assert avl == pytest.approx(min(25.4, 25.4 * math.sqrt(12000.0 / (60 * s))))
        assert (pp is None) == (not stable) and (ok is None) == (not stable)
        if stable:
            assert 0 < pp and ok == (pp < avl and pp < u["clearance_limit_um"])
    # RC as set is unstable below ≈ 65 Hz: those speeds are not assessed
    low = [st for s, st in zip(u["speeds_hz"], u["stable"]) if s < 60]
    assert low and not any(low)
    rows = reported["modes"]["rows"]
    assert rows and all(r["f_hz"] > 0 for r in rows)
    for r in rows:
        assert r["required_separation_pct"] == pytest.approx(
            standards.required_separation_pct(standards.amplification_factor(r["zeta"])))
        assert r["separation_pct"]["1x"] == pytest.approx(100 * abs(r["f_hz"] - 200.0) / 200.0)
    names = {c["claim"]: c for c in reported["claims"]}
    assert names["C_g + RC on: p-p coil current"]["reproduces"] is False       # 0.028 A vs the paper's 0.017 A
    assert names["PID only: DC coil current"]["reproduces"] is True
    assert reported["at_paper_values"] is True and all(a["meaningful"] for a in reported["axes"])


def test_every_json_key_is_documented(reported):
    doc = DOC.read_text(encoding="utf-8")
    keys = set(reported) | set(reported["unbalance_response"]) | set(reported["unbalance_response"]["at_set_speed"])
    keys |= set(reported["modes"]) | set(reported["modes"]["rows"][0]) | set(reported["claims"][0])
    keys |= set(reported["axes"][0]) | set(reported["axes"][1]) | set(reported["ranges"])
    missing = sorted(k for k in keys if f"`{k}`" not in doc and f"`{k}." not in doc and f".{k}`" not in doc)
    assert not missing, missing


def test_html_and_pdf_are_produced(tmp_path, capsys):
    html_path, pdf_path = tmp_path / "r.html", tmp_path / "r.pdf"
    code, out, err = _run(capsys, ["report", "xu2017", "--set", "kg=600", "--format", "html", "-o", str(html_path)])
    assert code == 0 and out == "" and "done" in err
    text = html_path.read_text(encoding="utf-8")
    assert text.startswith("<!doctype html>") and text.rstrip().endswith("</html>")
    pngs = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)
    assert len(pngs) == 3 and all(len(p) > 10000 for p in pngs)     # |S|, modes vs speed, unbalance
    assert "kg = 600" in text and "ISO 14839-3:2006" in text and "25.4·√(12000/N)" in text
    assert "http://" not in text and "https://" not in text and "<script" not in text   # standalone, static
    code, out, err = _run(capsys, ["report", "hu2009", "--format", "pdf", "-o", str(pdf_path)])
    assert code == 0
    data = pdf_path.read_bytes()
    assert data.startswith(b"%PDF") and data.rstrip().endswith(b"%%EOF")
    assert len(re.findall(rb"/Type\s*/Page\b", data)) >= 1


@pytest.mark.parametrize("argv, words", [
    (["report", "nosuch"], "unknown preset"),
    (["report", "xu2017", "--set", "kg=abc"], "kg"),
    (["report", "xu2017", "--set", "kg=1e9"], "kg"),
    (["report", "xu2017", "--set", "nosuch=1"], "unknown parameter"),
    (["report", "xu2017", "--format", "xml"], "invalid choice"),
    (["report", "xu2017", "--format", "pdf"], "needs -o"),
    (["report", "xu2017", "-o", "/dev/null"], "/dev/null"),
    (["report", "xu2017", "-o", "/nonexistent-folder/r.html"], "does not exist"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, words):
    code, out, err = _run(capsys, argv)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and words in err and "Traceback" not in err


def test_an_unstable_loop_is_not_given_a_meaningful_zone_and_off_parts_are_not_compared(capsys):
    code, out, _ = _run(capsys, ["report", "xu2017", "--set", "kg=2000", "--set", "enable_rc=false",
                                 "--format", "json"])
    assert code == 0
    rep = json.loads(out)
    assert rep["verdict"]["level"] == "unstable" and rep["at_paper_values"] is False
    assert all(a["meaningful"] is False and "unstable" in a["why"] for a in rep["axes"])
    rows = {c["claim"]: c for c in rep["claims"]}
    assert rows["p-p reduction"]["reproduces"] is None and "enable_rc" in rows["p-p reduction"]["not_compared"]
    assert rows["PID only: DC coil current"]["not_compared"] is None


def test_table_axes_equal_analyze(capsys):
    code, out, _ = _run(capsys, ["analyze", "hu2009", "--json"])
    assert code == 0
    axes = json.loads(out)["axes"]
    code, out, _ = _run(capsys, ["report", "hu2009", "--format", "json"])
    assert code == 0
    rep = json.loads(out)
    assert [a["axis"] for a in rep["axes"]] == list(axes)
    for a in rep["axes"]:
        for key, value in axes[a["axis"]]["margins"].items():
            assert a[key] == value
        assert rep["ranges"][a["axis"]]["kp_range_sampled"] == axes[a["axis"]]["kp_range_sampled"]
    assert rep["modes"] is None and rep["unbalance_response"] is None


def test_standards_limits():
    assert standards.allowable_vibration_um(200.0) == pytest.approx(25.4)          # 12000 rpm
    assert standards.allowable_vibration_um(400.0) == pytest.approx(25.4 / math.sqrt(2))
    assert standards.allowable_vibration_um(50.0) == pytest.approx(25.4)           # capped
    assert standards.clearance_limit_um(150.0) == pytest.approx(225.0)
    assert standards.required_separation_pct(2.4) == 0.0
    assert standards.required_separation_pct(4.0) == pytest.approx(17 * (1 - 1 / 2.5))
    assert standards.required_separation_pct(math.inf) == 17.0
    assert standards.amplification_factor(0.1) == pytest.approx(5.0)
    assert [z["below_db"] for z in standards.ISO_14839_3["zones"]] == [9.5, 12.0, 14.0, None]


def test_claim_table_arithmetic():
    scen = {"metrics": {"before": {"dc_current_A": 0.30, "pp_current_A": 0.36}, "after": {"dc_current_A": -2e-3},
                        "pp_reduction_pct": None}}
    rows = {r["claim"]: r for r in claims.table("bearing", scen, {"kg": {"continuous": [0.0, 1000.0]}})}
    dc = rows["PID only: DC coil current"]
    assert dc["deviation_pct"] == pytest.approx(20.0) and dc["reproduces"] is False
    assert rows["PID only: p-p coil current"]["reproduces"] is True and rows["PID only: p-p coil current"]["fitted"]
    assert rows["C_g + RC on: DC coil current"]["simulated"] == pytest.approx(2e-3)
    assert rows["C_g + RC on: DC coil current"]["reproduces"] is False
    assert rows["p-p reduction"]["simulated"] is None and rows["p-p reduction"]["reproduces"] is None
    assert rows["k_g stable upper limit (continuous)"]["deviation_pct"] == pytest.approx(100 * (1000 / 934 - 1))
