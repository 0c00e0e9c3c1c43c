"""`python -m pingpong eval-prediction` on the committed real flights, and its argument checks.

The bounds are the numbers measured with the estimators of 2026-12-21 (docs/real-flights.md)
plus a margin; they are upper bounds on errors and counts, so a better estimator passes them.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pingpong.__main__ import main

REPO = Path(__file__).resolve().parents[2]
REAL = REPO / "data" / "real-flights-125hz" / "trajectories.csv"
PNG = b"\x89PNG\r\n\x1a\n"


def _exit_code(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    with pytest.raises(SystemExit) as e:
        main(argv)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return int(e.value.code or 0), err


def test_eval_prediction_on_the_real_flights(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out, png = tmp_path / "real.json", tmp_path / "real.png"
    argv = ["eval-prediction", "--tracks", str(REAL), "--fit-table", "--observe-frames", "20", "--json", str(out), "--plot", str(png)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "table fit: top at" in text and "Physics-only" in text and "pingpong" in text
    s = json.loads(out.read_text())
    # Facts of the data set: 100 flights, 92 with a bounce and a rising crossing of 0.25 m.
    assert s["flights"] == 100 and s["scored"] == 92
    assert s["table_fit"]["bounces_used"] >= 90
    # Measured at 9e02e8f: 14.5, 42.5 / 21.9 / 16.2 mm, 5.5 ms at 150 ms (docs/real-flights.md).
    assert s["bounce_pos_err_mm_median"] <= 20.0
    assert s["crossing_pos_err_mm_median_300"] <= 50.0
    assert s["crossing_pos_err_mm_median_150"] <= 30.0
    assert s["crossing_pos_err_mm_median_50"] <= 22.0
    assert s["crossing_time_err_ms_median_150"] <= 9.0
    assert s["crossing_scored_150"] >= 85
    # Through the real bounce: measured 45 re-initialisations of 99 and 5 lost bounces (68 and 10 before).
    assert s["flights_with_bounce"] == 99
    assert s["reinit_after_bounce"] <= 25 and s["lost_bounces"] <= 1
    # Through the real bounce up to the strike plane: no restart in at least 90 % (issue 12).
    assert s["no_reinit_before_crossing_fraction"] >= 0.9
    # The paper's table, on the 92 shots all its predictors scored.
    t = s["paper_table"]
    assert t["shots_paper_scored"] == 92
    rows = t["rows"]
    assert rows["Physics-only"]["shots"] == rows["pingpong"]["shots"] == 92 - t["pingpong_unscored"]
    assert rows["pingpong"]["median"] <= 95.0
    assert rows["pingpong"]["median"] < rows["Physics-only"]["median"]
    per = [json.loads(line) for line in out.with_suffix(".flights.jsonl").read_text().splitlines()]
    assert len(per) == 100 and all(r["track_id"].startswith("shot_") for r in per)
    assert png.read_bytes()[:8] == PNG


def test_eval_prediction_refuses_bad_arguments(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text("shot_id,t_s,x_mm,y_mm,z_mm\na,1.0,0,1000,300\na,0.9,0,960,310\n")
    for argv, msg in (
        ([], "--tracks"),
        (["--tracks", str(tmp_path / "none.csv")], "no such file"),
        (["--tracks", str(bad)], "line 3"),
        (["--tracks", str(REAL), "--horizons-ms", "300,abc"], "not a number"),
        (["--tracks", str(REAL), "--horizons-ms", "300,0"], "(0, 2000]"),
        (["--tracks", str(REAL), "--horizons-ms", "150,150"], "twice"),
        (["--tracks", str(REAL), "--horizons-ms", ""], "horizons"),
        (["--tracks", str(REAL), "--plane-z", "5"], "[0.03, 2]"),
        (["--tracks", str(REAL), "--plane-z", "nan"], "finite"),
        (["--tracks", str(REAL), "--observe-frames", "0"], "> 0"),
        (["--tracks", str(REAL), "--turn", "left"], "invalid choice"),
        (["--tracks", str(REAL), "--bounce-lead-ms", "-5"], "(0, 2000]"),
    ):
        code, err = _exit_code(["eval-prediction", *argv], capsys)
        assert code == 2, argv
        assert msg in err, (argv, err)


def test_a_session_learns_the_real_tables_bounce(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "session.json"
    argv = ["eval-prediction", "--tracks", str(REAL), "--fit-table", "--limit", "40", "--session", "--learn-bounce", "--json", str(out)]
    assert main(argv) == 0
    assert "bounce map at the end" in capsys.readouterr().out
    s = json.loads(out.read_text())
    assert s["session"] is True and s["options"]["learn_bounce"] is True
    m = s["bounce_map_end"]
    # The real table keeps less vertical speed than the MuJoCo-matched map (e 0.9736): the
    # recording's own take-off fits give 0.886 (docs/ball-physics.md).
    assert m["learned_from"] >= 30
    assert 0.85 < m["restitution"] < 0.95
    per = [json.loads(line) for line in out.with_suffix(".flights.jsonl").read_text().splitlines()]
    # Each flight starts from what the earlier ones taught, never from its own frames.
    assert per[0]["bounce_map_before"]["learned_from"] == 0
    assert per[-1]["bounce_map_before"]["learned_from"] >= 30


def test_a_session_learns_the_opponents_spin(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "spin.json"
    argv = ["eval-prediction", "--tracks", str(REAL), "--fit-table", "--observe-frames", "20", "--session", "--json", str(out)]
    assert main(argv) == 0
    assert "spin prior at the end: topspin" in capsys.readouterr().out
    s = json.loads(out.read_text())
    assert s["options"]["learn_spin_prior"] is True
    sp = s["spin_prior_end"]
    # The recording's balls carry topspin (measured: 45 +- 26 rad/s from 99 bounces).
    assert sp["learned_from"] >= 90
    assert 20.0 < sp["mean_rad_s"][0] < 80.0 and abs(sp["mean_rad_s"][1]) < 20.0
    # The paper's metric from the first 20 frames: measured 58.3 mm (a fresh predictor 81.8,
    # the session without the prior 93.6; docs/real-flights.md).
    rows = s["paper_table"]["rows"]
    assert rows["pingpong"]["median"] <= 68.0
    assert rows["pingpong"]["median"] < 0.7 * rows["Physics-only"]["median"]
    per = [json.loads(line) for line in out.with_suffix(".flights.jsonl").read_text().splitlines()]
    assert per[0]["spin_prior_before"] == 0 and per[-1]["spin_prior_before"] >= 90


def test_the_estimator_of_a_run_configuration(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # --config hands its [estimator] section to the predictor; --learn-bounce wins over it.
    cfg = tmp_path / "hard.toml"
    cfg.write_text("[estimator]\nsoft_gate = false\nlearn_bounce = true\n")
    runs = {}
    for name, extra in (("soft", []), ("hard", ["--config", str(cfg), "--no-learn-bounce"])):
        out = tmp_path / f"{name}.json"
        assert main(["eval-prediction", "--tracks", str(REAL), "--fit-table", "--limit", "30", "--json", str(out), *extra]) == 0
        runs[name] = json.loads(out.read_text())
    capsys.readouterr()
    assert runs["hard"]["options"]["estimator"]["soft_gate"] is False
    assert runs["hard"]["options"]["learn_bounce"] is False
    assert runs["soft"]["options"]["estimator"]["soft_gate"] is True
    # The hard gate rejects more frames of the real flights after their bounce.
    rej = {k: sum(json.loads(x)["rejected_after_bounce"] for x in Path(tmp_path / f"{k}.flights.jsonl").read_text().splitlines()) for k in runs}
    assert rej["hard"] > 2 * rej["soft"], rej
    bad = tmp_path / "bad.toml"
    bad.write_text("[estimator]\ngate_chi2 = -1.0\n")
    code, err = _exit_code(["eval-prediction", "--tracks", str(REAL), "--config", str(bad)], capsys)
    assert code == 2 and "estimator.gate_chi2" in err, err
