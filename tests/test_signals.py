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
    assert info == {"file": str(path), "format": "npy", "column": None, "n_samples": 5}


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
    assert info == {"file": str(path), "format": "csv", "column": "ax", "n_samples": 3}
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
