"""The catalogue holds every item of IEC 62047-20 Tables 2, 3 and 4 with its marks.

The expected rows below are copied from the standard's Tables 2, 3 and 4 (marks per
category 1/2/3 and the spec column); the test parses them and compares with the CSV data.
"""

from __future__ import annotations

import pytest

from gyroqual.domain.catalogue import (
    definitions,
    get_item,
    items,
    items_for_kind,
    mandatory_items,
    missing_items,
)
from gyroqual.runfiles.kinds import RunKind

# The standard's Tables 2, 3 and 4 as read in docs/standard-notes.md section 1
# (item | name | cat 1/2/3 | spec ...)
GUIDE_ROWS = """
| 4.2.1 | storage temperature range | M M M | min, max | degC |
| 4.2.2 | operating temperature range | M M M | min, max | degC |
| 4.2.3 | storage humidity range (moisture sensitivity level) | o o o | - | % |
| 4.2.4 | mechanical shock, operating | M M M | max | m/s^2 (with duration, waveform) |
| 4.2.5 | mechanical shock, non-operating | M M M | max | m/s^2 |
| 4.2.6 | mechanical vibration, operating | M M M | max | m/s^2 (with frequency) |
| 4.2.7 | mechanical vibration, non-operating | M M M | max | m/s^2 |
| 4.2.8 | angular rate limit | M M M | max | deg/s |
| 4.2.9 | angular acceleration limit | M M M | max | deg/s^2 |
| 4.2.10 | maximum supply voltage | M M M | max | V |
| 4.2.11 | maximum supply current (constant-current driven devices only) | o o o | max | A |
| 4.3.1 | guaranteed operating temperature range | M M M | min, max | degC |
| 4.3.2 | guaranteed operating humidity range | M M M | max | % |
| 4.3.3 | supply voltage range | M M M | min, typ, max | V |
| 4.3.4 | current consumption | M M M | max | A |
| 4.3.5 | start-up current | o o M | max | A |
| 4.3.6 | power supply ripple requirement | o o M | max | Vpp |
| 4.3.7 | other environmental conditions (EMC, air pressure) | o o o | min, max | - |
| 4.3.8 | overload recovery time | o o M | max | s |
| 4.4.1 | measurement range | M M M | max | deg/s | - |
| 4.4.2 | nominal scale factor | M M M | typ | V/(deg/s) or LSB/(deg/s) | 5.1.3.1 |
| 4.4.3 | initial scale factor variation | o M M | min, max | % | 5.1.3.2 |
| 4.4.4 | scale factor variation with temperature / temperature coefficient | o M M | min, max | % (and %/degC) | 5.1.3.3, 5.1.3.4 |
| 4.4.5 | ratiometric error for scale factor | o o M | max | % | 5.1.3.5 |
| 4.4.6 | linearity | o o o | max | % of full scale | 5.1.3.6 |
| 4.4.7 | scale factor stability | n o M | typ | (fraction of full scale) | 5.1.3.7 |
| 4.4.8 | scale factor symmetry | n o M | typ | (fraction of aTYP) | 5.1.3.8 |
| 4.4.9 | cross axis sensitivity | o o M | max | % | 5.2 |
| 4.4.10 | nominal bias | M M M | typ | V or LSB | 5.3.3.1 |
| 4.4.11 | initial bias variation | o o M | min, max | deg/s | 5.3.3.2 |
| 4.4.12 | bias variation with temperature / temperature coefficient | o o M | min, max | deg/s (and (deg/s)/degC) | 5.3.3.6 |
| 4.4.13 | ratiometric error for bias (analogue output only) | o o M | max | V | 5.3.3.3 |
| 4.4.14 | bias repeatability (switch on to switch off) | o o M | min, max | deg/s | 5.3.3.4 |
| 4.4.15 | bias hysteresis | o o M | max | deg/s | 5.3.3.7 |
| 4.4.16 | linear g sensitivity | o o M | max | (deg/s)/g | 5.3.3.8 |
| 4.4.17 | bias drift after power on | o o M | max | deg/s | 5.3.3.5 |
| 4.4.18 | in-band noise | o o M | max | deg/s rms (density (deg/s)/sqrt(Hz)) | 5.4.5.1 |
| 4.4.19 | broadband noise | o o M | max | deg/s rms | 5.4.5.1 |
| 4.4.20 | angular random walk | o o M | max | deg/sqrt(h) or (deg/h)/sqrt(Hz) | 5.4.5.2 |
| 4.4.21 | bias instability | o o M | max | deg/s (often quoted in deg/h) | 5.4.5.3 |
| 4.4.22 | start-up time | o o M | max | s | 5.3.3.9 |
| 4.4.23 | frequency band | M M M | min | Hz | 5.5 |
| 4.4.24 | gain peak (with its frequency) | o o o (?) | max | dB | 5.5 |
| 4.4.25 | resolution | o o M (?) | max | deg/s | 5.6 |
"""


def _guide() -> dict[str, tuple[str, tuple[str, ...], tuple[str, ...]]]:
    out = {}
    for line in GUIDE_ROWS.strip().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        code, name, marks, spec = cells[0], cells[1], cells[2], cells[3]
        marks_t = tuple(marks.replace("(?)", "").split())
        spec_t = () if spec == "-" else tuple(s.strip() for s in spec.split(","))
        out[code] = (name, marks_t, spec_t)
    return out


def test_every_guide_item_present_with_its_marks_and_spec() -> None:
    guide = _guide()
    # 11 items in Table 2, 8 in Table 3, 25 in Table 4 (counted in the guide).
    assert len(guide) == 11 + 8 + 25
    got = {i.code: i for i in items()}
    assert set(got) == set(guide)
    for code, (name, marks, spec) in guide.items():
        item = got[code]
        assert item.marks == marks, code
        assert item.spec == spec, code
        assert item.name == name, code
        assert item.table == int(code.split(".")[1]), code


def test_measurable_items_name_result_keys_and_kinds() -> None:
    # Every Table 4 item with a measuring clause (all but 4.4.1) names the result keys that
    # measure it and the run kinds producing them.
    for item in items():
        if item.table == 4 and item.code != "4.4.1":
            assert item.clause, item.code
            assert item.result_keys, item.code
            assert item.run_kinds, item.code
    assert get_item("4.4.20").result_keys == ("arw",)  # type: ignore[union-attr]
    assert get_item("4.4.21").result_keys == (  # type: ignore[union-attr]
        "bias_instability",
        "bias_instability_allan_minimum",
    )
    assert get_item("4.4.2").result_keys == ("scale_factor",)  # type: ignore[union-attr]
    assert get_item("9.9.9") is None
    static = {i.code for i in items_for_kind(RunKind.static)}
    assert static == {"4.4.10", "4.4.11", "4.4.18", "4.4.19", "4.4.20", "4.4.21"}


def test_mandatory_items_per_category() -> None:
    # Table 4 items marked M for category 1 in the guide: 4.4.1, 4.4.2, 4.4.10, 4.4.23.
    cat1 = [i.code for i in mandatory_items(1) if i.table == 4]
    assert cat1 == ["4.4.1", "4.4.2", "4.4.10", "4.4.23"]
    # Category 2 adds 4.4.3 and 4.4.4 (marks "o M M").
    cat2 = [i.code for i in mandatory_items(2) if i.table == 4]
    assert cat2 == ["4.4.1", "4.4.2", "4.4.3", "4.4.4", "4.4.10", "4.4.23"]
    # 4.4.13 is analogue output only: mandatory for a V-output category 3 part, not for LSB.
    assert get_item("4.4.13") in mandatory_items(3, "V")
    assert get_item("4.4.13") not in mandatory_items(3, "LSB")
    with pytest.raises(ValueError, match="category must be 1, 2 or 3"):
        mandatory_items(4)


def test_missing_items_of_a_plan() -> None:
    # A category 1 plan needs a rate sweep (4.4.2), a static run (4.4.10) and a frequency
    # response (4.4.23); with only the static run the other two are missing.
    missing = missing_items(category=1, output_kind="LSB", measurements=[("static", {})])
    assert [i.code for i in missing] == ["4.4.2", "4.4.23"]
    full = [("static", {}), ("rate_sweep", {}), ("frequency_response", {})]
    assert missing_items(category=1, output_kind="LSB", measurements=full) == ()
    # Category 2: 4.4.4 needs rate sweeps at several temperatures (Table 5 T1..Tm+1).
    missing2 = missing_items(category=2, output_kind="LSB", measurements=full)
    assert [i.code for i in missing2] == ["4.4.4"]
    with_t = [*full, ("rate_sweep", {"temperatures_degc": [-40.0, 25.0, 85.0]})]
    assert missing_items(category=2, output_kind="LSB", measurements=with_t) == ()


def test_definition_vocabulary() -> None:
    names = {d.definition for d in definitions("4.4.21")}
    assert names == {"allan_min_over_0664", "allan_min_raw"}
    assert {d.definition for d in definitions("4.4.20")} == {"allan_tau1", "noise_density"}
    assert {d.definition for d in definitions("4.4.6")} == {"pct_full_scale", "absolute"}
    catalogue_keys = {k for i in items() for k in i.result_keys}
    for d in definitions():
        assert set(d.result_keys) <= catalogue_keys, d
