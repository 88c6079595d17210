"""Lab data files as instruments and spreadsheets write them (poromech.fitting.tables)."""

import codecs

import numpy as np
import pytest

import poromech as pm
from poromech.fitting.tables import parse_header, read_table

T = np.array([0.0, 30.0, 60.0, 120.0])  # s
DELTA = np.array([0.0, 1.25e-4, 2.5e-4, 4.0e-4])  # m
LOAD = np.array([-1000.0, -1500.0, -2000.0, -2500.0])  # Pa
AREA = 2e-4  # m^2
CREEP = pm.Consolidation(-1000.0)


def write(tmp_path, text: str | bytes, name="data.csv"):
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def rows(header: str, columns, delimiter=",", fmt=repr) -> str:
    lines = [header]
    for values in zip(*columns, strict=True):
        lines.append(delimiter.join(fmt(float(v)) for v in values))
    return "\n".join(lines) + "\n"


# The header styles of the Must-show list: (header, time factor, delta factor): the file's
# numbers are T / time factor and DELTA / delta factor.
STYLES = {
    "brackets": ("t [s],delta [mm]", 1.0, 1e-3),
    "brackets, no space": ("t[s],delta[mm]", 1.0, 1e-3),
    "parentheses, words": ("Time (min),Deflection (mm)", 60.0, 1e-3),
    "hours": ("time (h),delta (um)", 3600.0, 1e-6),
    "suffixes": ("t_s,delta_m", 1.0, 1.0),
    "suffixes with prefixes": ("t_min,delta_mm", 60.0, 1e-3),
    "quantity calculus": ("t / s,delta / mm", 1.0, 1e-3),
    "SI, no units": ("t,delta", 1.0, 1.0),
    "micro sign": ("Elapsed time [s],δ [µm]", 1.0, 1e-6),
    "displacement of a creep test": ("t [s],Displacement (mm)", 1.0, 1e-3),
    "an index and a temperature skipped": ("index,t [s],T [degC],delta [mm]", 1.0, 1e-3),
}


@pytest.mark.parametrize("style", list(STYLES))
def test_a_creep_file_in_each_header_style_reads_to_the_same_si_data(tmp_path, style):
    header, ft, fd = STYLES[style]
    columns = [T / ft, DELTA / fd]
    if "index" in header:
        columns = [np.arange(T.size), T / ft, np.full(T.size, 21.5), DELTA / fd]
    exp = pm.Experiment.from_csv(write(tmp_path, rows(header, columns)), CREEP)
    assert exp.observed == "delta"
    np.testing.assert_allclose(exp.t, T, rtol=1e-14)
    np.testing.assert_allclose(exp.data, DELTA, rtol=1e-14)


def test_excel_csv_utf8_with_its_byte_order_mark(tmp_path):
    text = rows("t [s],delta [mm]", [T, DELTA * 1e3])
    exp = pm.Experiment.from_csv(write(tmp_path, codecs.BOM_UTF8 + text.encode()), CREEP)
    np.testing.assert_allclose(exp.data, DELTA, rtol=1e-14)


def test_utf16_with_its_mark_and_windows_1252(tmp_path):
    text = rows("t [s],delta [µm]", [T, DELTA * 1e6])
    for name, data in (("u16.csv", text.encode("utf-16")), ("w.csv", text.encode("cp1252"))):
        exp = pm.Experiment.from_csv(write(tmp_path, data, name), CREEP)
        np.testing.assert_allclose(exp.data, DELTA, rtol=1e-14)


def test_semicolons_and_decimal_commas_as_european_spreadsheets_write(tmp_path):
    def comma(v):
        return f"{v:.6g}".replace(".", ",")

    text = rows("Zeit t [min];delta [mm]", [T / 60, DELTA * 1e3], ";", comma)
    text = text.replace("Zeit t", "t")
    exp = pm.Experiment.from_csv(write(tmp_path, text), CREEP)
    np.testing.assert_allclose(exp.t, T, rtol=1e-6)
    np.testing.assert_allclose(exp.data, DELTA, rtol=1e-6)


def test_tabs(tmp_path):
    path = write(tmp_path, rows("t (s)\tdelta (mm)", [T, DELTA * 1e3], "\t"))
    exp = pm.Experiment.from_csv(path, CREEP)
    np.testing.assert_allclose(exp.data, DELTA, rtol=1e-14)


@pytest.mark.parametrize("header", ["force [N]", "F [N]", "load [kN]", "Reaction force (mN)"])
def test_a_force_with_the_area_is_the_reaction_stress(tmp_path, header):
    scale = {"force [N]": 1.0, "F [N]": 1.0, "load [kN]": 1e3, "Reaction force (mN)": 1e-3}
    relax = pm.Consolidation(displacement=pm.RampHold(1e-4, ramp_time=10.0))
    text = rows(f"t [s],{header}", [T, LOAD * AREA / scale[header]])
    path = write(tmp_path, text)
    exp = pm.Experiment.from_csv(path, relax, area=f"{AREA * 1e4} cm^2")
    assert exp.observed == "load"
    np.testing.assert_allclose(exp.data, LOAD, rtol=1e-13)
    with pytest.raises(ValueError, match=r"is a force: give the sample's area") as info:
        pm.Experiment.from_csv(path, relax)
    assert header in str(info.value) and str(path) in str(info.value)


def test_a_stress_in_kpa_and_a_volume_flow_rate_with_the_area(tmp_path):
    relax = pm.Consolidation(displacement=pm.RampHold(1e-4, 10.0))
    stress = pm.Experiment.from_csv(
        write(tmp_path, rows("t [s],stress [kPa]", [T, LOAD / 1e3])), relax
    )
    np.testing.assert_allclose(stress.data, LOAD, rtol=1e-14)
    q = np.array([1e-6, 2e-6, 3e-6, 4e-6])  # m/s
    text = rows("dp [kPa],Q [mL/min]", [np.array([1, 2, 3, 4.0]), q * AREA * 6e7])
    steady = pm.Experiment.from_csv(write(tmp_path, text, "perm.csv"),
                                    pm.FluidDriven(pressure_drop=0.0), area=AREA)  # fmt: skip
    assert steady.steady and steady.observed == "flux"
    np.testing.assert_allclose(steady.data, q, rtol=1e-13)
    np.testing.assert_allclose(steady.problem.pressure_drop, [1e3, 2e3, 3e3, 4e3], rtol=1e-14)


def test_a_missing_column_lists_the_columns_found(tmp_path):
    path = write(tmp_path, rows("time [s],strain [%]", [T, DELTA]))
    with pytest.raises(ValueError) as info:
        pm.Experiment.from_csv(path, CREEP, observed="delta")
    text = str(info.value)
    assert "no column 'delta'" in text and "'time [s]' as t" in text
    assert "'strain [%]' skipped" in text
    with pytest.raises(ValueError, match=r"no measured quantities.*'strain \[%\]' skipped"):
        pm.Experiment.from_csv(path, CREEP)


def test_unreadable_text_and_bad_cells_name_the_file(tmp_path):
    path = write(tmp_path, b"t [s],delta [mm]\n0,\x81\x8d\x90\n")  # not UTF-8 nor cp1252
    with pytest.raises(ValueError, match=r"data.csv: cannot be read as text"):
        pm.Experiment.from_csv(path, CREEP)
    path = write(tmp_path, "t [s];delta [mm]\n0;1,5\n1;x\n", "bad.csv")
    with pytest.raises(ValueError, match=r"bad.csv, line 3, column 'delta \[mm\]': 'x' is not"):
        pm.Experiment.from_csv(path, CREEP)
    path = write(tmp_path, "t [s],delta [mm\n0,1\n", "open.csv")
    with pytest.raises(ValueError, match=r"open.csv: cannot read the header 'delta \[mm'"):
        pm.Experiment.from_csv(path, CREEP)
    path = write(tmp_path, "t [s],delta [mm],deflection [um]\n0,1,2\n", "twice.csv")
    with pytest.raises(ValueError, match=r"'delta \[mm\]' and 'deflection \[um\]' are both"):
        pm.Experiment.from_csv(path, CREEP)


def test_a_unit_of_the_wrong_dimension_names_the_column(tmp_path):
    path = write(tmp_path, rows("t [s],delta [kPa]", [T, DELTA]))
    with pytest.raises(pm.units.UnitsError, match=r"delta"):
        pm.Experiment.from_csv(path, CREEP)


def test_more_points_than_a_run_records_is_refused_before_any_solve():
    from poromech.solver import MAX_OUTPUT_TIMES

    n = MAX_OUTPUT_TIMES + 1
    with pytest.raises(ValueError, match=rf"t holds {n} points, more than a run records"):
        pm.Experiment(CREEP, np.linspace(0, 1, n), delta=np.zeros(n))


def test_the_header_reader_on_its_own():
    assert parse_header("pressure_drop_kPa") == ("pressure_drop", "kPa")
    assert parse_header("F [Hz]") == (None, "Hz")  # one letter: the unit decides
    assert parse_header("T [degC]") == (None, "degC") and parse_header("T [min]") == ("t", "min")
    assert parse_header("q") == ("flux", None) and parse_header("Q (uL/s)") == ("flow_rate", "uL/s")
    assert parse_header("sigma [mm]") == ("sigma", "mm")


def test_read_table_reports_what_it_read(tmp_path):
    table = read_table(write(tmp_path, rows("t [s],T [degC],delta [mm]", [T, T, DELTA])))
    assert table.headers == ("t [s]", "T [degC]", "delta [mm]")
    assert table.read_as == {"t [s]": "t", "delta [mm]": "delta"}
    assert table.columns["delta"][1] == "mm"
