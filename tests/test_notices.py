"""The command-line entry points show a warning as one ``notice:`` line, without a source location."""
import warnings

from uavmarl.notices import one_line_warnings


def test_a_warning_is_one_notice_line_without_its_location(capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        one_line_warnings()
        warnings.warn("a message", UserWarning, stacklevel=1)
    assert capsys.readouterr().err == "notice: a message\n"
