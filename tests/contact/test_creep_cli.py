"""``railwear creep`` (railwear.contact.creep_cli): interface of the issue, errors, curves."""

from __future__ import annotations

import json

import pytest

from railwear.cli import main
from railwear.contact.wear import creep_forces

BASE = ["creep", "--a-mm", "6", "--b-mm", "4", "--fn-n", "80000", "--g-pa", "8e10",
        "--nu", "0.28", "--mu", "0.3", "--xi", "1e-3", "--eta", "5e-4", "--phi-per-m", "0.3"]


@pytest.mark.parametrize("method", ["linear", "fastsim", "fastsim-elliptic", "fastrip",
                                    "polach"])
def test_json_output_matches_library(method, capsys):
    assert main([*BASE, "--method", method, "--grid", "16", "12", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"Fx_N", "Fy_N", "Mz_Nm", "tgamma_N", "inputs"}
    fx, fy, mz = creep_forces(method, 6e-3, 4e-3, 8e4, 8e10, 0.28, 0.3, 1e-3, 5e-4, 0.3,
                              nx=16, ny=12)
    assert (out["Fx_N"], out["Fy_N"], out["Mz_Nm"]) == (fx, fy, mz)
    assert out["tgamma_N"] == pytest.approx(abs(fx * 1e-3) + abs(fy * 5e-4), rel=1e-15)
    assert out["inputs"]["a_m"] == 6e-3 and out["inputs"]["method"] == method
    assert out["inputs"]["nx"] == 16 and out["inputs"]["ny"] == 12


def test_kalker_signs_on_the_command_line(capsys):
    """Positive xi gives negative Fx (force on the wheel opposes slip); positive spin alone
    gives negative Fy (the sign of -G c^3 C23 phi)."""
    main(["creep", "--a-mm", "6", "--b-mm", "4", "--fn-n", "80000", "--xi", "1e-4",
          "--method", "linear", "--json"])
    assert json.loads(capsys.readouterr().out)["Fx_N"] < 0
    main(["creep", "--a-mm", "6", "--b-mm", "4", "--fn-n", "80000", "--phi-per-m", "0.5",
          "--method", "fastrip", "--json"])
    assert json.loads(capsys.readouterr().out)["Fy_N"] < 0


def test_text_output(capsys):
    assert main([*BASE, "--method", "polach"]) == 0
    text = capsys.readouterr().out
    assert "Fx = " in text and "T-gamma = " in text


@pytest.mark.parametrize(
    "args, message",
    [
        (["--a-mm", "-6"], "--a-mm: -6 mm is outside the allowed range (0, 500] mm"),
        (["--mu", "0"], "--mu: 0 is outside the allowed range (0, inf]"),
        (["--grid", "0", "20"], "--grid NX: 0 is outside the allowed range [1, 1000]"),
        (["--xi", "nan"], "--xi: expected a finite number, got nan"),
        (["--method", "kalker"], "--method: 'kalker' is not one of 'linear', 'fastsim'"),
        (["--plot", "x.png"], "--plot: needs --curve xi|eta|phi"),
    ],
)
def test_bad_input_exit_2_with_message(args, message, capsys):
    assert main([*BASE, *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("railwear creep: error: ")
    assert message in err
    assert "Traceback" not in err


def test_curve_plot(tmp_path, capsys):
    png = tmp_path / "curves.png"
    assert main([*BASE, "--curve", "eta", "--plot", str(png), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert png.stat().st_size > 10_000
    assert set(out["methods"]) == {"linear", "fastsim", "fastsim-elliptic", "fastrip", "polach"}
    fy = out["methods"]["fastrip"]["Fy_N"]
    assert len(fy) == len(out["creepage"]) == 121
    assert fy[0] > 0 > fy[-1]  # Fy opposes eta over the sweep


def test_curve_needs_plot(capsys):
    assert main([*BASE, "--curve", "xi"]) == 2
    assert "--curve: needs --plot FILE.png" in capsys.readouterr().err
