"""Allan deviation against published reference tables.

NBS14 (NIST SP 1065 p. 107), the OCXO record with Stable32 1.60 results, and the maximal-
overlap Allan variance that SMAC-Group/avar published for a real ADIS16405 log. The files are
the project's shared reference data set, read where CI lays it beside the repository.
"""

from __future__ import annotations

import csv
import gzip
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis import noise
from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.procedures import analyze_run

REF = Path(__file__).resolve().parents[2].parent / "shared" / "reference"
ALLAN = REF / "allan"
ADIS = REF / "real-gyro" / "adis16405"

pytestmark = pytest.mark.skipif(not REF.exists(), reason="reference data not mounted")


def _nbs14() -> np.ndarray:
    return np.loadtxt(ALLAN / "nbs14" / "nbs14_freq_9samples.csv", comments="#", skiprows=3)


def _published_nbs14() -> dict[str, tuple[float, float]]:
    with open(ALLAN / "nbs14" / "nbs14_published_deviations.csv") as fh:
        rows = [r for r in csv.reader(line for line in fh if not line.startswith("#"))]
    return {r[0]: (float(r[1]), float(r[2])) for r in rows[1:]}


def test_nbs14_adev_and_oadev_every_published_digit() -> None:
    y = _nbs14()
    pub = _published_nbs14()
    a = noise.adev(y, 1.0, [1.0, 2.0])
    o = noise.overlapping_adev(y, 1.0, [1.0, 2.0])
    # published with 7 significant digits: ours rounded to 7 digits equals every one
    for got, want in zip(a.adev, pub["ADEV_nonoverlapping"], strict=True):
        assert float(f"{got:.7g}") == want
    for got, want in zip(o.adev, pub["OADEV_overlapping"], strict=True):
        assert float(f"{got:.7g}") == want
    assert list(o.n_terms) == [8, 6]  # 9 samples: N + 1 - 2m second differences


def _ocxo() -> np.ndarray:
    f = np.loadtxt(ALLAN / "ocxo_stable32" / "ocxo_frequency.txt", comments="#")
    return f / 1e7 - 1.0


def _stable32(name: str) -> np.ndarray:
    # columns: AF, Tau, #, Alpha, Min Sigma, Sigma, Max Sigma
    return np.loadtxt(ALLAN / "ocxo_stable32" / name, comments="#")


def test_ocxo_nonoverlapping_adev_with_intervals_matches_stable32() -> None:
    rows = _stable32("adev_octave.txt")
    c = noise.adev(_ocxo(), 1.0, rows[:, 1], alpha=rows[:, 3].astype(int))
    assert_allclose(c.n_terms, rows[:, 2])
    # Stable32 prints 5 significant digits (5e-5 relative at worst) for every AF but the
    # last (m = 2048, 8 differences), where it differs by 1.1e-4 (its input data were
    # normalised to f/1e7, not f/1e7 - 1); allantools' own test allows 2e-4 here.
    assert_allclose(c.adev[:-1], rows[:-1, 5], rtol=6e-5)
    assert_allclose(c.adev[-1], rows[-1, 5], rtol=2e-4)
    # interval: 5 printed digits (5e-5 each) plus Greenhall's 3-digit table constants (the
    # r > d + 1 cases, e.g. a0 = 0.852): at most 3.6e-4 found, 4e-4 allowed
    assert_allclose(c.lower, rows[:, 4], rtol=4e-4)
    assert_allclose(c.upper, rows[:, 6], rtol=4e-4)


def test_ocxo_overlapping_interval_widths_match_stable32() -> None:
    rows = _stable32("oadev_octave.txt")
    c = noise.overlapping_adev(_ocxo(), 1.0, rows[:, 1], alpha=rows[:, 3].astype(int))
    assert_allclose(c.n_terms, rows[:, 2])
    # README: the Sigma column is normalised differently (5e-4 below m = 4096, 1.2e-3 at
    # m = 4096): compare the interval relative to sigma
    assert_allclose(c.adev, rows[:, 5], rtol=1.3e-3)
    # ratio of two 5-digit numbers (1e-4) plus the 3-digit table constants: 4e-4
    assert_allclose(c.lower / c.adev, rows[:, 4] / rows[:, 5], rtol=4e-4)
    assert_allclose(c.upper / c.adev, rows[:, 6] / rows[:, 5], rtol=4e-4)


def test_ocxo_overlapping_all_taus_match_stable32() -> None:
    rows = _stable32("stable32_oadev_alltau.txt")
    c = noise.overlapping_adev(_ocxo(), 1.0, rows[:, 1], alpha=0)
    assert_allclose(c.n_terms, rows[:, 2])
    assert_allclose(c.adev, rows[:, 5], rtol=4e-5 + 5e-5)  # README: ~4e-5, plus 5 digits


def test_ocxo_noise_identification_matches_stable32_where_lag1_applies() -> None:
    rows = _stable32("oadev_octave.txt")
    y = _ocxo()
    c = noise.overlapping_adev(y, 1.0, rows[:, 1])
    many = (y.size // rows[:, 0]) >= 30  # lag-1 autocorrelation needs >= 30 averages
    assert many.sum() == 10
    assert_allclose(c.alpha[many], rows[many, 3])


def _adis() -> tuple[np.ndarray, dict[str, list[tuple[int, float]]]]:
    with gzip.open(ADIS / "adis16405_imu1_gyro_100Hz_dps.csv.gz", "rb") as fh:
        header = fh.readline().decode().strip().split(",")
        body = fh.read().replace(b",", b" ").decode()
    data = np.fromstring(body, dtype=np.float64, sep=" ").reshape(-1, len(header))
    assert header == ["gyro_x_dps", "gyro_y_dps", "gyro_z_dps"] and data.shape[0] == 1_000_000
    ref: dict[str, list[tuple[int, float]]] = {}
    with open(ADIS / "adis_av_reference_MOAV.csv") as fh:
        for r in csv.DictReader(fh):
            ref.setdefault(r["channel"], []).append(
                (int(r["m_samples"]), float(r["allan_variance"]))
            )
    return data, ref


@pytest.fixture(scope="module")
def adis() -> tuple[np.ndarray, dict[str, list[tuple[int, float]]]]:
    return _adis()


@pytest.mark.parametrize("col,channel", [(0, "Gyro_X"), (1, "Gyro_Y"), (2, "Gyro_Z")])
def test_adis16405_published_allan_variance_every_tau(
    adis: tuple[np.ndarray, dict[str, list[tuple[int, float]]]], col: int, channel: str
) -> None:
    data, ref = adis
    ms = np.array([m for m, _ in ref[channel]])
    want = np.array([v for _, v in ref[channel]])
    c = noise.overlapping_adev(data[:, col], 0.01, ms * 0.01)
    assert_allclose(c.tau_s, ms * 0.01)
    # README: 5 significant figures were reproduced by an independent check; we agree to
    # 3.6e-6 relative (the package's own summation), so 1e-5 = the 5 figures stated
    assert_allclose(c.adev**2, want, rtol=1e-5)


@pytest.mark.parametrize("col,channel", [(0, "Gyro_X"), (1, "Gyro_Y"), (2, "Gyro_Z")])
def test_adis16405_default_stored_series_holds_every_published_octave_tau(
    adis: tuple[np.ndarray, dict[str, list[tuple[int, float]]]], col: int, channel: str
) -> None:
    """The static run's stored Allan series (default grid "octave+decade", run-files.md)
    has every tau of the published maximal-overlap table (m = 2^k up to N/3) as a point of
    its own: compared at 1e-5 relative (the table's 5 figures) with no interpolation."""
    data, ref = adis
    n = data.shape[0]
    t = np.arange(n) * 0.01
    run = analyze_run(
        "static", {"t": t, "out": data[:, col]}, conditions=Conditions(), device=Device()
    )
    allan = run.series["allan"]
    assert allan.meta["tau_grid"] == "octave+decade"
    m = np.rint(np.asarray(allan.columns["tau_s"]) / 0.01).astype(np.int64)
    octaves = [2**k for k in range(int(np.log2((n - 1) // 3)) + 1)]
    assert set(octaves) <= set(m.tolist())  # every octave tau up to N/3 is stored
    adev = np.asarray(allan.columns["adev_dps"])
    for m_ref, avar_ref in ref[channel]:
        (at,) = np.flatnonzero(m == m_ref)  # the point itself, never an interpolation
        assert_allclose(adev[at] ** 2, avar_ref, rtol=1e-5)
    # the decade taus are still there beside them (1, 1.26, 1.58 ... s)
    assert {100, 126, 158, 200, 251} <= set(m.tolist())
