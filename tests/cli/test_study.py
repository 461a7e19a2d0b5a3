"""End to end: a short study, its report read back, checked against its NetCDF results, rendered in Chromium."""

import base64
import html.parser
import io
import re
import shutil
import subprocess

import pytest
from PIL import Image
from typer.testing import CliRunner

from geardiag.cli import app
from geardiag.io import store
from geardiag.io.config import load_case, write_case
from geardiag.study import labelled_lines, signal_spectrum, study_catalogue, study_signals

SECTIONS = ["Drivetrain", "Characteristic frequencies", "Natural frequencies", "Time-varying mesh stiffness",
            "Contact forces and speeds in time", "Spectra", "Lines found per case", "Diagnosis", "Timings"]


class _Page(html.parser.HTMLParser):
    """Sections, images and tables (by id) of a report."""

    def __init__(self):
        super().__init__()
        self.h2, self.images, self.tables = [], [], {}
        self._in_h2 = False
        self._table = None
        self._row = None
        self._cell = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "h2":
            self._in_h2 = True
            self.h2.append("")
        elif tag == "img":
            self.images.append(a)
        elif tag == "table" and "id" in a:
            self._table = self.tables.setdefault(a["id"], [])
        elif tag == "tr" and self._table is not None:
            self._row = []
        elif tag in ("td", "th") and self._row is not None:
            self._cell = ""

    def handle_endtag(self, tag):
        if tag == "h2":
            self._in_h2 = False
        elif tag in ("td", "th") and self._row is not None and self._cell is not None:
            self._row.append(self._cell)
            self._cell = None
        elif tag == "tr" and self._row is not None and self._table is not None:
            self._table.append(self._row)
            self._row = None
        elif tag == "table":
            self._table = None

    def handle_data(self, data):
        if self._in_h2:
            self.h2[-1] += data
        if self._cell is not None:
            self._cell += data


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("study")
    base = load_case("kumar-roy-2022")
    config = tmp / "quick.toml"  # the built-in as a file: the study reads a config path like any user's
    write_case(base, config)
    out = tmp / "out"
    # the sun's grid only (nine cases): judging every gear is the diagnosis tests' concern
    args = ["study", "--config", str(config), "--crack-levels", "0,0.3", "--duration", "7", "-o", str(out),
            "--workers", "2", "--gears", "sun"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    page = _Page()
    page.feed((out / "report.html").read_text())
    return out, page, result.output, args


def test_the_variable_speed_case_is_diagnosed_in_the_order_domain(study):
    """The 30 % crack at a +/- 3 % sine of speed: its tachometer's angle, the order domain, the crack found."""
    out, page, output, _ = study
    rows = {r[0]: r for r in page.tables["diagnosis"][1:]}
    assert rows["30% crack, speed +/- 3%"][-1].startswith("order (speed varies")
    assert rows["30% crack"][-1] == "time" and rows["healthy"][-1] == "time"
    assert "true crack 30% at a speed swinging +/- 3%: " in output and "not diagnosed" not in output
    profile = (out / "speed-profile.csv").read_text().splitlines()
    assert profile[0] == "time_s,rotor_speed_hz,input_torque_nm"
    speeds = [float(line.split(",")[1]) for line in profile[1:]]
    assert max(speeds) / min(speeds) == pytest.approx(1.03 / 0.97, rel=1e-4)
    torques = {line.split(",")[2] for line in profile[1:]}
    varying = [store.case_of(store.read(p)) for p in (out / "cases").glob("*.nc")]
    varying = [c for c in varying if c.operating.speed_profile]
    assert len(torques) == 1 and [c.operating.torque_law for c in varying] == ["constant"]


def test_every_section_is_present(study):
    _, page, _, _ = study
    assert page.h2 == SECTIONS


def test_every_image_decodes_and_is_saved_as_png_and_svg(study):
    out, page, _, _ = study
    # TVMS, a time figure and three bands per signal, the diagnosis curve of each case (three: the varying one too)
    assert len(page.images) == 1 + len(study_signals(load_case("kumar-roy-2022"))) * 4 + 3
    for img in page.images:
        assert img["src"].startswith("data:image/png;base64,")
        data = base64.b64decode(img["src"].split(",", 1)[1])
        with Image.open(io.BytesIO(data)) as im:
            im.verify()
        png = out / "figures" / f"{img['alt']}.png"
        assert png.read_bytes() == data
        assert (out / "figures" / f"{img['alt']}.svg").read_text().lstrip().startswith("<?xml")


def _number(text):
    return float(text.strip())


def test_table_numbers_match_the_netcdf_results(study):
    out, page, _, _ = study
    rows = page.tables["mean-forces"][1:]
    files = sorted((out / "cases").glob("*.nc"))
    by_case = {}
    for path in files:
        ds = store.read(path)
        case = store.case_of(ds)
        crack = case.fault("sun", "crack")
        label = "healthy" if crack is None else f"{crack.severity:.0%} crack"
        by_case[label + (", speed +/- 3%" if case.operating.speed_profile else "")] = ds
    # the most cracked case again at a speed swinging +/- 3 % (the default --speed-swing)
    assert [r[0] for r in rows] == ["healthy", "30% crack", "30% crack, speed +/- 3%"]
    for row in rows:
        ds = by_case[row[0]]
        for cell, mesh in zip(row[1:], ("sun-planet_1", "gear1-gear2", "gear3-gear4")):
            assert _number(cell) == pytest.approx(float(ds.contact_force.sel(mesh=mesh).mean()), rel=1e-6)
    # the lines table: recompute the cracked case's sun-planet force spectrum from its file
    table = page.tables["lines-contact_force-sun-planet_1"]
    header, body = table[0], table[1:]
    ds = by_case["30% crack"]
    case = store.case_of(ds)
    from geardiag.model.torsional import mean_mesh_stiffness, modes, torsional_model

    natural = modes(torsional_model(case.drivetrain), mean_mesh_stiffness(case)[0]).frequencies_hz
    found = {p.label: p.amplitude for p in labelled_lines(signal_spectrum(ds, study_signals(case)[0]),
                                                          study_catalogue(case, natural))}
    column = header.index("30% crack [N]")
    checked = 0
    for row in body:
        if row[column].strip():
            assert _number(row[column]) == pytest.approx(found[row[0]], rel=1e-3), row[0]
            checked += 1
    assert checked >= 10
    assert any(row[0] == "f1m" for row in body)


def test_a_rerun_reuses_every_case(study, tmp_path):
    out, _, _, args = study
    stamps = {p: p.stat().st_mtime_ns for p in (out / "cases").glob("*.nc")}
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    assert {p: p.stat().st_mtime_ns for p in (out / "cases").glob("*.nc")} == stamps
    timings = _Page()
    timings.feed((out / "report.html").read_text())
    assert "0 case(s) simulated, 3 reused" in (out / "report.html").read_text()


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.fail("Chromium is needed to render the report: apt-get install chromium (.ci/run does)")


def _render(path, profile):
    cmd = [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           f"--user-data-dir={profile}", "--virtual-time-budget=10000", "--dump-dom", path.as_uri()]
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout
    body = re.search(r"<body[^>]*>", dom)
    assert body, "Chromium printed no page"
    return dict(re.findall(r'data-([a-z-]+)="([^"]*)"', body.group(0)))


def test_report_renders_in_a_real_browser(study, tmp_path):
    out, page, _, _ = study
    state = _render(out / "report.html", tmp_path / "profile")
    assert state.get("images") == "ok", state
    assert state.get("image-count") == str(len(page.images))
    assert "errors" not in state, state


def test_the_browser_check_catches_a_broken_image(study, tmp_path):
    out, _, _, _ = study
    broken = tmp_path / "broken.html"
    text = (out / "report.html").read_text()
    broken.write_text(text.replace("data:image/png;base64,", "data:image/png;base64,AAAA", 1))
    state = _render(broken, tmp_path / "profile")
    assert state.get("images", "").startswith("missing: tvms")
