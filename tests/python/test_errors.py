"""Bad input from Python ends as nhtrack.InvalidInput: bytes that are not UTF-8 in a file, in
load_text's text or in a `set` value (issue 19: UnicodeDecodeError and TypeError)."""
import pytest

import nhtrack

INIT = "initial_state: {x_m: 0, y_m: 0, theta_rad: 0, v_m_per_s: 0, w_rad_per_s: 0}\n"


def test_a_file_with_bytes_that_are_not_utf8_gives_invalid_input(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_bytes(b"name: t\nduration_s: 5\nreference: {type: line, speed_m_per_s: 1\xff}\n"
                  + INIT.encode())
    with pytest.raises(nhtrack.InvalidInput) as e:
        nhtrack.load(str(p))
    # the byte is shown escaped, and the message keeps its rule after it
    assert "\\xff" in str(e.value)
    assert e.value.field == "reference.speed_m_per_s"
    assert "\\xff" in e.value.value
    assert e.value.rule


def test_a_set_value_with_bytes_that_are_not_utf8_gives_invalid_input():
    # "\udcff" is how Python decodes the byte 0xff from a file name or argv (surrogateescape)
    with pytest.raises(nhtrack.InvalidInput) as e:
        nhtrack.load("line", set={"reference.speed_m_per_s": "1\udcff"})
    assert str(e.value).startswith("--set reference.speed_m_per_s=1\\xff: ")
    assert e.value.field == "reference.speed_m_per_s"


def test_load_text_with_bytes_that_are_not_utf8_gives_invalid_input():
    with pytest.raises(nhtrack.InvalidInput) as e:
        nhtrack.load_text("name: t\nduration_s: 5\nreference: {type: line, speed_m_per_s: 1\udcff}\n"
                          + INIT, "text")
    assert "\\xff" in str(e.value)
