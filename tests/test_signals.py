"""bearing_app.study.signals.read_signal directly: .npy and CSV files, and the refusals, each a
ValueError naming the file (and the column and line where they apply)."""

import numpy as np
import pytest

from bearing_app.study.signals import SignalError, read_signal


def test_npy_is_read_as_float64(tmp_path):
    path = tmp_path / "x.npy"
    np.save(path, np.arange(5, dtype=np.int32))
    x, info = read_signal(str(path))
    assert x.dtype == np.float64
    np.testing.assert_array_equal(x, [0.0, 1.0, 2.0, 3.0, 4.0])
    assert info == {"file": str(path), "format": "npy", "column": None, "start": 0,
                    "n_samples": 5, "file_samples": 5, "fs_hz": None}


def test_npy_accepts_a_path_object(tmp_path):
    path = tmp_path / "x.npy"
    np.save(path, np.array([1.5, -2.0]))
    x, info = read_signal(path)
    np.testing.assert_array_equal(x, [1.5, -2.0])
    assert info["file"] == str(path)


def test_csv_with_header_takes_ax_by_default_and_any_column_by_name(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("t,ay,ax\n0,10,1.5\n1,20,2.5\n2,30,-3\n")
    x, info = read_signal(str(path))
    np.testing.assert_array_equal(x, [1.5, 2.5, -3.0])
    assert info == {"file": str(path), "format": "csv", "column": "ax", "start": 0,
                    "n_samples": 3, "file_samples": 3, "fs_hz": None}
    y, info = read_signal(str(path), column="ay")
    np.testing.assert_array_equal(y, [10.0, 20.0, 30.0])
    assert info["column"] == "ay"


def test_csv_without_ax_takes_the_first_numeric_column(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("name,value\na,1\nb,2\n")
    x, info = read_signal(str(path))
    np.testing.assert_array_equal(x, [1.0, 2.0])
    assert info["column"] == "value"


def test_csv_comment_and_blank_lines_are_skipped_and_lines_counted(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("# written by a test\n\nax\n# between samples\n0.25\n\n0.5\nabc\n")
    with pytest.raises(ValueError, match=r"line 8, column 'ax': 'abc' is not a number"):
        read_signal(str(path))
    path.write_text("# written by a test\n\nax\n# between samples\n0.25\n\n0.5\n")
    x, info = read_signal(str(path))
    np.testing.assert_array_equal(x, [0.25, 0.5])
    assert info["n_samples"] == 2


def test_a_bad_column_is_a_value_error_naming_it_and_the_columns(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("t,ax\n0,1\n1,2\n")
    with pytest.raises(ValueError) as err:
        read_signal(str(path), column="ay")
    assert isinstance(err.value, SignalError) and err.value.argument == "column"
    assert str(err.value) == f"column = 'ay' is not a column of {str(path)!r}; columns: t, ax"


def test_a_column_for_an_npy_file_is_refused(tmp_path):
    path = tmp_path / "x.npy"
    np.save(path, np.zeros(3))
    with pytest.raises(SignalError, match="column applies to CSV signals") as err:
        read_signal(str(path), column="ax")
    assert err.value.argument == "column"


@pytest.mark.parametrize("body, fragment", [
    ("", "is empty (no header line and no samples)"),
    ("ax\n", "has a header but contains no samples"),
    ("1,2\n3,4\n", "has no header line (line 1 is numbers)"),
    ("t,ax\n0,1\n1\n", "line 3 has 1 fields, the header has 2"),
    ("t,ax\n0,1\n1,\n", "column 'ax' contains NaN, inf or an empty cell (1 of 2 samples, "
                        "first at line 3)"),
])
def test_bad_csv_files_name_the_file_and_the_line(tmp_path, body, fragment):
    path = tmp_path / "bad.csv"
    path.write_text(body)
    with pytest.raises(SignalError) as err:
        read_signal(str(path))
    assert err.value.argument == "path"
    assert repr(str(path)) in str(err.value) and fragment in str(err.value)


def test_missing_file_and_nonfinite_npy(tmp_path):
    with pytest.raises(ValueError, match="cannot read .*missing.csv.*No such file"):
        read_signal(str(tmp_path / "missing.csv"))
    path = tmp_path / "x.npy"
    np.save(path, np.array([0.0, np.nan, 1.0]))
    with pytest.raises(ValueError, match=r"NaN or inf \(1 of 3 samples, first at index 1\)"):
        read_signal(str(path))


# ----------------------------------------------------------------------------------------------
# CSV dialects: the delimiter, decimal commas, a byte-order mark
# ----------------------------------------------------------------------------------------------


def test_semicolon_csv_with_decimal_commas_is_read(tmp_path):
    """What a spreadsheet in a German or French locale writes (with CRLF line ends)."""
    path = tmp_path / "eu.csv"
    path.write_bytes("t;ax;ay\r\n0;0,25;1\r\n0,5;-1,5;2\r\n1;2e-3;3\r\n".encode())
    x, info = read_signal(path)
    np.testing.assert_array_equal(x, [0.25, -1.5, 0.002])
    assert info["column"] == "ax"
    y, _ = read_signal(path, column="t")
    np.testing.assert_array_equal(y, [0.0, 0.5, 1.0])


def test_tab_separated_csv_is_read(tmp_path):
    path = tmp_path / "s.tsv"
    path.write_text("t\tv\n0\t1.5\n1\t-2\n")
    x, info = read_signal(path)
    np.testing.assert_array_equal(x, [0.0, 1.0])       # no ax: the first numeric column
    assert info["column"] == "t"
    np.testing.assert_array_equal(read_signal(path, column="v")[0], [1.5, -2.0])


def test_a_comma_csv_keeps_its_decimal_points_and_refuses_decimal_commas(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text('t,ax\n0,"0,25"\n')                 # quoted: one field, but no number
    with pytest.raises(SignalError, match=r"line 2, column 'ax': '0,25' is not a number"):
        read_signal(path)


@pytest.mark.parametrize("body", ["\ufeffax,ay\n0.25,1\n0.5,2\n",
                                  "\ufeff# exported by a spreadsheet\nax,ay\n0.25,1\n0.5,2\n",
                                  "# a comment\n\ufeffax,ay\n0.25,1\n0.5,2\n"])
def test_a_byte_order_mark_is_not_part_of_the_first_column_name(tmp_path, body):
    path = tmp_path / "bom.csv"
    path.write_text(body, encoding="utf-8")
    x, info = read_signal(path, column="ax")
    np.testing.assert_array_equal(x, [0.25, 0.5])
    assert info["column"] == "ax"
    assert read_signal(path)[1]["column"] == "ax"       # and ax is found by default


@pytest.mark.parametrize("body, hint", [
    ("t;ax\n0;1\n1,2\n", "line 3 has 1 fields, the header has 2 (the header is split at ';'; "
                         "this line also contains ',')"),
    ("ax\n0,25\n", "line 2 has 2 fields, the header has 1 (decimal commas? in a one-column "
                   "file ',' separates fields: use decimal points)"),
])
def test_a_line_with_other_fields_hints_at_the_delimiter(tmp_path, body, hint):
    path = tmp_path / "s.csv"
    path.write_text(body)
    with pytest.raises(SignalError) as err:
        read_signal(path)
    assert hint in str(err.value)


# ----------------------------------------------------------------------------------------------
# Windows and large files
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["npy", "csv"])
def test_a_window_is_the_slice_of_the_file(tmp_path, fmt):
    full = np.arange(50, dtype=float) * 0.5
    path = tmp_path / f"x.{fmt}"
    if fmt == "npy":
        np.save(path, full)
    else:
        path.write_text("ax\n" + "".join(f"{v!r}\n" for v in full.tolist()))
    x, info = read_signal(path, start=10, length=7)
    np.testing.assert_array_equal(x, full[10:17])
    assert (info["start"], info["n_samples"], info["file_samples"]) == (10, 7, 50)
    x, info = read_signal(path, start=45)                # to the end
    np.testing.assert_array_equal(x, full[45:])
    assert info["n_samples"] == 5


@pytest.mark.parametrize("start, length, argument, fragment", [
    (50, None, "start", "start = 50 is beyond the last sample of"),
    (40, 11, "length", "length = 11 runs past the end of"),
    (-1, None, "start", "start = -1 is outside the allowed range [0, inf) (samples)"),
    (0, 0, "length", "length = 0 is outside the allowed range [1, inf) (samples)"),
])
def test_a_window_outside_the_file_names_start_or_length(tmp_path, start, length, argument,
                                                         fragment):
    path = tmp_path / "x.npy"
    np.save(path, np.zeros(50))
    with pytest.raises(ValueError) as err:
        read_signal(path, start=start, length=length)
    assert str(err.value).startswith(argument) and fragment in str(err.value)
    if isinstance(err.value, SignalError):
        assert err.value.argument == argument


def test_only_samples_in_the_window_must_be_finite_and_the_first_bad_one_is_located(tmp_path):
    a = np.arange(30, dtype=float)
    a[[3, 20]] = np.nan
    np.save(tmp_path / "x.npy", a)
    x, _ = read_signal(tmp_path / "x.npy", start=5, length=10)
    np.testing.assert_array_equal(x, a[5:15])
    with pytest.raises(SignalError, match=r"\(1 of 10 samples, first at index 20\)"):
        read_signal(tmp_path / "x.npy", start=15, length=10)
    csv = tmp_path / "x.csv"
    # rows 0..19 on lines 3..22, then a comment and an empty cell (row 20) on line 24
    body = ["# header comment", "ax"] + [repr(float(i)) for i in range(20)] + ["# gap", '""']
    body += [repr(float(i)) for i in range(21, 30)]
    csv.write_text("\n".join(body) + "\n")
    with pytest.raises(SignalError, match=r"first at line 24\)"):
        read_signal(csv, start=15, length=10)


def test_an_npy_file_is_opened_without_reading_its_samples(tmp_path):
    """Memory-mapped: opening 2 million samples and reading 1000 of them allocates ~8 kB."""
    import tracemalloc

    from bearing_app.study.signals import open_signal

    path = tmp_path / "long.npy"
    np.save(path, np.linspace(0.0, 1.0, 2_000_000))
    tracemalloc.start()
    try:
        sig = open_signal(path)
        x, _ = sig.read(1_000_000, 1000)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert sig.n_samples == 2_000_000 and x.size == 1000
    assert peak < 1_000_000, peak                         # the whole file would be 16 MB


def test_a_csv_above_the_size_limit_is_refused_before_reading(tmp_path, monkeypatch):
    from bearing_app.study import signals

    path = tmp_path / "big.csv"
    path.write_text("ax\n" + "0.5\n" * 1000)
    monkeypatch.setattr(signals, "MAX_CSV_BYTES", 1000)
    with pytest.raises(SignalError) as err:
        read_signal(path)
    assert err.value.argument == "path"
    assert f"{str(path)!r} is 0.004 MB; a CSV signal may have at most 0.001 MB" in str(err.value)
    assert "numpy.save" in str(err.value)
