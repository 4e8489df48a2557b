"""`railwear simulate`: JSON interface and bad-input messages."""

from __future__ import annotations

import json

import pytest

from railwear.cli import main


def test_simulate_json_interface(capsys, tmp_path):
    code = main(["simulate", "--curve-length-m", "40", "--creep", "fast", "--irregularities",
                 "none", "--json", "--plot", str(tmp_path)])
    out, _err = capsys.readouterr()
    assert code == 0
    doc = json.loads(out)
    for key in ("wear_number_N", "max_Y_over_Q", "max_sum_Y_2m_kN", "sum_Y_limit_kN",
                "equilibrium_superelevation_m", "simulated_s", "wall_s", "provenance"):
        assert key in doc
    assert set(doc["wear_number_N"]) >= {"inner_tread", "outer_tread", "outer_flange", "total"}
    # S_e = 11.8 v^2 / R [mm]: 11.8 * 51^2 / 375 = 81.84 mm
    assert doc["equilibrium_superelevation_m"] == pytest.approx(0.0818448, rel=1e-9)
    # sum-Y limit 10 + P0/3 from the wagon's masses (study: 74.9 kN)
    assert doc["sum_Y_limit_kN"] == pytest.approx(74.95, abs=0.01)
    assert doc["provenance"]["seed"] == 1 and len(doc["provenance"]["scenario_hash"]) == 16
    assert (tmp_path / "histories.png").stat().st_size > 10_000
    assert (tmp_path / "diagnostics.png").stat().st_size > 10_000
    # the issue-8 diagnostics reach the JSON interface
    assert "mean_attack_outward_mrad" in doc["leading_wheelset"]
    assert len(doc["wheelsets"]) == 4
    assert set(doc["wear_number_parts_N"]["total"]) == {"longitudinal", "lateral", "spin"}
    assert set(doc["friction_slip_fraction"]) == {"lenoir", "side_bearer", "centre_bowl"}
    yb = doc["yaw_balance"]  # issue 20 item 2: the time-domain yaw balance in --json
    assert yb["n_states"] == len(yb["x_m"]) and (yb["bodies"] != []) == (yb["n_states"] > 0)


@pytest.mark.parametrize("vehicle", ["sgnss_y25", "sgnss_y25_tare", "sgnss_y25_guided",
                                     "manchester_v1"])
def test_plot_works_for_every_bundled_vehicle(vehicle, tmp_path, capsys):
    """Issue 22: `simulate --plot` for each bundled vehicle (their friction groups differ: the
    coach has none of the wagon's Lenoir faces, side bearers and bowls), on 30 m of curve."""
    from railwear.conventions import BUNDLED_VEHICLES

    assert vehicle in BUNDLED_VEHICLES and len(BUNDLED_VEHICLES) == 4
    code = main(["simulate", "--vehicle", vehicle, "--curve-length-m", "30", "--creep", "fast",
                 "--irregularities", "none", "--json", "--plot", str(tmp_path)])
    assert code == 0, capsys.readouterr().err
    assert json.loads(capsys.readouterr().out)["inputs"]["scenario"]["vehicle"] == vehicle
    for name in ("histories.png", "diagnostics.png"):
        assert (tmp_path / name).stat().st_size > 10_000, name


@pytest.mark.parametrize("argv, message", [
    (["--radius-m", "-5"], "radius_m: -5 m is outside the allowed range"),
    (["--superelevation-m", "80"], "superelevation is in metres"),
    (["--gauge-m", "1440"], "gauge is in metres"),
    (["--rail-inclination", "1/20"], "not of the form '1:N'"),
])
def test_simulate_bad_inputs(capsys, argv, message):
    code = main(["simulate", *argv])
    _out, err = capsys.readouterr()
    assert code == 2 and message in err and "Traceback" not in err


def test_simulate_reads_a_two_column_profile_with_its_unit(capsys, tmp_path):
    """`--profile-unit` reaches simulate (issue 9: it was rejected there); a two-column S1002
    in mm gives the standard S1002's wear number within 0.1 % (the same points, 0.05 mm
    apart, written to 1 pm; written to 1 nm the wear moves by 3.4 %: the Hertz curvatures come
    from the spline's second derivative, which rounding at 0.05 mm spacing changes by up to
    1.7 1/m, docs/vehicle-track.md 11.9)."""
    from railwear.profiles.standard import s1002_wheel

    w = s1002_wheel()
    f = tmp_path / "wheel.txt"
    f.write_text("\n".join(f"{a * 1e3:.12f} {b * 1e3:.12f}" for a, b in zip(w.s, w.f,
                                                                          strict=True)))
    base = ["simulate", "--curve-length-m", "40", "--creep", "fast", "--irregularities",
            "none", "--json"]
    assert main(base + ["--wheel", str(f), "--profile-unit", "mm"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert main(base) == 0
    ref = json.loads(capsys.readouterr().out)
    assert doc["wear_number_N"]["total"] == pytest.approx(ref["wear_number_N"]["total"],
                                                          rel=0.001)


def test_every_scenario_field_is_an_option_of_simulate_and_curving():
    """One list of scenario fields (Scenario.field_types) makes the command line's options."""
    import argparse

    from railwear.dynamics.cli import register
    from railwear.scenario import Scenario

    parser = argparse.ArgumentParser()
    register(parser.add_subparsers())
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for cmd in ("simulate", "curving"):
        dests = {a.dest for a in sub.choices[cmd]._actions}
        assert set(Scenario.field_names()) <= dests, cmd
    types = Scenario.field_types()
    assert types["straight_gauge_m"] is float and types["seed"] is int
    assert types["rail_inclination"] is str


def test_time_domain_yaw_balance_closes(tmp_path, capsys):
    """Issue 20 item 2: the yaw balance of the time domain, sampled every 2 s over the measured
    zone (120 m of the normal track's curve, ideal track). On the study's primary the creep
    forces turn the leading wheelset back (outward moment < 0) and its longitudinal stops hold
    it; on every wheelset and frame the sources sum to within 2 % of the largest one plus 60 N m
    (the rest is the body's yaw inertia: 60 N m is a wheelset's I_z = 593 kg m^2 at 0.1 rad/s^2;
    a missing source would leave its whole moment). Measured 2026-12-22: the leading
    wheelset's contact -14.2 kN m against its stops' +14.1 kN m, total -1.8 N m (the steady
    state of `railwear curving`: -18.5 / +18.4 kN m, the friction elements in another state).
    `--plot` draws it."""
    from railwear.dynamics.simulate import simulate
    from railwear.scenario import Scenario

    r = simulate(Scenario(creep="polach", irregularities="none", curve_length_m=120.0,
                          lead_in_m=30.0))
    yb = r.yaw_balance()
    assert yb["n_states"] >= 4
    bodies = {b["body"]: b["mean_outward_Nm"] for b in yb["bodies"]}
    assert set(bodies) >= {"wheelset 0", "bogie frame 0"}
    lead = bodies["wheelset 0"]
    assert lead["contact"] < -5e3 and lead["primary_stop_longitudinal"] > 5e3
    for name, m in bodies.items():
        biggest = max(abs(v) for k, v in m.items() if k != "total")
        assert abs(m["total"]) < 0.02 * biggest + 60.0, (name, m)
    from railwear.dynamics.plots import plot_yaw_balance

    assert plot_yaw_balance(r, tmp_path).stat().st_size > 10_000


def test_every_option_says_its_unit_default_and_values(capsys):
    """Issue 22 item 5: each scenario option's --help gives what it is, its unit or values and
    its default (scenario.FIELD_HELP, one entry per field: a new field without one fails)."""
    import dataclasses

    from railwear.scenario import FIELD_HELP, Scenario, field_help

    names = [f.name for f in dataclasses.fields(Scenario)]
    assert sorted(FIELD_HELP) == sorted(names)
    for cmd in ("simulate", "curving"):
        try:
            code = main([cmd, "--help"])
        except SystemExit as exc:
            code = exc.code
        assert code == 0
        text = " ".join(capsys.readouterr().out.split())
        assert "scenario field" not in text
        for name in names:
            assert " ".join(field_help(name).split()) in text, (cmd, name)
    assert field_help("radius_m") == ("curve radius R [m], 50-1e5, or inf for straight track "
                                      "(default 375.0)")
    assert "[km/h]" in field_help("speed_kmh") and "(default none)" in field_help(
        "straight_gauge_m")
