"""Measured vibration: `mixervib comfort FILE` against known answers and the simulation."""

import json
import math
import warnings

import numpy as np
import pytest
from scipy.io import wavfile

from mixervib.cli import main
from mixervib.comfort.measured import measured_comfort
from mixervib.comfort.records import G_M_S2, read_record, write_csv
from mixervib.comfort.weighting import ISO_TABLE, WEIGHTINGS, third_octave_centres
from mixervib.errors import AnalysisInputError, MeasurementWarning

FS = 1000.0


def _table(name: str, f_hz: float) -> float:
    """ISO 2631-1 Table 3's weighting factor at a band centre (the standard's numbers)."""
    return ISO_TABLE[name][list(third_octave_centres(0.1, 400.0)).index(f_hz)] / 1000.0


def _sine_csv(path, amplitude, f_hz, seconds=20.0):
    t = np.arange(int(seconds * FS)) / FS
    write_csv(path, t, {"z": amplitude * np.sin(2 * np.pi * f_hz * t)})
    return t


def _run(capsys, *argv):
    code = main(["comfort", *map(str, argv), "--json"])
    out = capsys.readouterr()
    return code, (json.loads(out.out) if code == 0 else None), out.err


def test_a_sine_at_a_table_frequency_gives_the_standards_numbers(tmp_path, capsys):
    _sine_csv(tmp_path / "s.csv", 2.0, 8.0)
    code, d, _ = _run(capsys, tmp_path / "s.csv", "--start", 5)
    assert code == 0
    exact = 2.0 / math.sqrt(2) * WEIGHTINGS["Wk"].magnitude(np.array([8.0]))[0]
    assert d["a_w_rms"] == pytest.approx(exact, rel=1e-4)  # the digital filter at 8 Hz
    assert d["a_w_rms"] == pytest.approx(2.0 / math.sqrt(2) * _table("Wk", 8.0), rel=2e-3)
    T = d["duration_s"]
    assert T == pytest.approx(14.999, abs=1e-9)  # from the sample at 5 s to the last, 19.999 s
    # VDV of a sine of amplitude A: (integral A^4 sin^4)^(1/4) = A (3 T / 8)^(1/4)
    assert d["vdv"] == pytest.approx(exact * math.sqrt(2) * (3 * T / 8) ** 0.25, rel=2e-4)
    assert d["crest_factor"] == pytest.approx(math.sqrt(2), rel=1e-3)
    assert d["mtvv"] == pytest.approx(d["a_w_rms"], rel=1e-3)  # steady: every second alike
    assert d["a8"] == pytest.approx(d["a_w_rms"])  # 8 h of it
    bands = d["third_octave"]
    k = bands["f_hz"].index(8.0)
    assert bands["z"][k] == pytest.approx(d["a_w_rms"], rel=1e-3)  # all of it in one band
    assert sum(b * b for b in bands["z"]) == pytest.approx(d["a_w_rms"] ** 2, rel=1e-3)
    assert d["iso2631_5"]["se_mpa"] > 0 and d["iso2631_5"]["r_factor"] > 0


def test_a_horizontal_axis_is_weighted_by_wd_and_counted_14_times(tmp_path):
    t = np.arange(int(20 * FS)) / FS
    write_csv(tmp_path / "xz.csv", t, {"x": np.sin(2 * np.pi * 2.0 * t),
                                        "z": 0.1 * np.sin(2 * np.pi * 8.0 * t)})
    d = measured_comfort(read_record(tmp_path / "xz.csv"), start_s=5.0).to_dict()
    x = d["locations"]["seat"]["axes"]["x"]
    assert x["weighting"] == "Wd" and x["k"] == 1.4
    assert x["a_w_rms"] == pytest.approx(_table("Wd", 2.0) / math.sqrt(2), rel=2e-3)
    assert d["governing_axis"] == "x"
    assert d["a8"] == pytest.approx(1.4 * x["a_w_rms"])  # the directive's highest k a_w
    z = d["locations"]["seat"]["axes"]["z"]["a_w_rms"]
    assert d["a_v_rms"] == pytest.approx(math.hypot(1.4 * x["a_w_rms"], z))


@pytest.mark.parametrize("vehicle", [None, "mixer-6x4-3d"])
def test_a_simulated_ride_written_as_csv_gives_the_simulations_numbers(
        tmp_path, capsys, vehicle):
    rec = tmp_path / "ride.csv"
    which = ["--preset", "typical"] if vehicle is None else ["--vehicle", vehicle]
    assert main(["ride", *which, "--method", "time", "--duration", "10", "--record-csv",
                 str(rec), "--json"]) == 0
    sim = json.loads(capsys.readouterr().out)
    code, got, _ = _run(capsys, rec, "--start", 0)
    assert code == 0
    for key in ("a_w_rms", "vdv", "mtvv", "crest_factor", "a8", "vdv_daily", "a_v_rms",
                "seat_effective_amplitude_transmissibility_pct"):
        assert got[key] == pytest.approx(sim[key], rel=1e-12), key
    assert got["governing_axis"] == sim["governing_axis"]
    for axis, a in sim["axes"].items():
        assert got["locations"]["seat"]["axes"][axis]["a_w_rms"] == pytest.approx(
            a["a_w_rms"], rel=1e-12)
        assert got["locations"]["seat"]["axes"][axis]["vdv"] == pytest.approx(a["vdv"],
                                                                             rel=1e-12)


def test_units_rates_and_formats_give_the_same_numbers(tmp_path):
    t = _sine_csv(tmp_path / "m.csv", 1.5, 5.0)
    ref = measured_comfort(read_record(tmp_path / "m.csv")).to_dict()
    z_g = 1.5 * np.sin(2 * np.pi * 5.0 * t) / G_M_S2
    (tmp_path / "g.csv").write_text("t,z [g]\n" + "".join(
        f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, z_g, strict=True)))
    same = [measured_comfort(read_record(tmp_path / "g.csv")).to_dict()]
    z = 1.5 * np.sin(2 * np.pi * 5.0 * t)
    (tmp_path / "r.csv").write_text("z\n" + "\n".join(repr(float(v)) for v in z) + "\n")
    same.append(measured_comfort(read_record(tmp_path / "r.csv", rate_hz=FS)).to_dict())
    scale = 1.5 / 32767
    wavfile.write(tmp_path / "i.wav", int(FS), np.round(z / scale).astype(np.int16))
    wav = read_record(tmp_path / "i.wav", calibration=scale)
    assert np.max(np.abs(wav.channels["z"] - z)) <= scale / 2 + 1e-15  # 16-bit rounding
    wavfile.write(tmp_path / "f.wav", int(FS), np.column_stack([z, 0.5 * z]).astype(np.float64))
    two = read_record(tmp_path / "f.wav", calibration=1.0, channels=["seat_z", "floor_z"])
    assert measured_comfort(two).to_dict()["seat_effective_amplitude_transmissibility_pct"] \
        == pytest.approx(200.0, rel=1e-12)
    same.append(measured_comfort(read_record(tmp_path / "f.wav", calibration=1.0,
                                             channels=["seat_z", "floor_z"]),
                                 seat="seat").to_dict()["locations"]["seat"])
    for d in same[:2]:
        for key in ("a_w_rms", "vdv", "mtvv", "crest_factor"):
            assert d[key] == pytest.approx(ref[key], rel=1e-12), key
    assert same[2]["axes"]["z"]["a_w_rms"] == pytest.approx(ref["a_w_rms"], rel=1e-12)


def test_universal_file_dataset_58(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    t = np.arange(int(20 * FS)) / FS
    seat, floor = np.sin(2 * np.pi * 4.0 * t), 0.8 * np.sin(2 * np.pi * 4.0 * t + 0.3)
    uff = pyuff.UFF(str(tmp_path / "r.uff"))
    for name, data, unit, entity, direction in (("seat_z", seat, "m/s^2", "seat", 3),
                                                ("floor vertical", floor / G_M_S2, "g",
                                                 "floor", 3)):
        uff.write_sets(pyuff.prepare_58(
            func_type=1, id1=name, rsp_ent_name=entity, rsp_node=1, rsp_dir=direction,
            ref_ent_name=entity, ref_node=1, ref_dir=direction, abscissa_spacing=1,
            abscissa_min=0.0, abscissa_inc=1.0 / FS, ordinate_spec_data_type=12,
            orddenom_spec_data_type=0, abscissa_spec_data_type=17, z_axis_spec_data_type=0,
            ordinate_axis_units_lab=unit, abscissa_axis_units_lab="s", data=data, x=t),
            mode="add")
    rec = read_record(tmp_path / "r.uff")
    assert set(rec.channels) == {"seat_z", "floor_z"}  # the second by entity and direction
    assert rec.fs_hz == pytest.approx(FS)
    np.testing.assert_allclose(rec.channels["floor_z"], floor, rtol=1e-6, atol=1e-9)
    write_csv(tmp_path / "r.csv", t, {"seat_z": rec.channels["seat_z"],
                                      "floor_z": rec.channels["floor_z"]})
    a = measured_comfort(rec).to_dict()
    b = measured_comfort(read_record(tmp_path / "r.csv")).to_dict()
    assert a["seat_effective_amplitude_transmissibility_pct"] == pytest.approx(
        b["seat_effective_amplitude_transmissibility_pct"], rel=1e-12)


BAD = {
    "time,z\n0,1\n0.001,2\n": "no time column t (rename time to t)",
    "t,z\n0,1\n0.001,nan\n0.002,1\n": "non-finite sample",
    "t,z\n0,1\n0.001,2\n0.003,1\n0.004,1\n": "uneven sampling, a step of 0.002 s at line 4",
    "t,z\n0,1\n0.001,2\n0.001,1\n": "t does not increase at line 4",
    "t,z [ft/s^2]\n0,1\n0.001,2\n": "unit 'ft/s^2' cannot be read",
    "t,seat_q\n0,1\n0.001,2\n": "'seat_q' is not a channel name",
    "t,z\n0,1\n0.001,abc\n": "line 3: '0.001,abc' is not 2 numbers",
    "t,z\n0,1\n0.001\n": "line 3",
    "": "is empty",
    "0,1\n0.001,2\n": "is not a header",
    "t,z,z\n0,1,1\n0.001,2,2\n": "repeated",
    "t,z,seat_z\n0,1,1\n0.001,2,2\n": "are the same axis of the seat",
    "t\n0\n0.001\n": "no acceleration channel",
    "t;z\n0;1\n0,001;2\n": "columns separated by ';'",
    "t,z\n" + "".join(f"{k / 100},{math.sin(k)}\n" for k in range(3000)): "too low for Wk",
}


@pytest.mark.parametrize("text", list(BAD), ids=range(len(BAD)))
def test_a_bad_file_is_one_line_and_nothing_is_written(tmp_path, capsys, text):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    plot = tmp_path / "p.png"
    code, _, err = _run(capsys, f, "--plot", plot)
    assert code == 2
    assert BAD[text] in err and err.count("\n") == 1, err
    assert not plot.exists()


@pytest.mark.parametrize(("argv", "message"), [
    (["--rate", "1000"], "--rate 1000 and a t column"),
    (["--calibration", "2"], "--calibration and --channels are for WAV files"),
    (["--start", "100"], "--start 100 s leaves 0 samples"),
    (["--exposure-h", "30"], "--exposure-h"),
    (["--seat", "driver"], "--seat 'driver' is not a location of s.csv; accepted: seat"),
])
def test_options_that_do_not_fit_the_file(tmp_path, capsys, argv, message):
    _sine_csv(tmp_path / "s.csv", 1.0, 8.0, seconds=20.0)
    code, _, err = _run(capsys, tmp_path / "s.csv", *argv)
    assert code == 2 and message in err and err.count("\n") == 1, err


def test_wav_needs_its_calibration_and_its_channel_names(tmp_path, capsys):
    wavfile.write(tmp_path / "two.wav", 1000, np.zeros((2000, 2), dtype=np.int16))
    for argv, message in ((["--channels", "seat_z,floor_z"], "needs --calibration"),
                          (["--calibration", "1e-3"], "has 2 channels; accepted: --channels"),
                          (["--calibration", "1e-3", "--channels", "seat_z"], "not 1 names"),
                          (["--calibration", "1e-3", "--channels", "seat_z,seat_z"],
                           "distinct channel names")):
        code, _, err = _run(capsys, tmp_path / "two.wav", *argv)
        assert code == 2 and message in err, (argv, err)
    (tmp_path / "no.wav").write_bytes(b"not a wav file")
    code, _, err = _run(capsys, tmp_path / "no.wav", "--calibration", "1")
    assert code == 2 and "not a readable WAV file" in err


def test_a_spreadsheets_byte_order_mark_is_not_part_of_the_first_name(tmp_path):
    t = np.arange(int(12 * FS)) / FS
    text = "t,z\n" + "".join(f"{a!r},{math.sin(8 * a)!r}\n" for a in t.tolist())
    (tmp_path / "bom.csv").write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert read_record(tmp_path / "bom.csv").fs_hz == pytest.approx(FS)


def test_clipping_and_a_short_record_are_warnings_not_errors(tmp_path, capsys):
    t = np.arange(int(5 * FS)) / FS
    write_csv(tmp_path / "c.csv", t, {"z": np.clip(3 * np.sin(2 * np.pi * 4 * t), -2, 2)})
    code, d, err = _run(capsys, tmp_path / "c.csv")
    assert code == 0 and d["a_w_rms"] > 0
    assert "may have clipped" in err and "5 s analysed" in err
    with warnings.catch_warnings():
        warnings.simplefilter("error", MeasurementWarning)
        with pytest.raises(MeasurementWarning, match="clipped"):
            read_record(tmp_path / "c.csv")


def test_the_result_displays_itself(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    t = np.arange(int(12 * FS)) / FS
    write_csv(tmp_path / "r.csv", t, {"seat_z": np.sin(2 * np.pi * 4 * t),
                                      "floor_z": 2 * np.sin(2 * np.pi * 4 * t)})
    r = measured_comfort(read_record(tmp_path / "r.csv"))
    assert repr(r).startswith("<MeasuredComfort: r.csv: seat a_v") and len(repr(r)) < 200
    assert "SEAT 50 %" in r.summary() and "<table" in r._repr_html_()
    json.dumps(r.to_dict(), allow_nan=False)
    fig = r.plot()
    assert len(fig.axes) == 3
    with pytest.raises(AnalysisInputError, match="ax: 1 axes"):
        r.plot(ax=[fig.axes[0]])
