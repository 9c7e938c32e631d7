"""The HTML report: generated from scratch, parsed, and opened in a real browser."""

import base64
import re
import shutil
import subprocess
from html.parser import HTMLParser

import pytest

from mixervib.report import write_report
from mixervib.report.fem_section import fem_available

HAVE_FEM = fem_available()
N_IMAGES = 10 if HAVE_FEM else 8  # sketch, Fig. 5, modes, Fig. 6, Fig. 7, robustness,
# ride (paper and typical); FE stress and modes


class Collect(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.text, self.tables, self.rows, self.ids = [], [], 0, [], set()
        self._row = None
        self._cell = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "img":
            self.images.append(a)
        elif tag == "table":
            self.tables += 1
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = []
        for k, v in a.items():
            if k != "src" and v:
                self.text.append(v)

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.rows.append(self._row)
            self._row = None

    def handle_data(self, data):
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)


@pytest.fixture(scope="module")
def report(tmp_path_factory, request):
    from mixervib import HalfCar, load_params

    out = tmp_path_factory.mktemp("report")
    path = write_report(HalfCar(load_params(preset="paper")), out, n_robust=60,
                        fem_base_size_m=0.3)
    return path


@pytest.fixture(scope="module")
def parsed(report):
    c = Collect()
    c.feed(report.read_text("utf-8"))
    return c


@pytest.mark.skipif(not HAVE_FEM, reason="the fem extra is not installed")
@pytest.mark.parametrize("command", ["report", "demo"])
def test_a_base_size_too_fine_for_the_machine_is_refused_before_any_work(tmp_path, capsys,
                                                                         command):
    """--fem-base-size 0.05 m would make the FE section's meshes about 4 million
    tetrahedra: one line naming the option, exit 2, nothing written."""
    from mixervib.cli import main

    out = tmp_path / "out"
    assert main([command, "--fem-base-size", "0.05", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--fem-base-size = 0.05 m" in err[0] and "tetrahedra" in err[0]
    assert not out.exists()


@pytest.mark.skipif(not HAVE_FEM, reason="the fem extra is not installed")
def test_the_convergence_study_runs_in_processes_even_on_one_core(monkeypatch, paper):
    """The report meshes the default truck while the convergence study runs; gmsh keeps
    its model in global state, so the study must not run in a thread of the same process,
    even where there is one core."""
    from concurrent.futures import ThreadPoolExecutor

    from mixervib.fem import convergence as conv
    from mixervib.report import fem_section

    seen = {}
    monkeypatch.setattr(conv, "convergence", lambda *a, **k: seen.update(k) or "done")
    monkeypatch.setattr(fem_section.os, "cpu_count", lambda: 1)
    with ThreadPoolExecutor(1) as background:
        assert fem_section.start_convergence(paper, 0.3, print, background).result() == "done"
    assert seen["workers"] >= 2


@pytest.mark.skipif(not HAVE_FEM, reason="the fem extra is not installed")
def test_a_truck_whose_fe_meshes_are_too_large_gets_its_report_without_them(tmp_path):
    """The typical preset's leaves (13-16 mm, meshed at half their thickness) would make
    the FE section's four meshes about 11 million tetrahedra: the report says so in place
    of the section, and everything else is there (this machine ran out of memory on it)."""
    from mixervib import HalfCar, load_params

    car = HalfCar(load_params(preset="typical"))
    said = []
    path = write_report(car, tmp_path, preset="typical", n_robust=10, progress=said.append)
    c = Collect()
    c.feed(path.read_text("utf-8"))
    text = " ".join(c.text)
    assert "Not computed for this truck" in text and "tetrahedra together" in text
    assert any("the FE section is left out" in m for m in said)
    alts = [img["alt"] for img in c.images]
    assert "fem" in c.ids and "robustness histograms" in alts
    assert not any(a.startswith("FE ") for a in alts), alts
    stress = next(r for r in c.rows if r and r[0].startswith("max von Mises"))
    assert stress[2] == "not yet computed"


def test_report_is_one_self_contained_file(report, parsed):
    assert [p.name for p in report.parent.iterdir()] == ["report.html"]
    html = report.read_text("utf-8")
    assert "http://" not in html and "https://" not in html  # nothing fetched to view it
    assert len(parsed.images) == N_IMAGES
    for img in parsed.images:
        assert img["src"].startswith("data:image/png;base64,")
        data = base64.b64decode(img["src"].split(",", 1)[1])
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
        assert img.get("alt")


def test_report_sections_and_rows(parsed):
    assert {"repro", "model", "fig5", "modes", "fig6", "fig7", "compare", "robust",
            "ride"} <= parsed.ids
    claims = [r[0] for r in parsed.rows if r]
    for needle in ("FE mode at 73.5 rad/s", "FE mode at 389 rad/s", "FE mode at 1237 rad/s",
                   "seat FRF peak near 73 rad/s", "seat FRF peak near 383 rad/s",
                   "seat FRF peak near 1250 rad/s", "seat response cut 20 dB",
                   "settling time without control", "settling time with IFF",
                   "IFF affects only the first mode", "IFF stable for all gains",
                   "max von Mises stress", "FE mesh"):
        assert any(c.startswith(needle) for c in claims), needle
    stress = next(r for r in parsed.rows if r and r[0].startswith("max von Mises"))
    if HAVE_FEM:
        assert stress[2].endswith(")") and "MPa" in stress[2]
        assert "fem" in parsed.ids
    else:
        assert stress[2] == "not yet computed"
    params = [r for r in parsed.rows if len(r) == 5 and r[0] in ("k_P", "c_P", "m_V", "L_PM")]
    assert len(params) == 4 and all(r[4] for r in params)  # each says where it came from
    modes = [r for r in parsed.rows if len(r) == 7 and r[0] in "123456" and "%" in r[5]]
    assert len(modes) == 6


def test_report_numbers_agree_with_the_library(parsed, paper):
    from mixervib.control.iff import IFFController
    from mixervib.control.performance import iff_performance

    perf = iff_performance(paper, IFFController(20.0))
    row = next(r for r in parsed.rows if r and r[0].startswith("seat response cut 20 dB"))
    assert row[2] == f"{perf.peak_reduction_db:.2f} dB"
    row = next(r for r in parsed.rows if r and r[0].startswith("IFF stable for all gains"))
    assert row[2].startswith("total sensor: stable")


def test_report_has_no_nan_or_inf(parsed):
    text = " ".join(parsed.text)
    assert not re.search(r"\bnan\b", text, re.IGNORECASE)
    assert not re.search(r"\binf\b", text, re.IGNORECASE)
    assert "None" not in text


def _chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync", "--hide-scrollbars"]


@pytest.mark.skipif(_chromium() is None,
                    reason="Debian's chromium is not installed (make test installs it where it "
                           "can: root and the Debian registry)")
def test_report_in_a_real_browser(report, tmp_path):
    exe = _chromium()
    url = report.resolve().as_uri()
    dom = subprocess.run([exe, *CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'a'}",
                          "--virtual-time-budget=10000", "--dump-dom", url],
                         capture_output=True, text=True, timeout=120, check=False)
    m = re.search(r'data-images-ok="(\d+)/(\d+)"', dom.stdout)
    assert m, dom.stderr[-2000:]
    assert m.group(1) == m.group(2) == str(N_IMAGES)  # every image decoded and rendered
    shot = tmp_path / "report.png"
    subprocess.run([exe, *CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'b'}",
                    "--window-size=1280,4000", f"--screenshot={shot}", url],
                   capture_output=True, text=True, timeout=120, check=False)
    assert shot.stat().st_size > 50_000
    from PIL import Image

    img = Image.open(shot).convert("L")
    assert img.size == (1280, 4000)
    lo, hi = img.getextrema()
    assert hi - lo > 200  # text and figures, not a blank page


@pytest.fixture(scope="module")
def vehicle_report(tmp_path_factory):
    from mixervib.report.vehicle_report import write_vehicle_report
    from mixervib.vehicles import load_vehicle

    out = tmp_path_factory.mktemp("vehicle-report")
    steps = []
    path = write_vehicle_report(load_vehicle("mixer-6x4"), out, n_robust=20,
                                progress=steps.append)
    c = Collect()
    c.feed(path.read_text("utf-8"))
    return path, c, steps


def test_a_vehicle_report_has_the_sections_that_apply(vehicle_report):
    """mixer-6x4: the vehicle's sections, each leg's IFF, no paper reproduction, every
    figure embedded, no NaN; its numbers are the library's."""
    from mixervib.control.iff import IFFController
    from mixervib.control.performance import iff_performance
    from mixervib.display import fmt
    from mixervib.vehicles import load_vehicle

    path, c, steps = vehicle_report
    assert {"vehicle", "static", "modes", "frf", "iff", "lqr", "robust", "ride"} <= c.ids
    assert "repro" not in c.ids and steps[-1].endswith("writing")
    assert all(img["src"].startswith("data:image/png;base64,") for img in c.images)
    assert len(c.images) == 6 + 2 * 2  # static, modes, FRF, LQR, robustness, ride; IFF and
    # its root locus on each of the two legs
    text = " ".join(c.text)
    assert not re.search(r"\bnan\b|\binf\b", text, re.IGNORECASE)
    car = load_vehicle("mixer-6x4")
    rows = {r[0]: r for r in c.rows if r and r[0] in car.legs}
    for leg in car.legs:
        perf = iff_performance(car, IFFController(20.0, leg=leg))
        assert rows[leg][2] == fmt(perf.peak_reduction_db, 3)  # as printed, 3 digits
    axle = {r[0]: r for r in c.rows if r and r[0] in ("steer", "rear_bogie_axle1")}
    st = car.static().to_dict()
    loads = {a["part"]: a["load_n"] for a in st["axles"]}
    assert axle["steer"][1] == fmt(loads["steer"], 6)


def test_a_half_car_vehicle_file_as_given_gets_the_preset_report():
    """--vehicle paper-halfcar without changes is the paper's report (the reproduction);
    with a --set it is a vehicle's report."""
    from argparse import Namespace

    from mixervib.cli.common import load_model
    from mixervib.cli.control import _preset_of

    def model(**kw):
        base = dict(vehicle="paper-halfcar", preset=None, params=None, overrides=[],
                    concrete_kg=None, load_case=None)
        return load_model(Namespace(**{**base, **kw}))

    assert _preset_of(model()) == "paper"
    assert _preset_of(model(vehicle="typical-halfcar")) == "typical"
    assert _preset_of(model(overrides=[("seat.mass", 90.0)])) is None
    assert _preset_of(model(load_case="empty")) is None
    assert _preset_of(model(vehicle="mixer-6x4")) is None
