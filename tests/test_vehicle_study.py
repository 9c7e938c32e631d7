"""Studies on vehicle files: dotted parameters, the vehicle's load cases, every tyre at its
own distance, two tracks; each case against the single-case API (its own assembly, its
own frequency responses, not the study's stacked kernels)."""

from __future__ import annotations

import numpy as np
import pytest

from mixervib.study.evaluate import evaluate_cases
from mixervib.study.spec import StudyError, parse_study

STUDY = """
[study]
vehicle = "{vehicle}"
load_cases = ["empty", "full"]
[parameters]
seat.suspension.c = {{ values = [400.0, 1200.0] }}
"rear_bogie.axle2.spring.k" = {{ values = [{k2}] }}
iff_gain = {{ values = [0.0, 25.0] }}
[analyses]
metrics = ["modes", "transmissibility", "iff", "ride"]
[ride]
road_class = "C"
speed_kmh = 50.0
"""


def _reference(vehicle, case, values, gain):
    """The single-case API's numbers for one case."""
    from mixervib.comfort.ride import Coherence, output_psds, ride, track_width
    from mixervib.control.iff import IFFController, closed_loop
    from mixervib.control.performance import peak_in_window
    from mixervib.control.robustness import seat_mode_damping
    from mixervib.excitation.road import class_level
    from mixervib.linear.modal import modes
    from mixervib.vehicles import load_vehicle

    car = load_vehicle(vehicle, load_case=case).with_values(values)
    ss = car.state_space()
    cl = closed_loop(ss, IFFController(gain)) if gain > 0 else ss
    md = modes(car)
    w1 = md.omega_rad_s[0]
    peak_p = peak_in_window(ss, 0.5 * w1, 2 * w1)[0]
    peak_a = peak_in_window(cl, 0.5 * w1, 2 * w1)[0]
    rd = ride(car, "C", 50.0, control="iff" if gain > 0 else "none", gain=gain)
    ref = {f"omega_{j + 1}_rad_s": md.omega_rad_s[j] for j in range(6)}
    ref.update(zeta_seat=seat_mode_damping(cl.A, car), peak_transmissibility=peak_a,
               iff_peak_reduction_db=20 * np.log10(peak_p / peak_a),
               a_w_rms=rd.axes["z"].a_w_rms, a8=rd.exposure.a8, a_v_rms=rd.a_v_rms,
               seat_disp_rms_m=rd.seat_rms_disp_m)
    for a in ("x", "y"):
        if a in rd.axes:
            ref[f"a_w_{a}_rms"] = rd.axes[a].a_w_rms
    susp = [o for o in ss.outputs if o.endswith("_susp_defl")]
    spatial = "road_roll" in [c.name for c in car.composites]
    tracks = None
    if spatial:
        from mixervib.comfort.ride import _Tracks

        tracks = _Tracks(Coherence(), track_width(car))
    f, psd = output_psds(cl, 50.0 / 3.6, class_level("C"), susp, tracks)
    rms = {o: np.sqrt(np.trapezoid(psd[o], f)) for o in susp}
    ref["rear_susp_defl_rms_m"] = max(v for o, v in rms.items() if o.startswith("drive2"))
    ref["front_susp_defl_rms_m"] = max(v for o, v in rms.items() if o.startswith("steer"))
    ref["max_susp_defl_rms_m"] = max(rms.values())
    return ref


@pytest.mark.parametrize("vehicle", ["mixer-6x4", "mixer-6x4-3d"])
def test_vehicle_study_equals_the_single_case_api(vehicle):
    k2 = "3.0e5" if vehicle == "mixer-6x4" else "1.5e5"
    study = parse_study(STUDY.format(vehicle=vehicle, k2=k2))
    assert study.vehicle == vehicle and study.n_cases == 8
    r = evaluate_cases(study, range(study.n_cases))
    assert all(s == "ok" for s in r["status"]), r["error"]
    for k in (0, 3, 5, 6):  # both load cases, both gains, both dampers
        values = {"seat.suspension.c": r["seat.suspension.c"][k],
                  "rear_bogie.axle2.spring.k": float(k2)}
        ref = _reference(vehicle, r["load_case"][k], values, r["iff_gain"][k])
        for key, value in ref.items():
            assert r[key][k] == pytest.approx(value, rel=1e-7, abs=1e-12), (key, k)


def test_a_varied_axle_position_moves_that_tyre_s_road_delay():
    """x of the second drive axle varied: the study's per-case delays follow it (the
    single-case ride on the moved vehicle agrees)."""
    from mixervib.comfort.ride import ride
    from mixervib.vehicles import load_vehicle

    study = parse_study("""
[study]
vehicle = "mixer-8x4"
[parameters]
"rear_bogie.axle2.x" = { values = [-6.2, -6.7] }
[analyses]
metrics = ["ride"]
[ride]
speed_kmh = 40.0
""")
    r = evaluate_cases(study, range(2))
    assert r["a_w_rms"][0] != r["a_w_rms"][1]
    for k, x in enumerate((-6.2, -6.7)):
        car = load_vehicle("mixer-8x4").with_values({"rear_bogie.axle2.x": x})
        ref = ride(car, "C", 40.0)
        assert r["a_w_rms"][k] == pytest.approx(ref.exposure.a_w_rms, rel=1e-7)


def test_compiled_spectra_equal_the_twin_on_six_tyres_and_two_tracks(monkeypatch):
    from mixervib.linear import kernels

    compiled, twin = kernels.TWINS["residue_spectra"]
    if compiled is None:
        pytest.skip("numba is not installed")
    study = parse_study(STUDY.format(vehicle="mixer-6x4-3d", k2="1.5e5"))
    monkeypatch.setattr(kernels, "residue_spectra", compiled)
    fast = evaluate_cases(study, range(study.n_cases))
    monkeypatch.setattr(kernels, "residue_spectra", twin)
    slow = evaluate_cases(study, range(study.n_cases))
    for col in ("a_w_rms", "seat_rel_disp_rms_m", "max_susp_defl_rms_m",
                "actuator_force_rms_n"):
        np.testing.assert_allclose(fast[col], slow[col], rtol=1e-12, atol=1e-300)


def test_nested_dotted_tables_name_the_same_parameter():
    text = STUDY.format(vehicle="mixer-6x4", k2="3e5")
    nested = text.replace('"rear_bogie.axle2.spring.k" = { values = [3e5] }\n', "") + \
        "[parameters.rear_bogie.axle2.spring]\nk = { values = [3e5] }\n"
    nested = nested.replace("[analyses]", "[analyses]", 1)
    a, b = parse_study(text), parse_study(nested)
    assert {g.name for g in a.grids} == {g.name for g in b.grids}


@pytest.mark.parametrize("edit, message", [
    (('vehicle = "mixer-6x4"', 'vehicle = "mixer-6x5"'), "did you mean mixer-6x4"),
    (('vehicle = "mixer-6x4"', 'vehicle = "mixer-6x4"\npreset = "paper"'),
     "gives preset and vehicle"),
    (("seat.suspension.c", "seat.suspension.cc"), "did you mean seat.suspension.c"),
    (('["empty", "full"]', '["empty", "half-full"]'), "load case 'half-full'"),
    (("values = [400.0, 1200.0]", "values = [-400.0]"), "outside its range"),
])
def test_bad_vehicle_studies_are_one_line(edit, message):
    text = STUDY.format(vehicle="mixer-6x4", k2="3e5").replace(*edit)
    with pytest.raises(StudyError, match=message.replace("(", r"\(")):
        parse_study(text)


def test_a_spatial_ride_study_refuses_to_vary_a_track_width():
    text = STUDY.format(vehicle="mixer-6x4-3d", k2="1.5e5").replace(
        "iff_gain", '"steer.tyre.track" = { values = [2.0, 2.1] }\niff_gain')
    with pytest.raises(StudyError, match="steer.tyre.track"):
        parse_study(text)


def test_half_car_studies_keep_their_digest():
    """The vehicle field is left out of a half-car study's digest (results already on
    disk stay valid)."""
    study = parse_study('[study]\npreset = "typical"\n[parameters]\nk_P = { values = [5e4] }\n')
    assert "vehicle" not in study.to_dict()
    v = parse_study(STUDY.format(vehicle="mixer-6x4", k2="3e5"))
    assert v.to_dict()["vehicle"] == "mixer-6x4"
    assert type(v).from_dict(v.to_dict()) == v


def test_the_mixer_study_example_sweeps_and_names_its_vehicle(tmp_path):
    """examples/study-mixer-cab.toml through the command line: every case evaluated, the
    JSON names the vehicle, the results carry the dotted columns."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    pytest.importorskip("pyarrow")
    from mixervib.study.runner import read_results

    example = Path(__file__).parent.parent / "examples" / "study-mixer-cab.toml"
    out = tmp_path / "mixer.parquet"
    proc = subprocess.run([sys.executable, "-m", "mixervib.cli", "sweep", str(example), "-o",
                           str(out), "--quiet", "--json"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["vehicle"] == "mixer-6x4" and summary["status_counts"] == {"ok": 432}
    r = read_results(out)
    assert {"seat.suspension.c", "cab.rear_mount.k", "a_w_x_rms"} <= set(r)
    assert all(v > 0 for v in r["a_w_x_rms"]) and all(v is None for v in r["a_w_y_rms"])


def test_sweep_vehicle_option_replaces_the_study_s_truck(tmp_path, capsys):
    """sweep --vehicle: the study on another vehicle (its dotted names must be that
    vehicle's: a half-car study on a mixer is one line, exit 2, nothing written)."""
    from pathlib import Path

    from mixervib.cli import main
    from mixervib.study.spec import read_study

    examples = Path(__file__).parent.parent / "examples"
    study = read_study(examples / "study-mixer-cab.toml", vehicle="mixer-8x4")
    assert study.vehicle == "mixer-8x4" and study.preset is None
    assert study.digest() != read_study(examples / "study-mixer-cab.toml").digest()
    out = tmp_path / "r.parquet"
    assert main(["sweep", str(examples / "study-seat.toml"), "--vehicle", "mixer-6x4", "-o",
                 str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "parameters.k_P: unknown parameter" in err
    assert not out.exists()
